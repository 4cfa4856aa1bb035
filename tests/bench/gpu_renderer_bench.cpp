// GPU renderer speed on this machine's EGL (llvmpipe on the CI host) against
// the CPU renderer in the same run: the default scene at 1024 x 768.
//
//   build/tests/bench/gpu_renderer_bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true   (one command line)
//
// Read the medians and the GPU/CPU ratio, never single figures: the machine is
// shared. Counters: `alu_ops` and `fetches` per pixel of the generated shader
// (worst case: every layer hit), the figure to plan a board GPU with.

#include <GLES3/gl3.h>
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "cpu_frame.h"
#include "render/gpu/gpu_renderer.h"

namespace lippmann {
namespace {

using bench::default_scene;

render::gpu::EglContext& context() {
  static const std::unique_ptr<render::gpu::EglContext> ctx = render::gpu::EglContext::headless();
  return *ctx;
}

void add_op_counters(benchmark::State& state, const render::gpu::GpuRenderer& r) {
  const auto ops = r.op_count().worst_pixel();
  state.counters["alu_ops"] = ops.alu;
  state.counters["fetches"] = ops.fetches;
  state.SetLabel(context().info().gl_renderer);
}

// The CPU renderer, whole frame, on a pool of state.range(0) threads.
void BM_Cpu_Render(benchmark::State& state) {
  bench::cpu_full_frame(state);
}
BENCHMARK(BM_Cpu_Render)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// What tests and previews get: draw into the offscreen framebuffer + glReadPixels.
void BM_Gpu_DrawReadback(benchmark::State& state) {
  const auto& s = default_scene();
  render::gpu::GpuRenderer r(context(), s.scene, s.effects);
  for (int i = 0; i < 3; ++i) r.render();  // shader JIT and first-use costs
  for (auto _ : state) {
    r.render();
    benchmark::DoNotOptimize(r.frame().pixels.data());
  }
  add_op_counters(state, r);
}
BENCHMARK(BM_Gpu_DrawReadback)->Unit(benchmark::kMillisecond)->UseRealTime();

// What the display path costs: the draw alone, waited for with glFinish.
void BM_Gpu_DrawOnly(benchmark::State& state) {
  const auto& s = default_scene();
  render::gpu::GpuRenderer r(context(), s.scene, s.effects);
  for (int i = 0; i < 3; ++i) r.render();
  for (auto _ : state) {
    r.draw(r.offscreen_framebuffer());
    glFinish();
  }
  add_op_counters(state, r);
}
BENCHMARK(BM_Gpu_DrawOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

// The interactive path: move the boat, draw and read back.
void BM_Gpu_MoveDrawReadback(benchmark::State& state) {
  const auto& s = default_scene();
  render::gpu::GpuRenderer r(context(), s.scene, s.effects);
  const int inter = render::interactive_layer(s.scene);
  for (int i = 0; i < 3; ++i) r.render();
  int frame = 0;
  for (auto _ : state) {
    const double a = 0.1 * frame++;
    r.move_layer(inter, 5.0 * std::cos(a), 5.0 * std::sin(a), 18.0);
    r.render();
  }
  add_op_counters(state, r);
}
BENCHMARK(BM_Gpu_MoveDrawReadback)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace lippmann

BENCHMARK_MAIN();
