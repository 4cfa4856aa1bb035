// The daemon's whole loop in simulated mode (issue 5): per-stage and
// capture-to-present latency (p50, p99), frame rate and peak RSS, with the
// simulated cameras free-running (a new pair whenever the loop asks) so the
// loop and the camera thread set the rate. Baseline in the same run: the
// simulated cameras' synthesis alone (it runs on its own thread beside the
// loop, as real cameras do, and shares the machine's two cores with it).
//
//   build/tests/bench/daemon_loop_bench --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "service/daemon/daemon.h"
#include "service/daemon/log.h"
#include "service/daemon/simulated_stereo.h"
#include "service/thread_pool.h"
#include "synth/hand.h"

namespace {

namespace fs = std::filesystem;
using namespace lippmann;

fs::path bench_config(int threads) {
  const fs::path dir = fs::temp_directory_path() / ("lippmann_daemon_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::path file = dir / "lippmann.toml";
  std::ofstream(file) << "[control]\ndir = \"" << (dir / "run").string() << "\"\n[state]\ndir = \""
                      << (dir / "state").string() << "\"\n[scenes]\ndir = \"" << (dir / "no-scenes").string()
                      << "\"\n[output]\nthreads = " << threads << "\n[simulation]\nfps = 0\n";
  return file;
}

void BM_DaemonLoop(benchmark::State& state) {
  daemon::set_log_threshold(daemon::LogLevel::error);
  const int frames = int(state.range(0)), threads = int(state.range(1));
  nlohmann::json status;
  double seconds = 0;
  for (auto _ : state) {
    daemon::DaemonOptions o;
    o.config_file = bench_config(threads);
    o.simulate = true;
    o.max_frames = std::uint64_t(frames);
    daemon::Daemon d(o);
    const auto t0 = std::chrono::steady_clock::now();
    d.run();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    status = d.status();
  }
  for (const char* k : {"capture_to_present", "track", "render", "present", "simulated_capture"}) {
    state.counters[std::string(k) + "_p50_ms"] = status["latency_ms"][k]["p50"].get<double>();
    state.counters[std::string(k) + "_p99_ms"] = status["latency_ms"][k]["p99"].get<double>();
  }
  state.counters["fps"] = double(frames) * double(state.iterations()) / seconds;
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["peak_rss_mb"] = double(ru.ru_maxrss) / 1024.0;
}
BENCHMARK(BM_DaemonLoop)->Args({120, 1})->Args({120, 2})->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_SimulatedCamerasAlone(benchmark::State& state) {
  service::ThreadPool pool(int(state.range(0)));
  const vision::Rig rig;
  synth::HandPose pose;
  const synth::SynthEffects fx;
  for (auto _ : state) {
    synth::StereoFrame f = synth::render_stereo(rig, pose, fx, pool.parallel_for());
    benchmark::DoNotOptimize(f.image[0].pixels.data());
  }
}
BENCHMARK(BM_SimulatedCamerasAlone)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// What the simulated cameras render now: one camera's view at a time (each
// at its own exposure instant), the wall cached, on the camera thread alone.
void BM_SimulatedCameraView(benchmark::State& state) {
  const vision::Rig rig;
  const daemon::SimulationConfig sim;
  const synth::HandPose pose = daemon::simulated_pose(daemon::simulated_mount(sim), sim.center_mm);
  synth::SynthEffects fx;
  fx.wall = std::make_shared<const std::array<common::BgrImage, 2>>(synth::render_wall(rig, fx));
  fx.views = {true, false};
  for (auto _ : state) {
    synth::StereoFrame f = synth::render_stereo(rig, pose, fx);
    benchmark::DoNotOptimize(f.image[0].pixels.data());
  }
}
BENCHMARK(BM_SimulatedCameraView)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
