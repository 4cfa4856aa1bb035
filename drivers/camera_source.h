#pragma once
// The seam between a camera driver and the daemon's event loop: a pollable fd
// and a non-blocking "what happened". V4L2 and libcamera both implement it.

#include <cstdint>
#include <string>

#include "drivers/camera_controls.h"
#include "drivers/frame.h"

namespace lippmann::drivers {

/// What one call of CameraSource::next() found.
struct CaptureEvent {
  enum class Kind {
    None,   ///< nothing ready yet: poll again
    Frame,  ///< `frame` holds a new frame
    Lost,   ///< the device went away or failed (ENODEV, EIO): `message` says
            ///< why; the source is dead, destroy it and reopen with backoff
  };
  Kind kind = Kind::None;
  Frame frame;
  std::string message;
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  /// The device as the user named it, for logs and status.
  virtual const std::string& name() const = 0;
  /// Readable (POLLIN) when next() has something to say. Owned by the source.
  virtual int poll_fd() const = 0;
  /// Never blocks. Returns at most one frame per call; call until None.
  virtual CaptureEvent next() = 0;
  /// Frames received but refused (a JPEG that is corrupt or of another size
  /// than the format's): skipped by next(), counted here for status.
  virtual std::uint64_t rejected_frames() const { return 0; }
  /// Set once the driver found its timestamps in another clock than the one
  /// it named (or in none) and converted or replaced them: what it found,
  /// for the log (drivers/camera_clock.h). Empty while they are as reported.
  virtual const std::string& timestamp_note() const {
    static const std::string none;
    return none;
  }
  /// The exposure, gain, white balance and power-line controls the camera
  /// offers (drivers/camera_controls.h), owned by the source; null: none.
  virtual CameraControls* controls() { return nullptr; }
};

}  // namespace lippmann::drivers
