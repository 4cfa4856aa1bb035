#pragma once
// The AF_UNIX address of the control socket, for the server that binds it
// and the client that connects to it.

#include <sys/un.h>

#include <filesystem>

namespace lippmann::daemon {

/// `path` as an AF_UNIX address. Throws std::runtime_error naming the path
/// when it does not fit (sun_path holds 107 bytes and the terminating NUL).
sockaddr_un socket_address(const std::filesystem::path& path);

/// The admin socket beside a control socket: the same directory, admin.sock
/// (mode 0600, for root and the daemon's user; control_socket.h).
std::filesystem::path admin_socket_beside(const std::filesystem::path& control_socket);

}  // namespace lippmann::daemon
