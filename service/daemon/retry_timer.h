#pragma once
// A device's retry: the backoff (backoff.h) on a timer in the loop, whose
// expiry calls the owner's handler. One for the cameras, one for the panel.

#include <utility>

#include "service/daemon/backoff.h"
#include "service/daemon/event_loop.h"

namespace lippmann::daemon {

class RetryTimer {
 public:
  /// `on_due` runs on the loop when the delay has passed.
  RetryTimer(EventLoop& loop, EventLoop::Handler on_due) : watch_(loop.add_timer(timer_, std::move(on_due))) {}
  void set_limits(double initial_s, double max_s) { backoff_.set_limits(initial_s, max_s); }
  /// Opening failed again: the next attempt after a longer delay (returned).
  double after_failure() {
    const double s = backoff_.next_s();
    timer_.arm(s);
    return s;
  }
  /// A working device was lost: the next attempt after the initial delay.
  double after_loss() {
    backoff_.reset();
    return after_failure();
  }
  /// The device may be back (its uevent): retry soon. udevd, when it runs,
  /// sets the node's group a moment after the kernel's event.
  void soon() {
    constexpr double kSoon_s = 0.3;
    backoff_.reset();
    timer_.arm(kSoon_s);
  }
  /// The device works: no retry pending, the next failure starts afresh.
  void succeeded() {
    backoff_.reset();
    timer_.disarm();
  }

 private:
  Backoff backoff_{0.5, 10};
  Timer timer_;
  EventLoop::Watch watch_;  // after timer_: unwatched before the timer closes
};

}  // namespace lippmann::daemon
