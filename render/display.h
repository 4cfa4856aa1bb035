#pragma once
// The display model: an LCD panel at z = -g behind a lenslet array centred on
// the origin (docs/geometry.md, "Display frame", is the contract). Lengths in mm.

#include <array>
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
  /// The lens sheet's registration on the panel (docs/registration.md): the
  /// lens grid's rotation against the panel's rows, in degrees, about the
  /// array centre, counter-clockwise as the viewer sees it. 0: the grid's axes
  /// are the panel's (the separable fast path); at most 45 either way.
  double rotation_deg = 0.0;
  /// The lens pitch as measured on the panel, in pixels, along the rotated
  /// grid's axes (x, y). When set it replaces lens_pitch_mm / pixel_pitch_mm
  /// for the grid (lens centres and cells); lens_pitch_mm stays the lenslet's
  /// aperture for the optics (spot size, viewing angle).
  std::optional<std::array<double, 2>> lens_pitch_px;

  bool operator==(const DisplayParams&) const = default;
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

/// The lens grid's pitch along its own axes, in mm: lens_pitch_px * pixel
/// pitch when measured, else lens_pitch_mm.
double lens_pitch_x_mm(const DisplayParams& d);
double lens_pitch_y_mm(const DisplayParams& d);

/// Elemental pitch along each grid axis (elemental_pitch_mm with the measured
/// pitch of that axis).
double elemental_pitch_x_mm(const DisplayParams& d, bool use_viewer_distance);
double elemental_pitch_y_mm(const DisplayParams& d, bool use_viewer_distance);

/// True when the lens grid is rotated against the panel (rotation_deg != 0):
/// the display ray is then not separable into a column and a row part.
bool is_rotated(const DisplayParams& d);

struct PointMm {
  double x = 0.0, y = 0.0;
};

/// A lens of the array: column i, row j (row 0 at the top of the grid), or
/// (-1, -1) for a point outside the array.
struct LensCell {
  int i = -1, j = -1;
  bool valid() const { return i >= 0; }
  bool operator==(const LensCell&) const = default;
};

/// The lens grid in the display frame, rotation included: which lens's cell
/// holds a panel point, and where each lens centre is. Built once (it holds
/// the rotation's cosine and sine); at rotation 0 the cosine is exactly 1 and
/// the sine exactly 0, so every answer equals the axis-aligned functions below.
class LensGrid {
 public:
  LensGrid(const DisplayParams& d, bool use_viewer_distance);
  /// The lens whose (rotated, half-open) cell contains (x, y): the point is
  /// turned into the grid's axes, a = x cos + y sin, b = -x sin + y cos, and
  /// then placed as lens_index_x / lens_index_y place it. NaN: outside.
  LensCell cell(double x_mm, double y_mm) const;
  /// Centre of lens (i, j): its axis-aligned position turned by the rotation.
  PointMm center(int i, int j) const;
  /// Centre of lens (i, j)'s cell: the same at the elemental pitch (the lens
  /// centre itself without a finite viewer).
  PointMm cell_center(int i, int j) const;
  double cos_theta() const { return cos_; }
  double sin_theta() const { return sin_; }

 private:
  double cos_ = 1.0, sin_ = 0.0;
  double pitch_x_ = 0.0, pitch_y_ = 0.0;  // lens centres
  double cell_x_ = 0.0, cell_y_ = 0.0;    // elemental cells
  int nx_ = 0, ny_ = 0;
};

/// Pixel centre of column `col` / row `row` (row 0 at the top), in mm.
double pixel_center_x_mm(const DisplayParams& d, double col);
double pixel_center_y_mm(const DisplayParams& d, double row);

/// Inverse of pixel_center_x_mm / _y_mm: the fractional column (row) of panel
/// position x (y) in mm, measured from the panel's left (top) edge, so pixel
/// col spans [col, col + 1). May lie outside the panel.
double panel_col_of_x_mm(const DisplayParams& d, double x_mm);
double panel_row_of_y_mm(const DisplayParams& d, double y_mm);

/// Lens centre of lens column i / lens row j (row 0 at the top), in mm, on
/// the grid's own axes (the display frame's only when the grid is not rotated).
double lens_center_x_mm(const DisplayParams& d, int i);
double lens_center_y_mm(const DisplayParams& d, int j);

/// The lens whose cell contains the point x (or y) on the panel, or -1 when
/// the point lies outside the array. Cells are half-open: a point exactly on a
/// boundary belongs to the lens to its right (x) or below it (y). Positions on
/// the grid's own axes: LensGrid::cell is the rotated form.
int lens_index_x(const DisplayParams& d, double x_mm, bool use_viewer_distance);
int lens_index_y(const DisplayParams& d, double y_mm, bool use_viewer_distance);

}  // namespace lippmann::render
