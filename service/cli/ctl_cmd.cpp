// lippmann ctl status|reload|next-scene|recalibrate|align ...|screenshot FILE: talks to a
// running lippmannd over its control socket (docs/daemon.md). The same verbs
// are `lippmannd ctl ...`: a board image without lippmann-tools (the arm64
// one, docs/arm64.md) has them too.

#include "service/cli/ctl_cmd.h"

#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "formats/calibration_file.h"
#include "service/control/control_client.h"

namespace lippmann::cli {

namespace {

std::string default_socket() {
  // NOLINTNEXTLINE(concurrency-mt-unsafe): the tool is one thread and nothing here sets the environment
  if (const char* s = std::getenv("LIPPMANN_CONTROL_SOCKET"); s && *s) return s;
  return "/run/lippmann/control.sock";
}

nlohmann::json ask(const std::string& socket, const std::string& request, std::string* payload = nullptr) {
  // Root and the daemon's user ask through admin.sock when it is there.
  return daemon::control_ask(daemon::preferred_socket(socket), request, 5.0, payload);
}

}  // namespace

void add_ctl(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "ctl", "Control a running lippmannd (status, reload, next-scene, recalibrate, align, screenshot)");
  auto socket = std::make_shared<std::string>(default_socket());
  cmd->add_option("--socket", *socket,
                  "control socket (default $LIPPMANN_CONTROL_SOCKET or /run/lippmann/control.sock; root and the "
                  "daemon's user go through the admin.sock beside a control.sock)");
  cmd->require_subcommand(1);

  cmd->add_subcommand("status", "Print the daemon's status as JSON")->callback([socket] {
    std::cout << ask(*socket, "status").dump(2) << "\n";
  });
  cmd->add_subcommand("reload", "Reload the configuration and wait for the answer (as systemctl reload does)")
      ->callback([socket] { std::cout << ask(*socket, "reload").value("message", "") << "\n"; });
  cmd->add_subcommand("next-scene", "Show the next scene (as the button does)")->callback([socket] {
    std::cout << ask(*socket, "next-scene").value("message", "") << "\n";
  });
  cmd->add_subcommand("recalibrate", "Start the guided calibration (as the button does)")->callback([socket] {
    std::cout << ask(*socket, "recalibrate").value("message", "") << "\n";
  });
  // Everything after `align` is the request's argument, negative numbers
  // included ("-0.02" is a value, not an option).
  auto* align = cmd->add_subcommand("align",
                                    "Align mode (docs/alignment.md): [on|off|save|reset|QUANTITY +V|-V|= V], QUANTITY "
                                    "rotation (deg), pitch-x, pitch-y, pitch (px), offset-x, offset-y (mm)");
  align->prefix_command();
  align->callback([socket, align] {
    std::string request = "align";
    for (const std::string& w : align->remaining()) request.append(" ").append(w);
    std::cout << ask(*socket, request).value("message", "") << "\n";
  });
  auto* shot = cmd->add_subcommand("screenshot", "Write what the panel shows now as PNG");
  auto file = std::make_shared<std::string>();
  shot->add_option("FILE", *file, "PNG file to write")->required();
  shot->callback([socket, file] {
    std::string png;
    const nlohmann::json j = ask(*socket, "screenshot", &png);
    if (png.size() != j.value("png_bytes", std::size_t(0)))
      throw std::runtime_error(*socket + ": screenshot truncated (" + std::to_string(png.size()) + " bytes)");
    // The tool may run as root in a directory others can write: a temporary
    // created exclusively beside FILE, renamed over it; FILE, when it exists,
    // must be a regular file (a link, a device node or a FIFO is refused and
    // left as it is), and a missing directory is an error, not created.
    formats::write_file_atomically(*file, png, formats::MissingDirectory::refuse);
    std::cout << "wrote " << *file << " (frame " << j.value("frame", 0) << ")\n";
  });
}

}  // namespace lippmann::cli
