#pragma once
// The simulated cameras: the synthetic stereo hand renderer (synth/hand.h)
// seen by the configured rig, the hand's fingertip moving along a path in
// front of the display (simulated_path.h). Like a real camera it runs beside the loop: a camera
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
#include "service/daemon/simulated_path.h"
#include "service/daemon/simulation_probe.h"
#include "service/daemon/stereo_source.h"
#include "synth/hand.h"
#include "vision/rig.h"

namespace lippmann::daemon {

/// The rig's true mounting in the simulation: the default calibration turned
/// and shifted by the configured mount error.
calibration::RigToDisplay simulated_mount(const SimulationConfig& sim);

class SimulatedStereo final : public StereoSource, public SimulationProbe {
 public:
  /// `start_ns` is CLOCK_MONOTONIC of the path's t = 0. Starts the camera thread.
  SimulatedStereo(const SimulationConfig& sim, const vision::Rig& rig, std::int64_t start_ns);
  ~SimulatedStereo() override;
  SimulatedStereo(const SimulatedStereo&) = delete;
  SimulatedStereo& operator=(const SimulatedStereo&) = delete;

  std::string describe() const override { return "simulated"; }
  std::vector<int> poll_fds() const override { return {event_.get()}; }
  SourceEvent poll() override;

  std::optional<vision::Vec3> truth_display_mm() const override { return truth_display_mm_; }
  std::optional<vision::Vec3> truth_at(std::int64_t t_ns) const override;
  std::optional<double> synthesis_us() const override { return synthesis_us_; }
  /// Takes effect from the next pair the camera renders; nothing: back to the path.
  void marker_shown(std::optional<vision::Vec3> display_mm) override;

  const calibration::RigToDisplay& mount() const { return mount_; }

 private:
  /// A rendered pair with what only the simulation knows of it.
  struct Shot {
    SourceEvent event;
    std::optional<vision::Vec3> truth_display_mm;
    double synthesis_us = 0;
  };
  void camera_loop();
  Shot capture(std::uint64_t sequence);

  SimulationConfig sim_;
  vision::Rig rig_;
  calibration::RigToDisplay mount_;
  std::int64_t start_ns_;
  std::shared_ptr<const common::BgrImage> wall_photo_;  // simulation.background, or none
  common::UniqueFd event_;                              // eventfd: a pair is in the slot

  std::mutex mutex_;  // guards everything below, shared with the camera thread
  std::condition_variable wake_;
  bool stop_ = false;
  std::optional<Shot> slot_;
  std::uint64_t superseded_ = 0;
  std::optional<vision::Vec3> user_target_;
  std::thread thread_;

  // The loop thread's: of the pair poll() delivered last.
  std::optional<vision::Vec3> truth_display_mm_;
  std::optional<double> synthesis_us_;
};

}  // namespace lippmann::daemon
