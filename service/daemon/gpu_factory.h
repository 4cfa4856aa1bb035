#pragma once
// What the daemon makes on the GPU, in one place: the GPU renderer of a scene
// and the panel the GPU draws into (GbmSink). The render path
// (render_backend.cpp, output.cpp, presenter.cpp) asks here and includes
// neither the GPU renderer's nor the GBM sink's header (they need GLES's),
// so that it compiles alike in a build with the GPU and in one without
// (LIPPMANN_WITH_GPU=OFF, docs/architecture.md "Optional features"), where
// gpu_factory_absent.cpp stands in for gpu_factory.cpp and gbm_sink.cpp.

#include <memory>
#include <string>

#include "drivers/gbm_scanout.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "service/daemon/frame_sink.h"
#include "service/daemon/gpu_target.h"

namespace lippmann::daemon {

/// Empty where the GPU may be tried; else why not, which the backend gives
/// as its reason to draw on the CPU: a build without one ("this build has
/// none (LIPPMANN_WITH_GPU=OFF)"), or a process that may not map memory
/// written and executed (MemoryDenyWriteExecute=, found by trying).
std::string gpu_absent();

/// A renderer and, when it is the GPU's, the same renderer typed (it can then
/// draw straight into a GpuTarget on its context).
struct TypedRenderer {
  std::unique_ptr<render::Renderer> renderer;
  render::gpu::GpuRenderer* gpu = nullptr;
  render::gpu::EglContext* gpu_context = nullptr;  ///< the context `gpu` draws with
};

/// A GPU renderer for `scene` on `context`, drawn once (the textures
/// uploaded, the program compiled). Throws render::gpu::GpuError.
TypedRenderer make_gpu_renderer(render::gpu::EglContext& context, const render::Scene& scene,
                                const render::Effects& effects);

/// A panel sink the GPU draws into, and its GpuTarget (the same object).
struct GpuSink {
  std::unique_ptr<FrameSink> sink;
  GpuTarget* target = nullptr;
};

/// The panel through GBM scanout (gbm_sink.h). Throws (drivers::DeviceError,
/// render::gpu::GpuError) naming what is missing: the caller then feeds the
/// panel through dumb buffers.
GpuSink open_gpu_sink(const drivers::GbmScanoutConfig& config);

}  // namespace lippmann::daemon
