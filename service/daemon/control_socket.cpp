#include "service/daemon/control_socket.h"

#include <fcntl.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/timerfd.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "common/clock.h"
#include "common/errno_text.h"
#include "service/control/socket_address.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;

namespace {

std::int64_t to_ns(double s) {
  return std::int64_t(s * 1e9);
}

void epoll_set(int epoll, int op, int fd, std::uint32_t events) {
  epoll_event ev{};
  ev.events = events;
  ev.data.fd = fd;
  ::epoll_ctl(epoll, op, fd, &ev);
}

// Reads and drops what the client sent and the server will not read (bytes
// after the request line, the rest of a request over the size limit) before
// the descriptor is closed: a Unix socket closed with unread data resets the
// peer (ECONNRESET), and the client could lose the reply already sent.
// Bounded: a client still sending is not waited for.
void drain(int fd) {
  static_cast<void>(::shutdown(fd, SHUT_WR));
  std::array<char, 4096> sink{};
  for (int i = 0; i < 16; ++i)
    if (::recv(fd, sink.data(), sink.size(), MSG_DONTWAIT) <= 0) break;
}

}  // namespace

std::string slot_refusal(const PeerCredentials& peer, bool privileged, const std::vector<PeerCredentials>& open,
                         const std::vector<bool>& open_privileged, const ControlLimits& limits) {
  if (open.size() >= limits.max_clients) return "busy: " + std::to_string(limits.max_clients) + " connections open";
  std::size_t same_pid = 0, same_uid = 0, unprivileged = 0;
  for (std::size_t i = 0; i < open.size(); ++i) {
    same_pid += open[i].pid == peer.pid ? 1 : 0;
    same_uid += open[i].uid == peer.uid ? 1 : 0;
    unprivileged += i < open_privileged.size() && open_privileged[i] ? 0 : 1;
  }
  const std::string share = std::to_string(limits.max_per_peer);
  if (same_pid >= limits.max_per_peer) return "busy: this process holds " + share + " connections, its share";
  if (privileged) return {};
  if (same_uid >= limits.max_per_peer) return "busy: this user holds " + share + " connections, its share";
  const std::size_t pool = limits.max_clients - std::min(limits.max_clients, limits.reserved_slots);
  if (unprivileged >= pool)
    return "busy: " + std::to_string(pool) + " connections open (the other " +
           std::to_string(limits.max_clients - pool) + " are kept for root and the daemon's user)";
  return {};
}

ControlServer::ControlServer(fs::path socket_path, Handler handler, ControlLimits limits, fs::path admin_path)
    : handler_(std::move(handler)), limits_(limits) {
  epoll_.reset(::epoll_create1(EPOLL_CLOEXEC));
  timer_.reset(::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK));
  if (!epoll_.valid() || !timer_.valid())
    throw std::runtime_error(socket_path.string() + ": epoll/timerfd: " + errno_text(errno));
  epoll_set(epoll_.get(), EPOLL_CTL_ADD, timer_.get(), EPOLLIN);
  listeners_.reserve(2);
  listen_on(std::move(socket_path), false);
  if (admin_path.empty()) return;
  try {
    listen_on(std::move(admin_path), true);
  } catch (const std::exception& e) {
    admin_error_ = e.what();  // control.sock serves alone; the caller says so
  }
}

void ControlServer::listen_on(fs::path path, bool admin) {
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  ::unlink(path.c_str());  // a socket left by a killed predecessor
  Listener l{.path = std::move(path),
             .fd = {},
             .admin = admin,
             .tokens = limits_.accept_burst,
             .tokens_ns = common::monotonic_now_ns(),
             .accepting = true};
  l.fd.reset(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!l.fd.valid()) throw std::runtime_error(l.path.string() + ": socket: " + errno_text(errno));
  const sockaddr_un a = socket_address(l.path);
  // Created with its mode from the start (umask), not chmod'ed afterwards:
  // no window in which others could connect.
  const mode_t old = ::umask(admin ? 0177 : 0117);
  const int rc = ::bind(l.fd.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a);
  ::umask(old);
  if (rc != 0) throw std::runtime_error(l.path.string() + ": bind: " + errno_text(errno));
  if (::listen(l.fd.get(), 64) != 0) {
    ::unlink(l.path.c_str());
    throw std::runtime_error(l.path.string() + ": listen: " + errno_text(errno));
  }
  epoll_set(epoll_.get(), EPOLL_CTL_ADD, l.fd.get(), EPOLLIN);
  listeners_.push_back(std::move(l));
}

bool ControlServer::may_accept(Listener& l, std::int64_t now) const {
  l.tokens = std::min(limits_.accept_burst, l.tokens + double(now - l.tokens_ns) * 1e-9 * limits_.max_accepts_per_s);
  l.tokens_ns = now;
  return l.tokens >= 1.0;
}

void ControlServer::set_accepting(Listener& l, bool on) {
  if (on == l.accepting) return;
  // Out of the set while paused: a level-triggered listening socket with a
  // backlog would wake the loop again and again.
  epoll_set(epoll_.get(), on ? EPOLL_CTL_ADD : EPOLL_CTL_DEL, l.fd.get(), EPOLLIN);
  l.accepting = on;
  if (!on) ++counters_.throttled;
}

ControlServer::~ControlServer() {
  for (const Listener& l : listeners_) ::unlink(l.path.c_str());
}

void ControlServer::serve_ready() {
  std::array<epoll_event, 32> events{};
  const int n = ::epoll_wait(epoll_.get(), events.data(), int(events.size()), 0);
  const std::int64_t now = common::monotonic_now_ns();
  for (int i = 0; i < n; ++i) {
    const int fd = events[std::size_t(i)].data.fd;
    const std::uint32_t what = events[std::size_t(i)].events;
    if (const auto l =
            std::find_if(listeners_.begin(), listeners_.end(), [fd](const Listener& x) { return x.fd.get() == fd; });
        l != listeners_.end()) {
      accept_all(*l, now);
      continue;
    }
    if (fd == timer_.get()) {
      std::uint64_t expirations = 0;
      static_cast<void>(::read(fd, &expirations, sizeof expirations));
      continue;
    }
    const auto it = clients_.find(fd);
    if (it == clients_.end()) continue;
    Client& c = it->second;
    bool alive = true;
    if (!c.replying && (what & (EPOLLIN | EPOLLHUP | EPOLLERR))) alive = on_readable(c, now);
    if (alive && c.replying && (what & (EPOLLOUT | EPOLLHUP | EPOLLERR))) alive = on_writable(c);
    if (!alive) {
      drain(fd);
      clients_.erase(it);  // closes the descriptor, which leaves the epoll set
    }
  }
  drop_expired(now);
  for (Listener& l : listeners_) {
    if (!l.accepting && may_accept(l, now)) {
      set_accepting(l, true);
      accept_all(l, now);
    }
  }
  arm_deadline_timer();
}

void ControlServer::accept_all(Listener& l, std::int64_t now) {
  for (;;) {
    if (!may_accept(l, now)) {
      set_accepting(l, false);  // the rest wait in the backlog until the budget refills
      return;
    }
    const int fd = ::accept4(l.fd.get(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return;  // EAGAIN: nobody else waiting (or out of descriptors: the next wake-up retries)
    common::UniqueFd client(fd);
    l.tokens -= 1.0;
    ucred cred{};
    socklen_t len = sizeof cred;
    PeerCredentials peer;
    if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) == 0) peer = {.pid = cred.pid, .uid = cred.uid};
    const bool privileged = peer.uid == 0 || peer.uid == ::geteuid();
    std::vector<PeerCredentials> open;
    std::vector<bool> open_privileged;
    open.reserve(clients_.size());
    open_privileged.reserve(clients_.size());
    for (const auto& [other_fd, other] : clients_) {
      open.push_back(other.peer);
      open_privileged.push_back(other.privileged);
    }
    std::string refusal = l.admin && !privileged
                              ? "refused: " + l.path.string() + " is for root and the daemon's user only"
                              : slot_refusal(peer, privileged, open, open_privileged, limits_);
    if (!refusal.empty()) {
      ++counters_.refused_busy;
      const std::string busy = error_reply(refusal) + "\n";
      static_cast<void>(::send(fd, busy.data(), busy.size(), MSG_NOSIGNAL | MSG_DONTWAIT));
      drain(fd);
      continue;
    }
    Client c{.fd = std::move(client),
             .peer = peer,
             .privileged = privileged,
             .reader = RequestReader(limits_.max_request_bytes),
             .out = {},
             .sent = 0,
             .deadline_ns = now + to_ns(limits_.request_timeout_s),
             .replying = false};
    epoll_set(epoll_.get(), EPOLL_CTL_ADD, fd, EPOLLIN | EPOLLRDHUP);
    clients_.emplace(fd, std::move(c));
  }
}

bool ControlServer::on_readable(Client& c, std::int64_t now) {
  char buf[512];
  for (;;) {
    const ssize_t n = ::recv(c.fd.get(), buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;  // the rest later
    if (n <= 0) {
      // End of the client's input (or an error): what came is the request.
      if (c.reader.end_of_input() == RequestReader::State::need_more) {
        ++counters_.disconnected;
        return false;
      }
    } else if (c.reader.feed(std::string_view(buf, std::size_t(n))) == RequestReader::State::need_more) {
      continue;
    }
    answer(c, now);
    return on_writable(c);
  }
}

void ControlServer::answer(Client& c, std::int64_t now) {
  ControlReply reply;
  std::string error;
  if (c.reader.state() == RequestReader::State::too_long) {
    ++counters_.bad_requests;
    reply.json = error_reply("request longer than " + std::to_string(limits_.max_request_bytes) + " bytes");
  } else if (const auto request = parse_request(c.reader.line(), error)) {
    try {
      reply = handler_(*request);
    } catch (const std::exception& e) {
      reply = {error_reply(e.what()), {}};
    }
  } else {
    ++counters_.bad_requests;
    reply.json = error_reply(error);
  }
  c.out = std::move(reply.json);
  c.out.append(1, '\n').append(reply.payload);
  c.replying = true;
  c.deadline_ns = now + to_ns(limits_.reply_timeout_s);
  // Nothing more is read from this client; wait for room to write instead.
  epoll_set(epoll_.get(), EPOLL_CTL_MOD, c.fd.get(), EPOLLOUT);
}

bool ControlServer::on_writable(Client& c) {
  while (c.sent < c.out.size()) {
    const ssize_t k = ::send(c.fd.get(), c.out.data() + c.sent, c.out.size() - c.sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (k < 0 && errno == EINTR) continue;
    if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;  // the socket is full: later
    if (k <= 0) {
      ++counters_.disconnected;
      return false;
    }
    c.sent += std::size_t(k);
  }
  ++counters_.served;
  return false;
}

void ControlServer::drop_expired(std::int64_t now) {
  for (auto it = clients_.begin(); it != clients_.end();) {
    if (it->second.deadline_ns <= now) {
      ++counters_.timed_out;
      if (!it->second.replying) {
        // Said once, without waiting: the client may not be reading.
        const std::string late = error_reply("request not complete within the deadline") + "\n";
        static_cast<void>(::send(it->first, late.data(), late.size(), MSG_NOSIGNAL | MSG_DONTWAIT));
      }
      drain(it->first);
      it = clients_.erase(it);
    } else {
      ++it;
    }
  }
}

void ControlServer::arm_deadline_timer() {
  itimerspec spec{};
  std::int64_t first = INT64_MAX;
  for (const auto& [fd, c] : clients_) first = std::min(first, c.deadline_ns);
  // Paused: wake when the budget has one connection again.
  for (const Listener& l : listeners_)
    if (!l.accepting)
      first = std::min(first, l.tokens_ns + std::int64_t((1.0 - l.tokens) / limits_.max_accepts_per_s * 1e9) + 1);
  if (first != INT64_MAX) {
    // Absolute time; a deadline already past fires at once.
    first = std::max<std::int64_t>(first, 1);
    spec.it_value.tv_sec = time_t(first / 1'000'000'000);
    spec.it_value.tv_nsec = long(first % 1'000'000'000);
  }
  ::timerfd_settime(timer_.get(), TFD_TIMER_ABSTIME, &spec, nullptr);
}

}  // namespace lippmann::daemon
