#pragma once
// UTF-8 checks for text that comes from outside (file names, files, clients)
// and goes where only well-formed text may go: JSON, the journal, toml++.
// Strict RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF,
// no truncated sequence.

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace lippmann::common {

/// The length of the well-formed UTF-8 sequence at s[i] (1-4), or 0 when the
/// bytes there are not one; then `why`, when given, says what is wrong.
inline std::size_t utf8_sequence_length(std::string_view s, std::size_t i, const char** why = nullptr) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const auto bad = [&](const char* reason) -> std::size_t {
    if (why) *why = reason;
    return 0;
  };
  const std::size_t left = s.size() - i;
  const unsigned c = b(0);
  if (c < 0x80) return 1;
  auto cont = [&](std::size_t k) { return k < left && (b(k) & 0xC0) == 0x80; };
  if (c >= 0xC2 && c <= 0xDF) return cont(1) ? 2 : bad("truncated sequence");
  if (c >= 0xE0 && c <= 0xEF) {
    if (!cont(1) || !cont(2)) return bad("truncated sequence");
    if (c == 0xE0 && b(1) < 0xA0) return bad("overlong encoding");
    if (c == 0xED && b(1) >= 0xA0) return bad("a UTF-16 surrogate");
    return 3;
  }
  if (c >= 0xF0 && c <= 0xF4) {
    if (!cont(1) || !cont(2) || !cont(3)) return bad("truncated sequence");
    if (c == 0xF0 && b(1) < 0x90) return bad("overlong encoding");
    if (c == 0xF4 && b(1) >= 0x90) return bad("a code point above U+10FFFF");
    return 4;
  }
  if (c <= 0xBF) return bad("a continuation byte without a lead byte");
  return bad(c <= 0xC1 ? "overlong encoding" : "a byte that no UTF-8 text holds");
}

/// The offset of the first byte that is not well-formed UTF-8, or s.size().
inline std::size_t utf8_valid_prefix(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const std::size_t n = utf8_sequence_length(s, i);
    if (n == 0) return i;
    i += n;
  }
  return i;
}

/// `s` as one printable line of valid UTF-8: a byte that is not part of a
/// well-formed sequence, and a control character (newline included), become
/// "\xNN"; a backslash stays as it is. Well-formed text without control
/// characters comes back unchanged.
inline std::string printable_line(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  std::size_t i = 0;
  while (i < s.size()) {
    const std::size_t n = utf8_sequence_length(s, i);
    const auto c = static_cast<unsigned char>(s[i]);
    if (n == 0 || (n == 1 && (c < 0x20 || c == 0x7F))) {
      char hex[5];
      static_cast<void>(std::snprintf(hex, sizeof hex, "\\x%02X", unsigned(c)));  // fits: 4 characters
      out.append(hex);
      ++i;
    } else {
      out.append(s.substr(i, n));
      i += n;
    }
  }
  return out;
}

}  // namespace lippmann::common
