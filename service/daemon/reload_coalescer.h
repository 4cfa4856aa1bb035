#pragma once
// Reloads asked for in a storm are few: the first request reloads soon,
// those that follow within min_interval_s of a reload are one more reload
// at the interval's end (a storm of SIGHUPs or reload verbs costs one reload
// a second, not one each). The reload itself is the owner's. SIGHUP and the
// control socket's reload verb go through the same coalescer: the verb
// reloads at once when it is due() and is otherwise answered with a retry
// (Daemon's reload verb, docs/hardening.md).

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "service/daemon/event_loop.h"

namespace lippmann::daemon {

class ReloadCoalescer {
 public:
  /// `reload(why)` reloads (on the loop thread); `why` says what asked for it.
  ReloadCoalescer(EventLoop& loop, std::function<void(const std::string& why)> reload, double min_interval_s = 1.0);

  /// One request (`source`: "SIGHUP", "the reload verb"): a reload is
  /// scheduled unless one already is.
  void request(const std::string& source = "SIGHUP");
  /// Whether a reload now keeps to min_interval_s (none ran within it).
  bool due() const { return wait_s() <= 0; }
  /// How long until a reload is due (0: now).
  double wait_s() const;
  /// A reload at once (the reload verb, answered when it is done), counted
  /// as the last reload for the requests that follow.
  void reload_now(const std::string& why);

  /// How long a request made at `now_ns` waits, when the last reload was at
  /// `last_reload_ns` (0: never): at least 10 ms, so that requests arriving
  /// together are one.
  static double delay_s(std::int64_t now_ns, std::int64_t last_reload_ns, double min_interval_s);

  std::uint64_t reloads() const { return reloads_; }
  /// {"reloads", "requests", "pending"} for the status document.
  nlohmann::json report() const;

 private:
  void on_timer();

  std::function<void(const std::string&)> reload_;
  double min_interval_s_;
  Timer timer_;
  EventLoop::Watch watch_;
  bool scheduled_ = false;
  int waiting_ = 0;      // requests since the last reload
  std::string sources_;  // what asked for them, comma separated
  std::int64_t last_reload_ns_ = 0;
  std::uint64_t reloads_ = 0, requests_ = 0;
};

}  // namespace lippmann::daemon
