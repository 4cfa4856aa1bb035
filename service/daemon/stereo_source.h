#pragma once
// Where the daemon's stereo pairs come from: real cameras (two drivers::CameraSource
// paired by timestamp) or the simulated rig. Like a driver, a source exposes
// pollable fds and a non-blocking poll() that drains what is ready and hands
// over only the newest pair: stale frames are dropped, not queued as latency.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/image.h"
#include "drivers/camera_controls.h"
#include "drivers/stereo_pairer.h"

namespace lippmann::daemon {

/// What a camera's last frame said about its timing (drivers/frame.h): the
/// facts its exposure midpoint is derived from.
struct CameraTiming {
  drivers::TimestampSource timestamp_source = drivers::TimestampSource::unknown;
  std::int64_t exposure_ns = 0;      ///< 0: unknown
  std::int64_t frame_period_ns = 0;  ///< 0: unknown
  static CameraTiming of(const drivers::Frame& f) { return {f.timestamp_source, f.exposure_ns, f.frame_period_ns}; }
};

/// Both cameras' timing; a camera that has sent no frame yet has none.
struct TimingReport {
  std::optional<CameraTiming> left, right;
};

struct SourceEvent {
  enum class Kind {
    none,  ///< nothing new
    pair,  ///< `pair` holds the newest stereo pair
    lost,  ///< a camera went away: `message` says which; destroy the source, retry later
  };
  Kind kind = Kind::none;
  drivers::StereoPair pair;
  std::uint64_t superseded = 0;  ///< older pairs dropped in favour of this one
  std::string message;
};

class StereoSource {
 public:
  virtual ~StereoSource() = default;
  /// For logs and status ("simulated", "v4l2 /dev/video0 + /dev/video2").
  virtual std::string describe() const = 0;
  /// Readable when poll() may have something; owned by the source.
  virtual std::vector<int> poll_fds() const = 0;
  /// Never blocks.
  virtual SourceEvent poll() = 0;
  /// True when the loop must register poll_fds() with epoll again after each
  /// poll() (EventLoop::Watch::rearm says why).
  virtual bool rearm_after_poll() const { return false; }
  /// Real cameras: how their frames paired (pairs, drops, skew); else nothing.
  virtual std::optional<drivers::PairingStats> pairing() const { return std::nullopt; }
  /// Real cameras: what their last frames said of their timing; else nothing.
  virtual std::optional<TimingReport> timing() const { return std::nullopt; }
  /// Frames the cameras received but refused (drivers::CameraSource::rejected_frames).
  virtual std::uint64_t frames_rejected() const { return 0; }
  /// Real cameras: camera `side`'s (0 left, 1 right) exposure, gain, white
  /// balance and power-line controls, owned by the source; null: none.
  virtual drivers::CameraControls* controls(int /*side*/) { return nullptr; }
};

/// Both views of a pair, made once per pair.
struct PairViews {
  common::ImageView left, right;
};
inline PairViews pair_views(const drivers::StereoPair& p) {
  return {p.left.view(), p.right.view()};
}

}  // namespace lippmann::daemon
