#pragma once
// The fingertip's 3D estimate over time (docs/latency.md, "Prediction"): fed
// the measured tips (display frame, mm) with the instants they are for, it
// says where the tip will be at another instant, the photon time of the frame
// being drawn, so that the floating image is where the finger is when the
// light leaves the panel, not where it was 30-60 ms before.
//
// Four estimators, side by side (docs/latency.md measures them):
//   one_euro          the One Euro filter alone, no prediction (the tip as
//                     filtered at its own instant: what the daemon did before);
//   one_euro_predict  One Euro plus its smoothed velocity times the horizon,
//                     the velocity gated by speed so that a still finger's
//                     noise is not extrapolated;
//   kalman            a constant-acceleration Kalman filter per axis whose
//                     process noise rises when the innovations say the finger
//                     manoeuvres (starts, stops, turns) and falls back when
//                     they say it does not;
//   gated (default)   the Kalman filter's prediction while the finger moves,
//                     a One Euro smoothing of the tip while it is still, and a
//                     blend between (by the Kalman filter's speed): a still or
//                     trembling finger is steady, a moving one is not late.
// Pure: no clocks, no threads. Non-finite samples and times that do not
// advance are ignored; a gap longer than reset_after_s starts afresh.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "vision/geometry.h"
#include "vision/one_euro.h"

namespace lippmann::vision {

struct TipEstimatorParams {
  enum class Kind { one_euro, one_euro_predict, kalman, gated };
  Kind kind = Kind::gated;
  /// The One Euro filter (one_euro, one_euro_predict; gated: the still
  /// finger's smoothing, for which 0.3 Hz at rest halves the jitter of 1 Hz).
  OneEuroParams one_euro{.min_cutoff_hz = 0.3, .beta_per_mm = 0.05, .derivative_cutoff_hz = 1.0, .reset_after_s = 0.5};
  /// The measurement's noise (1 sigma, mm): across the view and in depth,
  /// where a stereo rig is several times worse (display x, y and z).
  double noise_lateral_mm = 0.15, noise_depth_mm = 1.5;
  /// The Kalman filter's process noise at rest across the views (x, y: a
  /// constant-acceleration model driven by white jerk, mm^2/s^5) and the most
  /// it may rise to while the finger manoeuvres.
  double process_noise = 1e7, process_noise_max = 1e10;
  /// In depth (z) the measurement is several times noisier: a parabola
  /// through noisy depths amplifies the noise threefold 20 ms ahead, so depth
  /// is a constant-velocity model driven by white acceleration (mm^2/s^3),
  /// with its own ceiling (docs/latency.md, "Prediction").
  double process_noise_depth = 1e6, process_noise_depth_max = 1e9;
  /// A normalised innovation above this says the finger manoeuvres: the
  /// process noise is multiplied by maneuver_gain (then decays by 0.7 a sample).
  double maneuver_nis = 4, maneuver_gain = 16;
  /// gated: below the low speed the still smoothing alone, above the high the
  /// Kalman prediction alone (mm/s); one_euro_predict: its velocity's gate.
  double gate_low_mm_s = 25, gate_high_mm_s = 80;
  /// one_euro_predict: the cutoff of its velocity estimate (Hz).
  double velocity_cutoff_hz = 4;
  /// No prediction reaches further than this past the last sample.
  double max_horizon_s = 0.1;

  bool operator==(const TipEstimatorParams&) const = default;
};

std::string to_string(TipEstimatorParams::Kind k);

class TipEstimator {
 public:
  virtual ~TipEstimator() = default;
  /// A measured tip (display frame, mm) for the instant t_ns.
  virtual void update(Vec3 tip_mm, std::int64_t t_ns) = 0;
  /// Where the tip will be at t_ns (from the last sample's instant up to
  /// max_horizon_s after it; an earlier t_ns gives the last estimate).
  /// Nothing before the first sample. Always finite.
  virtual std::optional<Vec3> predict(std::int64_t t_ns) const = 0;
  /// The hand was lost: the next sample starts afresh.
  virtual void reset() = 0;
  /// The estimated speed (mm/s), 0 before two samples.
  virtual double speed_mm_s() const = 0;
};

std::unique_ptr<TipEstimator> make_tip_estimator(const TipEstimatorParams& params);

}  // namespace lippmann::vision
