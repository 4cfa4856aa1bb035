#include "service/daemon/event_loop.h"

#include <sys/timerfd.h>
#include <unistd.h>

#include <cerrno>
#include <ctime>
#include <stdexcept>

namespace lippmann::daemon {

EventLoop::EventLoop() : epoll_(::epoll_create1(EPOLL_CLOEXEC)) {
  if (!epoll_.valid()) throw std::runtime_error("cannot create the event loop's epoll descriptor");
}

void EventLoop::watch(int fd, std::uint64_t tag) {
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u64 = tag;
  ::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, fd, &ev);
}

void EventLoop::unwatch(int fd) {
  ::epoll_ctl(epoll_.get(), EPOLL_CTL_DEL, fd, nullptr);
}

int EventLoop::wait(std::span<epoll_event> events, int timeout_ms) {
  const int n = ::epoll_wait(epoll_.get(), events.data(), int(events.size()), timeout_ms);
  if (n < 0 && errno != EINTR) throw std::runtime_error("epoll_wait failed");
  return n < 0 ? 0 : n;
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
