#pragma once
// Numbers as text, the same way everywhere: in error messages (which quote a
// value so that it can be found in the file) and in the TOML files the
// project writes (which must read back as floats).

#include <sstream>
#include <string>

namespace lippmann::common {

/// `v` with up to `precision` significant digits (17: reads back exactly).
inline std::string format_number(double v, int precision = 17) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

/// A TOML float: as format_number, with ".0" added to a whole number so that
/// it reads back as a float, not an integer ("nan" and "inf" stay as they are).
inline std::string toml_float(double v, int precision = 17) {
  std::string t = format_number(v, precision);
  if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
  return t;
}

}  // namespace lippmann::common
