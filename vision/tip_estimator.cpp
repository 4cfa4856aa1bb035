#include "vision/tip_estimator.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace lippmann::vision {

std::string to_string(TipEstimatorParams::Kind k) {
  switch (k) {
    case TipEstimatorParams::Kind::one_euro:
      return "one_euro";
    case TipEstimatorParams::Kind::one_euro_predict:
      return "one_euro_predict";
    case TipEstimatorParams::Kind::kalman:
      return "kalman";
    case TipEstimatorParams::Kind::gated:
      return "gated";
  }
  return "?";
}

namespace {

double seconds(std::int64_t ns) {
  return double(ns) * 1e-9;
}

/// The common bookkeeping: the last sample's instant, and whether a new one
/// advances time (or restarts after a gap).
class Clock {
 public:
  enum class Step { ignore, restart, advance };
  Step step(Vec3 sample, std::int64_t t_ns, double reset_after_s) {
    if (!finite(sample)) return Step::ignore;
    if (!has_) {
      has_ = true;
      last_ns_ = t_ns;
      return Step::restart;
    }
    if (t_ns <= last_ns_) return Step::ignore;
    const double dt = seconds(t_ns - last_ns_);
    last_ns_ = t_ns;
    return dt > reset_after_s ? Step::restart : Step::advance;
  }
  void reset() { has_ = false; }
  bool has() const { return has_; }
  std::int64_t last_ns() const { return last_ns_; }
  /// The horizon from the last sample to t_ns, within [0, max_s].
  double horizon_s(std::int64_t t_ns, double max_s) const { return std::clamp(seconds(t_ns - last_ns_), 0.0, max_s); }

 private:
  bool has_ = false;
  std::int64_t last_ns_ = 0;
};

double gate(double speed, double low, double high) {
  if (high <= low) return speed >= high ? 1.0 : 0.0;
  return std::clamp((speed - low) / (high - low), 0.0, 1.0);
}

/// A constant-acceleration Kalman filter per axis (position, velocity,
/// acceleration), driven by white jerk whose density adapts to manoeuvres.
class KalmanCA {
 public:
  explicit KalmanCA(const TipEstimatorParams& p) : p_(p) { reset(); }

  void reset() {
    for (Axis& a : axes_) a = Axis{};
  }

  void restart(Vec3 m) {
    const double r[3] = {p_.noise_lateral_mm, p_.noise_lateral_mm, p_.noise_depth_mm};
    const double v[3] = {m.x, m.y, m.z};
    for (std::size_t k = 0; k < 3; ++k) {
      Axis& a = axes_[k];
      a = Axis{};
      a.x = {v[k], 0, 0};
      // Unknown speed and acceleration: a finger moves up to about 1 m/s.
      a.velocity_only = k == 2;
      a.P = {r[k] * r[k], 0, 0, 0, 1e6, 0, 0, 0, a.velocity_only ? 0 : 1e8};
      a.q = q_min(a);
    }
  }

  void update(Vec3 m, double dt) {
    const double meas[3] = {m.x, m.y, m.z};
    const double r[3] = {p_.noise_lateral_mm, p_.noise_lateral_mm, p_.noise_depth_mm};
    for (std::size_t k = 0; k < 3; ++k) update_axis(axes_[k], meas[k], r[k] * r[k], dt);
  }

  Vec3 predict(double h) const {
    auto at = [h](const Axis& a) { return a.x[0] + a.x[1] * h + 0.5 * a.x[2] * h * h; };
    return {at(axes_[0]), at(axes_[1]), at(axes_[2])};
  }
  Vec3 velocity() const { return {axes_[0].x[1], axes_[1].x[1], axes_[2].x[1]}; }

 private:
  struct Axis {
    std::array<double, 3> x{0, 0, 0};
    std::array<double, 9> P{};  // row-major
    double q = 0;
    bool velocity_only = false;  // depth: constant velocity, no acceleration state
  };
  double q_min(const Axis& a) const { return a.velocity_only ? p_.process_noise_depth : p_.process_noise; }
  double q_max(const Axis& a) const {
    return std::max(q_min(a), a.velocity_only ? p_.process_noise_depth_max : p_.process_noise_max);
  }

  void update_axis(Axis& a, double z, double r2, double dt) const {
    // Predict: x = F x, P = F P F' + Q (white jerk of density q; velocity
    // only: white acceleration, the acceleration state held at 0).
    const bool cv = a.velocity_only;
    const double F[9] = {1, dt, cv ? 0.0 : 0.5 * dt * dt, 0, 1, cv ? 0.0 : dt, 0, 0, cv ? 0.0 : 1.0};
    std::array<double, 3> x{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) x[std::size_t(i)] += F[i * 3 + j] * a.x[std::size_t(j)];
    double FP[9] = {}, P[9] = {};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) FP[i * 3 + j] += F[i * 3 + k] * a.P[std::size_t(k) * 3 + std::size_t(j)];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) P[i * 3 + j] += FP[i * 3 + k] * F[j * 3 + k];
    const double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
    const std::array<double, 9> Q =
        cv ? std::array<double, 9>{d3 / 3, d2 / 2, 0, d2 / 2, dt, 0, 0, 0, 0}
           : std::array<double, 9>{d5 / 20, d4 / 8, d3 / 6, d4 / 8, d3 / 3, d2 / 2, d3 / 6, d2 / 2, dt};
    for (int i = 0; i < 9; ++i) P[i] += a.q * Q[std::size_t(i)];
    // Update with the position measured.
    const double y = z - x[0], s = P[0] + r2;
    const double K[3] = {P[0] / s, P[3] / s, P[6] / s};
    for (int i = 0; i < 3; ++i) a.x[std::size_t(i)] = x[std::size_t(i)] + K[i] * y;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a.P[std::size_t(i) * 3 + std::size_t(j)] = P[i * 3 + j] - K[i] * P[j];
    // A manoeuvre shows as innovations larger than the filter expects.
    const double nis = y * y / s;
    a.q = nis > p_.maneuver_nis ? std::min(q_max(a), a.q * p_.maneuver_gain) : std::max(q_min(a), a.q * 0.7);
    if (!std::isfinite(a.x[0]) || !std::isfinite(a.x[1]) || !std::isfinite(a.x[2])) {
      a.x = {z, 0, 0};  // never NaN downstream: start from the measurement
      a.P = {r2, 0, 0, 0, 1e6, 0, 0, 0, cv ? 0 : 1e8};
      a.q = q_min(a);
    }
  }

  TipEstimatorParams p_;
  std::array<Axis, 3> axes_;
};

class OneEuroEstimator final : public TipEstimator {
 public:
  OneEuroEstimator(const TipEstimatorParams& p, bool predict) : p_(p), predict_(predict), filter_(p.one_euro) {}

  void update(Vec3 tip_mm, std::int64_t t_ns) override {
    const Clock::Step s = clock_.step(tip_mm, t_ns, p_.one_euro.reset_after_s);
    if (s == Clock::Step::ignore) return;
    const std::optional<Vec3> before = filter_.value();
    const double prev_s = last_s_;
    last_s_ = seconds(t_ns);
    if (s == Clock::Step::restart) {
      filter_.reset();
      velocity_ = {};
    }
    const Vec3 x = filter_.filter(tip_mm, last_s_);
    if (s == Clock::Step::advance && before) {
      const double dt = last_s_ - prev_s;
      const Vec3 v = (1.0 / dt) * (x - *before);
      const double tau = 1.0 / (2 * M_PI * p_.velocity_cutoff_hz);
      velocity_ = velocity_ + (1.0 / (1.0 + tau / dt)) * (v - velocity_);
    }
  }

  std::optional<Vec3> predict(std::int64_t t_ns) const override {
    const std::optional<Vec3> x = filter_.value();
    if (!x || !clock_.has()) return std::nullopt;
    if (!predict_) return x;
    const double g = gate(norm(velocity_), p_.gate_low_mm_s, p_.gate_high_mm_s);
    return *x + (g * clock_.horizon_s(t_ns, p_.max_horizon_s)) * velocity_;
  }

  void reset() override {
    filter_.reset();
    clock_.reset();
    velocity_ = {};
  }
  double speed_mm_s() const override { return norm(velocity_); }

 private:
  TipEstimatorParams p_;
  bool predict_;
  OneEuroFilter3 filter_;
  Clock clock_;
  double last_s_ = 0;
  Vec3 velocity_;
};

/// The speed of the last samples by a least-squares line through them: the
/// gate's measure of "moving", steadier than a filter's velocity state
/// (which a noisier tip than the model expects would make jump).
class WindowSpeed {
 public:
  static constexpr std::size_t kSamples = 6;  // about 170 ms at 30 fps
  void add(Vec3 p, std::int64_t t_ns) {
    if (n_ == kSamples) {
      for (std::size_t i = 1; i < kSamples; ++i) s_[i - 1] = s_[i];
      --n_;
    }
    s_[n_++] = {p, t_ns};
  }
  void clear() { n_ = 0; }
  double speed_mm_s() const {
    if (n_ < 3) return 0;
    const std::int64_t t0 = s_[n_ - 1].t_ns;
    double st = 0, stt = 0;
    Vec3 sp, spt;
    for (std::size_t i = 0; i < n_; ++i) {
      const double t = seconds(s_[i].t_ns - t0);
      st += t;
      stt += t * t;
      sp = sp + s_[i].p;
      spt = spt + t * s_[i].p;
    }
    const double det = double(n_) * stt - st * st;
    if (det <= 0) return 0;
    const double v = norm((1.0 / det) * (double(n_) * spt - st * sp));
    return std::isfinite(v) ? v : 0;
  }

 private:
  struct Sample {
    Vec3 p;
    std::int64_t t_ns = 0;
  };
  std::array<Sample, kSamples> s_{};
  std::size_t n_ = 0;
};

class KalmanEstimator final : public TipEstimator {
 public:
  KalmanEstimator(const TipEstimatorParams& p, bool gated) : p_(p), gated_(gated), kalman_(p), still_(p.one_euro) {}

  void update(Vec3 tip_mm, std::int64_t t_ns) override {
    const std::int64_t before_ns = clock_.last_ns();
    const Clock::Step s = clock_.step(tip_mm, t_ns, p_.one_euro.reset_after_s);
    if (s == Clock::Step::ignore) return;
    if (s == Clock::Step::restart) {
      kalman_.restart(tip_mm);
      still_.reset();
      speed_.clear();
    } else {
      kalman_.update(tip_mm, seconds(t_ns - before_ns));
    }
    still_.filter(tip_mm, seconds(t_ns));
    speed_.add(tip_mm, t_ns);
  }

  std::optional<Vec3> predict(std::int64_t t_ns) const override {
    if (!clock_.has()) return std::nullopt;
    const Vec3 moving = kalman_.predict(clock_.horizon_s(t_ns, p_.max_horizon_s));
    if (!gated_) return moving;
    const std::optional<Vec3> still = still_.value();
    if (!still) return moving;
    const double g = gate(speed_.speed_mm_s(), p_.gate_low_mm_s, p_.gate_high_mm_s);
    return *still + g * (moving - *still);
  }

  void reset() override {
    clock_.reset();
    kalman_.reset();
    still_.reset();
    speed_.clear();
  }
  double speed_mm_s() const override { return clock_.has() ? norm(kalman_.velocity()) : 0.0; }

 private:
  TipEstimatorParams p_;
  bool gated_;
  Clock clock_;
  KalmanCA kalman_;
  OneEuroFilter3 still_;
  WindowSpeed speed_;
};

}  // namespace

std::unique_ptr<TipEstimator> make_tip_estimator(const TipEstimatorParams& params) {
  switch (params.kind) {
    case TipEstimatorParams::Kind::one_euro:
      return std::make_unique<OneEuroEstimator>(params, false);
    case TipEstimatorParams::Kind::one_euro_predict:
      return std::make_unique<OneEuroEstimator>(params, true);
    case TipEstimatorParams::Kind::kalman:
      return std::make_unique<KalmanEstimator>(params, false);
    case TipEstimatorParams::Kind::gated:
      break;
  }
  return std::make_unique<KalmanEstimator>(params, true);
}

}  // namespace lippmann::vision
