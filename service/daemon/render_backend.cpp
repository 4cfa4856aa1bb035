#include "service/daemon/render_backend.h"

#include <csignal>

#include "render/gpu/egl_context.h"
#include "service/daemon/log.h"
#include "service/daemon/sd_notify.h"
#include "service/daemon/test_hooks.h"

namespace lippmann::daemon {

// A clean stop is no crash: the marker of a GPU renderer still in its first
// frames goes.
RenderBackend::~RenderBackend() {
  guard_.end();
}

void RenderBackend::use_cpu(const std::string& why) {
  guard_.end();  // the GPU path left without a crash (a reload, a sink change, a failure)
  context_ = nullptr;
  if (headless_) retired_.push_back(std::move(headless_));
  reason_ = why;
}

void RenderBackend::choose(RenderConfig::Backend requested, render::gpu::EglContext* panel,
                           const std::string& panel_note) {
  requested_ = requested;
  const std::string asked = "render.backend = " + to_string(requested);
  const std::string no_panel =
      panel_note.empty() ? std::string("no panel with an EGL context (headless output, or a panel without GBM)")
                         : panel_note;
  const std::string absent = gpu_absent();
  if (requested == RenderConfig::Backend::cpu) {
    use_cpu(asked);
  } else if (!absent.empty()) {
    use_cpu(asked + ", but the GPU cannot be used: " + absent);
  } else if (!crash_.empty()) {
    use_cpu(asked + ", but an earlier start died in the GPU driver while its renderer was made or drew its first " +
            "frames (" + crash_ + "): the CPU draws; a new daemon version, a reload with another [render] or the " +
            "marker removed tries the GPU again");
  } else if (!failure_.empty()) {
    use_cpu(asked + ", but the GPU failed: " + failure_ + " (a reload with another [render] tries it again)");
  } else if (hooks_ && hooks_->gpu_context_fails()) {
    use_cpu(asked + ", but the GPU cannot be used: test.gpu_fail = \"context\" (test hook)");
  } else if (panel) {
    if (headless_) retired_.push_back(std::move(headless_));
    context_ = panel;
    reason_ = asked + ": the GPU draws straight into the panel's framebuffer (GBM scanout)";
  } else if (requested == RenderConfig::Backend::automatic) {
    use_cpu(asked +
            ": no panel with an EGL context (headless output, or a panel without GBM); "
            "render.backend = gpu draws on the GPU offscreen");
  } else {
    try {
      if (headless_) retired_.push_back(std::move(headless_));
      headless_ = render::gpu::EglContext::headless();
      context_ = headless_.get();
      reason_ = asked + ": " + no_panel + ", so a headless one (" + render::gpu::to_string(headless_->info().platform) +
                "), its frames read back";
    } catch (const std::exception& e) {
      use_cpu(asked + ", but the GPU cannot be used: " + e.what());
    }
  }
  log_info(std::string("renderer: ") + name() + " (" + reason_ + ")");
}

RenderBackend::Adopted RenderBackend::adopt(std::unique_ptr<render::Renderer> cpu, const render::Scene& scene,
                                            const render::Effects& effects) {
  retired_.clear();
  if (!context_ || !cpu) return {std::move(cpu)};
  try {
    const WatchdogLeash leash(notifier_, kGpuBuildWatchdogUsec);
    guard_.begin(gpu_guard_identity(), context_->info().gl_renderer + ", " + context_->info().gl_version);
    if (hooks_ && hooks_->gpu_crashes()) {
      // A fault inside the driver, as the board image's llvmpipe shows one.
      (void)std::signal(SIGSEGV, SIG_DFL);
      (void)std::raise(SIGSEGV);
    }
    return make_gpu_renderer(*context_, scene, effects);
  } catch (const std::exception& e) {
    gpu_failed(e.what());
    return {std::move(cpu)};
  }
}

void RenderBackend::set_crash_marker(const std::filesystem::path& file) {
  if (file == guard_.file()) return;
  guard_ = GpuCrashGuard(file);
  crash_ = guard_.previous_crash(gpu_guard_identity());
  if (!crash_.empty()) log_error("an earlier start died in the GPU driver (" + crash_ + "): the CPU draws");
}

void RenderBackend::clear_failure() {
  failure_.clear();
  if (!crash_.empty()) {
    guard_.forget();
    crash_.clear();
  }
}

void RenderBackend::gpu_failed(const std::string& why) {
  guard_.end();  // caught: not a crash
  log_error("GPU renderer failed, the CPU draws from now on: " + why);
  failure_ = why;
  use_cpu("render.backend = " + to_string(requested_) + ", but the GPU failed: " + why);
}

nlohmann::json RenderBackend::report() const {
  nlohmann::json j = {{"backend", name()}, {"requested", to_string(requested_)}, {"reason", reason_}};
  if (context_) j["gl_renderer"] = context_->info().gl_renderer;
  return j;
}

}  // namespace lippmann::daemon
