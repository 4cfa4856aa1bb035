#pragma once
// The panel through DRM/KMS: one connector, its CRTC and mode, three dumb
// buffers (XRGB8888) and page flips. A frame is copied into a free buffer and
// flipped to at the next vblank; when a flip is still pending, the new frame
// waits in the third buffer and a newer one replaces it (mailbox: the panel
// always gets the newest frame, never a queue). The DRM fd is pollable: page-
// flip completions are handled by handle_events() from the caller's loop.
// Like kmscube's legacy path (drmModeSetCrtc + drmModePageFlip); the CRTC the
// console had is restored on destruction.
//
//   drivers::KmsOutput out({.device = "auto"});
//   poll(out.poll_fd()) -> out.handle_events();
//   out.present({rgba, w, h, stride});

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/unique_fd.h"

namespace lippmann::drivers {

struct KmsOutputConfig {
  std::string device = "auto";      ///< /dev/dri/cardN, or "auto": the first card with a connected connector
  std::string connector;            ///< "HDMI-A-1", "DSI-1", "Virtual-1"…; empty: the first connected one
  int width_px = 0, height_px = 0;  ///< the mode; 0: the connector's preferred mode
};

/// A frame to show: RGBA8, rows `stride_bytes` apart.
struct RgbaView {
  const std::uint8_t* data = nullptr;
  int width = 0, height = 0;
  std::size_t stride_bytes = 0;
};

/// /dev/dri/card* in name order (the primary nodes, which can modeset).
std::vector<std::string> drm_card_nodes();

/// "HDMI-A-1" from the connector's type and type id (the kernel's naming).
std::string drm_connector_name(std::uint32_t connector_type, std::uint32_t connector_type_id);

class KmsOutput {
 public:
  /// Opens the device, picks connector, CRTC and mode, creates the buffers and
  /// sets the mode (a black frame). Throws DeviceError naming the device and
  /// what is missing (no such connector, not connected, no such mode, not
  /// the DRM master…).
  explicit KmsOutput(const KmsOutputConfig& config);
  ~KmsOutput();
  KmsOutput(const KmsOutput&) = delete;
  KmsOutput& operator=(const KmsOutput&) = delete;

  int poll_fd() const { return fd_.get(); }
  /// Reads the DRM events (page flips done); flips to a waiting frame.
  /// Throws DeviceError when the device is gone.
  void handle_events();

  /// Copies the frame into a free buffer (centred; cropped or bordered in
  /// black when its size differs from the mode's) and flips to it, or, while
  /// a flip is pending, leaves it waiting for that flip (replacing an older
  /// waiting frame). Throws DeviceError when the flip fails (device gone).
  void present(const RgbaView& frame, std::int64_t tag = 0);

  /// A completed flip: the `tag` its frame was presented with (the daemon's
  /// capture time) and the kernel's timestamp of the flip, CLOCK_MONOTONIC ns.
  struct Flip {
    std::int64_t tag = 0, flip_ns = 0;
  };
  /// The flips completed since the last call (at most the 256 newest).
  std::vector<Flip> take_flips() { return std::exchange(flipped_, {}); }

  std::string describe() const;
  const std::string& device() const { return path_; }
  const std::string& connector_name() const { return connector_name_; }
  int width() const { return width_; }
  int height() const { return height_; }
  std::uint32_t crtc_id() const { return crtc_id_; }
  std::uint32_t connector_id() const { return connector_id_; }

  std::uint64_t flips_completed() const { return flips_; }
  std::uint64_t frames_replaced() const { return replaced_; }  ///< waiting frames a newer one replaced
  bool flip_pending() const { return pending_ >= 0; }
  /// The buffer on screen (XRGB8888, pitch() bytes per row), for tests.
  const std::uint8_t* front_pixels() const { return buffers_[std::size_t(front_)].map; }
  std::uint32_t pitch() const { return buffers_[0].pitch; }

 private:
  struct Buffer {
    std::uint32_t handle = 0, fb = 0, pitch = 0;
    std::uint64_t size = 0;
    std::uint8_t* map = nullptr;
  };
  void create_buffer(Buffer& b);
  void destroy_buffer(Buffer& b);
  void fill(Buffer& b, const RgbaView& frame) const;
  void flip_to(int index);
  static void on_flip(int fd, unsigned int sequence, unsigned int sec, unsigned int usec, void* data);

  std::string path_, connector_name_;
  common::UniqueFd fd_;
  std::uint32_t connector_id_ = 0, crtc_id_ = 0;
  int width_ = 0, height_ = 0, refresh_hz_ = 0;
  std::array<std::uint8_t, 68> mode_{};  // drmModeModeInfo, kept opaque here
  void* saved_crtc_ = nullptr;           // drmModeCrtcPtr to restore
  std::array<Buffer, 3> buffers_{};
  int front_ = 0, pending_ = -1, waiting_ = -1;
  std::array<std::int64_t, 3> tags_{};
  std::vector<Flip> flipped_;
  std::uint64_t flips_ = 0, replaced_ = 0;
};

}  // namespace lippmann::drivers
