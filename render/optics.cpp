#include "render/optics.h"

#include <cmath>

#include "render/registration.h"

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

std::optional<double> fringe_period_mm(double p, double rotation_error_deg, double e) {
  if (!std::isfinite(p) || !std::isfinite(rotation_error_deg) || !std::isfinite(e) || !(p > 0) || !(e > -1))
    return std::nullopt;
  const double delta = rotation_error_deg * M_PI / 180.0;
  const double k = 1.0 + e;
  // 1 + k^2 - 2 k cos(delta) = (1 - k)^2 + 4 k sin^2(delta / 2): no
  // cancellation for a tiny error.
  const double s = std::sin(0.5 * delta);
  const double q = (1.0 - k) * (1.0 - k) + 4.0 * k * s * s;
  if (!(q > 0.0)) return std::nullopt;
  const double period = p * k / std::sqrt(q);
  if (!std::isfinite(period)) return std::nullopt;
  return period;
}

RegistrationReport registration_report(const DisplayParams& d) {
  RegistrationReport r;
  r.rotation_deg = d.rotation_deg;
  r.nominal_pitch_px = d.lens_pitch_mm / d.pixel_pitch_mm;
  r.pitch_measured = d.lens_pitch_px.has_value();
  const std::array<double, 2> pitch = lens_pitch_px_of(d);
  r.pitch_px_x = pitch[0];
  r.pitch_px_y = pitch[1];
  r.offset_x_mm = d.panel_offset_x_mm;
  r.offset_y_mm = d.panel_offset_y_mm;
  // The corner of the array is sqrt(w^2 + h^2) / 2 from the centre; a small
  // turn delta moves it by that times delta.
  const double w = d.lens_nx * lens_pitch_x_mm(d), h = d.lens_ny * lens_pitch_y_mm(d);
  const double corner_mm = 0.5 * std::hypot(w, h) * (0.1 * M_PI / 180.0);
  r.corner_shift_px_per_0p1deg = corner_mm / d.pixel_pitch_mm;
  r.corner_shift_lenses_per_0p1deg = corner_mm / lens_pitch_x_mm(d);
  const double p = lens_pitch_x_mm(d);
  r.fringe_mm_per_0p1deg = fringe_period_mm(p, 0.1, 0.0).value_or(0.0);
  r.fringe_mm_per_0p1pct = fringe_period_mm(p, 0.0, 0.001).value_or(0.0);
  return r;
}

}  // namespace lippmann::render
