#include "service/daemon/log.h"

#include <unistd.h>

namespace lippmann::daemon {
namespace {
LogLevel g_threshold = LogLevel::info;
}

void set_log_threshold(LogLevel level) {
  g_threshold = level;
}
bool log_enabled(LogLevel level) {
  return int(level) <= int(g_threshold);
}

void log(LogLevel level, const std::string& message) {
  if (int(level) > int(g_threshold)) return;
  // One write() per line: atomic for lines shorter than PIPE_BUF on a pipe,
  // which is what journald's stdout stream is.
  // Built with append: GCC 12's -Wrestrict misfires on chained operator+ here.
  std::string line;
  line.reserve(message.size() + 16);
  line.append(1, '<').append(1, char('0' + int(level))).append(">lippmannd: ").append(message).append(1, '\n');
  const char* p = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, p, left);
    if (n <= 0) return;
    p += n;
    left -= std::size_t(n);
  }
}

}  // namespace lippmann::daemon
