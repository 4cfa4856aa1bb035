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

#include "service/daemon/config.h"
#include "service/daemon/event_loop.h"
#include "service/daemon/frame_sink.h"
#include "service/daemon/retry_timer.h"

namespace lippmann::daemon {

class Output {
 public:
  Output(EventLoop& loop, std::uint64_t sink_tag, std::uint64_t retry_tag);
  ~Output();
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;

  /// Opens the output `config` asks for (a reload that changed it, or the
  /// start). `gpu_scanout`: a panel is opened for the GPU to draw into (GBM
  /// scanout) when it can be, else through dumb buffers (gpu_note() says why).
  void open(const OutputConfig& config, bool gpu_scanout, double retry_initial_s, double retry_max_s);
  /// Called whenever the sink is about to be replaced (`closing` true; a GPU
  /// renderer drawing with its context must go first) and after it was.
  void on_sink_change(std::function<void(bool closing)> fn) { on_sink_change_ = std::move(fn); }
  /// Why the panel is fed through dumb buffers although GBM scanout was asked
  /// for; empty otherwise.
  const std::string& gpu_note() const { return gpu_note_; }
  /// FrameSink::ready(): false while a flip is pending on a GPU sink.
  bool ready() const { return sink_->ready(); }
  /// FrameSink::present_drawn. A device error fails the output (false);
  /// render::gpu::GpuError is the renderer's and is thrown on.
  bool present_drawn(render::Renderer& renderer, std::int64_t capture_ns);
  std::vector<FrameSink::Scanout> take_scanouts() { return sink_->take_scanouts(); }
  void note_capture(std::int64_t capture_ns) { sink_->note_capture(capture_ns); }
  /// The retry timer fired.
  void on_retry_timer();
  /// A DRM device appeared: retry the panel soon.
  void device_added(const std::string& what);
  /// The sink's fd is readable (page flips).
  void handle_events();
  /// Shows a frame; false when the output failed (now in memory, retried).
  bool present(const render::ImageRGBA8& frame, std::uint64_t frame_index);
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
  /// The sink's EGL context (FrameSink::gpu_context), or null.
  render::gpu::EglContext* gpu_context() { return sink_ ? sink_->gpu_context() : nullptr; }

  /// One line in frames.jsonl (when an output directory is set).
  void log_frame(const nlohmann::json& line);

 private:
  void open_sink(bool retrying);
  void set_sink(std::unique_ptr<FrameSink> sink);
  void fail(const std::string& what);

  EventLoop& loop_;
  std::uint64_t sink_tag_;
  RetryTimer retry_;
  OutputConfig config_;
  bool gpu_scanout_ = false;
  std::string gpu_note_;
  std::function<void(bool)> on_sink_change_;
  std::unique_ptr<FrameSink> sink_;
  std::string error_;
  std::string dir_error_;
  std::FILE* frames_log_ = nullptr;
};

}  // namespace lippmann::daemon
