#pragma once
// The control socket's protocol as pure functions, with no socket in them:
// the reader that gathers one request line from what a client sends (in any
// pieces), the parser that checks the line and splits it into a verb and an
// argument, and the error reply. ControlServer serves it; tests/fuzz/ fuzzes
// exactly this code.
//
// A request is one line of printable ASCII (0x20-0x7e), at most
// kMaxRequestBytes including its newline; a trailing "\r" is dropped. The
// verb is the text up to the first space, the argument the rest.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace lippmann::daemon {

inline constexpr std::size_t kMaxRequestBytes = 1024;

struct ControlRequest {
  std::string verb;
  std::string arg;  ///< empty when the line has no space
};

class RequestReader {
 public:
  enum class State { need_more, complete, too_long };

  explicit RequestReader(std::size_t max_bytes = kMaxRequestBytes) : max_(max_bytes) {}

  /// Takes the next bytes. `complete` once a newline has arrived (anything
  /// after it is ignored), `too_long` when max_bytes came without one; both
  /// are final: later bytes change nothing.
  State feed(std::string_view bytes);
  /// The client closed its sending side: what came is the line (complete
  /// when anything came, need_more when nothing did).
  State end_of_input();
  State state() const { return state_; }
  /// The line, without its newline and a trailing '\r' (valid once complete).
  std::string_view line() const;

 private:
  std::size_t max_;
  std::string buffer_;
  State state_ = State::need_more;
};

/// Checks and splits a line. nullopt with `error` set for an empty line or a
/// byte outside printable ASCII (named by its offset and value).
std::optional<ControlRequest> parse_request(std::string_view line, std::string& error);

/// {"ok":false,"error":MESSAGE}, MESSAGE escaped and made valid UTF-8.
std::string error_reply(std::string_view message);

}  // namespace lippmann::daemon
