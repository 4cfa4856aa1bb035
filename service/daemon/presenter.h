#pragma once
// The one owner of the render path (docs/gpu.md, "The daemon's renderer"):
// the output (the sink, its fallback to memory and its retry: output.h),
// the renderer of the scene on show, and which backend draws it
// (render_backend.h). It pairs them: on a panel with GBM scanout the GPU
// renderer draws straight into the panel's framebuffer (the sink's
// GpuTarget); otherwise the renderer's frame is presented as an image. A
// GPU that fails while drawing, or a sink whose context goes, leaves the
// CPU drawing the same scene at the layer's current place: the fallback is
// decided here and nowhere else. Images that are not the scene (the
// calibration marker, the alignment pattern) are presented through the
// same sink.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/parallel.h"
#include "render/renderer.h"
#include "service/daemon/config.h"
#include "service/daemon/event_loop.h"
#include "service/daemon/output.h"
#include "service/daemon/photon_clock.h"
#include "service/daemon/render_backend.h"
#include "service/daemon/test_hooks.h"

namespace lippmann::daemon {

class Notifier;

/// What the presenter tells its owner, on the loop thread.
struct PresenterEvents {
  /// A frame reached the screen (its flip event; its light leaves the panel
  /// at photon_ns); `backend` drew it.
  std::function<void(const Scanout& scanout, std::int64_t photon_ns, const std::string& backend)> scanned_out;
  /// A flip completed: a frame refused as `waiting` can be presented now.
  std::function<void()> ready;
};

class Presenter {
 public:
  /// `hooks` may inject GPU faults (test_hooks.h).
  Presenter(EventLoop& loop, Notifier* notifier, const TestHooks& hooks, PresenterEvents events);
  ~Presenter();
  Presenter(const Presenter&) = delete;
  Presenter& operator=(const Presenter&) = delete;

  /// The output and the renderer as the configuration asks. `reopen_output`:
  /// the output is opened again (at start, or [output] or a panel's
  /// [render] changed); `rechoose`: the backend is chosen again (and a GPU
  /// that failed may be tried again).
  void configure(const OutputConfig& output, const RenderConfig& render, double retry_initial_s, double retry_max_s,
                 bool reopen_output, bool rechoose);
  /// The CPU renderer's threads from now on (a new thread pool).
  /// The state directory: the GPU crash marker lives there (gpu_attempt,
  /// RenderBackend::set_crash_marker). Before configure().
  void set_state_dir(const std::filesystem::path& dir);
  void set_parallel(const common::ParallelFor& parallel);

  /// The scene to draw from now on: `cpu` is its CPU renderer, drawn once
  /// (the loader's); the backend in force adopts it (the GPU renderer is
  /// made for it, or `cpu` stays).
  void show(std::unique_ptr<render::Renderer> cpu, const render::Scene& scene, const render::Effects& effects);
  bool has_scene() const { return renderer_ != nullptr; }
  /// Who draws the scene on show ("cpu" or "gpu").
  const char* scene_backend() const { return renderer_ ? renderer_->backend() : "none"; }
  /// Moves a layer of the scene on show (render::Renderer::move_layer).
  render::MoveResult move_layer(int index, double center_x_mm, double center_y_mm, double depth_mm);

  enum class Result {
    presented,  ///< on its way to the panel
    waiting,    ///< a flip is pending: nothing drawn; try again at events.ready
    failed,     ///< the output failed (now in memory, retried)
  };
  /// Draws the scene on show and presents it.
  Result present_scene(std::int64_t capture_ns);
  /// Presents an image instead of the scene (the calibration marker, the
  /// alignment pattern).
  Result present_image(const render::ImageRGBA8& image, std::int64_t capture_ns);
  /// Frames presented so far.
  std::uint64_t frames() const { return frames_; }
  /// When a frame whose present starts at now_ns will be seen
  /// (photon_clock.h): what the fingertip is predicted to.
  std::int64_t expected_photon_ns(std::int64_t now_ns) const { return photons_.expected_photon_ns(now_ns); }
  /// When the frame presented last will be (headless: was) seen.
  std::int64_t last_photon_ns() const { return last_photon_ns_; }
  /// Who drew the frame presented last ("cpu" or "gpu").
  const std::string& last_backend() const { return last_backend_; }

  /// What the panel shows, for a screenshot: the sink's read-back, or where
  /// the sink cannot read back (GPU scanout without a writeback connector)
  /// the scene drawn offscreen now (`scene_on_show` false: none, empty).
  const render::ImageRGBA8& screenshot(bool scene_on_show);
  /// The scene's frame as the renderer has it (brought up to date).
  const render::ImageRGBA8& scene_frame();
  /// The panel's mode when the output is a panel.
  const std::optional<std::pair<int, int>>& mode_px() const { return output_.sink().mode_px(); }

  const Output& output() const { return output_; }
  Output& output() { return output_; }
  /// status.render: backend, requested, reason, and on the GPU the context's renderer.
  nlohmann::json report() const { return backend_.report(); }

 private:
  void open_output();
  void sink_change(bool closing);
  void on_output_events(const std::vector<Scanout>& scanouts);
  bool ready() const;
  /// Draws the scene: into the GPU target when `to_target` and it can (true),
  /// else brings the renderer's frame up to date (false). A GPU failure
  /// leaves the CPU drawing.
  bool draw(std::int64_t capture_ns, bool to_target);
  /// A CPU renderer for the scene on show at the layers' current places,
  /// adopted by the backend in force (a new choice, or the CPU after a failure).
  void renew_renderer();
  void adopt(std::unique_ptr<render::Renderer> cpu);
  Result presented(const std::string& backend, std::int64_t start_ns);

  const TestHooks& hooks_;
  PresenterEvents events_;
  // First, so destroyed last: its sink may hold the context the renderer
  // draws with (a GBM sink's).
  Output output_;
  OutputConfig output_config_;
  RenderConfig render_config_;
  double retry_initial_s_ = 0.5, retry_max_s_ = 10;
  common::ParallelFor parallel_;
  // The backend before the renderer: a GPU renderer on show needs its context.
  RenderBackend backend_;
  render::Scene scene_;  // the scene on show, its layers where they were moved
  render::Effects effects_;
  std::unique_ptr<render::Renderer> renderer_;
  render::gpu::GpuRenderer* gpu_ = nullptr;         // renderer_ when it is the GPU's
  render::gpu::EglContext* gpu_context_ = nullptr;  // the context gpu_ draws with
  std::uint64_t frames_ = 0;
  std::string last_backend_ = "cpu";
  PhotonClock photons_;
  std::int64_t last_photon_ns_ = 0;
};

}  // namespace lippmann::daemon
