#pragma once
// What lippmann and lippmann-hw do with a command line once their
// subcommands are added: parse it, run the chosen subcommand, and turn the
// outcome into an exit status and a message. One place for both programs, so
// that a command line lippmann hands over (hand_over.h) fails, says so and
// exits as it would have in lippmann itself.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace lippmann::cli {

/// Makes the app (`description`, the subcommands `add_commands` adds; one is
/// required), parses argv and runs the subcommand. Returns the exit status:
/// 0 success or help, 2 bad usage or bad input (formats::InputError), 1 any
/// other failure. Every message starts with "lippmann:".
int run_command_line(int argc, char** argv, const std::string& description,
                     const std::function<void(CLI::App&)>& add_commands);

}  // namespace lippmann::cli
