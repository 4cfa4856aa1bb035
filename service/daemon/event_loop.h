#pragma once
// The daemon's event loop, after libcamera's EventDispatcher: an epoll set in
// which each part registers its own descriptors with the handler that serves
// them (add_fd, add_timer), and hooks that run once after every batch of
// events (add_after_batch: a poll that serves both cameras of one wake-up
// together, the state derived from the facts). Nothing central knows which
// descriptors exist or what they mean. Timers are CLOCK_MONOTONIC timerfds.

#include <sys/epoll.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "common/unique_fd.h"

namespace lippmann::daemon {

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
  common::UniqueFd fd_;
};

class EventLoop {
 public:
  using Handler = std::function<void()>;

  /// A registration: the descriptor stays watched while this lives (it is
  /// removed from the loop when destroyed or reset). Movable, not copyable.
  class Watch {
   public:
    Watch() = default;
    ~Watch() { reset(); }
    Watch(Watch&& o) noexcept : loop_(o.loop_), id_(o.id_) { o.loop_ = nullptr; }
    Watch& operator=(Watch&& o) noexcept;
    Watch(const Watch&) = delete;
    Watch& operator=(const Watch&) = delete;
    /// Stops watching (the handler is never called again, even for an event
    /// of the batch being dispatched).
    void reset();
    bool active() const { return loop_ != nullptr; }
    /// Removes the descriptor from the epoll set and adds it again: some
    /// drivers (v4l2loopback 0.12) add their wait queue to a poll table only
    /// while nothing is readable, so a descriptor added while a frame was
    /// waiting is never woken again; added again right after a drain it is.
    void rearm();

   private:
    friend class EventLoop;
    Watch(EventLoop* loop, std::uint64_t id) : loop_(loop), id_(id) {}
    EventLoop* loop_ = nullptr;
    std::uint64_t id_ = 0;
  };

  /// Throws std::runtime_error when epoll cannot be created.
  EventLoop();
  EventLoop(const EventLoop&) = delete;
  EventLoop& operator=(const EventLoop&) = delete;

  /// `handler` runs on the loop thread whenever `fd` is readable.
  [[nodiscard]] Watch add_fd(int fd, Handler handler);
  /// `handler` runs when `timer` expires (its expiry already consumed).
  [[nodiscard]] Watch add_timer(Timer& timer, Handler handler);
  /// `hook` runs after every batch of events, in the order added (for the
  /// loop's lifetime).
  void add_after_batch(Handler hook);

  /// Waits up to timeout_ms for events, runs their handlers, then the
  /// after-batch hooks. Returns the number of events handled.
  int run_once(int timeout_ms);
  /// run_once until stop().
  void run();
  /// Ends run() after the current handler returns.
  void stop() { stopping_ = true; }
  bool stopping() const { return stopping_; }

 private:
  struct Entry {
    int fd = -1;
    std::shared_ptr<Handler> handler;  // shared: a handler may drop its own Watch
  };
  void remove(std::uint64_t id);
  void rearm(std::uint64_t id);

  common::UniqueFd epoll_;
  std::map<std::uint64_t, Entry> entries_;
  std::vector<Handler> after_batch_;
  std::uint64_t next_id_ = 1;
  bool stopping_ = false;
};

}  // namespace lippmann::daemon
