#pragma once
// The guided calibration (what the recalibrate button starts): the display
// shows a marker at each target point in turn; a touch is the fingertip held
// still (within still_mm of its mean for dwell_s) at the marker; its rig-frame
// position is paired with the target's display position. After the last
// target the rigid transform is fitted and checked (rig_to_display.h).
// With renew_skin, a first hold at marker 1 is the skin phase: while it lasts
// the daemon samples the hand's colour (vision/skin_fit.h), and when the hold
// completes it fits the skin model; then the touches start, at marker 1
// again, measured with the renewed model. That hold is seen in the images
// (each view's tip within still_px of its mean), not in 3D: with the colour
// box this hold exists to fix, each view may see a different fragment of the
// hand, which triangulate to nothing (epipolar_mismatch) while both are still.

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "calibration/rig_to_display.h"
#include "vision/skin_fit.h"

namespace lippmann::calibration {

/// The procedure's settings (the daemon's [calibration] keys).
struct ProcedureConfig {
  /// Marker positions in the display frame (mm); at least 4, not coplanar.
  std::vector<vision::Vec3> targets_mm{{-30, -20, 12}, {30, -20, 24}, {30, 20, 12},
                                       {-30, 20, 24},  {0, 0, 30},    {0, 0, 8}};
  double dwell_s = 0.5;   ///< the fingertip held still this long counts as a touch
  double still_mm = 3.0;  ///< "still": within this of the dwell's mean
  /// The skin hold's "still": each view's tip within this of its mean (px);
  /// 4 px is about still_mm at 450 mm from the seed rig's 554 px cameras.
  double still_px = 4.0;
  double settle_s = 0.3;   ///< ignored after a marker appears (the user reacts)
  double timeout_s = 60;   ///< the whole procedure
  bool renew_skin = true;  ///< a first hold at marker 1 renews the skin model from the user's hand
  vision::SkinFitParams skin_fit;
  FitLimits limits;
};

/// What one pair showed.
struct Sighting {
  std::optional<vision::Vec3> tip_rig_mm;         ///< the tracked fingertip (a consistent pair only)
  std::optional<vision::Vec2> left_px, right_px;  ///< each view's own tip, consistent or not
};

/// Both views' tips, for the skin hold; its deviation is the larger view's.
struct ViewTips {
  vision::Vec2 left, right;
};
inline ViewTips operator+(const ViewTips& a, const ViewTips& b) {
  return {a.left + b.left, a.right + b.right};
}
inline ViewTips operator*(double s, const ViewTips& a) {
  return {s * a.left, s * a.right};
}
inline double deviation(const ViewTips& a, const ViewTips& b) {
  return std::max(vision::norm(a.left - b.left), vision::norm(a.right - b.right));
}
inline double deviation(const vision::Vec3& a, const vision::Vec3& b) {
  return vision::norm(a - b);
}

/// Samples of a point held still: every one within a tolerance of their mean.
template <class P>
class StillHold {
 public:
  void clear() { samples_.clear(); }
  /// Adds p; when a sample strays from the mean the hold restarts from p.
  void add(const P& p, double tolerance, std::int64_t now_ns) {
    if (samples_.empty()) start_ns_ = now_ns;
    samples_.push_back(p);
    const P m = mean();
    for (const P& q : samples_)
      if (deviation(q, m) > tolerance) {
        samples_.assign(1, p);
        start_ns_ = now_ns;
        return;
      }
  }
  /// At least 3 samples over dwell_s.
  bool held(double dwell_s, std::int64_t now_ns) const {
    return samples_.size() >= 3 && double(now_ns - start_ns_) * 1e-9 >= dwell_s;
  }
  /// The samples' mean; P{} for none.
  P mean() const {
    P sum{};
    for (const P& q : samples_) sum = sum + q;
    return samples_.empty() ? sum : (1.0 / double(samples_.size())) * sum;
  }

 private:
  std::vector<P> samples_;
  std::int64_t start_ns_ = 0;
};

class CalibrationProcedure {
 public:
  enum class Step { running, skin_sampled, finished, timed_out };

  CalibrationProcedure(ProcedureConfig config, std::int64_t start_ns);

  /// True while the hold that teaches the skin model is under way.
  bool sampling_skin() const { return skin_phase_; }
  std::size_t target_index() const { return index_; }
  std::size_t target_count() const { return config_.targets_mm.size(); }
  /// Where the marker is now (display frame).
  vision::Vec3 target_mm() const { return config_.targets_mm.at(index_); }

  /// One pair's raw (unfiltered) sighting. The touches use its tracked
  /// fingertip (rig frame); the skin hold, its two views' tips.
  Step feed(const Sighting& seen, std::int64_t now_ns);

  /// After finished: the fit of the touches (check its status).
  FitResult fit() const;

  const std::vector<vision::Vec3>& touches_rig_mm() const { return touches_; }

 private:
  ProcedureConfig config_;
  std::int64_t start_ns_, target_since_ns_;
  std::size_t index_ = 0;
  bool skin_phase_;
  StillHold<vision::Vec3> touch_;
  StillHold<ViewTips> skin_hold_;
  std::vector<vision::Vec3> touches_;
};

}  // namespace lippmann::calibration
