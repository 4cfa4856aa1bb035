// lippmannd: the appliance daemon (docs/daemon.md).
//   lippmannd [--config FILE] [--simulate] [--output-dir DIR] [--max-frames N]
//   lippmannd [--config FILE] --reload [--socket PATH]   (the unit's ExecReload)
//   lippmannd [--config FILE] --print-config              (the configuration in effect, as TOML)
//   lippmannd --config-keys-markdown                      (docs/daemon.md's table of the keys)
//   lippmannd --control-verbs-markdown                    (docs/daemon.md's table of the control verbs)
//   lippmannd --version                                   (the version and what the build has: build_info.h)
//   lippmannd ctl [--socket PATH] VERB ...                (the control verbs, as `lippmann ctl`: ctl_cmd.h)
// Exit status: 0 clean stop, 2 bad configuration or usage, 1 run-time failure
// (--reload, ctl: 0 done, 1 refused or no daemon).

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>

#include "formats/errors.h"
#include "service/cli/ctl_cmd.h"
#include "service/control/control_client.h"
#include "service/daemon/build_info.h"
#include "service/daemon/command_router.h"
#include "service/daemon/config.h"
#include "service/daemon/config_schema.h"
#include "service/daemon/daemon.h"
#include "service/daemon/log.h"

namespace {

// `lippmannd --reload`: sends "reload" to the daemon's control socket
// (`socket`, else the one the configuration names, read leniently: a
// configuration that does not load may be what is being reloaded) and waits
// for the answer. 0 when the daemon reloaded, 1 when it
// refused (the reason on stderr, and so in the journal) or cannot be reached.
int ask_to_reload(const std::string& config, const std::string& socket) {
  using namespace lippmann::daemon;
  // Through admin.sock where this process may (systemctl reload runs this
  // as the daemon's user): a flood on control.sock does not hold it up.
  const std::filesystem::path path = preferred_socket(
      socket.empty()
          ? control_dir_of(config.empty() ? kDefaultConfigFile : std::filesystem::path(config)) / "control.sock"
          : std::filesystem::path(socket));
  try {
    // A reload reads the configuration and the scene library: allowed a while.
    const nlohmann::json j = control_ask(path, "reload", 60.0);
    std::cout << j.value("message", std::string("reloaded")) << "\n";
    return 0;
  } catch (const std::exception& e) {
    log_error(std::string("reload: ") + e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{"lippmannd: the Lippmann appliance daemon (cameras -> fingertip -> floating image)"};
  app.set_version_flag("--version", lippmann::daemon::build_summary());
  std::string config, output_dir;
  bool simulate = false;
  std::uint64_t max_frames = 0;
  app.add_option("--config", config, "configuration file (default /etc/lippmann/lippmann.toml when present)");
  app.add_flag("--simulate", simulate, "simulated cameras (synthetic hand) and headless output");
  app.add_option("--output-dir", output_dir, "where the headless output writes frames and status.json");
  app.add_option("--max-frames", max_frames, "stop cleanly after N presented frames");
  bool reload = false;
  std::string socket;
  app.add_flag("--reload", reload,
               "ask the running lippmannd to reload its configuration over its control socket and wait for the "
               "answer (the unit's ExecReload: needs nothing but this binary); exit 1 when it is refused");
  app.add_option("--socket", socket,
                 "with --reload: the control socket (default: [control] dir of the configuration, else "
                 "$RUNTIME_DIRECTORY, else /run/lippmann, + /control.sock)");
  bool print_config = false, config_keys_markdown = false, control_verbs_markdown = false;
  app.add_flag("--print-config", print_config,
               "print the configuration in effect (the defaults, the file, its drop-ins) as TOML, every key with "
               "its value, and exit; 2 when it is refused");
  app.add_flag("--config-keys-markdown", config_keys_markdown,
               "print the table of the configuration's keys that docs/daemon.md holds, and exit");
  app.add_flag("--control-verbs-markdown", control_verbs_markdown,
               "print the table of the control socket's verbs that docs/daemon.md holds, and exit");
  // `lippmannd ctl VERB`: a client of the running daemon, run by the verb's
  // callback while parsing (the image without lippmann-tools needs it).
  lippmann::cli::add_ctl(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const lippmann::formats::InputError& e) {
    lippmann::daemon::log_error(std::string("ctl: ") + e.what());
    return 2;
  } catch (const std::exception& e) {
    lippmann::daemon::log_error(std::string("ctl: ") + e.what());
    return 1;
  }
  using namespace lippmann;
  if (app.got_subcommand("ctl")) return 0;
  if (reload) return ask_to_reload(config, socket);
  if (config_keys_markdown) {
    std::cout << daemon::config_keys_markdown();
    return 0;
  }
  if (control_verbs_markdown) {
    std::cout << daemon::control_verbs_markdown();
    return 0;
  }
  try {
    if (print_config) {
      // As the daemon reads it: the default file only when it is there.
      std::cout << daemon::print_config(
          daemon::load_config(config.empty() ? daemon::kDefaultConfigFile : config, !config.empty()));
      return 0;
    }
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
