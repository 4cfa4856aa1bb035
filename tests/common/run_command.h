#pragma once
// A shell command line run to its end, for the tests of the programs: its
// exit status, stdout and stderr.

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace lippmann::test {

struct CommandResult {
  int status;  ///< the exit status; -1 when killed by a signal
  std::string out, err;
};

inline CommandResult run_command(const std::string& command) {
  namespace fs = std::filesystem;
  const fs::path err = fs::temp_directory_path() / ("lippmann_cli_err_" + std::to_string(::getpid()));
  const std::string cmd = command + " 2>" + err.string();
  CommandResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  if (FILE* e = std::fopen(err.c_str(), "r")) {
    while ((n = std::fread(buf.data(), 1, buf.size(), e)) > 0) r.err.append(buf.data(), n);
    std::fclose(e);  // NOLINT(cert-err33-c): read only, nothing to lose
  }
  fs::remove(err);
  return r;
}

}  // namespace lippmann::test
