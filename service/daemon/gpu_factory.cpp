#include "service/daemon/gpu_factory.h"

#include <sys/mman.h>

#include <cerrno>

#include "common/errno_text.h"
#include "render/gpu/gpu_renderer.h"
#include "service/daemon/gbm_sink.h"

namespace lippmann::daemon {

namespace {

// Whether this process may map memory that is written and executed, as
// Mesa's shader compilers (llvmpipe's JIT, a GPU driver's backend) need:
// under the unit's MemoryDenyWriteExecute=yes (its drop-in for
// render.backend = "cpu", lippmann-generator) a seccomp filter refuses it
// with EPERM. Tried, once: a filter is never lifted within a process.
std::string executable_memory_refused() {
  void* p = ::mmap(nullptr, 4096, PROT_READ | PROT_WRITE | PROT_EXEC, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p != MAP_FAILED) {
    ::munmap(p, 4096);
    return {};
  }
  return "memory that is written and executed is refused (" + errno_text(errno) +
         ": the unit's MemoryDenyWriteExecute=yes, which lippmann-generator sets while render.backend = \"cpu\"), "
         "so no shader compiler can run; after changing render.backend, `systemctl daemon-reload` and a restart";
}

}  // namespace

std::string gpu_absent() {
  static const std::string why = executable_memory_refused();
  return why;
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
