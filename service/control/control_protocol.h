#pragma once
// The control socket's protocol as pure functions, with no socket in them:
// the reader that gathers one request line from what a client sends (in any
// pieces), the parser that checks the line and splits it into a verb and an
// argument, the reply's shape and the error reply. ControlServer
// (service/daemon/control_socket.h) serves it, control_client.h asks it;
// tests/fuzz/ fuzzes exactly this code. The namespace is the daemon's: this
// is the daemon's protocol, in a library of its own so that a client links
// nothing else of the daemon.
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

/// The answer to one request: a JSON line, then (for "screenshot") raw bytes.
struct ControlReply {
  std::string json;     ///< one line, no newline
  std::string payload;  ///< raw bytes after the line (screenshot PNG), may be empty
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

/// The argument of the `align` verb (docs/daemon.md, "Alignment"):
///   ""                   toggle the alignment pattern
///   on | off             show it / return to the scene
///   save | reset         write the registration file / go back to it
///   QUANTITY +V | -V     adjust by V (relative)
///   QUANTITY = V | =V    set to V (absolute)
/// QUANTITY: rotation (degrees), pitch-x, pitch-y, pitch (both; lens pitch
/// in panel pixels), offset-x, offset-y (panel offset, mm). V is a finite
/// decimal number (no hex, no nan or inf, at most 32 characters). Words are
/// separated by single or repeated spaces.
struct AlignRequest {
  enum class Action { toggle, on, off, save, reset, adjust };
  enum class Quantity { rotation, pitch_x, pitch_y, pitch, offset_x, offset_y };
  Action action = Action::toggle;
  Quantity quantity = Quantity::rotation;
  bool absolute = false;  ///< "= V": set; else "+V"/"-V": add
  double value = 0;
};

/// Parses the argument of `align`. nullopt with `error` set (saying what is
/// accepted) for anything else. Pure; fuzzed with the request parser.
std::optional<AlignRequest> parse_align(std::string_view arg, std::string& error);

/// The quantity as the request spells it ("pitch-x").
const char* to_string(AlignRequest::Quantity q);

/// {"ok":false,"error":MESSAGE}, MESSAGE escaped and made valid UTF-8.
std::string error_reply(std::string_view message);

/// A refusal the client retries by itself (control_ask): {"ok": false,
/// "error": message, "busy": true, "retry_after_ms": N, "retry": request}:
/// the verb is rate limited, and `retry` is the line to send after N ms.
std::string retry_reply(std::string_view message, double retry_after_s, std::string_view retry_request);

}  // namespace lippmann::daemon
