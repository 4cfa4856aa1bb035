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
#include <vector>

namespace lippmann::formats {

/// Parses a TOML file; InputError "FILE:LINE:COL: ..." on a syntax error or an
/// unreadable file.
toml::table parse_toml_file(const std::filesystem::path& file);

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
  std::string text(const std::string& key) const;  // the value as written, for messages
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  const toml::node* get(const std::string& key);

  const toml::table* table_;
  std::filesystem::path file_;
  std::string prefix_;
  std::set<std::string> asked_;
};

}  // namespace lippmann::formats
