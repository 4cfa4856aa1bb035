#pragma once
// `ctl`: the control socket's verbs as a subcommand (status, reload,
// next-scene, recalibrate, align, screenshot; ctl_cmd.cpp). Added to both
// `lippmann` and `lippmannd`: the daemon's package alone can query and align
// a running daemon. Links the control client and formats/, nothing of the
// daemon or the renderer.

#include <CLI/CLI.hpp>

namespace lippmann::cli {

/// Adds the `ctl` subcommand with its verbs to `app`. A verb's callback
/// throws std::runtime_error (the socket, the daemon's refusal) on failure.
void add_ctl(CLI::App& app);

}  // namespace lippmann::cli
