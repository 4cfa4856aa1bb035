#include "service/daemon/control_protocol.h"

#include <nlohmann/json.hpp>

#include <cstdio>

namespace lippmann::daemon {

RequestReader::State RequestReader::feed(std::string_view bytes) {
  if (state_ != State::need_more) return state_;
  const std::size_t room = max_ - buffer_.size();
  const std::size_t nl = bytes.substr(0, room).find('\n');
  if (nl != std::string_view::npos) {
    buffer_.append(bytes.substr(0, nl));
    state_ = State::complete;
  } else if (bytes.size() >= room) {
    state_ = State::too_long;
    buffer_.clear();
  } else {
    buffer_.append(bytes);
  }
  return state_;
}

RequestReader::State RequestReader::end_of_input() {
  if (state_ == State::need_more && !buffer_.empty()) state_ = State::complete;
  return state_;
}

std::string_view RequestReader::line() const {
  std::string_view l = buffer_;
  if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
  return l;
}

std::optional<ControlRequest> parse_request(std::string_view line, std::string& error) {
  if (line.empty()) {
    error = "empty request";
    return std::nullopt;
  }
  for (std::size_t i = 0; i < line.size(); ++i) {
    const auto b = static_cast<unsigned char>(line[i]);
    if (b < 0x20 || b > 0x7e) {
      char what[96];
      static_cast<void>(  // fits: two numbers
          std::snprintf(what, sizeof what, "request byte %zu is 0x%02x: requests are printable ASCII", i, unsigned(b)));
      error = what;
      return std::nullopt;
    }
  }
  ControlRequest r;
  const auto space = line.find(' ');
  r.verb = std::string(line.substr(0, space));
  if (space != std::string_view::npos) r.arg = std::string(line.substr(space + 1));
  return r;
}

std::string error_reply(std::string_view message) {
  return nlohmann::json{{"ok", false}, {"error", std::string(message)}}.dump(-1, ' ', false,
                                                                            nlohmann::json::error_handler_t::replace);
}

}  // namespace lippmann::daemon
