// lippmann: the command-line tool (optics, render, reconstruct, ...).
// Exit status: 0 success, 2 bad usage or a bad file, 1 a run-time failure.

#include <CLI/CLI.hpp>
#include <iostream>

#include "formats/errors.h"
#include "service/cli/commands.h"

int main(int argc, char** argv) try {
  CLI::App app{"lippmann: integral-imaging display with fingertip interaction"};
  app.require_subcommand(1);
  lippmann::cli::add_optics(app);
  lippmann::cli::add_render(app);
  lippmann::cli::add_reconstruct(app);
  lippmann::cli::add_export_scenes(app);
  lippmann::cli::add_track(app);
  lippmann::cli::add_synth(app);
  lippmann::cli::add_calibrate_stereo(app);
  lippmann::cli::add_devices(app);
  lippmann::cli::add_ctl(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (argc > 1 && argv[1][0] != '-' &&
        app.get_subcommands([&](const CLI::App* c) { return c->check_name(argv[1]); }).empty()) {
      std::cerr << "lippmann: unknown command '" << argv[1] << "'; run with --help for the list\n";
      return 2;
    }
    const int code = app.exit(e);  // prints help (code 0) or the usage error
    return code == 0 ? 0 : 2;
  } catch (const lippmann::formats::InputError& e) {
    std::cerr << "lippmann: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lippmann: failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  // Setting up the commands, or a handler above, failed: a message and 1, not std::terminate.
  std::cerr << "lippmann: failed: " << e.what() << "\n";
  return 1;
}
