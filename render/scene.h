#pragma once
// A scene: the display it is shown on, planar image layers at given depths,
// and the effects the renderer must simulate for it. Pure data; loading from
// files happens in service/.

#include <memory>
#include <string>
#include <vector>

#include "render/display.h"
#include "render/image.h"

namespace lippmann::render {

struct Layer {
  std::string name;
  std::shared_ptr<const ImageRGBA8> image;  // shared: moving a layer never copies pixels
  double depth_mm = 0.0;                    // z: > 0 real field (in front), < 0 virtual
  double width_mm = 0.0;
  double height_mm = 0.0;
  double center_x_mm = 0.0;
  double center_y_mm = 0.0;
  bool interactive = false;
};

/// What the renderer simulates. Each effect is a separate code path; one that
/// is off is not executed at all (see docs/effects.md for costs).
struct Effects {
  bool occlusion = false;        // front-to-back visibility between layers
  bool alpha = false;            // per-texel transparency (filtered, premultiplied)
  bool viewer_distance = false;  // elemental pitch p (D + g) / D for a finite viewer
  int supersample = 1;           // N x N rays per pixel footprint (1 = one ray)

  bool operator==(const Effects&) const = default;
};

struct Scene {
  DisplayParams display;
  std::vector<Layer> layers;
  Effects effects;
  bool effects_declared = false;  // the scene file had an [effects] table
};

/// Index of the interactive layer, or -1.
int interactive_layer(const Scene& s);

/// Index of the layer with this name, or -1.
int find_layer(const Scene& s, const std::string& name);

/// Checks every layer and the effects for finiteness, range and consistency
/// (unique names, at most one interactive layer). Keys as in a scene file:
/// `layer[2].depth_mm`, `effects.supersample`. Includes validate(display).
std::vector<ParamIssue> validate(const Scene& s);

/// What every renderer's constructor checks first: throws std::invalid_argument
/// naming the first issue validate(scene) finds, or a supersample outside 1..16
/// in `effects` (the renderer's own, which may differ from scene.effects).
void check_renderable(const Scene& scene, const Effects& effects);

/// Largest |depth| a layer may have: 10 m.
inline constexpr double kMaxLayerDepthMm = 1.0e4;

/// Why moving layer `index` (of `count`) to (cx, cy, z) must be refused, or
/// an empty string when the move is fine. Every renderer's move_layer uses it.
std::string move_error(int index, int count, double cx, double cy, double z);

}  // namespace lippmann::render
