#pragma once
// The lens sheet's registration on this unit's panel (docs/alignment.md): how
// the sheet actually lies on the LCD, measured per unit with the alignment
// pattern and saved in STATE_DIR/display_registration.toml. Applied over the
// nominal display of every scene shown; a scene's own [display] stays the
// nominal.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "render/display.h"

namespace lippmann::render {

struct Registration {
  double rotation_deg = 0.0;                           ///< DisplayParams::rotation_deg
  std::optional<std::array<double, 2>> lens_pitch_px;  ///< none: the nominal lens_pitch_mm / pixel_pitch_mm
  double offset_x_mm = 0.0, offset_y_mm = 0.0;         ///< DisplayParams::panel_offset_{x,y}_mm

  bool operator==(const Registration&) const = default;
};

/// Replaces the display's registration fields (all four: a registration
/// without lens_pitch_px clears a measured pitch, so that applying is
/// idempotent and the result does not depend on what was applied before).
void apply(const Registration& r, DisplayParams& d);
/// `d` with `r` applied.
DisplayParams registered(DisplayParams d, const Registration& r);
/// The registration fields a display has now.
Registration registration_of(const DisplayParams& d);

/// The lens pitch along each grid axis in pixels: lens_pitch_px when
/// measured, else the nominal lens_pitch_mm / pixel_pitch_mm.
std::array<double, 2> lens_pitch_px_of(const DisplayParams& d);

/// validate(registered(d, r)), the issues of the registration's own keys
/// only, named `prefix` + rotation_deg / lens_pitch_px[k] / panel_offset_mm[k]
/// (as display_registration.toml spells them). Empty: usable over `d`.
std::vector<ParamIssue> validate_registration(const Registration& r, const DisplayParams& d,
                                              const std::string& prefix = "registration.");

}  // namespace lippmann::render
