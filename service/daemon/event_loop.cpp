#include "service/daemon/event_loop.h"

#include <sys/timerfd.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <ctime>
#include <stdexcept>
#include <string>

namespace lippmann::daemon {

EventLoop::Watch& EventLoop::Watch::operator=(Watch&& o) noexcept {
  if (this != &o) {
    reset();
    loop_ = o.loop_;
    id_ = o.id_;
    o.loop_ = nullptr;
  }
  return *this;
}

void EventLoop::Watch::reset() {
  if (loop_) loop_->remove(id_);
  loop_ = nullptr;
}

void EventLoop::Watch::rearm() {
  if (loop_) loop_->rearm(id_);
}

EventLoop::EventLoop() : epoll_(::epoll_create1(EPOLL_CLOEXEC)) {
  if (!epoll_.valid()) throw std::runtime_error("cannot create the event loop's epoll descriptor");
}

EventLoop::Watch EventLoop::add_fd(int fd, Handler handler) {
  const std::uint64_t id = next_id_++;
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u64 = id;
  if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, fd, &ev) != 0)
    throw std::runtime_error("cannot watch descriptor " + std::to_string(fd) + " in the event loop");
  entries_[id] = {fd, std::make_shared<Handler>(std::move(handler))};
  return {this, id};
}

EventLoop::Watch EventLoop::add_timer(Timer& timer, Handler handler) {
  return add_fd(timer.fd(), [&timer, h = std::move(handler)] {
    if (timer.consume()) h();
  });
}

void EventLoop::add_after_batch(Handler hook) {
  after_batch_.push_back(std::move(hook));
}

void EventLoop::remove(std::uint64_t id) {
  const auto it = entries_.find(id);
  if (it == entries_.end()) return;
  ::epoll_ctl(epoll_.get(), EPOLL_CTL_DEL, it->second.fd, nullptr);
  entries_.erase(it);
}

void EventLoop::rearm(std::uint64_t id) {
  const auto it = entries_.find(id);
  if (it == entries_.end()) return;
  ::epoll_ctl(epoll_.get(), EPOLL_CTL_DEL, it->second.fd, nullptr);
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u64 = id;
  ::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, it->second.fd, &ev);
}

int EventLoop::run_once(int timeout_ms) {
  std::array<epoll_event, 16> events{};
  int n = ::epoll_wait(epoll_.get(), events.data(), int(events.size()), timeout_ms);
  if (n < 0 && errno != EINTR) throw std::runtime_error("epoll_wait failed");
  n = std::max(n, 0);
  for (int i = 0; i < n && !stopping_; ++i) {
    // Looked up at dispatch: a handler earlier in the batch may have removed it.
    const auto it = entries_.find(events[std::size_t(i)].data.u64);
    if (it == entries_.end()) continue;
    const std::shared_ptr<Handler> h = it->second.handler;
    (*h)();
  }
  for (const Handler& hook : after_batch_) {
    if (stopping_) break;
    hook();
  }
  return n;
}

void EventLoop::run() {
  while (!stopping_) run_once(1000);
}

Timer::Timer() : fd_(::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK)) {
  if (!fd_.valid()) throw std::runtime_error("cannot create a timerfd");
}

void Timer::arm(double first_s, double interval_s) {
  auto ts = [](double s) {
    timespec t{};
    t.tv_sec = time_t(s);
    t.tv_nsec = long((s - double(t.tv_sec)) * 1e9);
    if (s > 0 && t.tv_sec == 0 && t.tv_nsec == 0) t.tv_nsec = 1;
    return t;
  };
  itimerspec spec{};
  spec.it_value = ts(first_s);
  spec.it_interval = ts(interval_s);
  ::timerfd_settime(fd_.get(), 0, &spec, nullptr);
}

bool Timer::consume() {
  std::uint64_t expirations = 0;
  return ::read(fd_.get(), &expirations, sizeof expirations) > 0;
}

}  // namespace lippmann::daemon
