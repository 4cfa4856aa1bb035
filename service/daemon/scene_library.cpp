#include "service/daemon/scene_library.h"

#include <algorithm>

#include "formats/errors.h"
#include "service/daemon/log.h"
#include "synth/scene_art.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;

SceneLibrary::SceneLibrary(const fs::path& dir, std::optional<render::DisplayParams> display,
                           formats::SceneLimits limits, std::optional<render::Registration> registration)
    : display_(display), limits_(limits), registration_(registration) {
  std::error_code ec;
  if (fs::is_directory(dir, ec)) {
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.is_directory() && fs::exists(e.path() / "scene.toml"))
        entries_.push_back({e.path().filename().string(), e.path() / "scene.toml"});
      else if (e.is_regular_file() && e.path().extension() == ".toml")
        entries_.push_back({e.path().stem().string(), e.path()});
    }
    std::sort(entries_.begin(), entries_.end(),
              [](const SceneEntry& a, const SceneEntry& b) { return a.name < b.name; });
    // The seed's scene first, when it is there: it is what the appliance shows at start.
    auto def = std::find_if(entries_.begin(), entries_.end(), [](const SceneEntry& e) { return e.name == "default"; });
    if (def != entries_.end()) std::rotate(entries_.begin(), def, def + 1);
  }
  if (entries_.empty()) {
    log_warning(dir.string() + ": no scenes there; showing the built-in default scene");
    entries_.push_back({"default (built-in)", {}});
  }
}

std::shared_ptr<const SceneLibrary> SceneLibrary::with_registration(std::optional<render::Registration> r) const {
  auto copy = std::make_shared<SceneLibrary>(*this);
  copy->registration_ = r;
  return copy;
}

formats::LoadedScene SceneLibrary::registered(formats::LoadedScene s, render::DisplayParams* nominal) const {
  if (nominal) *nominal = s.scene.display;
  if (!registration_) return s;
  // The registration's values were checked against the display limits when
  // they were read or adjusted (limits that do not depend on the display).
  render::apply(*registration_, s.scene.display);
  formats::LoadedScene r = formats::finish_scene(std::move(s.scene), s.file);
  r.warnings = std::move(s.warnings);  // the file's, said once
  return r;
}

formats::LoadedScene SceneLibrary::load(std::size_t index, render::DisplayParams* nominal) const {
  const SceneEntry& e = entries_.at(index);
  formats::LoadedScene loaded;
  if (e.file.empty()) {
    render::Scene s = synth::default_scene();
    if (display_) s.display = *display_;
    loaded = registered(formats::finish_scene(std::move(s), "built-in default scene"), nominal);
  } else {
    loaded = formats::load_scene(e.file, limits_);
    if (display_) {
      loaded.scene.display = *display_;
      loaded = formats::finish_scene(std::move(loaded.scene), e.file);
    }
    loaded = registered(std::move(loaded), nominal);
  }
  // On the display it is shown on: a frame's work within the budget (issue
  // 26: 64 layers at supersample 16 took 21 s a frame and the watchdog
  // killed the daemon at every start).
  formats::check_frame_cost(loaded, limits_);
  // And the bytes it holds within what the memory limit leaves a scene
  // (issue 26: two layers at the pixel limit held 2.7 GB, and the unit had
  // no MemoryMax=: the OOM killer decided).
  formats::check_memory_cost(loaded, limits_);
  return loaded;
}

formats::LoadedScene SceneLibrary::load_from(std::size_t start, std::size_t& index, std::vector<std::string>* errors,
                                             render::DisplayParams* nominal) const {
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    const std::size_t i = (start + k) % entries_.size();
    try {
      formats::LoadedScene s = load(i, nominal);
      for (const std::string& w : s.warnings) log_warning("scene " + entries_[i].name + ": " + w);
      index = i;
      return s;
    } catch (const std::exception& e) {
      const std::string msg = "scene " + entries_[i].name + " skipped: " + e.what();
      log_error(msg);
      if (errors) errors->push_back(msg);
    }
  }
  log_error("no scene could be loaded; showing the built-in default scene");
  index = 0;
  try {
    return registered(formats::finish_scene(synth::default_scene(), "built-in default scene"), nominal);
  } catch (const std::exception& e) {
    log_error(std::string("the built-in default scene is shown without the registration: ") + e.what());
    formats::LoadedScene fallback = formats::finish_scene(synth::default_scene(), "built-in default scene");
    if (nominal) *nominal = fallback.scene.display;
    return fallback;
  }
}

std::optional<std::size_t> SceneLibrary::find(const std::string& name) const {
  for (std::size_t i = 0; i < entries_.size(); ++i)
    if (entries_[i].name == name) return i;
  return std::nullopt;
}

}  // namespace lippmann::daemon
