#pragma once
// Where presented frames go: the panel (KmsSink: drivers/kms_output.h) or,
// headless, memory plus PNG files. The seam between "what is
// drawn" and "where pixels go", after kmscube.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "render/image.h"

namespace lippmann::render {
class Renderer;
}
namespace lippmann::render::gpu {
class EglContext;
}

namespace lippmann::daemon {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual std::string describe() const = 0;
  /// Shows `frame` (panel-sized RGBA). Throws std::runtime_error when the
  /// output is gone (the daemon goes degraded and retries).
  virtual void present(const render::ImageRGBA8& frame, std::uint64_t frame_index) = 0;
  /// What the panel shows now (for screenshots).
  virtual const render::ImageRGBA8& shown() const = 0;
  /// A descriptor the loop polls for the output's events (page flips), or -1.
  virtual int poll_fd() const { return -1; }
  /// Called when poll_fd() is readable. Throws std::runtime_error when the
  /// output is gone.
  virtual void handle_events() {}
  /// The panel's mode, when the sink is a panel: frames of another size are
  /// centred, not scaled. Nothing: any size is shown as it is.
  virtual std::optional<std::pair<int, int>> mode_px() const { return std::nullopt; }
  /// Finishes pending work (files being written) before the daemon exits.
  virtual void flush() {}
  /// The panel's EGL context when the GPU can draw straight into its
  /// framebuffer (GBM scanout), else null (headless, dumb buffers).
  virtual render::gpu::EglContext* gpu_context() { return nullptr; }
  /// Whether a frame offered now would be shown (a GPU sink: no flip
  /// pending). The loop draws nothing while it is not.
  virtual bool ready() const { return true; }
  /// A GPU sink draws `renderer` (a GPU renderer on gpu_context()) straight
  /// into the panel's framebuffer and shows it; `capture_ns` is the capture
  /// time of the pair behind the frame (0: none). False when the renderer is
  /// not one it can draw, or it is not ready: then present() is used.
  virtual bool present_drawn(render::Renderer& /*renderer*/, std::int64_t /*capture_ns*/) { return false; }
  /// A frame that reached the screen: when (the kernel's flip timestamp,
  /// CLOCK_MONOTONIC) and the capture time behind it (0: none).
  struct Scanout {
    std::int64_t capture_ns = 0, scanout_ns = 0;
  };
  /// The capture time of the pair behind the frame present() gets next (0:
  /// none): sinks that report scanouts tag the frame with it.
  virtual void note_capture(std::int64_t /*capture_ns*/) {}
  /// The scanouts since the last call (sinks that know them).
  virtual std::vector<Scanout> take_scanouts() { return {}; }
};

}  // namespace lippmann::daemon
