#pragma once
// The scene on show: the library the appliance cycles through, the loaded
// scene, its renderer, and where its interactive layer is now. Loading a
// scene that fails skips to the next (SceneLibrary); the errors are kept for
// the status document.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/parallel.h"
#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "service/daemon/scene_library.h"
#include "vision/geometry.h"

namespace lippmann::daemon {

class ScenePlayer {
 public:
  /// A new library (start or reload); load_at() must follow.
  void set_library(std::unique_ptr<SceneLibrary> library) { library_ = std::move(library); }
  const SceneLibrary& library() const { return *library_; }

  /// Shows the first loadable scene from `start` on (wrapping around).
  void load_at(std::size_t start, const common::ParallelFor& parallel);

  std::size_t index() const { return index_; }
  const std::string& name() const { return library_->entries()[index_].name; }
  const render::Scene& scene() const { return scene_.scene; }
  const render::ImageRGBA8& frame() const { return renderer_->frame(); }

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
  std::unique_ptr<SceneLibrary> library_;
  std::size_t index_ = 0;
  formats::LoadedScene scene_;
  std::unique_ptr<render::CpuRenderer> renderer_;
  int interactive_ = -1;
  vision::Vec3 home_mm_, layer_mm_;
  std::vector<std::string> errors_;  // the last 16
};

}  // namespace lippmann::daemon
