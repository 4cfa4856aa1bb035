#include "service/control/socket_address.h"

#include <sys/socket.h>

#include <cstring>
#include <stdexcept>
#include <string>

namespace lippmann::daemon {

sockaddr_un socket_address(const std::filesystem::path& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  const std::string s = path.string();
  if (s.size() >= sizeof a.sun_path) throw std::runtime_error(s + ": socket path too long");
  std::memcpy(a.sun_path, s.c_str(), s.size() + 1);
  return a;
}

std::filesystem::path admin_socket_beside(const std::filesystem::path& control_socket) {
  return control_socket.parent_path() / "admin.sock";
}

}  // namespace lippmann::daemon
