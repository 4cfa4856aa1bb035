// lippmann export-scenes DIR: writes the shipped scenes (scenes/ was made so).

#include <iostream>

#include "formats/scene_file.h"
#include "service/cli/commands.h"
#include "synth/scene_art.h"

namespace lippmann::cli {

namespace fs = std::filesystem;

void add_export_scenes(CLI::App& app) {
  auto* cmd = app.add_subcommand("export-scenes", "Write the built-in scenes as scene files");
  auto dir = std::make_shared<std::string>();
  cmd->add_option("DIR", *dir, "Output directory")->required();
  cmd->callback([dir] {
    for (const synth::ShippedScene& sh : synth::shipped_scenes())
      formats::save_scene(fs::path(*dir) / sh.name, sh.scene, sh.description);
    std::cout << "wrote scenes to " << *dir << "\n";
  });
}

}  // namespace lippmann::cli
