#pragma once
// The simulated cameras: the synthetic stereo hand renderer (vision/synth_hand.h)
// seen by the configured rig, the hand's fingertip moving along a path in
// front of the display, frames delivered at the camera rate by a timerfd. The
// rig is mounted "truly" at the default calibration plus the configured mount
// error, which is the ground truth a calibration must recover. During a
// calibration the simulated user touches the marker shown on the display.

#include <chrono>
#include <cstdint>
#include <optional>

#include "drivers/unique_fd.h"
#include "render/parallel.h"
#include "service/daemon/config.h"
#include "service/daemon/rig_to_display.h"
#include "service/daemon/stereo_source.h"
#include "vision/rig.h"
#include "vision/synth_hand.h"

namespace lippmann::daemon {

/// The rig's true mounting in the simulation: the default calibration turned
/// and shifted by the configured mount error.
RigToDisplay simulated_mount(const SimulationConfig& sim);

/// The path's fingertip in the display frame at time t_s, or nothing while
/// the hand is away (the present/absent cycle).
std::optional<vision::Vec3> simulated_tip_display(const SimulationConfig& sim, double t_s);

class SimulatedStereo final : public StereoSource {
 public:
  /// `start_ns` is CLOCK_MONOTONIC of the path's t = 0.
  SimulatedStereo(const SimulationConfig& sim, const vision::Rig& rig, render::ParallelFor parallel,
                  std::int64_t start_ns);

  std::string describe() const override { return "simulated"; }
  std::vector<int> poll_fds() const override { return {fd_.get()}; }
  SourceEvent poll() override;

  /// The simulated user's finger goes to this display point and stays (a
  /// calibration marker); nothing: back to the path.
  void set_user_target(std::optional<vision::Vec3> display_mm) { user_target_ = display_mm; }

  const RigToDisplay& mount() const { return mount_; }

 private:
  SimulationConfig sim_;
  vision::Rig rig_;
  render::ParallelFor parallel_;
  RigToDisplay mount_;
  std::int64_t start_ns_;
  drivers::UniqueFd fd_;  // timerfd at the camera rate, or an always-readable eventfd (fps 0)
  bool free_running_ = false;
  std::uint64_t sequence_ = 0;
  std::optional<vision::Vec3> user_target_;
};

}  // namespace lippmann::daemon
