#include "vision/one_euro.h"

#include <cmath>

namespace lippmann::vision {
namespace {

// Smoothing factor of a first-order low-pass with this cutoff over a step dt.
double alpha(double cutoff_hz, double dt_s) {
  const double tau = 1.0 / (2.0 * kPi * cutoff_hz);
  return 1.0 / (1.0 + tau / dt_s);
}

}  // namespace

OneEuroFilter3::OneEuroFilter3(OneEuroParams params) : params_(params) {}

void OneEuroFilter3::reset() {
  has_ = false;
}

std::optional<Vec3> OneEuroFilter3::value() const {
  if (!has_) return std::nullopt;
  return x_;
}

Vec3 OneEuroFilter3::filter(Vec3 sample, double time_s) {
  if (!finite(sample) || !std::isfinite(time_s)) return has_ ? x_ : Vec3{};
  if (!has_ || time_s - last_time_s_ > params_.reset_after_s) {
    has_ = true;
    x_ = sample;
    dx_ = {0, 0, 0};
    last_time_s_ = time_s;
    return x_;
  }
  const double dt = time_s - last_time_s_;
  if (!(dt > 0)) return x_;  // repeated (or out-of-order) timestamp: no time has passed
  last_time_s_ = time_s;
  const Vec3 raw_speed = (1.0 / dt) * (sample - x_);
  const double ad = alpha(params_.derivative_cutoff_hz, dt);
  dx_ = dx_ + ad * (raw_speed - dx_);
  const double cutoff = params_.min_cutoff_hz + params_.beta_per_mm * norm(dx_);
  const double a = alpha(cutoff, dt);
  x_ = x_ + a * (sample - x_);
  return x_;
}

}  // namespace lippmann::vision
