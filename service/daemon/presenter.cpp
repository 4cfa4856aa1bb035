#include "service/daemon/presenter.h"

#include "common/clock.h"
#include "render/cpu_renderer.h"
#include "render/gpu/egl_context.h"
#include "service/daemon/log.h"

namespace lippmann::daemon {

Presenter::Presenter(EventLoop& loop, Notifier* notifier, const TestHooks& hooks, PresenterEvents events)
    : hooks_(hooks),
      events_(std::move(events)),
      output_(loop, OutputEvents{.sink_change = [this](bool closing) { sink_change(closing); },
                                 .handled = [this](const std::vector<Scanout>& s) { on_output_events(s); }}) {
  backend_.set_notifier(notifier);  // a GPU renderer built on the loop widens the watchdog
  backend_.set_hooks(&hooks);
}

Presenter::~Presenter() = default;

void Presenter::configure(const OutputConfig& output, const RenderConfig& render, double retry_initial_s,
                          double retry_max_s, bool reopen_output, bool rechoose) {
  output_config_ = output;
  render_config_ = render;
  retry_initial_s_ = retry_initial_s;
  retry_max_s_ = retry_max_s;
  // The output's sink changes choose the backend again (sink_change); a new
  // [render] on the same sink chooses here.
  if (rechoose) backend_.clear_failure();
  if (reopen_output)
    open_output();
  else if (rechoose)
    sink_change(false);
}

void Presenter::set_state_dir(const std::filesystem::path& dir) {
  backend_.set_crash_marker(dir.empty() ? std::filesystem::path() : dir / "gpu_attempt");
}

void Presenter::set_parallel(const common::ParallelFor& parallel) {
  parallel_ = parallel;
  if (renderer_) renderer_->set_parallel(parallel);
}

void Presenter::open_output() {
  const bool gpu_scanout = render_config_.backend != RenderConfig::Backend::cpu && !backend_.failed() &&
                           !hooks_.gpu_context_fails() && gpu_absent().empty();
  output_.open(output_config_, gpu_scanout, retry_initial_s_, retry_max_s_);
}

void Presenter::sink_change(bool closing) {
  photons_.restart();
  GpuTarget* target = output_.gpu_target();
  if (closing) {
    // A GPU renderer drawing with the closing sink's context goes first.
    if (target && backend_.context() == &target->context()) {
      backend_.choose(RenderConfig::Backend::cpu, nullptr);
      renew_renderer();
    }
    return;
  }
  backend_.choose(render_config_.backend, target ? &target->context() : nullptr, output_.gpu_note());
  renew_renderer();
}

void Presenter::on_output_events(const std::vector<Scanout>& scanouts) {
  for (const Scanout& s : scanouts) {
    photons_.flipped(s.scanout_ns);
    if (events_.scanned_out) events_.scanned_out(s, photons_.photon_of_flip(s.scanout_ns), last_backend_);
  }
  if (ready() && events_.ready) events_.ready();
}

void Presenter::adopt(std::unique_ptr<render::Renderer> cpu) {
  renderer_.reset();  // before the backend frees a context it may draw with
  gpu_ = nullptr;
  gpu_context_ = nullptr;
  RenderBackend::Adopted a = backend_.adopt(std::move(cpu), scene_, effects_);
  renderer_ = std::move(a.renderer);
  gpu_ = a.gpu;
  gpu_context_ = a.gpu_context;
}

void Presenter::show(std::unique_ptr<render::Renderer> cpu, const render::Scene& scene,
                     const render::Effects& effects) {
  scene_ = scene;
  effects_ = effects;
  cpu->set_parallel(parallel_);
  adopt(std::move(cpu));
}

void Presenter::renew_renderer() {
  if (!renderer_) return;
  try {
    auto cpu = std::make_unique<render::CpuRenderer>(scene_, effects_, parallel_);
    cpu->render();
    adopt(std::move(cpu));
    log_info(std::string("the scene on show is now drawn by the ") + renderer_->backend());
  } catch (const std::exception& e) {
    log_error(std::string("renderer not renewed: ") + e.what());
  }
}

render::MoveResult Presenter::move_layer(int index, double center_x_mm, double center_y_mm, double depth_mm) {
  if (!renderer_ || index < 0 || std::size_t(index) >= scene_.layers.size()) return {.error = "no such layer"};
  const std::int64_t t0 = common::monotonic_now_ns();
  render::MoveResult m = renderer_->move_layer(index, center_x_mm, center_y_mm, depth_mm);
  photons_.moved(common::monotonic_now_ns() - t0);
  if (m.ok) {
    // Kept, so that a renderer made anew (another backend) draws the layer here.
    render::Layer& l = scene_.layers[std::size_t(index)];
    l.center_x_mm = center_x_mm;
    l.center_y_mm = center_y_mm;
    l.depth_mm = depth_mm;
  }
  return m;
}

bool Presenter::ready() const {
  const GpuTarget* t = output_.gpu_target();
  return !t || t->ready();
}

bool Presenter::draw(std::int64_t capture_ns, bool to_target) {
  try {
    if (gpu_ && hooks_.gpu_draw_fails(frames_))
      throw render::gpu::GpuError("test.gpu_fail = \"draw\" (test hook): the GPU context is lost");
    GpuTarget* target = output_.gpu_target();
    if (to_target && gpu_ && target && gpu_context_ == &target->context() && output_.draw_on_target(*gpu_, capture_ns))
      return true;
    renderer_->sync_frame();
  } catch (const render::gpu::GpuError& e) {
    backend_.gpu_failed(e.what());
    renew_renderer();
    // The panel's own context may be the one lost: the CPU's frames go
    // through dumb buffers from now on.
    if (output_.gpu_target()) open_output();
  }
  return false;
}

Presenter::Result Presenter::presented(const std::string& backend, std::int64_t start_ns) {
  const std::int64_t end_ns = common::monotonic_now_ns();
  photons_.presented(start_ns, end_ns);
  last_photon_ns_ = photons_.photon_of_ready(end_ns);
  ++frames_;
  last_backend_ = backend;
  if (backend == "gpu") backend_.gpu_frame_presented();
  return Result::presented;
}

Presenter::Result Presenter::present_scene(std::int64_t capture_ns) {
  // A flip is pending: a frame drawn now would never be shown.
  if (!ready()) return Result::waiting;
  if (!renderer_) return Result::failed;
  const std::int64_t start_ns = common::monotonic_now_ns();
  if (draw(capture_ns, true)) return presented(renderer_->backend(), start_ns);
  if (!output_.present(renderer_->frame(), {.index = frames_ + 1, .capture_ns = capture_ns})) return Result::failed;
  return presented(renderer_->backend(), start_ns);
}

Presenter::Result Presenter::present_image(const render::ImageRGBA8& image, std::int64_t capture_ns) {
  if (!ready()) return Result::waiting;
  const std::int64_t start_ns = common::monotonic_now_ns();
  if (!output_.present(image, {.index = frames_ + 1, .capture_ns = capture_ns})) return Result::failed;
  return presented("cpu", start_ns);
}

const render::ImageRGBA8& Presenter::scene_frame() {
  draw(0, false);
  return renderer_->frame();
}

const render::ImageRGBA8& Presenter::screenshot(bool scene_on_show) {
  const render::ImageRGBA8& on_panel = output_.sink().shown();
  if (!on_panel.empty() || !scene_on_show || !renderer_) return on_panel;
  // A GPU sink without a writeback connector: the scene drawn offscreen and
  // read back now, only because a screenshot was asked for.
  return scene_frame();
}

}  // namespace lippmann::daemon
