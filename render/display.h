#pragma once
// The display model: an LCD panel at z = -g behind a lenslet array centred on
// the origin (docs/geometry.md, "Display frame", is the contract). Lengths in mm.

#include <optional>
#include <string>
#include <vector>

namespace lippmann::render {

struct DisplayParams {
  int panel_w_px = 1024;
  int panel_h_px = 768;
  double pixel_pitch_mm = 0.15875;
  double lens_pitch_mm = 1.08;
  int lens_nx = 150;
  int lens_ny = 150;
  double focal_mm = 3.0;
  double gap_mm = 3.0;
  double panel_offset_x_mm = 0.0;
  double panel_offset_y_mm = 0.0;
  /// Finite viewer distance D: elemental images are laid out with pitch
  /// p (D + g) / D so that every lens's cell points at the viewer.
  std::optional<double> viewer_distance_mm;
};

/// One problem found in a parameter: the key (as written in a TOML file),
/// the offending value as text, and what is wrong with it.
struct ParamIssue {
  std::string key;
  std::string value;
  std::string message;
};

/// "key = value: message", as the renderers' exceptions say it.
std::string to_string(const ParamIssue& issue);

/// Checks every value for finiteness and range. Empty result = usable.
/// Keys are given as `display.<name>`.
std::vector<ParamIssue> validate(const DisplayParams& d);

enum class IntegralMode { DPII, RPII };
const char* to_string(IntegralMode m);

/// DPII when the gap equals the focal length (to 1e-9 relative), else RPII.
IntegralMode integral_mode(const DisplayParams& d);

/// 1 / central depth, (g - f) / (f g): 0 in DPII. Kept as the inverse so the
/// DPII case is exact, with no infinity anywhere.
double inverse_central_depth_per_mm(const DisplayParams& d);

/// Pitch of the elemental images on the panel: p, or p (D + g) / D with a
/// finite viewer distance when `use_viewer_distance`.
double elemental_pitch_mm(const DisplayParams& d, bool use_viewer_distance);

/// Elemental pitch over pixel pitch. Not an integer in general; never rounded.
double pixels_per_lens(const DisplayParams& d, bool use_viewer_distance);

/// Eq. 1: psi = 2 atan(p / 2g).
double viewing_angle_rad(const DisplayParams& d);

/// Pixel centre of column `col` / row `row` (row 0 at the top), in mm.
double pixel_center_x_mm(const DisplayParams& d, double col);
double pixel_center_y_mm(const DisplayParams& d, double row);

/// Lens centre of lens column i / lens row j (row 0 at the top), in mm.
double lens_center_x_mm(const DisplayParams& d, int i);
double lens_center_y_mm(const DisplayParams& d, int j);

/// The lens whose cell contains the point x (or y) on the panel, or -1 when
/// the point lies outside the array. Cells are half-open: a point exactly on a
/// boundary belongs to the lens to its right (x) or below it (y).
int lens_index_x(const DisplayParams& d, double x_mm, bool use_viewer_distance);
int lens_index_y(const DisplayParams& d, double y_mm, bool use_viewer_distance);

}  // namespace lippmann::render
