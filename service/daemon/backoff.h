#pragma once
// How long to wait before trying a missing device again: the first retry
// after `initial_s`, each further one twice as long, never more than `max_s`.
// Success resets it. One rule for the cameras and the panel.

#include <algorithm>

namespace lippmann::daemon {

class Backoff {
 public:
  Backoff(double initial_s, double max_s) : initial_s_(initial_s), max_s_(max_s) {}

  /// The delay before the next attempt, after one more failure.
  double next_s() {
    delay_s_ = delay_s_ <= 0 ? initial_s_ : std::min(max_s_, delay_s_ * 2);
    return delay_s_;
  }
  /// The device works (or came back): the next failure starts from initial_s.
  void reset() { delay_s_ = 0; }
  /// The delay last returned by next_s() (0 after a reset).
  double current_s() const { return delay_s_; }
  /// New limits (a reload); the current delay is kept within them.
  void set_limits(double initial_s, double max_s) {
    initial_s_ = initial_s;
    max_s_ = max_s;
    if (delay_s_ > 0) delay_s_ = std::clamp(delay_s_, initial_s_, max_s_);
  }

 private:
  double initial_s_, max_s_;
  double delay_s_ = 0;
};

}  // namespace lippmann::daemon
