// lippmannd: the appliance daemon (docs/daemon.md).
//   lippmannd [--config FILE] [--simulate] [--output-dir DIR] [--max-frames N]
// Exit status: 0 clean stop, 2 bad configuration or usage, 1 run-time failure.

#include <CLI/CLI.hpp>
#include <iostream>

#include "formats/errors.h"
#include "service/daemon/daemon.h"
#include "service/daemon/log.h"

int main(int argc, char** argv) try {
  CLI::App app{"lippmannd: the Lippmann appliance daemon (cameras -> fingertip -> floating image)"};
  std::string config, output_dir;
  bool simulate = false;
  std::uint64_t max_frames = 0;
  app.add_option("--config", config, "configuration file (default /etc/lippmann/lippmann.toml when present)");
  app.add_flag("--simulate", simulate, "simulated cameras (synthetic hand) and headless output");
  app.add_option("--output-dir", output_dir, "where the headless output writes frames and status.json");
  app.add_option("--max-frames", max_frames, "stop cleanly after N presented frames");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  using namespace lippmann;
  try {
    daemon::DaemonOptions o;
    if (!config.empty()) o.config_file = config;
    o.simulate = simulate;
    if (!output_dir.empty()) o.output_dir = output_dir;
    o.max_frames = max_frames;
    daemon::Daemon d(o);
    return d.run();
  } catch (const formats::InputError& e) {
    daemon::log_error(e.what());
    return 2;
  } catch (const std::exception& e) {
    daemon::log_error(e.what());
    return 1;
  }
} catch (const std::exception& e) {
  // Setting up the options, or a handler above, failed: logged and 1, not std::terminate.
  lippmann::daemon::log_error(e.what());
  return 1;
}
