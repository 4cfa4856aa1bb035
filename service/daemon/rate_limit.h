#pragma once
// A control verb that starts work runs at most once per interval: a request
// sooner than that is refused with how long to wait (a retry_reply, which
// `lippmann ctl` retries by itself), so a client looping on next-scene or
// recalibrate costs the frame loop one scene load or calibration start per
// interval, not one per request (issue 26, docs/hardening.md). One rule for
// those verbs; the reload verb has the coalescer it shares with SIGHUP.

#include <algorithm>
#include <cstdint>

namespace lippmann::daemon {

class RateLimit {
 public:
  explicit RateLimit(double min_interval_s) : min_interval_s_(min_interval_s) {}

  /// 0 when the work may start at `now_ns` (it is then counted as started),
  /// else the seconds until it may (the request is counted as refused).
  double take(std::int64_t now_ns) {
    const double wait = last_ns_ == 0 ? 0.0 : std::max(0.0, min_interval_s_ - double(now_ns - last_ns_) * 1e-9);
    if (wait > 0) {
      ++refused_;
      return wait;
    }
    last_ns_ = now_ns;
    return 0;
  }
  std::uint64_t refused() const { return refused_; }

 private:
  double min_interval_s_;
  std::int64_t last_ns_ = 0;
  std::uint64_t refused_ = 0;
};

}  // namespace lippmann::daemon
