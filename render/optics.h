#pragma once
// What the display can show: viewing angle, sampling, mode, the depth range
// shown sharply and the spot size of an integrated point. Derivations in
// docs/optics.md.

#include <optional>

#include "render/display.h"

namespace lippmann::render {

/// Width of the light bundle that one panel pixel sends through its lens, at
/// depth z (geometric optics, thin lens of aperture p):
///   s(z) = p |1 - z / d| + pp |z| / g,   1/d = (g - f) / (f g)   (1/d = 0 in DPII).
double spot_size_mm(const DisplayParams& d, double depth_mm);

/// A depth is shown sharply while s(z) <= 2 p: the blur the optics add to the
/// lens-pitch sampling limit p is at most p itself. In DPII this is
/// |z| <= g p / pp, i.e. g times the pixels per lens.
inline constexpr double kSharpSpotInLensPitches = 2.0;

struct OpticsReport {
  double viewing_angle_deg = 0;
  double pixels_per_lens = 0;
  double elemental_pitch_mm = 0;
  IntegralMode mode = IntegralMode::DPII;
  std::optional<double> central_depth_mm;  // RPII only
  double spot_limit_mm = 0;                // 2 p
  bool has_sharp_range = false;            // false if no depth meets the criterion
  double sharp_min_mm = 0, sharp_max_mm = 0;
};

OpticsReport optics_report(const DisplayParams& d, bool use_viewer_distance);

}  // namespace lippmann::render
