#pragma once
// The kinds of value a configuration key holds. Each kind reads its value from
// a TOML table and checks it (bad input: an InputError naming the file, the
// key and the value, through TomlReader::fail), prints it back as TOML
// (lippmannd --print-config), and says in words what it accepts (the
// "values" column of docs/daemon.md's table). config_schema.cpp gives every
// key one of them.
//
// A kind is a small struct (its members, if any, its settings) with
//   std::optional<V> read(TomlReader&, const std::string& key);  // nothing: the key is absent
//   std::optional<std::string> print(const V&);                   // nothing: unset
//   std::string accepts();

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "formats/errors.h"
#include "formats/toml_reader.h"
#include "service/daemon/config_enums.h"
#include "service/daemon/log.h"
#include "vision/geometry.h"

namespace lippmann::daemon::values {

using formats::TomlReader;

/// A TOML basic string: quoted, with escapes where TOML needs them.
std::string toml_string(std::string_view s);
/// The shortest text that reads back as the same double.
std::string toml_number(double v);
/// [a, b, c]
std::string toml_numbers(std::span<const double> v);
/// [a, b]
std::string toml_integers(long long a, long long b);

/// true or false.
struct Flag {
  static std::optional<bool> read(TomlReader& t, const std::string& key) { return t.boolean(key); }
  static std::optional<std::string> print(bool v) { return v ? "true" : "false"; }
  static std::string accepts() { return "true or false"; }
};

/// A string; with `if_empty`, an empty one is refused with that message.
struct Text {
  const char* if_empty = nullptr;
  std::optional<std::string> read(TomlReader& t, const std::string& key) const;
  static std::optional<std::string> print(const std::string& v) { return toml_string(v); }
  std::string accepts() const { return if_empty ? "a string, not empty" : "a string"; }
};

/// A path; a relative one is relative to the file's directory, "" is none.
struct FilePath {
  static std::optional<std::filesystem::path> read(TomlReader& t, const std::string& key);
  static std::optional<std::string> print(const std::filesystem::path& v) { return toml_string(v.string()); }
  static std::string accepts() { return "a path (relative: to the file's directory)"; }
};

/// A FilePath to an image OpenCV reads, read when the configuration is: a bad
/// photograph is refused with the configuration, and the last good one kept.
struct ImageFile : FilePath {
  static std::optional<std::filesystem::path> read(TomlReader& t, const std::string& key);
  static std::string accepts() { return "an image's path (PNG, JPEG...; relative: to the file's directory)"; }
};

/// A finite number above zero, or from zero on with `zero_ok`.
struct Positive {
  bool zero_ok = false;
  std::optional<double> read(TomlReader& t, const std::string& key) const;
  static std::optional<std::string> print(double v) { return toml_number(v); }
  std::string accepts() const { return zero_ok ? "a number >= 0" : "a number > 0"; }
};

/// A finite number from lo to hi.
struct NumberIn {
  double lo = 0, hi = 0;
  std::optional<double> read(TomlReader& t, const std::string& key) const;
  static std::optional<std::string> print(double v) { return toml_number(v); }
  std::string accepts() const { return "a number " + toml_number(lo) + ".." + toml_number(hi); }
};

/// An integer from lo to hi.
struct IntIn {
  long long lo = 0, hi = 0;
  std::optional<long long> read(TomlReader& t, const std::string& key) const;
  static std::optional<std::string> print(long long v) { return std::to_string(v); }
  std::string accepts() const { return "an integer " + std::to_string(lo) + ".." + std::to_string(hi); }
};

/// An integer, one of a few.
struct IntOneOf {
  std::vector<long long> allowed;
  std::optional<long long> read(TomlReader& t, const std::string& key) const;
  static std::optional<std::string> print(long long v) { return std::to_string(v); }
  std::string accepts() const;
};

/// [x, y, z], finite.
struct Point3 {
  static std::optional<vision::Vec3> read(TomlReader& t, const std::string& key);
  static std::optional<std::string> print(const vision::Vec3& v);
  static std::string accepts() { return "[x, y, z]"; }
};

/// One of the enum's spellings (config_enums.h); a deprecated one is read with a warning.
template <class E>
struct Choice {
  static std::optional<E> read(TomlReader& t, const std::string& key) {
    const auto s = t.string(key);
    if (!s) return std::nullopt;
    const auto found = spelling_to<E>(*s);
    if (!found) t.fail(key, "must be " + offered_spellings<E>());
    if (found->deprecated)
      log_warning(formats::input_message(
          t.file(), t.full_key(key), t.text(key),
          "a deprecated spelling, read as \"" + std::string(spelling_of(found->value)) + "\" (write that)"));
    return found->value;
  }
  static std::optional<std::string> print(E v) { return toml_string(spelling_of(v)); }
  static std::string accepts() {
    std::string out = offered_spellings<E>();
    for (const Spelling<E>& s : spellings(E{}))
      if (s.deprecated)
        out.append(" (\"")
            .append(s.text)
            .append("\": deprecated, read as \"")
            .append(spelling_of(s.value))
            .append("\")");
    return out;
  }
};

/// A kind of value that may also be unset (a std::optional field): printed as
/// a comment then, and never read as unset (leave the key out for that).
template <class Kind>
struct OrUnset {
  Kind kind;
  auto read(TomlReader& t, const std::string& key) const { return kind.read(t, key); }
  template <class V>
  std::optional<std::string> print(const std::optional<V>& v) const {
    return v ? kind.print(*v) : std::nullopt;
  }
  std::string accepts() const { return kind.accepts() + ", or unset"; }
};

// The kinds one key has alone: pairs and lists with their own rules. A pair
// reads as std::pair and prints from anything std::get takes (a std::tie of
// the two fields it fills).

/// cameras.size_px: [w, h], 16..8192 pixels, an even width (YUYV's pixel pairs).
struct CameraSize {
  static std::optional<std::pair<int, int>> read(TomlReader& t, const std::string& key);
  template <class P>
  static std::optional<std::string> print(const P& v) {
    return toml_integers(std::get<0>(v), std::get<1>(v));
  }
  static std::string accepts() { return "[w, h]: 16..8192 pixels, w even"; }
};

/// output.mode: [width, height], 1..8192 pixels; [0, 0] (the preferred mode) prints as unset.
struct PanelMode {
  static std::optional<std::pair<int, int>> read(TomlReader& t, const std::string& key);
  template <class P>
  static std::optional<std::string> print(const P& v) {
    if (std::get<0>(v) == 0 && std::get<1>(v) == 0) return std::nullopt;
    return CameraSize::print(v);
  }
  static std::string accepts() { return "[width, height]: 1..8192 pixels, or unset"; }
};

/// follow.depth_range_mm: [near, far], near < far, within +-1000 mm.
struct DepthRange {
  static std::optional<std::pair<double, double>> read(TomlReader& t, const std::string& key);
  template <class P>
  static std::optional<std::string> print(const P& v) {
    return toml_numbers(std::array<double, 2>{std::get<0>(v), std::get<1>(v)});
  }
  static std::string accepts() { return "[near, far]: near < far, within +-1000"; }
};

/// calibration.targets_mm: a flat list of 4 to 64 x, y, z triples, finite, z > 0.
struct Targets {
  static std::optional<std::vector<vision::Vec3>> read(TomlReader& t, const std::string& key);
  static std::optional<std::string> print(const std::vector<vision::Vec3>& v);
  static std::string accepts() { return "[x, y, z, x, y, z...]: 4 to 64 points, z > 0"; }
};

/// simulation.skin_rgb: [r, g, b], integers 0..255.
struct Rgb8 {
  static std::optional<std::array<std::uint8_t, 3>> read(TomlReader& t, const std::string& key);
  static std::optional<std::string> print(const std::array<std::uint8_t, 3>& v);
  static std::string accepts() { return "[r, g, b]: integers 0..255"; }
};

/// simulation.camera: a camera model synth::parse_camera_model knows.
struct CameraModelName {
  static std::optional<std::string> read(TomlReader& t, const std::string& key);
  static std::optional<std::string> print(const std::string& v) { return toml_string(v); }
  static std::string accepts();
};

/// simulation.light_rgb: [r, g, b] gains, each in (0, 4].
struct RgbGains {
  static std::optional<std::array<double, 3>> read(TomlReader& t, const std::string& key);
  static std::optional<std::string> print(const std::array<double, 3>& v) { return toml_numbers(v); }
  static std::string accepts() { return "[r, g, b]: each in (0, 4]"; }
};

}  // namespace lippmann::daemon::values
