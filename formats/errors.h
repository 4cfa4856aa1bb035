#pragma once
// Error kinds that decide a program's exit status: bad input (a file, a key, a
// value, a usage mistake) is status 2; anything else that fails at run time is 1.

#include <filesystem>
#include <stdexcept>
#include <string>

namespace lippmann::formats {

/// Bad input: the message names the file, the key and the value.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "FILE: KEY = VALUE: MESSAGE", the one format every input error uses.
inline std::string input_message(const std::filesystem::path& file, const std::string& key, const std::string& value,
                                 const std::string& message) {
  std::string s = file.string();
  if (!key.empty()) s += ": " + key;
  if (!value.empty()) s += " = " + value;
  return s + ": " + message;
}

[[noreturn]] inline void throw_input(const std::filesystem::path& file, const std::string& key,
                                     const std::string& value, const std::string& message) {
  throw InputError(input_message(file, key, value, message));
}

}  // namespace lippmann::formats
