#pragma once
// Align mode (docs/alignment.md): the lens sheet's registration on this
// unit's panel, loaded at start from STATE_DIR/display_registration.toml,
// adjusted live while the panel shows the alignment pattern, saved
// atomically. The daemon asks it what registration is in effect (applied
// over every scene shown, SceneLibrary) and, while the mode is on, for the
// frame to present instead of the scene.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "render/display.h"
#include "render/image.h"
#include "render/registration.h"
#include "service/control/control_protocol.h"

namespace lippmann::daemon {

class Alignment {
 public:
  /// Reads `file` when it is there. Missing: no registration (the scenes'
  /// displays as they are). Bad: the same, with the error (file, key, value)
  /// logged and kept for the status. Never throws.
  void load(const std::filesystem::path& file);

  struct Outcome {
    bool ok = false;
    std::string message;
    bool registration_changed = false;  ///< active() changed
  };
  /// One `align` request over the scene on show (its nominal display and
  /// whether it renders for a finite viewer). Adjusting needs the mode on;
  /// a value out of range is refused with the reason and nothing changes.
  Outcome handle(const AlignRequest& r, const render::DisplayParams& nominal, bool use_viewer_distance);

  /// The registration in effect (none: the scenes' displays as they are).
  const std::optional<render::Registration>& active() const { return active_; }
  bool on() const { return on_; }
  /// The active registration differs from the file's (or there is no file
  /// and something was adjusted).
  bool unsaved() const { return active_ != saved_; }
  /// The pattern for `nominal` with the active registration (drawn when the
  /// mode is turned on, after each adjustment, and when a scene is shown).
  void redraw(const render::DisplayParams& nominal, bool use_viewer_distance);
  const render::ImageRGBA8& frame() const { return frame_; }
  const std::filesystem::path& file() const { return file_; }

  /// status.registration: the values in effect over `nominal`, source,
  /// saved, align, load_error, message.
  nlohmann::json report(const render::DisplayParams& nominal) const;

 private:
  Outcome set_mode(bool on, const render::DisplayParams& nominal, bool vd);

  std::filesystem::path file_;
  std::optional<render::Registration> saved_;   // the file's
  std::optional<render::Registration> active_;  // in effect
  std::string source_ = "none";                 // the file active_ came from, or "none"
  std::string load_error_, message_;
  bool on_ = false;
  render::ImageRGBA8 frame_;
};

}  // namespace lippmann::daemon
