#include "service/daemon/output.h"

#include <cerrno>
#include <filesystem>

#include "common/errno_text.h"
#include "drivers/device_error.h"
#include "service/daemon/gpu_factory.h"
#include "service/daemon/headless_sink.h"
#include "service/daemon/kms_sink.h"
#include "service/daemon/log.h"
#include "service/daemon/status_json.h"

namespace lippmann::daemon {

Output::Output(EventLoop& loop, OutputEvents events)
    : loop_(loop),
      events_(std::move(events)),
      retry_(loop,
             [this] {
               if (failed()) open_sink(true);
             }),
      sink_(std::make_unique<HeadlessSink>(std::filesystem::path(), 0)) {}

// The frames log is for looking at afterwards, best effort: as a failed fopen
// leaves it out, a failed write, flush or close does not stop the output.

Output::~Output() {
  if (frames_log_) static_cast<void>(std::fclose(frames_log_));
}

void Output::open(const OutputConfig& config, bool gpu_scanout, double retry_initial_s, double retry_max_s) {
  config_ = config;
  gpu_scanout_ = gpu_scanout;
  retry_.set_limits(retry_initial_s, retry_max_s);
  if (frames_log_) static_cast<void>(std::fclose(frames_log_));
  frames_log_ = nullptr;
  dir_error_.clear();
  if (!config_.dir.empty()) {
    // The directory is for looking at afterwards: one that cannot be written
    // is said (log and status) and left out; the panel does not depend on it.
    std::error_code ec;
    std::filesystem::create_directories(config_.dir, ec);
    if (!ec) frames_log_ = std::fopen((config_.dir / "frames.jsonl").c_str(), "w");
    if (ec || !frames_log_) {
      dir_error_ = "output.dir = \"" + config_.dir.string() + "\": " + (ec ? ec.message() : errno_text(errno)) +
                   ": no frames, frames.jsonl or status.json written";
      log_warning(dir_error_);
    }
  }
  open_sink(false);
}

void Output::open_sink(bool retrying) {
  // The panel is released before it is opened again: a DRM card has one
  // master, and the old sink would hold it (a reload that changes the mode).
  set_sink(nullptr);
  auto recovered = [&] {
    error_.clear();
    retry_.succeeded();
  };
  if (config_.kind != OutputConfig::Kind::headless) {
    drivers::KmsOutputConfig k;
    k.device = config_.device;
    k.connector = config_.connector;
    k.width_px = config_.mode_width_px;
    k.height_px = config_.mode_height_px;
    gpu_note_.clear();
    if (gpu_scanout_) {
      try {
        drivers::GbmScanoutConfig g;
        g.output = k;
        g.modeset = scanout_modeset(config_.modeset);
        GpuSink gbm = open_gpu_sink(g);
        set_sink(std::move(gbm.sink), gbm.target);
        log_info("output: " + sink_->describe());
        recovered();
        return;
      } catch (const std::exception& e) {
        gpu_note_ = std::string("no GBM scanout on the panel: ") + e.what();
        log_info(gpu_note_ + "; dumb buffers instead");
      }
    }
    try {
      set_sink(std::make_unique<KmsSink>(k));
      log_info("output: " + sink_->describe());
      recovered();
      return;
    } catch (const std::exception& e) {
      if (config_.kind == OutputConfig::Kind::kms || retrying) {
        fail(e.what());
        return;
      }
      log_info(std::string("no panel (") + e.what() + "): headless output");
    }
  }
  set_sink(std::make_unique<HeadlessSink>(dir_error_.empty() ? config_.dir : std::filesystem::path(), config_.every));
  recovered();
}

void Output::set_sink(std::unique_ptr<FrameSink> sink, GpuTarget* gpu_target) {
  if (events_.sink_change && sink_) events_.sink_change(true);
  sink_watch_.reset();
  gpu_target_ = nullptr;
  sink_ = std::move(sink);
  gpu_target_ = gpu_target;
  if (sink_ && sink_->poll_fd() >= 0) sink_watch_ = loop_.add_fd(sink_->poll_fd(), [this] { on_sink_events(); });
  if (events_.sink_change && sink_) events_.sink_change(false);
}

void Output::fail(const std::string& what) {
  // Frames go to memory meanwhile (screenshots keep working); the panel is retried.
  set_sink(std::make_unique<HeadlessSink>(std::filesystem::path(), 0));
  error_ = what;
  const double delay_s = retry_.after_failure();
  log_warning("display unavailable (" + what + "); retrying in " + std::to_string(delay_s) + " s");
}

void Output::device_added(const std::string& what) {
  if (!failed()) return;
  log_info("device added (" + what + "): retrying the display now");
  retry_.soon();
}

void Output::on_sink_events() {
  std::vector<Scanout> done;
  try {
    done = sink_->handle_events();
  } catch (const std::exception& e) {
    fail(e.what());
  }
  if (events_.handled) events_.handled(done);
}

bool Output::present(const render::ImageRGBA8& frame, const FrameTag& tag) {
  try {
    sink_->present(frame, tag);
    return true;
  } catch (const std::exception& e) {
    log_error(std::string("output failed: ") + e.what());
    fail(e.what());
    return false;
  }
}

bool Output::draw_on_target(render::gpu::GpuRenderer& renderer, std::int64_t capture_ns) {
  if (!gpu_target_) return false;
  try {
    gpu_target_->draw(renderer, capture_ns);
    return true;
  } catch (const drivers::DeviceError& e) {
    log_error(std::string("output failed: ") + e.what());
    fail(e.what());
    return false;
  }
}

void Output::flush() {
  sink_->flush();
  if (frames_log_) static_cast<void>(std::fflush(frames_log_));
}

void Output::log_frame(const nlohmann::json& line) {
  if (frames_log_) static_cast<void>(std::fprintf(frames_log_, "%s\n", json_text(line).c_str()));
}

}  // namespace lippmann::daemon
