#pragma once
// Small file helpers for the tests: a fresh temporary directory, a file
// written or read whole.

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace lippmann::test {

/// A file's bytes (C stdio: GCC 12's -Wnull-dereference misfires on istreambuf_iterator).
inline std::string read_text(const std::filesystem::path& p) {
  std::string s;
  if (std::FILE* f = std::fopen(p.c_str(), "rb")) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
    std::fclose(f);  // NOLINT(cert-err33-c): read only, nothing to lose
  }
  return s;
}

/// TMPDIR/lippmann_<name>_<pid>, emptied.
inline std::filesystem::path temp_dir(const std::string& name) {
  namespace fs = std::filesystem;
  fs::path d = fs::temp_directory_path() / ("lippmann_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Writes `text` to `p`, creating its directory.
inline void write(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

}  // namespace lippmann::test
