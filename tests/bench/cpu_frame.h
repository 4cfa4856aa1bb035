#pragma once
// What the renderer benchmarks share: the default scene (built in, identical to
// scenes/default) and the CPU renderer's whole frame on a pool of
// state.range(0) threads, so that the CPU and GPU benchmarks time the same thing.

#include <benchmark/benchmark.h>

#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "service/thread_pool.h"
#include "synth/scene_art.h"

namespace lippmann::bench {

inline const formats::LoadedScene& default_scene() {
  static const formats::LoadedScene s = formats::finish_scene(synth::default_scene(), "default");
  return s;
}

inline void cpu_full_frame(benchmark::State& state) {
  const auto& s = default_scene();
  service::ThreadPool pool(int(state.range(0)));
  render::CpuRenderer r(s.scene, s.effects, pool.parallel_for());
  r.render();
  for (auto _ : state) {
    r.render();
    benchmark::DoNotOptimize(r.frame().pixels.data());
  }
  state.counters["threads"] = double(state.range(0));
}

}  // namespace lippmann::bench
