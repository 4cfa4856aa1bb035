#pragma once
// Where presented frames go, after libcamera cam's FrameSink: the panel
// (KmsSink through dumb buffers, GbmSink through the GPU's scanout) or,
// headless, memory plus PNG files. The interface is what every sink does:
// show a frame, say what is on show, be polled for its events (completed
// flips) and finish its work before exit. A sink the GPU can draw into
// straight (GbmSink) also offers a GpuTarget (gpu_target.h); whoever opened
// it holds both, so no one asks a sink what it is.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "render/image.h"

namespace lippmann::daemon {

/// The capture time of the pair behind a frame (0: none), and its index.
struct FrameTag {
  std::uint64_t index = 0;
  std::int64_t capture_ns = 0;
};

/// A frame that reached the screen: when (the kernel's flip timestamp,
/// CLOCK_MONOTONIC) and the capture time behind it (0: none).
struct Scanout {
  std::int64_t capture_ns = 0, scanout_ns = 0;
};

/// The frame files a sink writes (headless, output.every): written, left
/// out because the writer was still busy, failed (no file is left behind)
/// and why the last one failed.
struct FrameFiles {
  std::uint64_t written = 0, skipped = 0, failed = 0;
  std::string last_error;
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual std::string describe() const = 0;
  /// Shows `frame` (panel-sized RGBA). Throws std::runtime_error when the
  /// output is gone (the daemon goes degraded and retries).
  virtual void present(const render::ImageRGBA8& frame, const FrameTag& tag) = 0;
  /// What the panel shows now (for screenshots); empty when the sink cannot
  /// tell (a GPU scanout without a writeback connector).
  virtual const render::ImageRGBA8& shown() const = 0;
  /// A descriptor the loop polls for the sink's events (page flips), or -1.
  virtual int poll_fd() const { return -1; }
  /// Called when poll_fd() is readable: the frames that reached the screen
  /// since the last call. Throws std::runtime_error when the output is gone.
  virtual std::vector<Scanout> handle_events() { return {}; }
  /// Finishes pending work (files being written) before the daemon exits.
  virtual void flush() {}
  /// What became of the frame files, when the sink writes them.
  virtual std::optional<FrameFiles> frame_files() const { return std::nullopt; }

  /// The panel's mode, when the sink is a panel: frames of another size are
  /// centred, not scaled. Nothing: any size is shown as it is.
  const std::optional<std::pair<int, int>>& mode_px() const { return mode_px_; }

 protected:
  FrameSink() = default;
  explicit FrameSink(std::pair<int, int> mode_px) : mode_px_(mode_px) {}

 private:
  std::optional<std::pair<int, int>> mode_px_;
};

/// XRGB8888 rows (as a DRM framebuffer holds them: B, G, R, X in memory) read
/// back as RGBA, for screenshots of what a panel shows.
render::ImageRGBA8 xrgb_to_rgba(const std::uint8_t* pixels, std::size_t pitch_bytes, int width, int height);

}  // namespace lippmann::daemon
