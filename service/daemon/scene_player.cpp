#include "service/daemon/scene_player.h"

#include <stdexcept>

#include "service/daemon/log.h"
#include "service/daemon/presenter.h"
#include "service/daemon/status_json.h"

namespace lippmann::daemon {

using nlohmann::json;

ScenePlayer::ScenePlayer(EventLoop& loop, Presenter& presenter, std::function<void()> on_shown)
    : presenter_(presenter),
      on_shown_(std::move(on_shown)),
      loaded_watch_(loop.add_fd(loader_.poll_fd(), [this] { on_loaded(); })) {}

ScenePlayer::~ScenePlayer() = default;

bool ScenePlayer::show(PreparedScene p) {
  for (auto& e : p.errors) errors_.push_back(std::move(e));
  if (errors_.size() > 16) errors_.erase(errors_.begin(), errors_.end() - 16);
  if (!p.renderer) {
    log_error("no scene could be loaded: " + (errors_.empty() ? std::string("?") : errors_.back()) +
              (loaded() ? "; the scene on show stays" : ""));
    return false;
  }
  presenter_.show(std::move(p.renderer), p.scene.scene, p.scene.effects);
  library_ = std::move(p.library);
  index_ = p.index;
  scene_ = std::move(p.scene);
  nominal_ = p.nominal;
  interactive_ = render::interactive_layer(scene_.scene);
  if (interactive_ >= 0) {
    const render::Layer& l = scene_.scene.layers[std::size_t(interactive_)];
    home_mm_ = {l.center_x_mm, l.center_y_mm, l.depth_mm};
    layer_mm_ = home_mm_;
  }
  log_info("scene " + name() + " (" + std::to_string(scene_.scene.layers.size()) + " layers" +
           (interactive_ >= 0 ? ", interactive " + scene_.scene.layers[std::size_t(interactive_)].name : "") +
           ", drawn by the " + presenter_.scene_backend() + ")");
  if (on_shown_) on_shown_();
  return true;
}

void ScenePlayer::show_now(std::shared_ptr<const SceneLibrary> library, std::size_t start) {
  if (!show(prepare_scene(std::move(library), start)) && !loaded())
    throw std::runtime_error("no scene could be loaded: " + errors_.back());
}

void ScenePlayer::request(std::shared_ptr<const SceneLibrary> library, std::size_t start) {
  requested_library_ = library;
  requested_start_ = start;
  loader_.request(std::move(library), start);
}

const std::shared_ptr<const SceneLibrary>& ScenePlayer::newest_library() const {
  return loader_.busy() ? requested_library_ : library_;
}

std::size_t ScenePlayer::newest_index() const {
  return loader_.busy() ? requested_start_ : index_;
}

void ScenePlayer::next() {
  // Pressed again while one loads: the one after that.
  request(newest_library(), newest_index() + 1);
}

bool ScenePlayer::follow_registration(const std::optional<render::Registration>& registration) {
  const std::shared_ptr<const SceneLibrary>& lib = newest_library();
  if (!lib || lib->registration() == registration) return false;
  log_info("the scene follows the registration in effect: reloading it");
  request(lib->with_registration(registration), newest_index());
  return true;
}

void ScenePlayer::on_loaded() {
  std::optional<PreparedScene> p = loader_.take();
  if (!p) return;
  if (!loader_.busy()) requested_library_.reset();
  show(std::move(*p));
}

double ScenePlayer::half_width_mm() const {
  return scene_.scene.display.lens_nx * scene_.scene.display.lens_pitch_mm / 2;
}
double ScenePlayer::half_height_mm() const {
  return scene_.scene.display.lens_ny * scene_.scene.display.lens_pitch_mm / 2;
}

void ScenePlayer::move_layer_to(vision::Vec3 target) {
  if (interactive_ < 0) return;
  if (vision::norm(target - layer_mm_) < 1e-6) return;
  const render::MoveResult m = presenter_.move_layer(interactive_, target.x, target.y, target.z);
  if (!m.ok) {
    log(LogLevel::debug, "move refused: " + m.error);
    return;
  }
  layer_mm_ = target;
}

json ScenePlayer::report() const {
  json names = json::array();
  for (const auto& e : library_->entries()) names.push_back(e.name);
  return {{"scene", name()},
          {"scene_index", index_},
          {"scenes", names},
          {"scene_errors", errors_},
          {"layer_mm", interactive_ >= 0 ? vec_json(layer_mm_) : json(nullptr)},
          {"home_mm", interactive_ >= 0 ? vec_json(home_mm_) : json(nullptr)},
          {"scene_loading", loader_.busy()}};
}

}  // namespace lippmann::daemon
