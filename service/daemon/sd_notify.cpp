#include "service/daemon/sd_notify.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace lippmann::daemon {

Notifier::Notifier() {
  const char* sock = std::getenv("NOTIFY_SOCKET");
  if (sock && *sock && (sock[0] == '/' || sock[0] == '@') && std::strlen(sock) < sizeof(sockaddr_un::sun_path)) {
    address_ = sock;
    fd_.reset(::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  }
  if (const char* w = std::getenv("WATCHDOG_USEC")) {
    const char* pid = std::getenv("WATCHDOG_PID");
    if (!pid || std::strtoll(pid, nullptr, 10) == ::getpid()) watchdog_usec_ = std::strtoull(w, nullptr, 10);
  }
}

bool Notifier::send(const std::string& text) {
  if (!fd_.valid()) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, address_.data(), address_.size());
  auto len = socklen_t(offsetof(sockaddr_un, sun_path) + address_.size());
  if (address_[0] == '@')
    addr.sun_path[0] = '\0';  // abstract namespace
  else
    len += 1;  // include the terminating NUL
  return ::sendto(fd_.get(), text.data(), text.size(), MSG_NOSIGNAL, reinterpret_cast<sockaddr*>(&addr), len) ==
         ssize_t(text.size());
}

void Notifier::watchdog_kick(std::int64_t now_ns) {
  if (watchdog_usec_ == 0 || !fd_.valid()) return;
  const std::int64_t period_ns = std::int64_t(watchdog_usec_) * 1000 / 4;
  if (last_kick_ns_ >= 0 && now_ns - last_kick_ns_ < period_ns) return;
  last_kick_ns_ = now_ns;
  send("WATCHDOG=1");
}

bool Notifier::widen_watchdog(std::uint64_t usec) {
  if (!ready_sent_ || watchdog_usec_ == 0 || usec <= watchdog_usec_ || widened_) return false;
  widened_ = send("WATCHDOG=1\nWATCHDOG_USEC=" + std::to_string(usec));
  return widened_;
}

void Notifier::restore_watchdog() {
  if (!widened_) return;
  widened_ = false;
  send("WATCHDOG_USEC=" + std::to_string(watchdog_usec_) + "\nWATCHDOG=1");
}

WatchdogLeash::~WatchdogLeash() {
  if (n_) n_->restore_watchdog();
}

}  // namespace lippmann::daemon
