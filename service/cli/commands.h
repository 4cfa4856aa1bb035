#pragma once
// The subcommands of `lippmann`. Each adds itself to the app; its callback does
// the work and reports bad input by throwing formats::InputError (exit 2) and
// run-time failures by any other exception (exit 1). devices, track and
// render --gpu need display, camera or GPU libraries, which lippmann does not
// link: lippmann-hw runs them (hand_over.h).

#include <CLI/CLI.hpp>
#include <functional>

namespace lippmann::cli {

struct RenderJob;  // render_run.h

/// What `render --gpu` does with the job: lippmann hands its command line
/// over to lippmann-hw, lippmann-hw renders on the GPU (render_on_gpu).
using GpuRender = std::function<void(const RenderJob& job)>;

/// A subcommand lippmann-hw defines and runs, named here once: for
/// lippmann's --help and for lippmann-hw's definition.
struct HandedOverCommand {
  const char* name;
  const char* summary;
};
inline constexpr HandedOverCommand kDevicesCommand{"devices",
                                                   "List cameras, GPIO chips and displays (DRM) on this machine"};
inline constexpr HandedOverCommand kTrackCommand{"track", "Track the pointing fingertip in stereo images"};

// Both programs.
void add_render(CLI::App& app, GpuRender gpu);

// lippmann.
void add_optics(CLI::App& app);
void add_reconstruct(CLI::App& app);
void add_export_scenes(CLI::App& app);
void add_synth(CLI::App& app);
void add_calibrate_stereo(CLI::App& app);

// lippmann-hw.
void add_track(CLI::App& app);
void add_devices(CLI::App& app);
void render_on_gpu(const RenderJob& job);

}  // namespace lippmann::cli
