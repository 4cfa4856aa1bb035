// gpu_factory.h in a build without the GPU (LIPPMANN_WITH_GPU=OFF,
// docs/architecture.md "Optional features"): the backend is told why and
// draws on the CPU; a panel is fed through dumb buffers.

#include "common/build_features.h"
#include "render/gpu/egl_context.h"
#include "service/daemon/gpu_factory.h"

namespace lippmann::daemon {

std::string gpu_absent() {
  return common::none_built(common::kGpu);
}

TypedRenderer make_gpu_renderer(render::gpu::EglContext& /*context*/, const render::Scene& /*scene*/,
                                const render::Effects& /*effects*/) {
  throw render::gpu::GpuError(common::none_built_message(common::kGpu));
}

GpuSink open_gpu_sink(const drivers::GbmScanoutConfig& /*config*/) {
  throw render::gpu::GpuError(common::none_built_message(common::kGpu));
}

}  // namespace lippmann::daemon
