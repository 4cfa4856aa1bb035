#pragma once
// Tracking as the daemon runs it: the rig, the tracker made for it (with the
// skin box in force), and what the last pair gave (the tip in the rig and
// display frames, the tracker's status) with the pairs whose tip moved
// nothing counted by reason. What follows the tip (the follower, or a
// calibration) is the caller's; the verdicts it reaches are counted here.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "drivers/stereo_pairer.h"
#include "vision/geometry.h"
#include "vision/rig.h"
#include "vision/tracker.h"

namespace lippmann::daemon {

class TrackingPipeline {
 public:
  /// A tracker for the default rig and settings until configure().
  TrackingPipeline();

  /// The rig and the tracker settings (the rig file's, `from_rig_file`; else
  /// the defaults): a new tracker, the room to be learned anew. Its skin box
  /// is the settings' until set_skin(). `identity` names what rig and config
  /// were made from (the rig file's path and bytes, the daemon's settings
  /// that reach the tracker): the same identity again (a reload that changed
  /// nothing the tracker uses) keeps the tracker, its learned room and its
  /// last tips, and returns false; a new one returns true.
  bool configure(const vision::Rig& rig, const vision::TrackerConfig& config, bool from_rig_file,
                 const std::string& identity = {});
  const vision::Rig& rig() const { return rig_; }
  /// The tracker settings as configured (their skin box is the rig file's
  /// or the default, not the one in force).
  const vision::TrackerConfig& configured() const { return config_; }
  bool from_rig_file() const { return from_rig_file_; }

  /// Tracks one pair and counts it (`superseded`: older pairs dropped for it).
  vision::StereoResult track(const drivers::StereoPair& pair, std::uint64_t superseded);
  /// The last pair's tip (rig frame) when it was found.
  const std::optional<vision::Vec3>& tip_rig_mm() const { return tip_rig_mm_; }
  /// Where the last tip went in the display frame (the follower's filtered
  /// tip, or a calibration's raw one), or nothing.
  void set_tip_display_mm(std::optional<vision::Vec3> tip) { tip_display_mm_ = tip; }
  const std::optional<vision::Vec3>& tip_display_mm() const { return tip_display_mm_; }
  /// A tip moved nothing for `reason` (the follower's verdict).
  void reject(const std::string& reason) { ++rejected_[reason]; }
  const std::string& status() const { return status_; }
  /// The last pair's timing: the instant its tip is for (the middle of its views'
  /// midpoints
  /// exposure midpoint), left minus right (ns), and which views were brought
  /// to that instant by their own motion (docs/latency.md, "Skew").
  std::int64_t tip_time_ns() const { return tip_time_ns_; }
  std::int64_t skew_ns() const { return skew_ns_; }
  const std::array<bool, 2>& compensated() const { return compensated_; }

  /// The cameras were (re)opened: the last tips and the room are forgotten.
  void reset() { tracker_->reset(); }
  /// Another skin box (a calibration renewed or dropped one); the room stays.
  void set_skin(const vision::SkinParams& skin) { tracker_->set_skin(skin); }
  vision::StereoTracker& tracker() { return *tracker_; }
  const vision::StereoTracker& tracker() const { return *tracker_; }

  /// {"fingertip": {track, rig_mm, display_mm, rejected}, "pairs", "superseded_pairs"}.
  nlohmann::json report() const;

 private:
  vision::Rig rig_;
  vision::TrackerConfig config_;
  bool from_rig_file_ = false;
  std::optional<std::string> identity_;  // nothing: the default tracker, never configured
  std::unique_ptr<vision::StereoTracker> tracker_;
  std::optional<vision::Vec3> tip_rig_mm_, tip_display_mm_;
  std::string status_ = "none";
  /// Pairs whose tip moved nothing, by reason: the tracker's status, or the
  /// follower's (outside_display_volume, entering).
  std::map<std::string, std::uint64_t> rejected_;
  std::uint64_t pairs_ = 0, superseded_ = 0;
  std::int64_t tip_time_ns_ = 0, skew_ns_ = 0;
  std::array<bool, 2> compensated_{};
};

}  // namespace lippmann::daemon
