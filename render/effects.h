#pragma once
// Which effects a scene needs, inferred from its content, and which of them a
// declared [effects] table leaves out. See docs/effects.md.

#include <string>
#include <vector>

#include "render/scene.h"

namespace lippmann::render {

struct EffectNote {
  std::string effect;  // "occlusion", "alpha", "viewer_distance"
  std::string reason;  // why the scene needs it, naming the layers involved
};

/// The effects this scene needs to render correctly, with the reason for each:
/// occlusion where two layers meet on some display ray (or an interactive layer
/// could move into another), alpha where an image has a pixel with alpha < 255,
/// viewer_distance when the display sets viewer_distance_mm. Supersampling is a
/// quality choice, never needed.
std::vector<EffectNote> needed_effects(const Scene& s);

/// Effects with exactly the needs switched on (supersample 1).
Effects effects_from_needs(const std::vector<EffectNote>& needs);

/// Needs that `declared` leaves out: each is a load-time warning.
std::vector<EffectNote> missing_effects(const std::vector<EffectNote>& needs, const Effects& declared);

}  // namespace lippmann::render
