#include "service/daemon/control_socket.h"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "common/errno_text.h"
#include "service/daemon/log.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;

namespace {

sockaddr_un address(const fs::path& p) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  const std::string s = p.string();
  if (s.size() >= sizeof a.sun_path) throw std::runtime_error(s + ": socket path too long");
  std::memcpy(a.sun_path, s.c_str(), s.size() + 1);
  return a;
}

void set_timeouts(int fd, double recv_s, double send_s) {
  auto tv = [](double s) {
    timeval t{};
    t.tv_sec = long(s);
    t.tv_usec = long((s - double(t.tv_sec)) * 1e6);
    return t;
  };
  const timeval r = tv(recv_s), w = tv(send_s);
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &r, sizeof r);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &w, sizeof w);
}

bool write_all(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::send(fd, p, n, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= std::size_t(k);
  }
  return true;
}

}  // namespace

ControlServer::ControlServer(fs::path socket_path, Handler handler)
    : path_(std::move(socket_path)), handler_(std::move(handler)) {
  std::error_code ec;
  fs::create_directories(path_.parent_path(), ec);
  ::unlink(path_.c_str());  // a socket left by a killed predecessor
  listen_.reset(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!listen_.valid()) throw std::runtime_error(path_.string() + ": socket: " + errno_text(errno));
  const sockaddr_un a = address(path_);
  // Created 0660 from the start (umask), not chmod'ed afterwards: no window
  // in which others could connect.
  const mode_t old = ::umask(0117);
  const int rc = ::bind(listen_.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a);
  ::umask(old);
  if (rc != 0) throw std::runtime_error(path_.string() + ": bind: " + errno_text(errno));
  if (::listen(listen_.get(), 8) != 0) throw std::runtime_error(path_.string() + ": listen: " + errno_text(errno));
}

ControlServer::~ControlServer() {
  if (listen_.valid()) ::unlink(path_.c_str());
}

void ControlServer::serve_ready() {
  for (;;) {
    const int c = ::accept4(listen_.get(), nullptr, nullptr, SOCK_CLOEXEC);
    if (c < 0) return;  // EAGAIN: nobody else waiting
    drivers::UniqueFd client(c);
    serve(client.get());
  }
}

void ControlServer::serve(int client) {
  set_timeouts(client, 0.2, 2.0);
  std::string line;
  char buf[256];
  while (line.find('\n') == std::string::npos && line.size() < 4096) {
    const ssize_t n = ::recv(client, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    line.append(buf, std::size_t(n));
  }
  if (const auto nl = line.find('\n'); nl != std::string::npos) line.resize(nl);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  ControlReply reply;
  try {
    reply = handler_(line);
  } catch (const std::exception& e) {
    reply.json = std::string(R"({"ok":false,"error":")") + e.what() + R"("})";
  }
  const std::string head = reply.json + "\n";
  if (write_all(client, head.data(), head.size()) && !reply.payload.empty())
    write_all(client, reply.payload.data(), reply.payload.size());
}

ControlReply control_request(const fs::path& socket_path, const std::string& request, double timeout_s) {
  drivers::UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!fd.valid()) throw std::runtime_error(socket_path.string() + ": socket: " + errno_text(errno));
  set_timeouts(fd.get(), timeout_s, timeout_s);
  const sockaddr_un a = address(socket_path);
  if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0)
    throw std::runtime_error(socket_path.string() + ": cannot connect (" + errno_text(errno) +
                             "): is lippmannd running, and are you in its group?");
  const std::string line = request + "\n";
  if (!write_all(fd.get(), line.data(), line.size()))
    throw std::runtime_error(socket_path.string() + ": send: " + errno_text(errno));
  std::string all;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::recv(fd.get(), buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(socket_path.string() + ": no reply: " + errno_text(errno));
    if (n == 0) break;
    all.append(buf, std::size_t(n));
  }
  ControlReply r;
  const auto nl = all.find('\n');
  if (nl == std::string::npos) throw std::runtime_error(socket_path.string() + ": incomplete reply");
  r.json = all.substr(0, nl);
  r.payload = all.substr(nl + 1);
  return r;
}

}  // namespace lippmann::daemon
