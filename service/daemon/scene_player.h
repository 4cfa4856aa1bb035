#pragma once
// The scene on show: the library the appliance cycles through, the loaded
// scene, where its interactive layer is now, and the loading of the next one
// (off the loop thread, SceneLoader: the scene on the panel stays until the
// next is ready). Loading a scene that fails skips to the next
// (SceneLibrary); the errors are kept for the status document. The pixels
// are the presenter's (presenter.h): a scene shown is handed to it.

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "formats/scene_file.h"
#include "render/registration.h"
#include "service/daemon/event_loop.h"
#include "service/daemon/scene_library.h"
#include "service/daemon/scene_loader.h"
#include "vision/geometry.h"

namespace lippmann::daemon {

class Presenter;

class ScenePlayer {
 public:
  /// Scenes are drawn by `presenter`; `on_shown` runs on the loop after a new
  /// scene is on show. Starts the loader's thread (signals must already be
  /// blocked: it inherits the mask).
  ScenePlayer(EventLoop& loop, Presenter& presenter, std::function<void()> on_shown);
  ~ScenePlayer();
  ScenePlayer(const ScenePlayer&) = delete;
  ScenePlayer& operator=(const ScenePlayer&) = delete;

  /// Shows a prepared scene (its library becomes the current one). False,
  /// with the scene on show kept, when it has no renderer.
  bool show(PreparedScene prepared);
  /// prepare_scene + show, on this thread (at start, before the loop runs).
  /// Throws std::runtime_error when nothing, not even the built-in default,
  /// could be shown and no scene is on show.
  void show_now(std::shared_ptr<const SceneLibrary> library, std::size_t start);
  /// Loads the first loadable scene of `library` from `start` on, off the
  /// loop; the newest request wins.
  void request(std::shared_ptr<const SceneLibrary> library, std::size_t start);
  /// The scene after the one on show, or after the one being loaded.
  void next();
  /// The scene on show (or being loaded) follows `registration`: reloaded
  /// with it when its library's differs. False when nothing needed to change.
  bool follow_registration(const std::optional<render::Registration>& registration);
  /// A request is being loaded.
  bool loading() const { return loader_.busy(); }

  bool loaded() const { return library_ != nullptr; }
  const SceneLibrary& library() const { return *library_; }
  std::size_t index() const { return index_; }
  const std::string& name() const { return library_->entries()[index_].name; }
  const render::Scene& scene() const { return scene_.scene; }
  /// The scene's display before the library's registration was applied.
  const render::DisplayParams& nominal_display() const { return nominal_; }
  const render::Effects& effects() const { return scene_.effects; }

  bool has_interactive() const { return interactive_ >= 0; }
  vision::Vec3 home_mm() const { return home_mm_; }
  vision::Vec3 layer_mm() const { return layer_mm_; }
  /// Half the array's width and height (mm): how far the layer may go sideways.
  double half_width_mm() const;
  double half_height_mm() const;
  /// Moves the interactive layer (no-op without one, or when it is there already).
  void move_layer_to(vision::Vec3 target);

  /// scene, scene_index, scenes, scene_errors, layer_mm, home_mm, scene_loading.
  nlohmann::json report() const;

 private:
  void on_loaded();
  /// The library of the newest request while one loads, else the one on show.
  const std::shared_ptr<const SceneLibrary>& newest_library() const;
  std::size_t newest_index() const;

  Presenter& presenter_;
  std::function<void()> on_shown_;
  std::shared_ptr<const SceneLibrary> library_;
  std::size_t index_ = 0;
  formats::LoadedScene scene_;
  render::DisplayParams nominal_;
  int interactive_ = -1;
  vision::Vec3 home_mm_, layer_mm_;
  std::vector<std::string> errors_;                        // the last 16
  std::shared_ptr<const SceneLibrary> requested_library_;  // the newest request's, while the loader is busy
  std::size_t requested_start_ = 0;
  SceneLoader loader_;
  EventLoop::Watch loaded_watch_;
};

}  // namespace lippmann::daemon
