#pragma once
// The service manager's notification protocol (sd_notify(3)): datagrams like
// "READY=1", "WATCHDOG=1", "STATUS=..." sent to the AF_UNIX socket named by
// $NOTIFY_SOCKET ("@name" = abstract namespace). Without the variable every
// call is a no-op, so the daemon runs the same by hand and under systemd.

#include <cstdint>
#include <string>

#include "common/unique_fd.h"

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

  void ready() { ready_sent_ = send("READY=1") || ready_sent_; }
  void status(const std::string& text) { send("STATUS=" + text); }
  void stopping() { send("STOPPING=1"); }
  void reloading() { send("RELOADING=1"); }

  /// WATCHDOG=1, at most every watchdog_usec / 4 (rate-limited against now_ns).
  /// Called from the frame loop after a frame is presented, only then.
  void watchdog_kick(std::int64_t now_ns);

  /// A step on the loop known to be long (the GPU renderer's build: texture
  /// uploads, a program compile, seconds under llvmpipe on a slow CPU) may
  /// outlast the watchdog: while it runs the period is widened to `usec`
  /// (WATCHDOG_USEC=, systemd 236 and later), then set back. The loop stays
  /// supervised on a longer leash. Only once READY=1 was sent (the watchdog
  /// runs from then on) and only to widen; false when nothing was sent.
  bool widen_watchdog(std::uint64_t usec);
  /// Back to the period systemd asked for, with a kick (the step just ended).
  void restore_watchdog();

 private:
  common::UniqueFd fd_;
  std::string address_;
  std::uint64_t watchdog_usec_ = 0;
  std::int64_t last_kick_ns_ = -1;
  bool ready_sent_ = false;
  bool widened_ = false;
};

/// widen_watchdog for a scope (a null notifier: nothing).
class WatchdogLeash {
 public:
  WatchdogLeash(Notifier* n, std::uint64_t usec) : n_(n && n->widen_watchdog(usec) ? n : nullptr) {}
  ~WatchdogLeash();
  WatchdogLeash(const WatchdogLeash&) = delete;
  WatchdogLeash& operator=(const WatchdogLeash&) = delete;

 private:
  Notifier* n_;
};

}  // namespace lippmann::daemon
