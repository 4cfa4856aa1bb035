#pragma once
// The panel as the GPU's render target: a GBM surface the size of the mode,
// whose buffers are scanned out directly (no copy, unlike KmsOutput's dumb
// buffers). The caller draws with EGL into the surface (render/gpu's
// EglContext::attach_window_surface), calls eglSwapBuffers, then
// flip_front_buffer(): the new front buffer gets a DRM framebuffer (made once
// per buffer object and cached on it) and is flipped to at the next vblank.
// Never more than one flip is in flight; the caller draws only when
// ready_for_frame() (the mailbox: state changes made while a flip is pending
// are drawn once, as the newest state, when it completes; nothing queues).
//
// Modesetting is atomic where the driver offers it (a TEST_ONLY commit first,
// then the commit with ALLOW_MODESET; flips as nonblocking commits with a
// page-flip event), legacy otherwise (drmModeSetCrtc for the first frame,
// drmModePageFlip after), or as forced by the config. Device, connector and
// mode are chosen exactly as for KmsOutput; the CRTC the console had is
// restored on destruction. Keeps EGL out: the gbm_device comes from the caller.
//
//   drivers::GbmScanout scanout({.output = {.device = "auto"}});
//   auto ctx = EglContext::on_gbm(scanout.drm_fd());        // the same fd
//   scanout.create_surface(ctx->shared_gbm_device());
//   ctx->attach_window_surface(scanout.surface());
//   loop: poll(scanout.poll_fd()) -> scanout.handle_events();
//         if (scanout.ready_for_frame()) { renderer.draw(0); ctx->swap_buffers(); scanout.flip_front_buffer(); }
//
// Teardown order: the EGL window surface (which owns the buffer objects; their
// framebuffers are removed with them) before the scanout, which destroys the
// gbm_surface, then drops its reference to the gbm_device, then closes the fd.
// Declaring the scanout before the context gives exactly that.

#include <cstdint>
#include <memory>
#include <string>

#include "drivers/drm_output.h"
#include "drivers/kms_output.h"

namespace lippmann::drivers {

enum class Modeset {
  Automatic,  ///< atomic when the driver offers it (and the test-only commit passes), else legacy
  Atomic,     ///< atomic or a DeviceError
  Legacy,     ///< drmModeSetCrtc + drmModePageFlip even on an atomic driver
};
const char* to_string(Modeset m);
/// "automatic", "atomic", "legacy"; std::invalid_argument naming the value otherwise.
Modeset parse_modeset(const std::string& text);

struct GbmScanoutConfig {
  KmsOutputConfig output;  ///< device, connector, mode: chosen as for KmsOutput
  Modeset modeset = Modeset::Automatic;
};

class GbmScanout {
 public:
  /// Opens the device, picks connector, CRTC and mode and, unless legacy,
  /// finds the atomic properties (connector CRTC_ID; CRTC MODE_ID, ACTIVE; the
  /// primary plane's FB_ID, CRTC_ID, SRC_*, CRTC_*). Sets no mode yet: the
  /// first flip does. Throws DeviceError naming the device and what is
  /// missing (as KmsOutput; for Modeset::Atomic also the missing capability,
  /// plane or property).
  explicit GbmScanout(const GbmScanoutConfig& config);
  ~GbmScanout();
  GbmScanout(const GbmScanout&) = delete;
  GbmScanout& operator=(const GbmScanout&) = delete;

  /// The DRM card's fd: for the gbm_device (gbm_create_device, or
  /// EglContext::on_gbm) and for poll(). Owned by the scanout.
  int drm_fd() const { return out_.fd.get(); }
  int poll_fd() const { return out_.fd.get(); }

  /// Creates the mode-sized gbm_surface (GBM_FORMAT_XRGB8888, GBM_BO_USE_SCANOUT
  /// | GBM_BO_USE_RENDERING) on `gbm_device` (a gbm_device* made on drm_fd();
  /// the scanout keeps the reference until the surface is destroyed) and
  /// returns it (gbm_surface*). Once only. Throws DeviceError.
  void* create_surface(std::shared_ptr<void> gbm_device);
  void* surface() const { return surface_; }

  /// No flip pending (and a surface exists): the caller may draw, swap and flip.
  bool ready_for_frame() const { return surface_ && !pending_; }

  /// After the caller's eglSwapBuffers: locks the new front buffer, gets its
  /// framebuffer (added on first use, cached on the buffer object), and shows
  /// it: the first time with a modeset (atomic: TEST_ONLY then ALLOW_MODESET;
  /// legacy: drmModeSetCrtc), later as a page flip. std::logic_error while a
  /// flip is pending or before create_surface(); DeviceError when the kernel
  /// refuses (device gone, no front buffer).
  void flip_front_buffer();

  /// Reads the DRM events: a completed flip releases the buffer it replaced.
  /// Throws DeviceError when the device is gone.
  void handle_events();

  bool atomic() const { return atomic_; }
  Modeset modeset_requested() const { return requested_; }
  std::string describe() const;  ///< "gbm /dev/dri/card0 Virtual-1 1024x768@60 atomic"
  const std::string& device() const { return out_.path; }
  const std::string& connector_name() const { return out_.connector_name; }
  int width() const { return out_.width; }
  int height() const { return out_.height; }
  std::uint32_t crtc_id() const { return out_.crtc_id; }
  std::uint32_t connector_id() const { return out_.connector_id; }

  bool flip_pending() const { return pending_ != nullptr; }
  /// Frames that reached the screen (the first modeset included).
  std::uint64_t flips_completed() const { return flips_; }
  /// When the last one did: the kernel's flip-event timestamp (CLOCK_MONOTONIC),
  /// or, for a legacy modeset (no event), the time drmModeSetCrtc returned. 0 before.
  std::int64_t last_flip_ns() const { return last_flip_ns_; }
  /// DRM framebuffers added so far: at most one per buffer object of the surface.
  int framebuffers_created() const { return fbs_created_; }

 private:
  struct AtomicIds {
    std::uint32_t plane = 0;
    std::uint32_t conn_crtc_id = 0, crtc_mode_id = 0, crtc_active = 0;
    std::uint32_t fb_id = 0, plane_crtc_id = 0, src_x = 0, src_y = 0, src_w = 0, src_h = 0, crtc_x = 0, crtc_y = 0,
                  crtc_w = 0, crtc_h = 0;
  };
  bool setup_atomic(std::string& why);
  std::uint32_t framebuffer_for(void* bo);
  void first_frame(void* bo, std::uint32_t fb);
  bool atomic_modeset(std::uint32_t fb, std::uint32_t flags);
  void page_flip(std::uint32_t fb);
  static void on_flip(int fd, unsigned int sequence, unsigned int sec, unsigned int usec, void* data);

  detail::DrmOutput out_;       // device, fd, connector, CRTC, mode
  void* saved_crtc_ = nullptr;  // drmModeCrtcPtr to restore
  Modeset requested_ = Modeset::Automatic;
  bool atomic_ = false, mode_set_ = false;
  AtomicIds ids_;
  std::uint32_t mode_blob_ = 0;

  std::shared_ptr<void> gbm_device_;  // gbm_device*: outlives surface_
  void* surface_ = nullptr;           // gbm_surface*
  void* front_ = nullptr;             // gbm_bo* on screen (locked)
  void* pending_ = nullptr;           // gbm_bo* flipped to, not yet on screen (locked)
  std::uint64_t flips_ = 0;
  std::int64_t last_flip_ns_ = 0;
  int fbs_created_ = 0;
};

}  // namespace lippmann::drivers
