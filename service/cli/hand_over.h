#pragma once
// lippmann links no display, camera or GPU library (no libdrm, GBM, EGL,
// GLES, libcamera, libgpiod): the subcommands that need them are run by a
// second program, lippmann-hw, which lippmann execs with the same command
// line, as git runs git-foo:
//   devices        libdrm, libcamera, libgpiod (drivers/)
//   render --gpu   EGL, GLES, GBM (render/gpu/)
//   track          OpenCV's videoio for recorded video, whose FFmpeg brings
//                  VA-API and with it libdrm
// lippmann-hw is found beside the running program (the build tree's bin/),
// else in LIPPMANN_LIBEXEC_DIR (/usr/libexec/lippmann once installed).

#include <CLI/CLI.hpp>

#include "service/cli/commands.h"

namespace lippmann::cli {

/// Replaces this process by lippmann-hw with the same argv, so that its
/// output and exit status are the command's. Returns only by throwing
/// std::runtime_error: lippmann-hw is in neither place (the message names
/// `what`, both paths and what to install or build), or exec failed.
[[noreturn]] void hand_over(const char* what, char** argv);

/// Adds `command` as a subcommand whose whole command line, --help included,
/// goes to lippmann-hw, which defines its options.
void add_handed_over(CLI::App& app, const HandedOverCommand& command, char** argv);

}  // namespace lippmann::cli
