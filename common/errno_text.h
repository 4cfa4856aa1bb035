#pragma once
// The message of an errno value, thread-safe: std::strerror may share one
// buffer between threads, and the daemon reports device errors from more than
// one.

#include <cstring>
#include <string>

namespace lippmann {

inline std::string errno_text(int errno_value) {
  char buf[256];
  // GNU strerror_r: returns the message, in buf or in static storage.
  return ::strerror_r(errno_value, buf, sizeof buf);
}

}  // namespace lippmann
