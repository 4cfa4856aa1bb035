#include "service/daemon/gbm_sink.h"

#include <poll.h>

#include "render/gpu/gpu_renderer.h"
#include "service/daemon/log.h"

namespace lippmann::daemon {

namespace {

std::pair<int, int> mode_of(const drivers::GbmScanout& s) {
  return {s.width(), s.height()};
}

}  // namespace

GbmSink::GbmSink(const drivers::GbmScanoutConfig& config) : GbmSink(std::make_unique<drivers::GbmScanout>(config)) {}

GbmSink::GbmSink(std::unique_ptr<drivers::GbmScanout> scanout)
    : FrameSink(mode_of(*scanout)), scanout_(std::move(scanout)) {
  context_ = render::gpu::EglContext::on_gbm(scanout_->drm_fd());
  scanout_->create_surface(context_->shared_gbm_device());
  context_->attach_window_surface(scanout_->surface());
  blit_ = std::make_unique<render::gpu::ImageBlit>(*context_);
}

GbmSink::~GbmSink() {
  blit_.reset();
  context_.reset();  // the window surface and its buffer objects before the scanout
  scanout_.reset();
}

std::string GbmSink::describe() const {
  return scanout_->describe() + ", drawn by " + context_->info().gl_renderer;
}

void GbmSink::flip(std::int64_t capture_ns) {
  context_->swap_buffers();
  scanout_->flip_front_buffer();
  in_flight_capture_ns_ = capture_ns;
}

void GbmSink::draw_image(const render::ImageRGBA8& frame) {
  blit_->draw(frame, 0, scanout_->width(), scanout_->height());
  flip(0);
}

void GbmSink::present(const render::ImageRGBA8& frame, const FrameTag& /*tag*/) {
  if (!scanout_->ready_for_frame()) {
    waiting_ = frame;  // the newest replaces an older waiting one
    has_waiting_ = true;
    return;
  }
  draw_image(frame);
}

void GbmSink::draw(render::gpu::GpuRenderer& renderer, std::int64_t capture_ns) {
  has_waiting_ = false;  // the renderer's state is newer than any waiting image
  renderer.draw(0);
  flip(capture_ns);
}

std::vector<Scanout> GbmSink::handle_events() {
  scanout_->handle_events();
  std::vector<Scanout> done;
  if (scanout_->flips_completed() != flips_seen_) {
    flips_seen_ = scanout_->flips_completed();
    done.push_back({in_flight_capture_ns_, scanout_->last_flip_ns()});
  }
  if (has_waiting_ && scanout_->ready_for_frame()) {
    has_waiting_ = false;
    draw_image(waiting_);
  }
  return done;
}

const render::ImageRGBA8& GbmSink::shown() const {
  if (!writeback_) writeback_ = std::make_unique<drivers::DrmWriteback>(*scanout_);
  if (!writeback_->error().empty()) return none_;
  // An atomic commit is refused while a flip is pending: let it complete.
  for (int k = 0; k < 20 && scanout_->flip_pending(); ++k) {
    pollfd p{scanout_->poll_fd(), POLLIN, 0};
    if (::poll(&p, 1, 10) > 0) scanout_->handle_events();  // the flip is counted by the next handle_events()
  }
  if (const auto why = writeback_->capture()) {
    log_warning("screenshot through the writeback connector failed: " + *why);
    return none_;
  }
  shot_ = xrgb_to_rgba(writeback_->pixels(), writeback_->pitch(), writeback_->width(), writeback_->height());
  return shot_;
}

}  // namespace lippmann::daemon
