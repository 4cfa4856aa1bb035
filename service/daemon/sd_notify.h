#pragma once
// The service manager's notification protocol (sd_notify(3)): datagrams like
// "READY=1", "WATCHDOG=1", "STATUS=..." sent to the AF_UNIX socket named by
// $NOTIFY_SOCKET ("@name" = abstract namespace). Without the variable every
// call is a no-op, so the daemon runs the same by hand and under systemd.

#include <cstdint>
#include <string>

#include "drivers/unique_fd.h"

namespace lippmann::daemon {

class Notifier {
 public:
  /// Reads NOTIFY_SOCKET and WATCHDOG_USEC (and WATCHDOG_PID, which must be
  /// this process when set) from the environment.
  Notifier();

  bool enabled() const { return fd_.valid(); }
  /// The watchdog period systemd asked for, 0 when none.
  std::uint64_t watchdog_usec() const { return watchdog_usec_; }

  /// Sends one datagram; false (and nothing else) when it could not.
  bool send(const std::string& text);

  void ready() { send("READY=1"); }
  void status(const std::string& text) { send("STATUS=" + text); }
  void stopping() { send("STOPPING=1"); }
  void reloading() { send("RELOADING=1"); }

  /// WATCHDOG=1, at most every watchdog_usec / 4 (rate-limited against now_ns).
  /// Called from the frame loop after a frame is presented, only then.
  void watchdog_kick(std::int64_t now_ns);

 private:
  drivers::UniqueFd fd_;
  std::string address_;
  std::uint64_t watchdog_usec_ = 0;
  std::int64_t last_kick_ns_ = -1;
};

}  // namespace lippmann::daemon
