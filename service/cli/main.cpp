// lippmann: the command-line tool (optics, render, reconstruct, ...).
// Exit status: 0 success, 2 bad usage or a bad file, 1 a run-time failure.
// devices, track and render --gpu are run by lippmann-hw (hand_over.h).

#include "service/cli/command_line.h"
#include "service/cli/commands.h"
#include "service/cli/ctl_cmd.h"
#include "service/cli/hand_over.h"

int main(int argc, char** argv) {
  namespace cli = lippmann::cli;
  return cli::run_command_line(
      argc, argv, "lippmann: integral-imaging display with fingertip interaction", [argv](CLI::App& app) {
        cli::add_optics(app);
        cli::add_render(app, [argv](const cli::RenderJob&) { cli::hand_over("render --gpu", argv); });
        cli::add_reconstruct(app);
        cli::add_export_scenes(app);
        cli::add_handed_over(app, cli::kTrackCommand, argv);
        cli::add_synth(app);
        cli::add_calibrate_stereo(app);
        cli::add_handed_over(app, cli::kDevicesCommand, argv);
        cli::add_ctl(app);
      });
}
