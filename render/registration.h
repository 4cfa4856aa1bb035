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

/// How much of the panel and the lens grid cover each other: the area of
/// their intersection over the smaller of the two areas (0..1). The grid is
/// lens_nx x lens_ny lenses of the registered pitch, rotated by rotation_deg
/// about the array centre (the origin); the panel is panel_w x panel_h
/// pixels centred at the panel offset. A registration whose grid misses the
/// panel draws nothing (a black panel).
double panel_grid_overlap(const DisplayParams& d);

/// The least panel_grid_overlap a registration may have: half. The sheet as
/// it really sits is a few mm and a few degrees off at most; a grid that
/// covers less than half of the panel (or the panel less than half of the
/// grid) is a typing error or a hostile file, not a registration.
inline constexpr double kMinPanelGridOverlap = 0.5;

/// validate(registered(d, r)), the issues of the registration's own keys
/// only, named `prefix` + rotation_deg / lens_pitch_px[k] / panel_offset_mm[k]
/// (as display_registration.toml spells them), and then whether the grid
/// overlaps the panel by kMinPanelGridOverlap (key panel_offset_mm). Empty:
/// usable over `d`.
std::vector<ParamIssue> validate_registration(const Registration& r, const DisplayParams& d,
                                              const std::string& prefix = "registration.");

}  // namespace lippmann::render
