#include "service/daemon/scene_player.h"

#include "render/cpu_renderer.h"
#include "service/daemon/log.h"
#include "service/daemon/status_json.h"

namespace lippmann::daemon {

using nlohmann::json;

PreparedScene ScenePlayer::prepare(std::shared_ptr<const SceneLibrary> library, std::size_t start) {
  PreparedScene p;
  p.library = std::move(library);
  try {
    p.scene = p.library->load_from(start, p.index, &p.errors, &p.nominal);
    p.renderer = std::make_unique<render::CpuRenderer>(p.scene.scene, p.scene.effects);
    p.renderer->render();
  } catch (const std::exception& e) {  // std::bad_alloc, or the built-in default refused
    p.renderer.reset();
    p.errors.push_back(std::string("scene not loaded: ") + e.what());
  }
  return p;
}

bool ScenePlayer::show(PreparedScene p, const common::ParallelFor& parallel, RenderBackend& backend) {
  for (auto& e : p.errors) errors_.push_back(std::move(e));
  if (errors_.size() > 16) errors_.erase(errors_.begin(), errors_.end() - 16);
  if (!p.renderer) {
    log_error("no scene could be loaded: " + (errors_.empty() ? std::string("?") : errors_.back()) +
              (renderer_ ? "; the scene on show stays" : ""));
    return false;
  }
  p.renderer->set_parallel(parallel);
  renderer_.reset();  // before the backend frees a context it may draw with
  p.renderer = backend.adopt(std::move(p.renderer), p.scene.scene, p.scene.effects);
  library_ = std::move(p.library);
  index_ = p.index;
  scene_ = std::move(p.scene);
  nominal_ = p.nominal;
  renderer_ = std::move(p.renderer);
  interactive_ = render::interactive_layer(scene_.scene);
  if (interactive_ >= 0) {
    const render::Layer& l = scene_.scene.layers[std::size_t(interactive_)];
    home_mm_ = {l.center_x_mm, l.center_y_mm, l.depth_mm};
    layer_mm_ = home_mm_;
  }
  log_info("scene " + name() + " (" + std::to_string(scene_.scene.layers.size()) + " layers" +
           (interactive_ >= 0 ? ", interactive " + scene_.scene.layers[std::size_t(interactive_)].name : "") +
           ", drawn by the " + renderer_->backend() + ")");
  return true;
}

bool ScenePlayer::renew_renderer(RenderBackend& backend, const common::ParallelFor& parallel) {
  if (!renderer_) return false;
  try {
    render::Scene s = scene_.scene;
    if (interactive_ >= 0) {
      render::Layer& l = s.layers[std::size_t(interactive_)];
      l.center_x_mm = layer_mm_.x;
      l.center_y_mm = layer_mm_.y;
      l.depth_mm = layer_mm_.z;
    }
    auto cpu = std::make_unique<render::CpuRenderer>(s, scene_.effects, parallel);
    cpu->render();
    renderer_.reset();  // before the backend frees a context it may draw with
    renderer_ = backend.adopt(std::move(cpu), s, scene_.effects);
    log_info(std::string("scene ") + name() + " now drawn by the " + renderer_->backend());
    return true;
  } catch (const std::exception& e) {
    log_error(std::string("renderer not renewed: ") + e.what());
    return false;
  }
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
  const render::MoveResult m = renderer_->move_layer(interactive_, target.x, target.y, target.z);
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
          {"home_mm", interactive_ >= 0 ? vec_json(home_mm_) : json(nullptr)}};
}

}  // namespace lippmann::daemon
