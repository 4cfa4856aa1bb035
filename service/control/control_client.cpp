#include "service/control/control_client.h"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <stdexcept>

#include "common/errno_text.h"
#include "common/unique_fd.h"
#include "service/control/socket_address.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;

ControlReply control_request(const fs::path& socket_path, const std::string& request, double timeout_s) {
  common::UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!fd.valid()) throw std::runtime_error(socket_path.string() + ": socket: " + errno_text(errno));
  const sockaddr_un a = socket_address(socket_path);
  if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0)
    throw std::runtime_error(socket_path.string() + ": cannot connect (" + errno_text(errno) +
                             "): is lippmannd running, and are you in its group?");
  // One deadline for the whole exchange, however the reply is split.
  using clock = std::chrono::steady_clock;
  const clock::time_point deadline =
      clock::now() + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(timeout_s));
  auto wait_for = [&](short events) {
    for (;;) {
      const std::int64_t left_ms =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now()).count();
      if (left_ms <= 0)
        throw std::runtime_error(socket_path.string() + ": no reply within " + std::to_string(timeout_s) + " s");
      pollfd p{.fd = fd.get(), .events = events, .revents = 0};
      const int r = ::poll(&p, 1, int(std::min<std::int64_t>(left_ms, 60'000)));
      if (r > 0) return;
      if (r < 0 && errno != EINTR) throw std::runtime_error(socket_path.string() + ": poll: " + errno_text(errno));
    }
  };
  const std::string line = request + "\n";
  for (std::size_t sent = 0; sent < line.size();) {
    wait_for(POLLOUT);
    const ssize_t k = ::send(fd.get(), line.data() + sent, line.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (k < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (k <= 0) throw std::runtime_error(socket_path.string() + ": send: " + errno_text(errno));
    sent += std::size_t(k);
  }
  std::string all;
  std::array<char, 65536> buf{};
  for (;;) {
    wait_for(POLLIN);
    const ssize_t n = ::recv(fd.get(), buf.data(), buf.size(), MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n < 0) throw std::runtime_error(socket_path.string() + ": no reply: " + errno_text(errno));
    if (n == 0) break;
    all.append(buf.data(), std::size_t(n));
  }
  ControlReply r;
  const auto nl = all.find('\n');
  if (nl == std::string::npos) throw std::runtime_error(socket_path.string() + ": incomplete reply");
  r.json = all.substr(0, nl);
  r.payload = all.substr(nl + 1);
  return r;
}

nlohmann::json control_ask(const fs::path& socket_path, const std::string& request, double timeout_s,
                           std::string* payload) {
  ControlReply r = control_request(socket_path, request, timeout_s);
  nlohmann::json j = nlohmann::json::parse(r.json, nullptr, false);
  if (j.is_discarded()) throw std::runtime_error(socket_path.string() + ": not a JSON reply: " + r.json);
  if (!j.value("ok", false)) throw std::runtime_error(j.value("error", std::string("request refused")));
  if (payload) *payload = std::move(r.payload);
  return j;
}

}  // namespace lippmann::daemon
