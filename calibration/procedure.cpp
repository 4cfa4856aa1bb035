#include "calibration/procedure.h"

namespace lippmann::calibration {

using vision::Vec3;

CalibrationProcedure::CalibrationProcedure(ProcedureConfig config, std::int64_t start_ns)
    : config_(std::move(config)), start_ns_(start_ns), target_since_ns_(start_ns), skin_phase_(config_.renew_skin) {}

CalibrationProcedure::Step CalibrationProcedure::feed(std::optional<Vec3> tip, std::int64_t now_ns) {
  if (index_ >= config_.targets_mm.size()) return Step::finished;
  if (double(now_ns - start_ns_) * 1e-9 > config_.timeout_s) return Step::timed_out;
  // The user needs a moment to move to a new marker: early samples are not touches.
  if (double(now_ns - target_since_ns_) * 1e-9 < config_.settle_s) return Step::running;
  if (!tip || !vision::finite(*tip)) {
    dwell_.clear();
    return Step::running;
  }
  if (dwell_.empty()) dwell_start_ns_ = now_ns;
  dwell_.push_back(*tip);
  const Vec3 m = mean_of(dwell_);
  for (const Vec3& p : dwell_)
    if (vision::norm(p - m) > config_.still_mm) {
      // Still moving: the dwell starts again from this sample.
      dwell_.assign(1, *tip);
      dwell_start_ns_ = now_ns;
      return Step::running;
    }
  if (double(now_ns - dwell_start_ns_) * 1e-9 >= config_.dwell_s && dwell_.size() >= 3) {
    if (skin_phase_) {
      // The hold taught the colour; the touches start now, at marker 1.
      skin_phase_ = false;
      dwell_.clear();
      target_since_ns_ = now_ns;
      return Step::skin_sampled;
    }
    touches_.push_back(m);
    dwell_.clear();
    ++index_;
    target_since_ns_ = now_ns;
    if (index_ >= config_.targets_mm.size()) return Step::finished;
  }
  return Step::running;
}

FitResult CalibrationProcedure::fit() const {
  std::vector<Vec3> targets(config_.targets_mm.begin(), config_.targets_mm.begin() + std::ptrdiff_t(touches_.size()));
  return fit_rig_to_display(touches_, targets, config_.limits);
}

}  // namespace lippmann::calibration
