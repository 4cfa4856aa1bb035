#include "service/daemon/gpu_factory.h"

#include "render/gpu/gpu_renderer.h"
#include "service/daemon/gbm_sink.h"

namespace lippmann::daemon {

std::string gpu_absent() {
  return {};
}

TypedRenderer make_gpu_renderer(render::gpu::EglContext& context, const render::Scene& scene,
                                const render::Effects& effects) {
  auto gpu = std::make_unique<render::gpu::GpuRenderer>(context, scene, effects);
  gpu->render();
  render::gpu::GpuRenderer* typed = gpu.get();
  return {std::move(gpu), typed, &context};
}

GpuSink open_gpu_sink(const drivers::GbmScanoutConfig& config) {
  auto gbm = std::make_unique<GbmSink>(config);
  GpuTarget* target = gbm.get();
  return {std::move(gbm), target};
}

}  // namespace lippmann::daemon
