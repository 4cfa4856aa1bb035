#include "service/daemon/follower.h"

#include <algorithm>

namespace lippmann::daemon {

using vision::Vec3;

Follower::Follower(const FollowConfig& config)
    : config_(config), estimator_(vision::make_tip_estimator(config.estimator)) {}

void Follower::set_config(const FollowConfig& config) {
  // The same estimator settings (a reload that changed something else) keep
  // the filter and what it has learned of the motion.
  const bool same_estimator = estimator_ && config.estimator == config_.estimator;
  config_ = config;
  if (!same_estimator) estimator_ = vision::make_tip_estimator(config_.estimator);
}

void Follower::set_scene(Vec3 home_mm, double half_width_mm, double half_height_mm) {
  home_mm_ = home_mm;
  half_w_mm_ = half_width_mm;
  half_h_mm_ = half_height_mm;
}

std::pair<Vec3, Vec3> Follower::volume_mm() const {
  if (config_.volume_mm) return *config_.volume_mm;
  const double m = config_.volume_margin_mm;
  return {{-half_w_mm_ - m, -half_h_mm_ - m, -m}, {half_w_mm_ + m, half_h_mm_ + m, config_.reach_mm}};
}

Vec3 Follower::in_volume(Vec3 p) const {
  const auto [lo, hi] = volume_mm();
  return {std::clamp(p.x, lo.x, hi.x), std::clamp(p.y, lo.y, hi.y), std::clamp(p.z, lo.z, hi.z)};
}

Vec3 Follower::target_for(Vec3 d) const {
  // The layer stays over the array and inside the real-field depth range the
  // display can show; the fingertip itself may wander further.
  Vec3 target{std::clamp(d.x, -half_w_mm_, half_w_mm_), std::clamp(d.y, -half_h_mm_, half_h_mm_), home_mm_.z};
  if (config_.follow_depth) target.z = std::clamp(d.z, config_.depth_min_mm, config_.depth_max_mm);
  return target;
}

std::optional<Vec3> Follower::retarget(std::int64_t photon_ns) const {
  if (!hand_) return std::nullopt;
  const std::optional<Vec3> p = estimator_->predict(photon_ns);
  if (!p) return std::nullopt;
  return target_for(in_volume(*p));
}

Follower::Step Follower::feed(std::optional<Vec3> tip_rig, const calibration::RigToDisplay& to_display,
                              std::int64_t tip_ns, std::int64_t photon_ns, std::int64_t now_ns) {
  Step s;
  if (tip_rig) {
    const Vec3 raw = to_display.apply(*tip_rig);
    const auto [lo, hi] = volume_mm();
    const bool inside =
        raw.x >= lo.x && raw.x <= hi.x && raw.y >= lo.y && raw.y <= hi.y && raw.z >= lo.z && raw.z <= hi.z;
    if (!inside) {
      s.verdict = Verdict::outside_volume;
      tip_rig.reset();
    } else if (++inside_run_ < config_.enter_frames) {
      s.verdict = Verdict::entering;
      s.tip_display_mm = raw;
      return s;  // not yet trusted: nothing moves, nothing is idle either
    }
  }
  hand_ = tip_rig.has_value();
  if (!tip_rig) {
    inside_run_ = 0;
    estimator_->reset();
    s.target_mm = idle(now_ns);
    return s;
  }
  s.verdict = Verdict::followed;
  estimator_->update(to_display.apply(*tip_rig), tip_ns);
  s.tip_display_mm = estimator_->predict(tip_ns);
  // A prediction never leaves the volume a tip is accepted in (a finger
  // leaving it at speed is not flung further).
  if (const std::optional<Vec3> p = estimator_->predict(photon_ns)) s.predicted_mm = in_volume(*p);
  last_hand_ns_ = now_ns;
  if (s.predicted_mm) s.target_mm = target_for(*s.predicted_mm);
  return s;
}

std::optional<Vec3> Follower::idle(std::int64_t now_ns) const {
  if (double(now_ns - last_hand_ns_) * 1e-9 >= config_.idle_hold_s) return home_mm_;
  return std::nullopt;
}

void Follower::restart(std::int64_t now_ns) {
  estimator_->reset();
  inside_run_ = 0;
  last_hand_ns_ = now_ns;
  hand_ = false;
}

}  // namespace lippmann::daemon
