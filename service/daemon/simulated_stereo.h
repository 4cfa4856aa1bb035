#pragma once
// The simulated cameras: the synthetic hand renderer (synth/hand.h) seen by
// the configured rig, the hand's fingertip moving along a path in front of
// the display (simulated_path.h). They behave as two USB webcams do: each on
// its own clock (simulation.fps, fps_right, skew_ms: simulated_timing.h),
// each frame's image showing the hand at the midpoint of its own exposure,
// handed over transfer_ms after the exposure ends with the timestamp its
// driver would report (simulation.timestamps, plus jitter). Like real
// cameras they run beside the loop: one camera thread renders each camera's
// view when its exposure ends (serially: it is the cameras, not a user of
// the loop's thread pool) and hands it over through an eventfd into a queue
// of at most kBuffers frames a camera, as a driver's buffers (a frame with no
// free buffer is dropped before it is rendered). The loop pairs the frames
// with the pairer real cameras use (drivers::StereoPairer, cameras.max_skew_ms)
// and takes the newest pair; older ones are counted as superseded.
// The rig is mounted "truly" at the default calibration plus the configured
// mount error, which is the ground truth a calibration must recover. During
// a calibration the simulated user touches the marker shown on the display.

#include <array>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "calibration/rig_to_display.h"
#include "common/image.h"
#include "common/unique_fd.h"
#include "drivers/stereo_pairer.h"
#include "service/daemon/config.h"
#include "service/daemon/simulated_controls.h"
#include "service/daemon/simulated_path.h"
#include "service/daemon/simulated_timing.h"
#include "service/daemon/simulation_probe.h"
#include "service/daemon/stereo_source.h"
#include "synth/hand.h"
#include "vision/rig.h"

namespace lippmann::daemon {

/// The rig's true mounting in the simulation: the default calibration turned
/// and shifted by the configured mount error.
calibration::RigToDisplay simulated_mount(const SimulationConfig& sim);

/// The synthetic hand whose fingertip is at `tip_display_mm` (display frame),
/// pointing up (display +y) and seen side-on by both cameras; nothing: no
/// hand in the room.
synth::HandPose simulated_pose(const calibration::RigToDisplay& mount,
                               const std::optional<vision::Vec3>& tip_display_mm);

class SimulatedStereo final : public StereoSource, public SimulationProbe {
 public:
  /// Frames a camera holds for the loop, as a driver's buffers.
  static constexpr std::size_t kBuffers = 4;

  /// `start_ns` is CLOCK_MONOTONIC of the path's t = 0; the cameras' clocks
  /// start now. Pairs are frames at most `max_skew_ms` apart
  /// (cameras.max_skew_ms). Starts the camera thread.
  SimulatedStereo(const SimulationConfig& sim, double max_skew_ms, const vision::Rig& rig, std::int64_t start_ns);
  ~SimulatedStereo() override;
  SimulatedStereo(const SimulatedStereo&) = delete;
  SimulatedStereo& operator=(const SimulatedStereo&) = delete;

  std::string describe() const override { return "simulated"; }
  std::vector<int> poll_fds() const override { return {event_.get()}; }
  SourceEvent poll() override;
  std::optional<drivers::PairingStats> pairing() const override { return pairer_.stats(); }
  /// The simulated webcams' controls (simulated_controls.h); null with clean cameras.
  drivers::CameraControls* controls(int side) override { return controls_[side == 0 ? 0 : 1].get(); }

  /// The truth at the later of the two exposure midpoints of the pair
  /// delivered last (the instant its tracked tip is for).
  std::optional<vision::Vec3> truth_display_mm() const override { return truth_display_mm_; }
  std::optional<vision::Vec3> truth_at(std::int64_t t_ns) const override;
  /// The two views' rendering of the pair delivered last, together.
  std::optional<double> synthesis_us() const override { return synthesis_us_; }
  /// From now on (CLOCK_MONOTONIC) the finger is at the marker; nothing: back to the path.
  void marker_shown(std::optional<vision::Vec3> display_mm) override;

  const calibration::RigToDisplay& mount() const { return mount_; }

  /// What the simulation knows of one view of the pair delivered last.
  struct ViewTruth {
    std::uint64_t sequence = 0;
    std::int64_t exposure_mid_ns = 0;    ///< the instant the image shows (no jitter)
    std::optional<vision::Vec2> tip_px;  ///< the rendered fingertip's projection (synth's)
    double render_us = 0;
  };
  /// Left and right; zeros before any pair.
  const std::array<ViewTruth, 2>& last_pair_views() const { return last_views_; }

 private:
  /// A frame rendered, on its way to the loop.
  struct Shot {
    int camera = 0;
    drivers::Frame frame;
    ViewTruth truth;
    std::int64_t arrival_ns = 0;
  };
  /// The camera thread's own state of one camera.
  struct Clock {
    Clock(const CameraClock& t, const StampJitter& j) : timing(t), jitter(j) {}
    CameraClock timing;
    StampJitter jitter;
    std::uint64_t next = 0;    ///< the next frame's index
    bool catching_up = false;  ///< `next` was chosen to pair with the other camera's: render it as it is
    std::optional<std::int64_t> last_start_ns;  ///< the exposure start of the frame rendered last
    std::int64_t free_running_start_ns = 0;     ///< fps 0: the left's last exposure start; the right's next
  };

  void camera_loop();
  /// Hands over the frames in flight whose arrival has come, in the order they arrive.
  void hand_over_arrived(std::vector<Shot>& in_flight, std::int64_t now_ns);
  /// The camera (0, 1) whose next frame's exposure ends first, and its start.
  static std::pair<int, std::int64_t> next_exposure(const std::array<Clock, 2>& clocks, std::int64_t now_ns);
  /// Camera `behind` is behind: it skips to the frame nearest the other's
  /// last, when that has no partner yet; else both skip to the frames nearest
  /// the older of their newest exposures. Either way the frames rendered next
  /// still pair.
  static void catch_up(std::array<Clock, 2>& clocks, int behind, std::int64_t now_ns);
  Shot render(int camera, std::uint64_t sequence, const FrameTimes& times, const synth::SynthEffects& fx);
  std::size_t buffers_in_use(int camera, const std::vector<Shot>& in_flight) const;

  SimulationConfig sim_;
  vision::Rig rig_;
  calibration::RigToDisplay mount_;
  std::int64_t start_ns_;
  std::int64_t clocks_start_ns_;
  std::shared_ptr<const common::BgrImage> wall_photo_;  // simulation.background, or none
  common::UniqueFd event_;                              // eventfd: frames were handed over

  mutable std::mutex mutex_;  // guards everything below, shared with the camera thread
  std::condition_variable wake_;
  bool stop_ = false;
  std::array<std::deque<Shot>, 2> arrived_;  // handed over, not taken by the loop yet
  std::uint64_t takings_ = 0;                // how often the loop took them
  /// When the user's finger went to a marker or back to the path (marker_shown).
  std::vector<std::pair<std::int64_t, std::optional<vision::Vec3>>> markers_;
  std::array<std::unique_ptr<SimulatedControls>, 2> controls_;  // before the thread: it reads them
  std::thread thread_;

  // The loop thread's.
  drivers::StereoPairer pairer_;
  std::array<std::deque<ViewTruth>, 2> waiting_;  // of the frames in the pairer, by sequence
  std::optional<vision::Vec3> truth_display_mm_;
  std::optional<double> synthesis_us_;
  std::array<ViewTruth, 2> last_views_{};
};

}  // namespace lippmann::daemon
