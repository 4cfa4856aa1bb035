#include "render/registration.h"

namespace lippmann::render {

void apply(const Registration& r, DisplayParams& d) {
  d.rotation_deg = r.rotation_deg;
  d.lens_pitch_px = r.lens_pitch_px;
  d.panel_offset_x_mm = r.offset_x_mm;
  d.panel_offset_y_mm = r.offset_y_mm;
}

DisplayParams registered(DisplayParams d, const Registration& r) {
  apply(r, d);
  return d;
}

Registration registration_of(const DisplayParams& d) {
  return {.rotation_deg = d.rotation_deg,
          .lens_pitch_px = d.lens_pitch_px,
          .offset_x_mm = d.panel_offset_x_mm,
          .offset_y_mm = d.panel_offset_y_mm};
}

std::array<double, 2> lens_pitch_px_of(const DisplayParams& d) {
  if (d.lens_pitch_px) return *d.lens_pitch_px;
  const double p = d.lens_pitch_mm / d.pixel_pitch_mm;
  return {p, p};
}

std::vector<ParamIssue> validate_registration(const Registration& r, const DisplayParams& d,
                                              const std::string& prefix) {
  std::vector<ParamIssue> out;
  const std::string display = "display.";
  for (ParamIssue& issue : validate(registered(d, r))) {
    if (issue.key.rfind(display, 0) != 0) continue;
    const std::string name = issue.key.substr(display.size());
    if (name.rfind("rotation_deg", 0) == 0 || name.rfind("lens_pitch_px", 0) == 0 ||
        name.rfind("panel_offset_mm", 0) == 0) {
      issue.key = prefix + name;
      out.push_back(std::move(issue));
    }
  }
  return out;
}

}  // namespace lippmann::render
