#include "service/control/control_protocol.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <system_error>
#include <utility>
#include <vector>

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

namespace {

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && s[i] == ' ') ++i;
    const std::size_t start = i;
    while (i < s.size() && s[i] != ' ') ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

/// A plain decimal number: optional sign, digits with at most one '.', an
/// optional exponent. from_chars would take "inf", "nan" and hex too.
std::optional<double> decimal(std::string_view t) {
  if (t.empty() || t.size() > 32) return std::nullopt;
  std::size_t i = 0;
  if (t[i] == '+' || t[i] == '-') ++i;
  bool digits = false, dot = false;
  for (; i < t.size() && t[i] != 'e' && t[i] != 'E'; ++i) {
    if (t[i] >= '0' && t[i] <= '9')
      digits = true;
    else if (t[i] == '.' && !dot)
      dot = true;
    else
      return std::nullopt;
  }
  if (!digits) return std::nullopt;
  if (i < t.size()) {  // exponent
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    if (i == t.size()) return std::nullopt;
    for (; i < t.size(); ++i)
      if (t[i] < '0' || t[i] > '9') return std::nullopt;
  }
  const std::string_view body = t[0] == '+' ? t.substr(1) : t;  // from_chars takes no '+'
  double v = 0;
  const auto [end, ec] = std::from_chars(body.data(), body.data() + body.size(), v);
  if (ec != std::errc() || end != body.data() + body.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

constexpr const char* kAlignUsage =
    "align takes nothing (toggle), on, off, save, reset, or QUANTITY +V / -V (adjust by) / = V (set), "
    "QUANTITY one of rotation (deg), pitch-x, pitch-y, pitch (px), offset-x, offset-y (mm)";

}  // namespace

const char* to_string(AlignRequest::Quantity q) {
  using Q = AlignRequest::Quantity;
  switch (q) {
    case Q::rotation:
      return "rotation";
    case Q::pitch_x:
      return "pitch-x";
    case Q::pitch_y:
      return "pitch-y";
    case Q::pitch:
      return "pitch";
    case Q::offset_x:
      return "offset-x";
    case Q::offset_y:
      return "offset-y";
  }
  return "?";
}

std::optional<AlignRequest> parse_align(std::string_view arg, std::string& error) {
  using A = AlignRequest::Action;
  using Q = AlignRequest::Quantity;
  const std::vector<std::string_view> w = words(arg);
  AlignRequest r;
  if (w.empty()) return r;
  if (w.size() == 1) {
    for (const auto& [name, action] :
         {std::pair{"on", A::on}, std::pair{"off", A::off}, std::pair{"save", A::save}, std::pair{"reset", A::reset}})
      if (w[0] == name) {
        r.action = action;
        return r;
      }
  }
  bool known = false;
  for (Q q : {Q::rotation, Q::pitch_x, Q::pitch_y, Q::pitch, Q::offset_x, Q::offset_y})
    if (w[0] == to_string(q)) {
      r.quantity = q;
      known = true;
    }
  if (!known || w.size() < 2 || w.size() > 3) {
    error = kAlignUsage;
    return std::nullopt;
  }
  r.action = A::adjust;
  std::string_view v;
  if (w.size() == 3) {
    if (w[1] != "=") {
      error = kAlignUsage;
      return std::nullopt;
    }
    r.absolute = true;
    v = w[2];
  } else if (w[1] == "=") {
    error = kAlignUsage;
    return std::nullopt;
  } else if (w[1][0] == '=') {
    r.absolute = true;
    v = w[1].substr(1);
  } else {
    v = w[1];
    if (v[0] != '+' && v[0] != '-') {
      error = std::string("align ")
                  .append(w[0])
                  .append(": say +")
                  .append(v)
                  .append(" or -")
                  .append(v)
                  .append(" to adjust by, or = ")
                  .append(v)
                  .append(" to set");
      if (v.size() > 40) error = kAlignUsage;
      return std::nullopt;
    }
  }
  const auto value = decimal(v);
  if (!value) {
    error = std::string("align ").append(w[0]).append(": not a finite decimal number (e.g. +0.02, -1.5e-3, = 0.1)");
    return std::nullopt;
  }
  r.value = *value;
  return r;
}

std::string error_reply(std::string_view message) {
  return nlohmann::json{{"ok", false}, {"error", std::string(message)}}.dump(-1, ' ', false,
                                                                             nlohmann::json::error_handler_t::replace);
}

std::string retry_reply(std::string_view message, double retry_after_s, std::string_view retry_request) {
  const double ms = std::isfinite(retry_after_s) ? std::clamp(std::ceil(retry_after_s * 1e3), 1.0, 60'000.0) : 1000.0;
  return nlohmann::json{{"ok", false},
                        {"error", std::string(message)},
                        {"busy", true},
                        {"retry_after_ms", static_cast<std::int64_t>(ms)},
                        {"retry", std::string(retry_request)}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace lippmann::daemon
