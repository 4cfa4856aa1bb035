#pragma once
// Logging for the daemon: one line per message on stderr with the sd-daemon
// priority prefix ("<3>" error ... "<7>" debug), which journald turns into the
// entry's priority. stderr is unbuffered, so lines are never interleaved
// half-way with another writer's.
//
// Every message is made one printable line of valid UTF-8 first
// (common::printable_line: a newline in a quoted value, a Latin-1 file name
// become "\x0A", "\xE9"). Messages that repeat are rate-limited (LogRateLimiter:
// a message and those that differ from it only in their digits share a
// budget of `burst` lines, refilled by one every `refill_s`); the next line of
// the kind that gets through says how many were suppressed. Debug messages
// are not limited (they are asked for).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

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

/// The rate limit, as a pure part (the clock is passed in).
class LogRateLimiter {
 public:
  LogRateLimiter(int burst = 5, double refill_s = 10.0) : burst_(burst), refill_ns_(std::int64_t(refill_s * 1e9)) {}
  /// nullopt: suppress this one. Otherwise print it, noting the returned
  /// number of messages of its kind suppressed since the last one printed.
  std::optional<std::uint64_t> admit(std::string_view message, std::int64_t now_ns);
  /// The kind of a message: the message with each run of digits replaced by '#'.
  static std::string kind(std::string_view message);

 private:
  struct Budget {
    double tokens = 0;
    std::int64_t last_ns = 0;
    std::uint64_t suppressed = 0;
  };
  int burst_;
  std::int64_t refill_ns_;
  std::unordered_map<std::string, Budget> budgets_;
};

}  // namespace lippmann::daemon
