#pragma once
// The scene on show: the library the appliance cycles through, the loaded
// scene, its renderer, and where its interactive layer is now. Loading a
// scene that fails skips to the next (SceneLibrary); the errors are kept for
// the status document.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/parallel.h"
#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "service/daemon/render_backend.h"
#include "service/daemon/scene_library.h"
#include "vision/geometry.h"

namespace lippmann::daemon {

/// A scene read, checked and drawn once, ready to be shown (SceneLoader
/// makes these off the loop thread).
struct PreparedScene {
  std::shared_ptr<const SceneLibrary> library;
  std::size_t index = 0;
  formats::LoadedScene scene;
  render::DisplayParams nominal;               ///< the scene's display before the registration
  std::unique_ptr<render::Renderer> renderer;  ///< the CPU's, drawn once; null when even the fallback failed
  std::vector<std::string> errors;             ///< the entries skipped on the way
  std::uint64_t ticket = 0;
};

class ScenePlayer {
 public:
  /// Loads the first loadable scene of `library` from `start` on (wrapping
  /// around, skipping broken ones; the built-in default when none loads) and
  /// draws its first frame, serially. Safe on any thread; never throws (a
  /// failure is a result without renderer, its reason in errors).
  static PreparedScene prepare(std::shared_ptr<const SceneLibrary> library, std::size_t start);

  /// Shows a prepared scene (its library becomes the current one); later
  /// frames are drawn with `parallel`, by the renderer `backend` adopts for
  /// it (the GPU's, or the prepared CPU renderer). False, with the scene on
  /// show kept, when it has no renderer.
  bool show(PreparedScene prepared, const common::ParallelFor& parallel, RenderBackend& backend);

  /// prepare + show, on this thread (at start, before the loop runs).
  /// Throws std::runtime_error when nothing, not even the built-in default,
  /// could be shown and no scene is on show.
  void load_at(std::shared_ptr<const SceneLibrary> library, std::size_t start, const common::ParallelFor& parallel,
               RenderBackend& backend) {
    if (!show(prepare(std::move(library), start), parallel, backend) && !loaded())
      throw std::runtime_error("no scene could be loaded: " + errors_.back());
  }

  bool loaded() const { return renderer_ != nullptr; }
  /// The scene on show draws with `parallel` from now on (a new thread pool).
  void set_parallel(const common::ParallelFor& parallel) {
    if (renderer_) renderer_->set_parallel(parallel);
  }
  const SceneLibrary& library() const { return *library_; }
  const std::shared_ptr<const SceneLibrary>& library_ptr() const { return library_; }

  std::size_t index() const { return index_; }
  const std::string& name() const { return library_->entries()[index_].name; }
  const render::Scene& scene() const { return scene_.scene; }
  /// The scene's display before the library's registration was applied.
  const render::DisplayParams& nominal_display() const { return nominal_; }
  const render::Effects& effects() const { return scene_.effects; }
  const render::ImageRGBA8& frame() const { return renderer_->frame(); }
  /// The renderer on show ("cpu" or "gpu" by its backend()).
  render::Renderer& renderer() { return *renderer_; }
  /// Makes frame() show the moves so far (a GPU draw and read-back). Throws
  /// what the renderer throws (render::gpu::GpuError: the GPU failed).
  void sync_frame() { renderer_->sync_frame(); }
  /// The renderer the backend adopts now for the scene on show (a new
  /// backend, or the CPU after a GPU failure): a CPU renderer is made and
  /// drawn at the layer's current place. False when that fails (the renderer
  /// on show stays).
  bool renew_renderer(RenderBackend& backend, const common::ParallelFor& parallel);

  bool has_interactive() const { return interactive_ >= 0; }
  vision::Vec3 home_mm() const { return home_mm_; }
  vision::Vec3 layer_mm() const { return layer_mm_; }
  /// Half the array's width and height (mm): how far the layer may go sideways.
  double half_width_mm() const;
  double half_height_mm() const;
  /// Moves the interactive layer (no-op without one, or when it is there already).
  void move_layer_to(vision::Vec3 target);

  /// scene, scene_index, scenes, scene_errors, layer_mm, home_mm.
  nlohmann::json report() const;

 private:
  std::shared_ptr<const SceneLibrary> library_;
  std::size_t index_ = 0;
  formats::LoadedScene scene_;
  render::DisplayParams nominal_;
  std::unique_ptr<render::Renderer> renderer_;
  int interactive_ = -1;
  vision::Vec3 home_mm_, layer_mm_;
  std::vector<std::string> errors_;  // the last 16
};

}  // namespace lippmann::daemon
