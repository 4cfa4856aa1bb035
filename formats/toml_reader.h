#pragma once
// Typed, checked access to a TOML table that remembers where it came from, so
// every error names the file, the full key and the value. Keys a reader never
// asked for are reported by reject_unknown(): a misspelt key is an error, not
// a silently ignored line.

#include <toml++/toml.h>

#include <array>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace lippmann::formats {

/// The largest TOML file read (1 MiB): every file the project reads is a few
/// kilobytes; the limit keeps a hostile file from holding the reader.
inline constexpr std::size_t kMaxTomlBytes = std::size_t(1) << 20;

/// Parses a TOML file; InputError "FILE:LINE:COL: ..." on a syntax error or an
/// unreadable file, and before the parser sees it (check_toml_text) when the
/// file is larger than kMaxTomlBytes or its text is not one toml++ 3.3.0
/// reads safely.
toml::table parse_toml_file(const std::filesystem::path& file);

/// parse_toml_file on text in memory; `origin` names it in messages.
toml::table parse_toml(std::string_view text, const std::filesystem::path& origin);

/// What parse_toml checks before it calls toml++ (docs/fuzz.md), throwing an
/// InputError "ORIGIN: byte offset N (line L): ..." at the first problem:
/// - more than kMaxTomlBytes;
/// - not strict UTF-8 (overlong forms, surrogates, code points above
///   U+10FFFF, truncated sequences, stray continuation bytes);
/// - a non-ASCII character outside a string or a comment (TOML allows none
///   there; toml++ 3.3.0's tables of Unicode whitespace reach
///   __builtin_unreachable on many such characters, e.g. "[\u042C");
/// - in a multi-line basic string, a non-ASCII character right after a
///   backslash or after the blanks that follow a line-ending backslash (the
///   same tables, asked whether it is whitespace);
/// - a table header whose first character is no key's (toml++ asserts it
///   is, in parse_key, and assumes it without assertions).
void check_toml_text(std::string_view text, const std::filesystem::path& origin);

class TomlReader {
 public:
  TomlReader(const toml::table& table, std::filesystem::path file, std::string prefix = "");

  std::optional<double> number(const std::string& key);  // integer or float
  std::optional<long long> integer(const std::string& key);
  std::optional<bool> boolean(const std::string& key);
  std::optional<std::string> string(const std::string& key);
  /// An array of numbers of length between min_len and max_len.
  std::optional<std::vector<double>> numbers(const std::string& key, std::size_t min_len, std::size_t max_len);
  /// An array of exactly two integers.
  std::optional<std::array<long long, 2>> integer_pair(const std::string& key);
  std::optional<TomlReader> table(const std::string& key);
  /// The array of tables under key (e.g. [[layer]]), each with prefix key[i].
  std::vector<TomlReader> table_array(const std::string& key);

  void reject_unknown() const;

  const std::filesystem::path& file() const { return file_; }
  std::string full_key(const std::string& key) const { return prefix_ + key; }
  /// The value for messages, on one line and at most about 200 characters
  /// (not toml++'s formatter: it has undefined behaviour on some values).
  std::string text(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  const toml::node* get(const std::string& key);

  const toml::table* table_;
  std::filesystem::path file_;
  std::string prefix_;
  std::set<std::string> asked_;
};

}  // namespace lippmann::formats
