#pragma once
// The scenes the appliance cycles through: every DIR/NAME/scene.toml and
// DIR/NAME.toml, in name order. A scene that fails to load is skipped with a
// logged error; when none loads (or the directory is missing or empty) the
// built-in default scene is shown, so the display never goes dark.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "formats/limits.h"
#include "formats/scene_file.h"
#include "render/display.h"
#include "render/registration.h"

namespace lippmann::daemon {

struct SceneEntry {
  std::string name;            ///< the directory (or file stem)
  std::filesystem::path file;  ///< empty: the built-in default
};

class SceneLibrary {
 public:
  /// Lists the directory. `display`, when set, replaces each scene's display
  /// (the appliance's panel is what it is, whatever the scene file says).
  /// `registration`, when set, is applied over the display of every scene
  /// loaded (the lens sheet's registration on this unit's panel,
  /// docs/alignment.md); the scene's own [display] stays the nominal.
  SceneLibrary(const std::filesystem::path& dir, std::optional<render::DisplayParams> display,
               formats::SceneLimits limits = {}, std::optional<render::Registration> registration = {});

  /// The same directory listing, display and limits with another registration.
  std::shared_ptr<const SceneLibrary> with_registration(std::optional<render::Registration> r) const;
  const std::optional<render::Registration>& registration() const { return registration_; }

  const std::vector<SceneEntry>& entries() const { return entries_; }

  /// Loads the entry at `index` (throws InputError when it is broken).
  /// `nominal`, when given, is set to the scene's display before the
  /// registration was applied.
  formats::LoadedScene load(std::size_t index, render::DisplayParams* nominal = nullptr) const;

  /// Loads the first loadable entry from `start` on, wrapping around and
  /// skipping (and logging) broken ones; sets `index` to the one loaded.
  /// Falls back to the built-in default when none loads.
  formats::LoadedScene load_from(std::size_t start, std::size_t& index, std::vector<std::string>* errors = nullptr,
                                 render::DisplayParams* nominal = nullptr) const;

  std::optional<std::size_t> find(const std::string& name) const;

 private:
  formats::LoadedScene registered(formats::LoadedScene s, render::DisplayParams* nominal) const;

  std::optional<render::DisplayParams> display_;
  formats::SceneLimits limits_;
  std::optional<render::Registration> registration_;
  std::vector<SceneEntry> entries_;
};

}  // namespace lippmann::daemon
