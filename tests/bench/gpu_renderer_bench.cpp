// GPU renderer speed on this machine's EGL (llvmpipe on the CI host) against
// the CPU renderer in the same run: the default scene at 1024 x 768, with the
// lens grid as designed (rotation 0, the separable ray tables) and, in the
// `_Rotated` cases, registered (rotated 0.3 degrees, measured pitch: the
// per-pixel lens table and the rotated shader variant), for the ratio.
//
//   build/tests/bench/gpu_renderer_bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true   (one command line)
//
// Read the medians and the GPU/CPU ratio, never single figures: the machine is
// shared. Counters: `alu_ops` and `fetches` per pixel of the generated shader
// (worst case: every layer hit), the figure to plan a board GPU with.

#include <GLES3/gl3.h>
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <memory>

#include "cpu_frame.h"
#include "render/gpu/gpu_renderer.h"

namespace lippmann {
namespace {

// The default scene, or the same scene on a registered lens sheet.
const formats::LoadedScene& scene(bool rotated) {
  static const formats::LoadedScene registered = [] {
    formats::LoadedScene s = bench::default_scene();
    s.scene.display.rotation_deg = 0.3;
    s.scene.display.lens_pitch_px = std::array<double, 2>{6.80, 6.81};
    return s;
  }();
  return rotated ? registered : bench::default_scene();
}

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

// The same on the rotated grid (the CPU's per-pixel path).
void BM_Cpu_Render_Rotated(benchmark::State& state) {
  const auto& s = scene(true);
  service::ThreadPool pool(int(state.range(0)));
  render::CpuRenderer r(s.scene, s.effects, pool.parallel_for());
  r.render();
  for (auto _ : state) {
    r.render();
    benchmark::DoNotOptimize(r.frame().pixels.data());
  }
  state.counters["threads"] = double(state.range(0));
}
BENCHMARK(BM_Cpu_Render_Rotated)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// What tests and previews get: draw into the offscreen framebuffer + glReadPixels.
void draw_readback(benchmark::State& state, bool rotated) {
  const auto& s = scene(rotated);
  render::gpu::GpuRenderer r(context(), s.scene, s.effects);
  for (int i = 0; i < 3; ++i) r.render();  // shader JIT and first-use costs
  for (auto _ : state) {
    r.render();
    benchmark::DoNotOptimize(r.frame().pixels.data());
  }
  add_op_counters(state, r);
}
void BM_Gpu_DrawReadback(benchmark::State& state) {
  draw_readback(state, false);
}
void BM_Gpu_DrawReadback_Rotated(benchmark::State& state) {
  draw_readback(state, true);
}
BENCHMARK(BM_Gpu_DrawReadback)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gpu_DrawReadback_Rotated)->Unit(benchmark::kMillisecond)->UseRealTime();

// What the display path costs: the draw alone, waited for with glFinish.
void draw_only(benchmark::State& state, bool rotated) {
  const auto& s = scene(rotated);
  render::gpu::GpuRenderer r(context(), s.scene, s.effects);
  for (int i = 0; i < 3; ++i) r.render();
  for (auto _ : state) {
    r.draw(r.offscreen_framebuffer());
    glFinish();
  }
  add_op_counters(state, r);
}
void BM_Gpu_DrawOnly(benchmark::State& state) {
  draw_only(state, false);
}
void BM_Gpu_DrawOnly_Rotated(benchmark::State& state) {
  draw_only(state, true);
}
BENCHMARK(BM_Gpu_DrawOnly)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gpu_DrawOnly_Rotated)->Unit(benchmark::kMillisecond)->UseRealTime();

// The interactive path: move the boat, draw and read back.
void move_draw_readback(benchmark::State& state, bool rotated) {
  const auto& s = scene(rotated);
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
void BM_Gpu_MoveDrawReadback(benchmark::State& state) {
  move_draw_readback(state, false);
}
void BM_Gpu_MoveDrawReadback_Rotated(benchmark::State& state) {
  move_draw_readback(state, true);
}
BENCHMARK(BM_Gpu_MoveDrawReadback)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gpu_MoveDrawReadback_Rotated)->Unit(benchmark::kMillisecond)->UseRealTime();

// What a display change costs (new ray tables; the rotated grid's per-pixel
// lens texture): set_display alternating between two registrations of the
// same variant, so no compile is timed.
void display_change(benchmark::State& state, bool rotated) {
  const auto& s = scene(rotated);
  render::gpu::GpuRenderer r(context(), s.scene, s.effects);
  render::DisplayParams a = s.scene.display, b = a;
  b.panel_offset_x_mm += 0.01;
  r.render();
  int frame = 0;
  for (auto _ : state) {
    r.set_display(frame++ % 2 ? a : b);
    glFinish();
  }
  state.counters["compiles"] = r.program_compiles();
}
void BM_Gpu_SetDisplay(benchmark::State& state) {
  display_change(state, false);
}
void BM_Gpu_SetDisplay_Rotated(benchmark::State& state) {
  display_change(state, true);
}
BENCHMARK(BM_Gpu_SetDisplay)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gpu_SetDisplay_Rotated)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace lippmann

BENCHMARK_MAIN();
