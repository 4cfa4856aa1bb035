// The control socket's request parser (service/daemon/control_protocol), the
// code ControlServer runs on what a client sends: the bytes arrive in pieces
// (each piece: one length byte, then that many bytes), perhaps followed by
// the client closing its side; the line read is parsed, and the error reply
// must be valid JSON in valid UTF-8, whatever the message; the argument goes
// through the align verb's parser as well.
// First byte: bit 0 ends the input with end_of_input(), bit 1 a small
// request limit (16 bytes) instead of kMaxRequestBytes.

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "common/utf8.h"
#include "service/control/control_protocol.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

void check_reply(const std::string& reply) {
  if (lippmann::common::utf8_valid_prefix(reply) != reply.size()) __builtin_trap();
  const nlohmann::json j = nlohmann::json::parse(reply);  // throws, so fails, on anything but JSON
  if (j.at("ok").get<bool>()) __builtin_trap();
  static_cast<void>(j.at("error").get<std::string>());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using lippmann::daemon::RequestReader;
  if (size < 1) return 0;
  const std::uint8_t flags = data[0];
  const std::size_t limit = flags & 2 ? 16 : lippmann::daemon::kMaxRequestBytes;
  RequestReader reader(limit);
  std::size_t i = 1;
  while (i < size) {
    const std::size_t n = std::min<std::size_t>(data[i], size - i - 1);
    reader.feed(lippmann::fuzz::as_text(data + i + 1, n));
    i += 1 + n;
  }
  if (flags & 1) reader.end_of_input();
  check_reply(lippmann::daemon::error_reply(lippmann::fuzz::as_text(data, size)));
  if (reader.state() != RequestReader::State::complete) return 0;
  const std::string_view line = reader.line();
  if (line.size() >= limit || line.find('\n') != std::string_view::npos) __builtin_trap();
  std::string error;
  if (const auto r = lippmann::daemon::parse_request(line, error)) {
    if (r->verb.find(' ') != std::string::npos) __builtin_trap();
    const std::string whole = r->arg.empty() && line.find(' ') == std::string_view::npos
                                  ? r->verb
                                  : std::string(r->verb).append(" ").append(r->arg);
    if (whole != line) __builtin_trap();  // verb and argument are the line, split at its first space
    // Every argument goes through the align parser too (the align verb's):
    // a request or an error saying why, and an adjustment's value finite.
    std::string align_error;
    if (const auto a = lippmann::daemon::parse_align(r->arg, align_error)) {
      if (!std::isfinite(a->value)) __builtin_trap();
    } else if (align_error.empty()) {
      __builtin_trap();
    }
  } else {
    check_reply(lippmann::daemon::error_reply(error));
  }
  return 0;
}
