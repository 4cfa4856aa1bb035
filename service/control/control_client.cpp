#include "service/control/control_client.h"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <stdexcept>
#include <thread>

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
  // The daemon may answer before it has read everything (a request over its
  // size limit, `busy`) and close: a send that then fails with EPIPE or
  // ECONNRESET is not the end, the answer may be waiting to be read.
  int send_error = 0;
  for (std::size_t sent = 0; sent < line.size();) {
    wait_for(POLLOUT);
    const ssize_t k = ::send(fd.get(), line.data() + sent, line.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (k < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (k < 0 && (errno == EPIPE || errno == ECONNRESET)) {
      send_error = errno;
      break;
    }
    if (k <= 0) throw std::runtime_error(socket_path.string() + ": send: " + errno_text(errno));
    sent += std::size_t(k);
  }
  std::string all;
  std::array<char, 65536> buf{};
  for (;;) {
    wait_for(POLLIN);
    const ssize_t n = ::recv(fd.get(), buf.data(), buf.size(), MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    // A reset after a complete reply line loses nothing a reply without a
    // payload carries: the line is the answer (a payload is checked by its
    // announced size, screenshot's png_bytes).
    if (n < 0 && errno == ECONNRESET && all.find('\n') != std::string::npos) break;
    if (n < 0)
      throw std::runtime_error(socket_path.string() +
                               ": no reply: " + errno_text(send_error != 0 && all.empty() ? send_error : errno));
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

fs::path preferred_socket(const fs::path& socket_path) {
  if (socket_path.filename() != "control.sock") return socket_path;
  const fs::path admin = admin_socket_beside(socket_path);
  return ::access(admin.c_str(), R_OK | W_OK) == 0 ? admin : socket_path;
}

nlohmann::json control_ask(const fs::path& socket_path, const std::string& request, double timeout_s,
                           std::string* payload) {
  using clock = std::chrono::steady_clock;
  const clock::time_point deadline =
      clock::now() + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(timeout_s));
  std::string asked = request;
  for (;;) {
    const double left_s = std::chrono::duration<double>(deadline - clock::now()).count();
    if (left_s <= 0)
      throw std::runtime_error(socket_path.string() + ": no reply within " + std::to_string(timeout_s) + " s");
    ControlReply r = control_request(socket_path, asked, left_s);
    nlohmann::json j = nlohmann::json::parse(r.json, nullptr, false);
    if (j.is_discarded()) throw std::runtime_error(socket_path.string() + ": not a JSON reply: " + r.json);
    const std::string error = j.value("error", std::string("request refused"));
    if (j.value("ok", false)) {
      if (payload) *payload = std::move(r.payload);
      return j;
    }
    // Rate limited (control_protocol.h, retry_reply): asked again after the
    // wait it names, with the request it gives, while the deadline allows.
    const auto wait = j.find("retry_after_ms");
    if (wait == j.end() || !wait->is_number() || !(wait->get<double>() >= 0)) throw std::runtime_error(error);
    const double wait_s = std::min(wait->get<double>(), 10'000.0) * 1e-3;
    if (wait_s >= std::chrono::duration<double>(deadline - clock::now()).count())
      throw std::runtime_error(error + " (no time left to retry)");
    asked = j.value("retry", asked);
    std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
  }
}

}  // namespace lippmann::daemon
