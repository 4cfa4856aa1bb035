#include "formats/registration_file.h"

#include <charconv>
#include <system_error>

#include "formats/calibration_file.h"
#include "formats/errors.h"
#include "formats/toml_reader.h"

namespace lippmann::formats {

namespace fs = std::filesystem;

namespace {

/// The shortest text that reads back as exactly `v`, as a TOML float.
std::string float_text(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string t = ec == std::errc() ? std::string(buf, end) : std::string("nan");
  if (t.find_first_of(".eEn") == std::string::npos) t.append(".0");
  return t;
}

}  // namespace

fs::path registration_path(const fs::path& state_dir) {
  return state_dir / "display_registration.toml";
}

std::string registration_text(const render::Registration& r) {
  std::string s;
  s.append("# Lens sheet registration, written by `lippmann ctl align save` (docs/alignment.md)\n")
      .append("[registration]\n")
      .append("rotation_deg = ")
      .append(float_text(r.rotation_deg))
      .append("\n");
  if (r.lens_pitch_px)
    s.append("lens_pitch_px = [")
        .append(float_text((*r.lens_pitch_px)[0]))
        .append(", ")
        .append(float_text((*r.lens_pitch_px)[1]))
        .append("]\n");
  s.append("panel_offset_mm = [")
      .append(float_text(r.offset_x_mm))
      .append(", ")
      .append(float_text(r.offset_y_mm))
      .append("]\n");
  return s;
}

render::Registration read_registration(const fs::path& file, const render::DisplayParams& nominal) {
  const toml::table table = parse_toml_file(file);
  TomlReader top(table, file);
  auto t = top.table("registration");
  if (!t) top.fail("registration", "the [registration] table is required");
  top.reject_unknown();
  render::Registration r;
  const auto rot = t->number("rotation_deg");
  if (!rot) t->fail("rotation_deg", "is required (degrees)");
  r.rotation_deg = *rot;
  if (auto p = t->numbers("lens_pitch_px", 2, 2)) r.lens_pitch_px = std::array<double, 2>{(*p)[0], (*p)[1]};
  const auto off = t->numbers("panel_offset_mm", 2, 2);
  if (!off) t->fail("panel_offset_mm", "is required ([x, y] in mm)");
  r.offset_x_mm = (*off)[0];
  r.offset_y_mm = (*off)[1];
  t->reject_unknown();
  const auto issues = render::validate_registration(r, nominal, "registration.");
  if (!issues.empty()) throw_input(file, issues.front().key, issues.front().value, issues.front().message);
  return r;
}

void save_registration(const fs::path& file, const render::Registration& r) {
  write_file_atomically(file, registration_text(r));
}

}  // namespace lippmann::formats
