#pragma once
// Reloads asked for in a storm are few: the first request reloads soon,
// those that follow within min_interval_s of a reload are one more reload
// at the interval's end (a storm of SIGHUPs costs one reload a second, not
// one each). The reload itself is the owner's.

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

  /// One request (a SIGHUP): a reload is scheduled unless one already is.
  void request();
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
  int waiting_ = 0;  // requests since the last reload
  std::int64_t last_reload_ns_ = 0;
  std::uint64_t reloads_ = 0, requests_ = 0;
};

}  // namespace lippmann::daemon
