#include "render/optics.h"

#include <cmath>

namespace lippmann::render {

double spot_size_mm(const DisplayParams& d, double z) {
  const double k = inverse_central_depth_per_mm(d);
  return d.lens_pitch_mm * std::abs(1.0 - z * k) + d.pixel_pitch_mm * std::abs(z) / d.gap_mm;
}

OpticsReport optics_report(const DisplayParams& d, bool vd) {
  OpticsReport r;
  r.viewing_angle_deg = viewing_angle_rad(d) * 180.0 / M_PI;
  r.elemental_pitch_mm = elemental_pitch_mm(d, vd);
  r.pixels_per_lens = pixels_per_lens(d, vd);
  r.mode = integral_mode(d);
  const double k = inverse_central_depth_per_mm(d);
  if (r.mode == IntegralMode::RPII) r.central_depth_mm = 1.0 / k;
  r.spot_limit_mm = kSharpSpotInLensPitches * d.lens_pitch_mm;

  // s(z) is convex and piecewise linear with kinks at 0 and d, so its minimum
  // is at one of them and the sharp set is one interval around it; each end is
  // found by bisection on the side where s grows monotonically.
  double zmin = 0.0;
  if (r.central_depth_mm && spot_size_mm(d, *r.central_depth_mm) < spot_size_mm(d, 0.0)) zmin = *r.central_depth_mm;
  const double limit = r.spot_limit_mm;
  if (spot_size_mm(d, zmin) > limit) return r;
  r.has_sharp_range = true;
  auto edge = [&](double dir) {
    double lo = 0.0, hi = 1.0;
    // s grows at least pp/g per mm away from the minimum, so this terminates.
    while (spot_size_mm(d, zmin + dir * hi) <= limit && hi < 1e12) hi *= 2.0;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (spot_size_mm(d, zmin + dir * mid) <= limit ? lo : hi) = mid;
    }
    return zmin + dir * lo;
  };
  r.sharp_max_mm = edge(+1.0);
  r.sharp_min_mm = edge(-1.0);
  return r;
}

}  // namespace lippmann::render
