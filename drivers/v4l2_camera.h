#pragma once
// A V4L2 capture device (USB webcam, vivid, v4l2loopback) streaming through a
// small ring of mmap'ed buffers. One object owns the device fd and the ring.

#include <linux/videodev2.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/unique_fd.h"
#include "drivers/camera_source.h"
#include "drivers/v4l2_controls.h"

namespace lippmann::drivers {

/// Which wire format to ask the device for. Auto prefers YUYV (no decoding),
/// then MJPEG (decoded to BGR24 here), then BGR24.
enum class V4l2FormatChoice { Auto, Yuyv, Mjpeg, Bgr24 };

struct V4l2Config {
  /// A path (/dev/video0, /dev/v4l/by-id/usb-...) or a bare stable name looked
  /// up in /dev/v4l/by-id and /dev/v4l/by-path.
  std::string device;
  int width = 640;
  int height = 480;
  int fps = 30;  ///< 0 leaves the driver's rate alone
  int buffer_count = 4;
  V4l2FormatChoice format = V4l2FormatChoice::Auto;
  // Controls, applied after the format; unset leaves the camera's setting.
  std::optional<bool> auto_exposure;
  std::optional<int> exposure_100us;  ///< V4L2_CID_EXPOSURE_ABSOLUTE's unit
  /// false locks white balance where it is: auto white balance drifts with the
  /// scene and moves skin colour, which the tracker's skin model relies on.
  std::optional<bool> auto_white_balance;
  std::optional<int> white_balance_kelvin;
};

/// "YUYV", "MJPG", ... for a V4L2 fourcc.
std::string fourcc_to_string(std::uint32_t fourcc);

/// The device path `name` stands for: itself when it contains a '/', else
/// /dev/v4l/by-id/NAME, /dev/v4l/by-path/NAME or /dev/NAME, whichever exists.
/// Throws DeviceError listing where it looked.
std::string resolve_v4l2_device(const std::string& name);

class V4l2Camera final : public CameraSource {
 public:
  /// Opens, negotiates and starts streaming. Throws DeviceError naming the
  /// device and the format when the device cannot do what `config` asks.
  explicit V4l2Camera(const V4l2Config& config);
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  const std::string& name() const override { return config_.device; }
  int poll_fd() const override { return fd_.get(); }
  CaptureEvent next() override;

  const std::string& path() const { return path_; }
  const std::string& card() const { return card_; }
  const std::string& driver() const { return driver_; }
  std::uint32_t wire_fourcc() const { return fourcc_; }
  int width() const { return width_; }
  int height() const { return height_; }
  /// The rate the driver agreed to (0 when it does not say).
  double fps() const { return fps_; }
  /// What every frame carries as its period: the negotiated timeperframe,
  /// else the configured fps, else 0 (unknown).
  std::int64_t frame_period_ns() const { return frame_period_ns_; }
  /// The exposure the camera reports (V4L2_CID_EXPOSURE_ABSOLUTE), 0 when
  /// it has no such control. Read at open and at most once a second while
  /// frames are taken (a UVC control read is a USB round trip), never per frame.
  std::int64_t exposure_ns() const { return exposure_ns_; }
  /// Frames the driver flagged as bad: dropped.
  std::uint64_t dropped_frames() const { return dropped_; }
  /// MJPEG frames the decoder refused: corrupt, of another size than the
  /// format's (checked from the header, before decoding) or too large to
  /// allocate. Skipped, never an exception.
  std::uint64_t rejected_frames() const override { return rejected_; }
  /// Why the last one was refused (empty before any).
  const std::string& last_rejection() const { return last_rejection_; }
  const std::string& timestamp_note() const override { return timestamp_note_; }
  /// The controls queried at open, after the configured ones were applied.
  CameraControls* controls() override { return controls_.get(); }

  /// Sets a V4L2 control by id; throws DeviceError naming the control when
  /// the device lacks it or refuses the value.
  void set_control(std::uint32_t id, std::int32_t value);
  std::int32_t get_control(std::uint32_t id) const;

 private:
  struct Buffer {
    void* data = nullptr;
    std::size_t length = 0;
  };
  void negotiate_format();
  void negotiate_rate();
  void apply_controls();
  void read_exposure(std::int64_t now_ns);
  void start_streaming();
  std::string format_label() const;
  CaptureEvent lost(const std::string& what, int errno_value);

  V4l2Config config_;
  std::string path_;
  common::UniqueFd fd_;
  std::string card_, driver_;
  std::uint32_t fourcc_ = 0;
  int width_ = 0, height_ = 0;
  std::uint32_t stride_bytes_ = 0, image_bytes_ = 0;
  double fps_ = 0;
  std::int64_t frame_period_ns_ = 0;
  bool has_exposure_control_ = false;
  std::int64_t exposure_ns_ = 0;
  std::int64_t exposure_read_ns_ = 0;  ///< CLOCK_MONOTONIC of the last read
  std::string timestamp_note_;
  std::unique_ptr<V4l2Controls> controls_;
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
  bool dead_ = false;
  std::uint64_t dropped_ = 0;
  std::uint64_t rejected_ = 0;
  std::string last_rejection_;
};

}  // namespace lippmann::drivers
