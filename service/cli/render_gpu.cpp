// `lippmann render --gpu`, in lippmann-hw: the job on the GPU renderer (GLES 3
// through headless EGL), with the CPU path's output and the GL renderer's name.

#include "render/gpu/egl_context.h"
#include "render/gpu/gpu_renderer.h"
#include "service/cli/commands.h"
#include "service/cli/render_run.h"

namespace lippmann::cli {

void render_on_gpu(const RenderJob& job) {
  auto ctx = render::gpu::EglContext::headless();
  render::gpu::GpuRenderer r(*ctx, job.scene.scene, job.effects);
  run_render(
      r, job, "gpu",
      {{"gpu_renderer", ctx->info().gl_renderer}, {"egl_platform", render::gpu::to_string(ctx->info().platform)}},
      true);
}

}  // namespace lippmann::cli
