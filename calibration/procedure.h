#pragma once
// The guided calibration (what the recalibrate button starts): the display
// shows a marker at each target point in turn; a touch is the fingertip held
// still (within still_mm of its mean for dwell_s) at the marker; its rig-frame
// position is paired with the target's display position. After the last
// target the rigid transform is fitted and checked (rig_to_display.h).
// With renew_skin, a first hold at marker 1 is the skin phase: while it lasts
// the daemon samples the hand's colour (vision/skin_fit.h), and when the hold
// completes it fits the skin model; then the touches start, at marker 1
// again, measured with the renewed model.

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
  double dwell_s = 0.5;    ///< the fingertip held still this long counts as a touch
  double still_mm = 3.0;   ///< "still": within this of the dwell's mean
  double settle_s = 0.3;   ///< ignored after a marker appears (the user reacts)
  double timeout_s = 60;   ///< the whole procedure
  bool renew_skin = true;  ///< a first hold at marker 1 renews the skin model from the user's hand
  vision::SkinFitParams skin_fit;
  FitLimits limits;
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

  /// One frame's raw (unfiltered) tracked fingertip in the rig frame, or
  /// nothing when none was tracked.
  Step feed(std::optional<vision::Vec3> tip_rig_mm, std::int64_t now_ns);

  /// After finished: the fit of the touches (check its status).
  FitResult fit() const;

  const std::vector<vision::Vec3>& touches_rig_mm() const { return touches_; }

 private:
  ProcedureConfig config_;
  std::int64_t start_ns_, target_since_ns_;
  std::size_t index_ = 0;
  bool skin_phase_;
  std::vector<vision::Vec3> dwell_;
  std::int64_t dwell_start_ns_ = 0;
  std::vector<vision::Vec3> touches_;
};

}  // namespace lippmann::calibration
