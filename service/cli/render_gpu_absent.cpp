// `lippmann render --gpu` in a build without the GPU (LIPPMANN_WITH_GPU=OFF,
// docs/architecture.md "Optional features"): a run-time failure (exit 1)
// that says so, as on a machine without EGL; without --gpu the CPU renders.

#include "common/build_features.h"
#include "render/gpu/egl_context.h"
#include "service/cli/commands.h"

namespace lippmann::cli {

void render_on_gpu(const RenderJob& /*job*/) {
  throw render::gpu::GpuError("--gpu: " + common::none_built_message(common::kGpu) + "; without --gpu the CPU renders");
}

}  // namespace lippmann::cli
