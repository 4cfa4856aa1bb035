#pragma once
// The output as the daemon keeps it: the frame sink (the panel through
// DRM/KMS, or headless), chosen by output.kind; a panel that is missing or
// fails means frames go to memory meanwhile (screenshots keep working) and
// the panel is retried with backoff. Also the per-frame log
// (OUTPUT_DIR/frames.jsonl).

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "service/daemon/config.h"
#include "service/daemon/event_loop.h"
#include "service/daemon/frame_sink.h"
#include "service/daemon/gpu_target.h"
#include "service/daemon/retry_timer.h"

namespace lippmann::daemon {

/// What the output tells its owner, on the loop thread.
struct OutputEvents {
  /// The sink is about to be replaced (`closing` true: a GPU renderer
  /// drawing with its context must go first) or was replaced (false).
  std::function<void(bool closing)> sink_change;
  /// The sink's events were handled: the frames that reached the screen
  /// (maybe none); a flip that completed may have made the GPU target ready.
  std::function<void(const std::vector<Scanout>& scanouts)> handled;
};

class Output {
 public:
  Output(EventLoop& loop, OutputEvents events);
  ~Output();
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;

  /// Opens the output `config` asks for (a reload that changed it, or the
  /// start). `gpu_scanout`: a panel is opened for the GPU to draw into (GBM
  /// scanout) when it can be, else through dumb buffers (gpu_note() says why).
  void open(const OutputConfig& config, bool gpu_scanout, double retry_initial_s, double retry_max_s);
  /// Why the panel is fed through dumb buffers although GBM scanout was asked
  /// for; empty otherwise.
  const std::string& gpu_note() const { return gpu_note_; }
  /// The sink's GPU target, when the GPU can draw into the panel (GBM
  /// scanout), else null.
  GpuTarget* gpu_target() const { return gpu_target_; }
  /// GpuTarget::draw on gpu_target(). A device error fails the output
  /// (false); render::gpu::GpuError is the renderer's and is thrown on.
  bool draw_on_target(render::gpu::GpuRenderer& renderer, std::int64_t capture_ns);
  /// A DRM device appeared: retry the panel soon.
  void device_added(const std::string& what);
  /// Shows a frame; false when the output failed (now in memory, retried).
  bool present(const render::ImageRGBA8& frame, const FrameTag& tag);
  void flush();

  /// The panel is configured (or was there) but is missing.
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }
  std::string describe() const { return sink_->describe(); }
  /// Why output.dir is not written (read-only, full at start, not a
  /// directory): frames, frames.jsonl and status.json are then left out and
  /// the loop goes on. Empty when it is written (or none is set).
  const std::string& dir_error() const { return dir_error_; }
  bool writes_dir() const { return !config_.dir.empty() && dir_error_.empty(); }
  const FrameSink& sink() const { return *sink_; }

  /// One line in frames.jsonl (when an output directory is set).
  void log_frame(const nlohmann::json& line);

 private:
  void open_sink(bool retrying);
  void set_sink(std::unique_ptr<FrameSink> sink, GpuTarget* gpu_target = nullptr);
  void fail(const std::string& what);
  void on_sink_events();

  EventLoop& loop_;
  OutputEvents events_;
  RetryTimer retry_;
  OutputConfig config_;
  bool gpu_scanout_ = false;
  std::string gpu_note_;
  std::unique_ptr<FrameSink> sink_;
  GpuTarget* gpu_target_ = nullptr;  // sink_ itself when it offers one
  EventLoop::Watch sink_watch_;
  std::string error_;
  std::string dir_error_;
  std::FILE* frames_log_ = nullptr;
};

}  // namespace lippmann::daemon
