#include "service/daemon/signals.h"

#include <sys/signalfd.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <stdexcept>
#include <string>

namespace lippmann::daemon {

namespace {

common::UniqueFd block_signals_into_fd() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  if (::signal(SIGPIPE, SIG_IGN) == SIG_ERR) throw std::runtime_error("cannot ignore SIGPIPE");
  common::UniqueFd fd(::signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK));
  if (!fd.valid()) throw std::runtime_error("cannot create the signalfd");
  return fd;
}

/// The signal's description ("Terminated"), as strsignal(3) gives it but
/// without its buffer, which another thread's call may overwrite.
std::string signal_text(int signo) {
  const char* d = sigdescr_np(signo);
  return d ? std::string(d) : "Unknown signal " + std::to_string(signo);
}

}  // namespace

Signals::Signals(EventLoop& loop, SignalEvents events)
    : events_(std::move(events)),
      fd_(block_signals_into_fd()),
      watch_(loop.add_fd(fd_.get(), [this] { on_readable(); })) {}

void Signals::on_readable() {
  signalfd_siginfo si{};
  while (::read(fd_.get(), &si, sizeof si) == ssize_t(sizeof si)) {
    if (si.ssi_signo == SIGHUP) {
      if (events_.hangup) events_.hangup();
    } else if (events_.stop) {
      events_.stop(signal_text(int(si.ssi_signo)));
    }
  }
}

}  // namespace lippmann::daemon
