#include "service/daemon/gbm_sink.h"

#include <poll.h>

#include "render/gpu/gpu_renderer.h"
#include "service/daemon/log.h"

namespace lippmann::daemon {

GbmSink::GbmSink(const drivers::GbmScanoutConfig& config) : scanout_(std::make_unique<drivers::GbmScanout>(config)) {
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

void GbmSink::present(const render::ImageRGBA8& frame, std::uint64_t /*frame_index*/) {
  if (!scanout_->ready_for_frame()) {
    waiting_ = frame;  // the newest replaces an older waiting one
    has_waiting_ = true;
    return;
  }
  draw_image(frame);
}

bool GbmSink::present_drawn(render::Renderer& renderer, std::int64_t capture_ns) {
  auto* gpu = dynamic_cast<render::gpu::GpuRenderer*>(&renderer);
  if (!gpu || &gpu->context() != context_.get() || !scanout_->ready_for_frame()) return false;
  has_waiting_ = false;  // the renderer's state is newer than any waiting image
  gpu->draw(0);
  flip(capture_ns);
  return true;
}

void GbmSink::handle_events() {
  scanout_->handle_events();
  if (scanout_->flips_completed() != flips_seen_) {
    flips_seen_ = scanout_->flips_completed();
    scanouts_.push_back({in_flight_capture_ns_, scanout_->last_flip_ns()});
    if (scanouts_.size() > 256) scanouts_.erase(scanouts_.begin());
  }
  if (has_waiting_ && scanout_->ready_for_frame()) {
    has_waiting_ = false;
    draw_image(waiting_);
  }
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
  shot_ = render::ImageRGBA8(writeback_->width(), writeback_->height());
  for (int y = 0; y < shot_.height; ++y) {
    const std::uint8_t* src = writeback_->pixels() + std::size_t(y) * writeback_->pitch();
    std::uint8_t* dst = shot_.row(y);
    for (int x = 0; x < shot_.width; ++x, src += 4, dst += 4) {
      dst[0] = src[2];  // XRGB8888 in memory: B, G, R, X
      dst[1] = src[1];
      dst[2] = src[0];
      dst[3] = 255;
    }
  }
  return shot_;
}

std::vector<FrameSink::Scanout> GbmSink::take_scanouts() {
  return std::exchange(scanouts_, {});
}

}  // namespace lippmann::daemon
