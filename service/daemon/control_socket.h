#pragma once
// The control socket: RUNTIME_DIR/control.sock (AF_UNIX stream, mode 0660, so
// only the service's user and group may talk to it). One request line per
// connection ("status", "next-scene", "recalibrate", "screenshot"), one JSON
// line back, for "screenshot" followed by png_bytes of PNG data; then the
// daemon closes the connection. Requests are served on the event loop's thread.

#include <filesystem>
#include <functional>
#include <string>

#include "drivers/unique_fd.h"

namespace lippmann::daemon {

struct ControlReply {
  std::string json;     ///< one line, no newline
  std::string payload;  ///< raw bytes after the line (screenshot PNG), may be empty
};

class ControlServer {
 public:
  using Handler = std::function<ControlReply(const std::string& request)>;

  /// Binds `socket_path` (a stale socket file is replaced), mode 0660.
  /// Throws std::runtime_error naming the path.
  ControlServer(std::filesystem::path socket_path, Handler handler);
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  int poll_fd() const { return listen_.get(); }
  const std::filesystem::path& path() const { return path_; }

  /// Accepts and serves every waiting client. A client gets 200 ms to send
  /// its line and 2 s to take the reply, so a stuck client cannot stall the
  /// loop for long.
  void serve_ready();

 private:
  void serve(int client);

  std::filesystem::path path_;
  Handler handler_;
  drivers::UniqueFd listen_;
};

/// Client side (lippmann ctl): sends `request`, returns the reply (JSON line
/// and payload). Throws std::runtime_error naming the socket on failure.
ControlReply control_request(const std::filesystem::path& socket_path, const std::string& request,
                             double timeout_s = 5.0);

}  // namespace lippmann::daemon
