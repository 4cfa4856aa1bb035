#pragma once
// The cameras as the daemon keeps them: the stereo source (real cameras or
// the simulated rig), opened, lost and reopened with backoff, and counted as
// lost when they stop delivering without an error (cameras.stall_s). The
// source's descriptors are registered in the loop under one tag, its retry
// timer under another; the daemon dispatches both here.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "service/daemon/config.h"
#include "service/daemon/event_loop.h"
#include "service/daemon/retry_timer.h"
#include "service/daemon/stereo_source.h"
#include "vision/rig.h"

namespace lippmann::daemon {

class Cameras {
 public:
  Cameras(EventLoop& loop, std::uint64_t source_tag, std::uint64_t retry_tag);
  ~Cameras();
  Cameras(const Cameras&) = delete;
  Cameras& operator=(const Cameras&) = delete;

  /// What to open next time (takes effect at the next open()). `start_ns` is
  /// the simulated path's t = 0.
  void configure(const DaemonConfig& config, const vision::Rig& rig, std::int64_t start_ns);

  /// Opens the source; on failure logs, arms the backoff and returns false.
  bool open();
  void close(const std::string& reason);
  /// The source failed while running: closed, retried after the initial delay.
  void lost(const std::string& why);
  /// The retry timer fired: true when the source is open afterwards (it was reopened).
  bool on_retry_timer();
  /// A camera device appeared: retry soon instead of at the end of the backoff.
  void device_added(const std::string& what);

  /// The source's fds are readable: drains it. A `lost` event has closed the source.
  SourceEvent poll();
  /// Called every tick: a loop that was itself blocked gives the cameras a
  /// fresh window; cameras silent for stall_s are lost (returns true then).
  bool check_stall(std::int64_t now_ns, bool loop_was_blocked);

  bool is_open() const { return source_ != nullptr; }
  /// Why the cameras are missing (empty while open).
  const std::string& error() const { return error_; }
  std::string describe() const { return source_ ? source_->describe() : "missing"; }
  void marker_shown(std::optional<vision::Vec3> display_mm);

  /// {"cameras": ..., "pairing": ..., "frames_rejected": N} for the status
  /// document; N counts the frames refused since the daemon started, over
  /// every reopening of the cameras.
  nlohmann::json report() const;

 private:
  EventLoop& loop_;
  std::uint64_t source_tag_;
  RetryTimer retry_;
  CameraConfig config_;
  SimulationConfig simulation_;
  vision::Rig rig_;
  std::int64_t start_ns_ = 0;
  std::unique_ptr<StereoSource> source_;
  std::string error_;
  std::int64_t last_pair_ns_ = 0;      // or when the cameras opened
  std::uint64_t rejected_closed_ = 0;  // frames_rejected of the sources closed so far
};

}  // namespace lippmann::daemon
