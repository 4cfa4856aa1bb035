#include "service/daemon/log.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <ctime>
#include <mutex>
#include <utility>

#include "common/clock.h"
#include "common/utf8.h"

namespace lippmann::daemon {
namespace {

LogLevel g_threshold = LogLevel::info;
std::mutex g_mutex;  // the limiter's state: the PNG writer and the pool's threads log too

/// Kinds kept at most; past that the table starts again (a storm of distinct
/// messages must not grow it without bound).
constexpr std::size_t kMaxKinds = 256;

void write_line(const std::string& line) {
  const char* p = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    p += n;
    left -= std::size_t(n);
  }
}

}  // namespace

void set_log_threshold(LogLevel level) {
  g_threshold = level;
}
bool log_enabled(LogLevel level) {
  return int(level) <= int(g_threshold);
}

std::string LogRateLimiter::kind(std::string_view message) {
  std::string k;
  k.reserve(message.size());
  for (const char c : message) {
    if (std::isdigit(static_cast<unsigned char>(c)) == 0) {
      k.push_back(c);
    } else if (k.empty() || k.back() != '#') {
      k.push_back('#');
    }
  }
  return k;
}

std::optional<std::uint64_t> LogRateLimiter::admit(std::string_view message, std::int64_t now_ns) {
  std::string k = kind(message);
  auto it = budgets_.find(k);
  if (it == budgets_.end()) {
    if (budgets_.size() >= kMaxKinds) budgets_.clear();
    it = budgets_.emplace(std::move(k), Budget{double(burst_), now_ns, 0}).first;
  }
  Budget& b = it->second;
  if (refill_ns_ > 0) b.tokens = std::min(double(burst_), b.tokens + double(now_ns - b.last_ns) / double(refill_ns_));
  b.last_ns = now_ns;
  if (b.tokens < 1.0) {
    ++b.suppressed;
    return std::nullopt;
  }
  b.tokens -= 1.0;
  return std::exchange(b.suppressed, 0);
}

void log(LogLevel level, const std::string& message) {
  if (int(level) > int(g_threshold)) return;
  std::string text = common::printable_line(message);
  if (level != LogLevel::debug) {
    static LogRateLimiter limiter;
    const std::lock_guard lock(g_mutex);
    const auto admitted = limiter.admit(text, common::monotonic_now_ns());
    if (!admitted) return;
    if (*admitted > 0) text.append(" (").append(std::to_string(*admitted)).append(" more like this suppressed)");
  }
  // One write() per line: atomic for lines shorter than PIPE_BUF on a pipe,
  // which is what journald's stdout stream is.
  // Built with append: GCC 12's -Wrestrict misfires on chained operator+ here.
  std::string line;
  line.reserve(text.size() + 16);
  line.append(1, '<').append(1, char('0' + int(level))).append(">lippmannd: ").append(text).append(1, '\n');
  write_line(line);
}

}  // namespace lippmann::daemon
