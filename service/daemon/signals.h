#pragma once
// SIGTERM, SIGINT and SIGHUP through a signalfd in the loop. The signals are
// blocked when this is made, which must be before any thread starts (the
// thread pool, the scene loader, the PNG writer, the simulated cameras), so
// that every thread inherits the mask and none takes a signal meant for the
// loop. SIGPIPE is ignored (a client that goes away mid-reply).

#include <functional>

#include "common/unique_fd.h"
#include "service/daemon/event_loop.h"

namespace lippmann::daemon {

struct SignalEvents {
  /// SIGTERM or SIGINT: `what` is the signal's description ("Terminated").
  std::function<void(const std::string& what)> stop;
  /// SIGHUP.
  std::function<void()> hangup;
};

class Signals {
 public:
  /// Throws std::runtime_error when the signals cannot be routed.
  Signals(EventLoop& loop, SignalEvents events);

 private:
  void on_readable();

  SignalEvents events_;
  common::UniqueFd fd_;
  EventLoop::Watch watch_;
};

}  // namespace lippmann::daemon
