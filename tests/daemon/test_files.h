#pragma once
// Small file helpers for the daemon tests.

#include <cstdio>
#include <filesystem>
#include <string>

namespace lippmann::daemon::test {

/// A file's bytes (C stdio: GCC 12's -Wnull-dereference misfires on istreambuf_iterator).
inline std::string read_text(const std::filesystem::path& p) {
  std::string s;
  if (std::FILE* f = std::fopen(p.c_str(), "rb")) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
    std::fclose(f);
  }
  return s;
}

}  // namespace lippmann::daemon::test
