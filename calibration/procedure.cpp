#include "calibration/procedure.h"

namespace lippmann::calibration {

using vision::Vec3;

CalibrationProcedure::CalibrationProcedure(ProcedureConfig config, std::int64_t start_ns)
    : config_(std::move(config)), start_ns_(start_ns), target_since_ns_(start_ns), skin_phase_(config_.renew_skin) {}

CalibrationProcedure::Step CalibrationProcedure::feed(const Sighting& seen, std::int64_t now_ns) {
  if (index_ >= config_.targets_mm.size()) return Step::finished;
  if (double(now_ns - start_ns_) * 1e-9 > config_.timeout_s) return Step::timed_out;
  // The user needs a moment to move to a new marker: early samples are not touches.
  if (double(now_ns - target_since_ns_) * 1e-9 < config_.settle_s) return Step::running;
  if (skin_phase_) {
    if (!seen.left_px || !seen.right_px || !vision::finite(*seen.left_px) || !vision::finite(*seen.right_px)) {
      skin_hold_.clear();
      return Step::running;
    }
    skin_hold_.add({*seen.left_px, *seen.right_px}, config_.still_px, now_ns);
    if (!skin_hold_.held(config_.dwell_s, now_ns)) return Step::running;
    // The hold taught the colour; the touches start now, at marker 1.
    skin_phase_ = false;
    skin_hold_.clear();
    target_since_ns_ = now_ns;
    return Step::skin_sampled;
  }
  if (!seen.tip_rig_mm || !vision::finite(*seen.tip_rig_mm)) {
    touch_.clear();
    return Step::running;
  }
  touch_.add(*seen.tip_rig_mm, config_.still_mm, now_ns);
  if (touch_.held(config_.dwell_s, now_ns)) {
    touches_.push_back(touch_.mean());
    touch_.clear();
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
