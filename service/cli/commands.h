#pragma once
// The subcommands of `lippmann`. Each adds itself to the app; its callback does
// the work and reports bad input by throwing formats::InputError (exit 2) and
// run-time failures by any other exception (exit 1).

#include <CLI/CLI.hpp>

namespace lippmann::cli {

void add_optics(CLI::App& app);
void add_render(CLI::App& app);
void add_reconstruct(CLI::App& app);
void add_export_scenes(CLI::App& app);
void add_track(CLI::App& app);
void add_synth(CLI::App& app);
void add_calibrate_stereo(CLI::App& app);
void add_devices(CLI::App& app);
void add_ctl(CLI::App& app);

}  // namespace lippmann::cli
