// lippmann export-scenes DIR: writes the shipped scenes (scenes/ was made so).

#include <iostream>

#include "service/cli/commands.h"
#include "service/scene_art.h"

namespace lippmann::cli {

void add_export_scenes(CLI::App& app) {
  auto* cmd = app.add_subcommand("export-scenes", "Write the built-in scenes as scene files");
  auto dir = std::make_shared<std::string>();
  cmd->add_option("DIR", *dir, "Output directory")->required();
  cmd->callback([dir] {
    service::export_scenes(*dir);
    std::cout << "wrote scenes to " << *dir << "\n";
  });
}

}  // namespace lippmann::cli
