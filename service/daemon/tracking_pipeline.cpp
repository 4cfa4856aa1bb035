#include "service/daemon/tracking_pipeline.h"

#include "service/daemon/status_json.h"
#include "service/daemon/stereo_source.h"

namespace lippmann::daemon {

TrackingPipeline::TrackingPipeline() : tracker_(std::make_unique<vision::StereoTracker>(rig_, config_)) {}

bool TrackingPipeline::configure(const vision::Rig& rig, const vision::TrackerConfig& config, bool from_rig_file,
                                 const std::string& identity) {
  if (identity_ && !identity.empty() && *identity_ == identity) return false;
  rig_ = rig;
  config_ = config;
  from_rig_file_ = from_rig_file;
  identity_ = identity;
  tracker_ = std::make_unique<vision::StereoTracker>(rig_, config_);
  return true;
}

vision::StereoResult TrackingPipeline::track(const drivers::StereoPair& pair, std::uint64_t superseded) {
  ++pairs_;
  superseded_ += superseded;
  const PairViews views = pair_views(pair);
  vision::StereoResult r = tracker_->track(
      views.left, views.right, {.left_ns = pair.left.exposure_mid_ns(), .right_ns = pair.right.exposure_mid_ns()});
  status_ = vision::to_string(r.status);
  tip_time_ns_ = r.tip_time_ns;
  skew_ns_ = r.skew_ns;
  compensated_ = r.compensated;
  if (r.status != vision::TrackStatus::ok) ++rejected_[status_];
  tip_rig_mm_ = r.status == vision::TrackStatus::ok ? r.tip_mm : std::nullopt;
  tip_display_mm_.reset();
  return r;
}

nlohmann::json TrackingPipeline::report() const {
  return {{"fingertip",
           {{"track", status_},
            {"rig_mm", vec_json(tip_rig_mm_)},
            {"display_mm", vec_json(tip_display_mm_)},
            {"rejected", rejected_}}},
          {"pairs", pairs_},
          {"superseded_pairs", superseded_}};
}

}  // namespace lippmann::daemon
