#pragma once
// What a viewer would see: computational reconstruction of an elemental image
// array (EIA), for checking the renderer and for previews.

#include <optional>

#include "render/display.h"
#include "render/image.h"

namespace lippmann::render {

/// A grid of square cells on a plane parallel to the array.
struct PlaneGrid {
  double left_mm = 0, top_mm = 0, pitch_mm = 0;
  int width = 0, height = 0;
};

/// Covers the lens array (plus `margin_mm`) with cells of `pitch_mm`.
PlaneGrid array_grid(const DisplayParams& d, double pitch_mm, double margin_mm = 0.0);

/// Back-projects every panel pixel along its display ray to depth z and splats
/// its colour bilinearly into the grid; each cell is the weighted mean of the
/// rays that reach it (black where none does).
ImageRGBA8 reconstruct_plane(const ImageRGBA8& eia, const DisplayParams& d, double depth_mm, const PlaneGrid& grid,
                             bool use_viewer_distance = false);

/// The image a viewer far away in direction (ax, ay) (radians from the array
/// normal, positive toward +x / +y) sees: through each lens, the panel point
/// whose display ray has that direction, sampled bilinearly. One pixel per lens,
/// magnified `scale` times (nearest) for viewing. Directions outside the
/// viewing angle show the neighbouring elemental image, as the optics would.
ImageRGBA8 reconstruct_view(const ImageRGBA8& eia, const DisplayParams& d, double ax_rad, double ay_rad, int scale = 1);

/// Agreement between neighbouring elemental images at depth z: for each pixel
/// and each of its lens's 4 neighbours, the neighbour's pixel whose display
/// ray meets this pixel's ray at depth z is sampled and the squared colour
/// difference accumulated. Returns the mean squared difference (0..65025),
/// lower = more consistent. Only a depth at which the EIA was really rendered
/// is consistent, so a depth-reversed (pseudoscopic) EIA agrees at -z, not z.
/// nullopt when fewer than a quarter of the comparisons are possible: a
/// neighbour sees the point only for a fraction 1 - g/|z| of the pixels, so
/// near the lens plane (|z| < 4 g / 3) the depth is not observable this way.
std::optional<double> elemental_disagreement(const ImageRGBA8& eia, const DisplayParams& d, double depth_mm,
                                             bool use_viewer_distance = false);

/// The depth in [z0, z1] of least elemental_disagreement: a scan in steps of
/// `step_mm`, then one of step / 20 around the best, to within step / 20.
/// Depths where the disagreement is not observable (near the lens plane) are
/// skipped; nullopt when none in the range is. `step_mm` must be > 0 and
/// (z1 - z0) / step at most 10000 (else std::invalid_argument).
std::optional<double> depth_of_least_disagreement(const ImageRGBA8& eia, const DisplayParams& d, double z0_mm,
                                                  double z1_mm, double step_mm, bool use_viewer_distance = false);

}  // namespace lippmann::render
