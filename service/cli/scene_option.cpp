#include "service/cli/scene_option.h"

#include <iostream>

#include "service/scene_art.h"

namespace lippmann::cli {

service::LoadedScene load_scene_or_default(const std::string& path) {
  service::LoadedScene s = path.empty()
                               ? service::finish_scene(service::default_scene(), "<built-in default scene>")
                               : service::load_scene(path);
  for (const std::string& w : s.warnings) std::cerr << "lippmann: warning: " << w << "\n";
  return s;
}

}  // namespace lippmann::cli
