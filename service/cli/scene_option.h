#pragma once
// The --scene option shared by the commands: a scene file, or the built-in
// default scene when left out. Load-time warnings go to stderr.

#include <string>

#include "formats/scene_file.h"

namespace lippmann::cli {

formats::LoadedScene load_scene_or_default(const std::string& path);

}  // namespace lippmann::cli
