#pragma once
// The simulated cameras: the synthetic stereo hand renderer (synth/hand.h)
// seen by the configured rig, the hand's fingertip moving along a path in
// front of the display. Like a real camera it runs beside the loop: a camera
// thread renders pairs at the camera rate (serially: it is the camera, not a
// user of the loop's thread pool) into a one-pair slot and signals an
// eventfd; a pair the loop has not taken when the next is ready is dropped
// (counted as superseded). The
// rig is mounted "truly" at the default calibration plus the configured mount
// error, which is the ground truth a calibration must recover. During a
// calibration the simulated user touches the marker shown on the display.

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "calibration/rig_to_display.h"
#include "common/image.h"
#include "common/unique_fd.h"
#include "service/daemon/config.h"
#include "service/daemon/stereo_source.h"
#include "synth/hand.h"
#include "vision/rig.h"

namespace lippmann::daemon {

/// The rig's true mounting in the simulation: the default calibration turned
/// and shifted by the configured mount error.
calibration::RigToDisplay simulated_mount(const SimulationConfig& sim);

/// The path's fingertip in the display frame at time t_s, or nothing while
/// the hand is away (the present/absent cycle).
std::optional<vision::Vec3> simulated_tip_display(const SimulationConfig& sim, double t_s);

class SimulatedStereo final : public StereoSource {
 public:
  /// `start_ns` is CLOCK_MONOTONIC of the path's t = 0. Starts the camera thread.
  SimulatedStereo(const SimulationConfig& sim, const vision::Rig& rig, std::int64_t start_ns);
  ~SimulatedStereo() override;
  SimulatedStereo(const SimulatedStereo&) = delete;
  SimulatedStereo& operator=(const SimulatedStereo&) = delete;

  std::string describe() const override { return "simulated"; }
  std::vector<int> poll_fds() const override { return {event_.get()}; }
  SourceEvent poll() override;

  /// The simulated user's finger goes to this display point and stays (a
  /// calibration marker); nothing: back to the path. Takes effect from the
  /// next pair the camera renders.
  void marker_shown(std::optional<vision::Vec3> display_mm) override;

  const calibration::RigToDisplay& mount() const { return mount_; }

 private:
  void camera_loop();
  SourceEvent capture(std::uint64_t sequence);

  SimulationConfig sim_;
  vision::Rig rig_;
  calibration::RigToDisplay mount_;
  std::int64_t start_ns_;
  std::shared_ptr<const common::BgrImage> wall_photo_;  // simulation.background, or none
  common::UniqueFd event_;                              // eventfd: a pair is in the slot

  std::mutex mutex_;  // guards everything below, shared with the camera thread
  std::condition_variable wake_;
  bool stop_ = false;
  std::optional<SourceEvent> slot_;
  std::uint64_t superseded_ = 0;
  std::optional<vision::Vec3> user_target_;
  std::thread thread_;
};

}  // namespace lippmann::daemon
