#pragma once
// Logging for the daemon: one line per message on stderr with the sd-daemon
// priority prefix ("<3>" error ... "<7>" debug), which journald turns into the
// entry's priority. stderr is unbuffered, so lines are never interleaved
// half-way with another writer's.

#include <string>

namespace lippmann::daemon {

enum class LogLevel { error = 3, warning = 4, notice = 5, info = 6, debug = 7 };

void log(LogLevel level, const std::string& message);
inline void log_error(const std::string& m) {
  log(LogLevel::error, m);
}
inline void log_warning(const std::string& m) {
  log(LogLevel::warning, m);
}
inline void log_info(const std::string& m) {
  log(LogLevel::info, m);
}

/// Messages above this level are not printed (default info; LIPPMANN_DEBUG=1 sets debug).
void set_log_threshold(LogLevel level);
/// Whether a message of this level would be printed (to skip building it).
bool log_enabled(LogLevel level);

}  // namespace lippmann::daemon
