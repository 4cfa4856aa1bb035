// What time-correct tracking costs per frame (issue 21): each tip
// estimator's update and prediction, and a view's image-motion fit, against
// the One Euro filter alone in the same run. scripts/bench-motion.py puts
// these beside each estimator's lag, jitter and error at photon time.

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "vision/tip_estimator.h"
#include "vision/view_motion.h"

namespace {

using lippmann::vision::Vec3;

/// 30 fps samples of a finger on a 25 mm circle at 313 mm/s, with noise.
std::vector<Vec3> circle_samples(int n) {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 0.3);
  std::vector<Vec3> s;
  for (int i = 0; i < n; ++i) {
    const double t = i / 30.0, w = 313.0 / 25;
    s.push_back({25 * std::cos(w * t) + noise(rng), 25 * std::sin(w * t) + noise(rng), 18 + 3 * noise(rng)});
  }
  return s;
}

void BM_TipEstimator(benchmark::State& state) {
  lippmann::vision::TipEstimatorParams p;
  p.kind = lippmann::vision::TipEstimatorParams::Kind(state.range(0));
  state.SetLabel(lippmann::vision::to_string(p.kind));
  const std::vector<Vec3> samples = circle_samples(300);
  auto e = lippmann::vision::make_tip_estimator(p);
  std::size_t i = 0;
  std::int64_t t = 0;
  for (auto _ : state) {
    e->update(samples[i], t);
    benchmark::DoNotOptimize(e->predict(t + 30'000'000));
    t += 33'333'333;
    i = (i + 1) % samples.size();
  }
}
BENCHMARK(BM_TipEstimator)
    ->Arg(int(lippmann::vision::TipEstimatorParams::Kind::one_euro))
    ->Arg(int(lippmann::vision::TipEstimatorParams::Kind::one_euro_predict))
    ->Arg(int(lippmann::vision::TipEstimatorParams::Kind::kalman))
    ->Arg(int(lippmann::vision::TipEstimatorParams::Kind::gated))
    ->Unit(benchmark::kNanosecond);

void BM_ViewMotion(benchmark::State& state) {
  lippmann::vision::ViewMotionParams p;
  p.model = state.range(0) == 0 ? lippmann::vision::ViewMotionParams::Model::velocity
                                : lippmann::vision::ViewMotionParams::Model::acceleration;
  p.history = state.range(0) == 0 ? 4 : 5;
  state.SetLabel(state.range(0) == 0 ? "velocity" : "acceleration");
  lippmann::vision::ViewMotion m(p);
  std::int64_t t = 0;
  double x = 100;
  for (auto _ : state) {
    m.observe(t, {x, 200});
    benchmark::DoNotOptimize(m.shift(t, t + 15'000'000));
    t += 33'333'333;
    x += 10;
  }
}
BENCHMARK(BM_ViewMotion)->Arg(0)->Arg(1)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
