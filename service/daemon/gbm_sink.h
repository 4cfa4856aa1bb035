#pragma once
// The panel with the GPU drawing straight into its framebuffer (docs/gpu.md,
// "Scanout"): drivers::GbmScanout's surface as the window surface of an EGL
// context on the panel's own DRM fd. A GPU renderer made on its context
// draws into the surface (GpuTarget::draw: draw, eglSwapBuffers, flip;
// nothing read back); a frame that is an image (the alignment pattern, calibration
// markers, the CPU's frame after a GPU failure) is copied in by ImageBlit.
// One flip in flight: while it is pending the target is not ready() and the
// daemon draws nothing (a frame that would never be shown); an image offered
// meanwhile waits and the newest replaces it (mailbox), drawn when the flip
// completes. Each completed flip's kernel timestamp, with the capture time of
// the pair behind the frame, is the capture-to-scanout latency.

#include <memory>
#include <vector>

#include "drivers/drm_writeback.h"
#include "drivers/gbm_scanout.h"
#include "render/gpu/egl_context.h"
#include "render/gpu/image_blit.h"
#include "service/daemon/frame_sink.h"
#include "service/daemon/gpu_target.h"

namespace lippmann::daemon {

class GbmSink final : public FrameSink, public GpuTarget {
 public:
  /// Opens the scanout and its EGL context. Throws (drivers::DeviceError,
  /// render::gpu::GpuError) naming what is missing: the caller then feeds
  /// the panel through dumb buffers.
  explicit GbmSink(const drivers::GbmScanoutConfig& config);
  ~GbmSink() override;

  std::string describe() const override;
  void present(const render::ImageRGBA8& frame, const FrameTag& tag) override;
  /// What the CRTC scans out, captured through the device's writeback
  /// connector when it has one (drivers/drm_writeback.h: the panel misses one
  /// frame); empty when it has none (the daemon then draws the scene
  /// offscreen for the screenshot). Only when asked: nothing per frame.
  const render::ImageRGBA8& shown() const override;
  int poll_fd() const override { return scanout_->poll_fd(); }
  std::vector<Scanout> handle_events() override;

  render::gpu::EglContext& context() override { return *context_; }
  bool ready() const override { return scanout_->ready_for_frame(); }
  void draw(render::gpu::GpuRenderer& renderer, std::int64_t capture_ns) override;

 private:
  explicit GbmSink(std::unique_ptr<drivers::GbmScanout> scanout);
  void draw_image(const render::ImageRGBA8& frame);
  void flip(std::int64_t capture_ns);

  // Declared in teardown order's reverse: the context (and its window
  // surface) goes before the scanout (drivers/gbm_scanout.h).
  std::unique_ptr<drivers::GbmScanout> scanout_;
  std::unique_ptr<render::gpu::EglContext> context_;
  std::unique_ptr<render::gpu::ImageBlit> blit_;
  render::ImageRGBA8 waiting_, none_;
  mutable std::unique_ptr<drivers::DrmWriteback> writeback_;  // made on the first screenshot
  mutable render::ImageRGBA8 shot_;
  bool has_waiting_ = false;
  std::int64_t in_flight_capture_ns_ = 0;
  std::uint64_t flips_seen_ = 0;
};

}  // namespace lippmann::daemon
