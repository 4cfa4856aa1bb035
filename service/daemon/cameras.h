#pragma once
// The cameras as the daemon keeps them: the stereo source (real cameras or
// the simulated rig), opened, lost and reopened with backoff, and counted as
// lost when they stop delivering without an error (cameras.stall_s). The
// source's descriptors and the retry timer are registered in the loop here;
// what happens is told through CameraEvents (a pair, opened, gone).

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "service/daemon/camera_control_policy.h"
#include "service/daemon/config.h"
#include "service/daemon/event_loop.h"
#include "service/daemon/retry_timer.h"
#include "service/daemon/simulation_probe.h"
#include "service/daemon/stereo_source.h"
#include "vision/rig.h"

namespace lippmann::daemon {

/// What the cameras tell their owner, on the loop thread.
struct CameraEvents {
  /// The newest pair (both cameras of one wake-up are served by one poll);
  /// `poll_us` is how long taking it from the source took.
  std::function<void(const SourceEvent& ev, double poll_us)> pair;
  /// The source was (re)opened.
  std::function<void()> opened;
  /// The source is gone (lost, stalled, closed): `why`.
  std::function<void(const std::string& why)> gone;
};

/// {"left": ..., "right": ...}, each camera's {"timestamp_source",
/// "exposure_ms", "period_ms"} (null: not known), or null before its first frame.
nlohmann::json timing_json(const TimingReport& t);

class Cameras {
 public:
  Cameras(EventLoop& loop, CameraEvents events);
  ~Cameras();
  Cameras(const Cameras&) = delete;
  Cameras& operator=(const Cameras&) = delete;

  /// What to open next time (takes effect at the next open()). `start_ns` is
  /// the simulated path's t = 0.
  void configure(const DaemonConfig& config, const vision::Rig& rig, std::int64_t start_ns);

  /// Opens the source (events.opened); on failure logs, arms the backoff and
  /// returns false.
  bool open();
  /// Closes the source without telling events.gone (the owner asked).
  void close(const std::string& reason);
  /// The source failed while running: closed (events.gone), retried after
  /// the initial delay.
  void lost(const std::string& why);
  /// A camera device appeared: retry soon instead of at the end of the backoff.
  void device_added(const std::string& what);
  /// After each pair, both rooms' state (the tracker's background models):
  /// the control policy locks, keeps or lets go of the cameras' exposure and
  /// white balance (camera_control_policy.h), on this thread; what it did is logged.
  void after_pair(const std::array<RoomState, 2>& rooms);
  const CameraControlPolicy& control_policy() const { return policy_; }

  /// Called every tick: a loop that was itself blocked gives the cameras a
  /// fresh window; cameras silent for stall_s are lost.
  void check_stall(std::int64_t now_ns, bool loop_was_blocked);

  bool is_open() const { return source_ != nullptr; }
  /// Why the cameras are missing (empty while open).
  const std::string& error() const { return error_; }
  std::string describe() const { return source_ ? source_->describe() : "missing"; }
  /// The simulated source's probe while one is open; null for real cameras.
  SimulationProbe* simulation() const { return probe_; }

  /// {"cameras": ..., "pairing": ..., "frames_rejected": N, "camera_controls":
  /// ...} for the status document; N counts the frames refused since the
  /// daemon started, over every reopening of the cameras; camera_controls
  /// is the policy's report (CameraControlPolicy::report), null without
  /// real cameras.
  nlohmann::json report() const;

 private:
  void drain();
  void close_source();

  EventLoop& loop_;
  CameraEvents events_;
  RetryTimer retry_;
  CameraConfig config_;
  SimulationConfig simulation_;
  vision::Rig rig_;
  std::int64_t start_ns_ = 0;
  std::unique_ptr<StereoSource> source_;
  CameraControlPolicy policy_;        // over source_'s controls while it is open
  SimulationProbe* probe_ = nullptr;  // source_ itself when it is the simulation
  std::vector<EventLoop::Watch> watches_;
  bool readable_ = false;  // a source fd was readable in this batch
  std::string error_;
  std::int64_t last_pair_ns_ = 0;      // or when the cameras opened
  std::uint64_t rejected_closed_ = 0;  // frames_rejected of the sources closed so far
};

}  // namespace lippmann::daemon
