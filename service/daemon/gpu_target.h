#pragma once
// A panel the GPU draws into straight (docs/gpu.md, "Scanout"): the GPU
// renderer, made on the target's EGL context, draws into the window surface
// and the target flips it; nothing is read back. One flip in flight: while
// it is pending the target is not ready() and nothing is drawn (a frame that
// would never be shown). Offered beside the FrameSink by a sink that can
// (GbmSink); the presenter pairs it with the GPU renderer.

#include <cstdint>

namespace lippmann::render::gpu {
class EglContext;
class GpuRenderer;
}  // namespace lippmann::render::gpu

namespace lippmann::daemon {

class GpuTarget {
 public:
  virtual ~GpuTarget() = default;
  /// The context a renderer must be made on to draw here.
  virtual render::gpu::EglContext& context() = 0;
  /// No flip pending: a frame drawn now would be shown.
  virtual bool ready() const = 0;
  /// Draws `renderer` (made on context()) into the panel's framebuffer and
  /// flips it; `capture_ns` is the capture time of the pair behind the frame
  /// (0: none). Throws render::gpu::GpuError (the GPU failed) or
  /// drivers::DeviceError (the panel is gone).
  virtual void draw(render::gpu::GpuRenderer& renderer, std::int64_t capture_ns) = 0;
};

}  // namespace lippmann::daemon
