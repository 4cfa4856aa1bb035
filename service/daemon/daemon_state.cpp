#include "service/daemon/daemon_state.h"

namespace lippmann::daemon {

std::string to_string(DaemonState s) {
  switch (s) {
    case DaemonState::starting:
      return "starting";
    case DaemonState::tracking:
      return "tracking";
    case DaemonState::idle:
      return "idle";
    case DaemonState::calibrating:
      return "calibrating";
    case DaemonState::degraded:
      return "degraded";
  }
  return "unknown";
}

DaemonState derive_state(const StateFacts& f) {
  if (!f.cameras || f.output_failed) return DaemonState::degraded;
  if (f.calibrating) return DaemonState::calibrating;
  if (!f.presented) return DaemonState::starting;
  return f.hand ? DaemonState::tracking : DaemonState::idle;
}

}  // namespace lippmann::daemon
