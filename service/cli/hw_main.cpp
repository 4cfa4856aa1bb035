// lippmann-hw: the subcommands of lippmann that link display, camera or GPU
// libraries (devices, track, render --gpu; hand_over.h). lippmann execs it
// with its own command line, so messages and exit statuses are lippmann's.

#include "service/cli/command_line.h"
#include "service/cli/commands.h"

int main(int argc, char** argv) {
  namespace cli = lippmann::cli;
  return cli::run_command_line(argc, argv,
                               "lippmann-hw: the subcommands of lippmann that need the camera, display and GPU "
                               "libraries (run by lippmann)",
                               [](CLI::App& app) {
                                 cli::add_render(app, cli::render_on_gpu);
                                 cli::add_track(app);
                                 cli::add_devices(app);
                               });
}
