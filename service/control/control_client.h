#pragma once
// The client side of the control socket (lippmann ctl, lippmannd --reload,
// the daemon's tests): one request line to RUNTIME_DIR/control.sock, the
// reply back (control_protocol.h). Blocking, with one deadline for the whole
// exchange; links nothing of the daemon.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "service/control/control_protocol.h"

namespace lippmann::daemon {

/// Sends `request` (no newline), returns the reply (JSON line
/// and payload). Throws std::runtime_error naming the socket on failure.
ControlReply control_request(const std::filesystem::path& socket_path, const std::string& request,
                             double timeout_s = 5.0);

/// The socket a client should ask through: for a path named control.sock,
/// the admin.sock beside it when this process may connect to it (root, the
/// daemon's user: the kernel's own check, access(2)), else `socket_path`
/// itself. The admin socket has its own backlog, which a group member's
/// connection flood on control.sock does not reach.
std::filesystem::path preferred_socket(const std::filesystem::path& socket_path);

/// control_request with its JSON line parsed (lippmann ctl, lippmannd
/// --reload): the reply when its "ok" is true. Throws std::runtime_error with
/// the daemon's "error" when it refused, naming the socket when the reply is
/// not JSON. `payload`, when given, receives the bytes after the line.
nlohmann::json control_ask(const std::filesystem::path& socket_path, const std::string& request, double timeout_s = 5.0,
                           std::string* payload = nullptr);

}  // namespace lippmann::daemon
