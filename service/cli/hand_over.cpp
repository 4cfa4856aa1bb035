#include "service/cli/hand_over.h"

#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>

#include "common/errno_text.h"

namespace lippmann::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kHwProgram = "lippmann-hw";

bool executable(const fs::path& p) {
  return ::access(p.c_str(), X_OK) == 0;
}

}  // namespace

void hand_over(const char* what, char** argv) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const fs::path beside = ec ? fs::path() : self.parent_path() / kHwProgram;
  const fs::path installed = fs::path(LIPPMANN_LIBEXEC_DIR) / kHwProgram;
  const fs::path& program = !beside.empty() && executable(beside) ? beside : installed;
  if (!executable(program))
    throw std::runtime_error(std::string(what) + " is run by " + kHwProgram +
                             " (the part of lippmann that links the camera, display and GPU libraries), which is "
                             "neither beside this program (" +
                             (beside.empty() ? "/proc/self/exe unreadable" : beside.string()) + ") nor installed (" +
                             installed.string() + "): install lippmann-tools again, or build the target " + kHwProgram);
  std::cout.flush();
  std::cerr.flush();
  ::execv(program.c_str(), argv);
  throw std::runtime_error("cannot run " + program.string() + ": " + errno_text(errno));
}

void add_handed_over(CLI::App& app, const HandedOverCommand& command, char** argv) {
  auto* cmd = app.add_subcommand(command.name, command.summary);
  // Every argument after the name stays unparsed, --help too: the options
  // are lippmann-hw's.
  cmd->set_help_flag();
  cmd->prefix_command();
  cmd->callback([name = command.name, argv] { hand_over(name, argv); });
}

}  // namespace lippmann::cli
