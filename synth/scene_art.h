#pragma once
// The project's own scene pictures, drawn by code: the built-in default scene
// (the seed's boat over a beach) and the other shipped scenes. `lippmann
// export-scenes DIR` writes them as scene files (formats::save_scene), which
// is how scenes/ was made.

#include <filesystem>
#include <string>
#include <vector>

#include "render/scene.h"

namespace lippmann::synth {

/// The seed's experiment: boat (interactive) at z = +18 mm over beach at z = -15 mm.
render::Scene default_scene();

struct ShippedScene {
  std::string name;         // directory name under scenes/
  std::string description;  // one line, written into the scene file
  render::Scene scene;
};

/// Every shipped scene, the default first.
std::vector<ShippedScene> shipped_scenes();

}  // namespace lippmann::synth
