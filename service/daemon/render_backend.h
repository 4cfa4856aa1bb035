#pragma once
// Which renderer draws the scene on show (docs/gpu.md, "The daemon's
// renderer"): the CPU renderer, or the GPU renderer on an EGL context (the
// panel's, on the GBM platform, or a headless one whose frames are read back
// for the headless sink). Chosen at start and on a reload that changes
// [render] or [output]; a GPU that cannot be used (no EGL, no GLES 3, a
// shader this driver does not compile, a lost context) leaves the CPU
// drawing, with the reason in the log and in status. Nothing stops showing.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render/renderer.h"
#include "service/daemon/config.h"
#include "service/daemon/gpu_crash_guard.h"
#include "service/daemon/gpu_factory.h"

namespace lippmann::render::gpu {
class EglContext;
}  // namespace lippmann::render::gpu

namespace lippmann::daemon {

class Notifier;
class TestHooks;

class RenderBackend {
 public:
  RenderBackend() = default;
  ~RenderBackend();
  RenderBackend(const RenderBackend&) = delete;
  RenderBackend& operator=(const RenderBackend&) = delete;

  /// Chooses the backend for `requested`. `panel` is the panel's EGL context
  /// when the output is a panel that offers one (GBM), else null (headless,
  /// or a panel of dumb buffers; `panel_note` says why a panel has none).
  /// auto takes the panel's GPU when there is one; gpu takes it, or a
  /// headless context.
  void choose(RenderConfig::Backend requested, render::gpu::EglContext* panel, const std::string& panel_note = "");

  /// A renderer the backend made, and the same renderer typed when it is the
  /// GPU's (it can then draw straight into a GpuTarget on its context).
  using Adopted = TypedRenderer;
  /// The renderer for `scene`, made on the loop thread once the renderer it
  /// replaces is gone: `cpu` itself on the CPU backend; on the GPU a
  /// GpuRenderer drawn once (the textures uploaded, the program compiled),
  /// or `cpu` after a failure, which switches the backend to the CPU with
  /// the reason.
  Adopted adopt(std::unique_ptr<render::Renderer> cpu, const render::Scene& scene, const render::Effects& effects);

  /// Told of the GPU renderer's build, which runs on the loop and may take
  /// longer than the watchdog (WatchdogLeash, kGpuBuildWatchdogUsec).
  void set_notifier(Notifier* n) { notifier_ = n; }
  /// The watchdog's period while a GPU renderer is built: 60 s. Under
  /// llvmpipe on an emulated CPU the build took longer than WatchdogSec=5 s;
  /// on a real GPU it takes milliseconds. A build that hangs still trips it.
  static constexpr std::uint64_t kGpuBuildWatchdogUsec = 60'000'000;

  /// The GPU failed while drawing: from now on the CPU (the reason kept),
  /// whatever choose() is asked, until clear_failure().
  void gpu_failed(const std::string& why);
  /// A reload with another [render]: the GPU may be tried again (a crash an
  /// earlier start left on record included).
  void clear_failure();
  /// A failure while drawing, or an earlier process's crash in the driver on
  /// record (crash_guard): the GPU is not used, the panel not opened for it.
  bool failed() const { return !failure_.empty() || !crash_.empty(); }
  /// Where the GPU crash marker lives (the state directory's gpu_attempt;
  /// empty: no guard). Read at once: a marker another process left means it
  /// died in the GPU driver, and the CPU draws.
  void set_crash_marker(const std::filesystem::path& file);
  /// The GPU presented a frame on show (after GpuCrashGuard::kTrustedFrames
  /// the marker goes).
  void gpu_frame_presented() { guard_.frame_drawn(); }
  /// The test hooks (test.gpu_fail = "context": no GPU context at all);
  /// null: none.
  void set_hooks(const TestHooks* hooks) { hooks_ = hooks; }

  bool gpu() const { return context_ != nullptr; }
  /// The context the GPU renderer draws with (null on the CPU).
  render::gpu::EglContext* context() const { return context_; }
  const char* name() const { return gpu() ? "gpu" : "cpu"; }
  const std::string& reason() const { return reason_; }
  /// backend, requested, reason, and on the GPU the context's renderer.
  nlohmann::json report() const;

 private:
  void use_cpu(const std::string& why);

  RenderConfig::Backend requested_ = RenderConfig::Backend::automatic;
  std::unique_ptr<render::gpu::EglContext> headless_;  // gpu with headless output
  // Contexts given up (a new choice, a failure) while a renderer on show may
  // still hold one: freed by the next adopt(), which comes after that
  // renderer is gone (the Presenter drops the old renderer first).
  std::vector<std::unique_ptr<render::gpu::EglContext>> retired_;
  render::gpu::EglContext* context_ = nullptr;  // the panel's or headless_
  std::string reason_;
  std::string failure_;  // why the GPU failed while drawing
  GpuCrashGuard guard_;
  std::string crash_;  // what an earlier process's marker says: it died in the driver
  const TestHooks* hooks_ = nullptr;
  Notifier* notifier_ = nullptr;
};

}  // namespace lippmann::daemon
