#pragma once
// The daemon's event loop primitives: an epoll set whose entries carry a tag
// (what the daemon dispatches on), and one-shot or periodic timers on
// timerfd. The parts that own descriptors (cameras, output) register them
// here; the daemon's run() waits and dispatches.

#include <sys/epoll.h>

#include <cstdint>
#include <span>

#include "drivers/unique_fd.h"

namespace lippmann::daemon {

class EventLoop {
 public:
  /// Throws std::runtime_error when epoll cannot be created.
  EventLoop();
  void watch(int fd, std::uint64_t tag);
  void unwatch(int fd);
  /// Waits up to timeout_ms; returns how many of `events` were filled (0 on EINTR).
  int wait(std::span<epoll_event> events, int timeout_ms);

 private:
  drivers::UniqueFd epoll_;
};

/// A CLOCK_MONOTONIC timerfd.
class Timer {
 public:
  /// Throws std::runtime_error when the timerfd cannot be created.
  Timer();
  int fd() const { return fd_.get(); }
  /// First expiry after first_s, then every interval_s (0: once). first_s 0 disarms.
  void arm(double first_s, double interval_s = 0);
  void disarm() { arm(0, 0); }
  /// Reads the expiry count: true when the timer had expired (the fd was readable).
  bool consume();

 private:
  drivers::UniqueFd fd_;
};

}  // namespace lippmann::daemon
