#include "service/cli/scene_option.h"

#include <iostream>

#include "synth/scene_art.h"

namespace lippmann::cli {

formats::LoadedScene load_scene_or_default(const std::string& path) {
  formats::LoadedScene s = path.empty() ? formats::finish_scene(synth::default_scene(), "<built-in default scene>")
                                        : formats::load_scene(path);
  for (const std::string& w : s.warnings) std::cerr << "lippmann: warning: " << w << "\n";
  return s;
}

}  // namespace lippmann::cli
