#pragma once
// The service manager's end of sd_notify(3) for the tests: a datagram socket
// the test binds and names in NOTIFY_SOCKET, and what arrived on it.

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace lippmann::daemon::test {

class NotifySink {
 public:
  explicit NotifySink(const std::filesystem::path& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    EXPECT_LT(std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str()), int(sizeof a.sun_path)) << path;
    ::unlink(path.c_str());
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~NotifySink() { ::close(fd_); }
  /// Messages received within timeout_s, each with its arrival time.
  std::vector<std::pair<double, std::string>> collect(double timeout_s) const {
    std::vector<std::pair<double, std::string>> out;
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      const double left = timeout_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (left <= 0) break;
      timeval tv{long(left), long((left - double(long(left))) * 1e6)};
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
      char buf[1024];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      out.emplace_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                       std::string(buf, std::size_t(n)));
    }
    return out;
  }

 private:
  std::filesystem::path path_;
  int fd_;
};

inline int count(const std::vector<std::pair<double, std::string>>& m, const std::string& what) {
  int n = 0;
  for (const auto& x : m) n += x.second == what;
  return n;
}

/// The longest time between two WATCHDOG=1 among notifications (s).
inline double longest_kick_gap(const std::vector<std::pair<double, std::string>>& m) {
  double last = -1, worst = 0;
  for (const auto& [t, what] : m) {
    if (what != "WATCHDOG=1") continue;
    if (last >= 0) worst = std::max(worst, t - last);
    last = t;
  }
  return worst;
}

/// How many gaps between two WATCHDOG=1 are longer than `bound_s`.
inline int kick_gaps_over(const std::vector<std::pair<double, std::string>>& m, double bound_s) {
  double last = -1;
  int n = 0;
  for (const auto& [t, what] : m) {
    if (what != "WATCHDOG=1") continue;
    if (last >= 0 && t - last > bound_s) ++n;
    last = t;
  }
  return n;
}

}  // namespace lippmann::daemon::test
