// CPU renderer benchmarks (issue 2): the default scene at 1024 x 768 on 1 and
// 2 threads against the straightforward scalar renderer in the same run, the
// cost of moving the interactive layer, the cost of each effect, and what
// accuracy costs: supersampling N = 1..4 against an 8 x 8 reference
// (counter psnr_db). scripts/bench-render.py turns the JSON into the table
// and the plot in docs/bench/ (shown in docs/benchmarks.md).

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>

#include "cpu_frame.h"
#include "render/reference_renderer.h"

namespace lippmann {
namespace {

using bench::default_scene;

void BM_ScalarBaseline(benchmark::State& state) {
  const auto& s = default_scene();
  for (auto _ : state) {
    render::ImageRGBA8 img = render::render_reference(s.scene, s.effects);
    benchmark::DoNotOptimize(img.pixels.data());
  }
}
BENCHMARK(BM_ScalarBaseline)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FullFrame(benchmark::State& state) {
  bench::cpu_full_frame(state);
}
BENCHMARK(BM_FullFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MoveInteractive(benchmark::State& state) {
  const auto& s = default_scene();
  service::ThreadPool pool(int(state.range(0)));
  render::CpuRenderer r(s.scene, s.effects, pool.parallel_for());
  r.render();
  const int inter = render::interactive_layer(s.scene);
  const render::Layer base = r.layer(inter);
  long long i = 0, pixels = 0;
  for (auto _ : state) {
    const double a = 2.0 * M_PI * double(i++ % 60) / 60.0;
    pixels += r.move_layer(inter, base.center_x_mm + 5 * std::cos(a), base.center_y_mm + 5 * std::sin(a), base.depth_mm)
                  .pixels_recomputed;
  }
  state.counters["pixels_recomputed"] = double(pixels) / double(std::max<long long>(1, i));
}
BENCHMARK(BM_MoveInteractive)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Effects: 0 = none, 1 = occlusion, 2 = alpha, 3 = both (the default scene's needs).
void BM_Effects(benchmark::State& state) {
  const auto& s = default_scene();
  render::Effects fx;
  fx.occlusion = state.range(0) & 1;
  fx.alpha = state.range(0) & 2;
  render::CpuRenderer r(s.scene, fx);
  for (auto _ : state) {
    r.render();
    benchmark::DoNotOptimize(r.frame().pixels.data());
  }
  state.counters["occlusion"] = fx.occlusion;
  state.counters["alpha"] = fx.alpha;
}
BENCHMARK(BM_Effects)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();

const render::ImageRGBA8& reference_8x8() {
  static const render::ImageRGBA8 ref = [] {
    render::Effects fx = default_scene().effects;
    fx.supersample = 8;
    service::ThreadPool pool(2);
    render::CpuRenderer r(default_scene().scene, fx, pool.parallel_for());
    r.render();
    return r.frame();
  }();
  return ref;
}

void BM_Supersample(benchmark::State& state) {
  const auto& s = default_scene();
  render::Effects fx = s.effects;
  fx.supersample = int(state.range(0));
  render::CpuRenderer r(s.scene, fx);
  r.render();
  for (auto _ : state) {
    r.render();
    benchmark::DoNotOptimize(r.frame().pixels.data());
  }
  state.counters["supersample"] = fx.supersample;
  state.counters["psnr_db"] = render::psnr_rgb(r.frame(), reference_8x8());
}
BENCHMARK(BM_Supersample)->Arg(1)->Arg(2)->Arg(3)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

// The lens sheet's registration (issue 13): the default scene on a sheet
// turned 0.3 degree with a measured pitch, against the same scene unturned,
// on one thread. 0: rotation 0 (the separable path), 1: turned (the rotated
// path), 2: turned, the scalar reference (the oracle, the baseline),
// 3: turned, moving the boat.
const formats::LoadedScene& turned_scene() {
  static const formats::LoadedScene s = [] {
    formats::LoadedScene t = default_scene();
    t.scene.display.rotation_deg = 0.3;
    t.scene.display.lens_pitch_px = std::array<double, 2>{6.8157, 6.7981};
    return t;
  }();
  return s;
}

void BM_Registration(benchmark::State& state) {
  const int mode = int(state.range(0));
  const auto& s = mode == 0 ? default_scene() : turned_scene();
  if (mode == 2) {
    for (auto _ : state) {
      render::ImageRGBA8 img = render::render_reference(s.scene, s.effects);
      benchmark::DoNotOptimize(img.pixels.data());
    }
    return;
  }
  render::CpuRenderer r(s.scene, s.effects);
  r.render();
  if (mode == 3) {
    const int inter = render::interactive_layer(s.scene);
    const render::Layer base = r.layer(inter);
    long long i = 0, pixels = 0;
    for (auto _ : state) {
      const double a = 2.0 * M_PI * double(i++ % 60) / 60.0;
      pixels +=
          r.move_layer(inter, base.center_x_mm + 5 * std::cos(a), base.center_y_mm + 5 * std::sin(a), base.depth_mm)
              .pixels_recomputed;
    }
    state.counters["pixels_recomputed"] = double(pixels) / double(std::max<long long>(1, i));
    return;
  }
  for (auto _ : state) {
    r.render();
    benchmark::DoNotOptimize(r.frame().pixels.data());
  }
}
BENCHMARK(BM_Registration)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();

// What a new registration costs before the first frame (each live adjustment
// in align mode pays it): the ray tables, 0: unturned, 1: turned.
void BM_RegistrationGeometry(benchmark::State& state) {
  const auto& s = state.range(0) == 0 ? default_scene() : turned_scene();
  for (auto _ : state) {
    render::RayGeometry g = render::make_ray_geometry(s.scene.display, 1, false);
    benchmark::DoNotOptimize(&g);
  }
}
BENCHMARK(BM_RegistrationGeometry)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace lippmann

BENCHMARK_MAIN();
