// The simulated fingertip's paths (service/daemon/simulated_path.h): the
// minimum-jerk profile, the reaches' rules, the tremor's amplitude and
// frequency, determinism by seed, the present/absent cycle on every path.

#include "service/daemon/simulated_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace lippmann::daemon {
namespace {

using vision::Vec3;

TEST(SimulatedPath, MinimumJerkStartsAndStopsAtRestWithItsPeakSpeedInTheMiddle) {
  const MinimumJerk m{{10, -20, 15}, {70, 40, 25}, 0.5};
  const double distance_mm = vision::norm(m.to_mm - m.from_mm);
  EXPECT_LT(vision::norm(m.position_mm(0) - m.from_mm), 1e-12);
  EXPECT_LT(vision::norm(m.position_mm(m.duration_s) - m.to_mm), 1e-12);
  EXPECT_LT(vision::norm(m.position_mm(-1) - m.from_mm), 1e-12);                      // before: at the start
  EXPECT_LT(vision::norm(m.position_mm(9) - m.to_mm), 1e-12);                         // after: at the end
  EXPECT_LT(vision::norm(m.position_mm(0.25) - 0.5 * (m.from_mm + m.to_mm)), 1e-12);  // symmetric
  for (const double t : {0.0, m.duration_s}) {
    EXPECT_EQ(vision::norm(m.velocity_mm_s(t)), 0.0) << t;
    EXPECT_EQ(vision::norm(m.acceleration_mm_s2(t)), 0.0) << t;
  }
  // Near the ends speed and acceleration vanish (as t^2 and t), continuously.
  EXPECT_LT(vision::norm(m.velocity_mm_s(1e-4)), 1e-3);
  const double peak_acceleration_mm_s2 = 10 / std::sqrt(3.0) * distance_mm / (m.duration_s * m.duration_s);
  EXPECT_LT(vision::norm(m.acceleration_mm_s2(1e-4)), 0.01 * peak_acceleration_mm_s2);
  EXPECT_NEAR(vision::norm(m.velocity_mm_s(0.25)), 1.875 * distance_mm / m.duration_s, 1e-9);
  double peak_mm_s = 0;
  for (int i = 0; i <= 1000; ++i) {
    const double t = m.duration_s * i / 1000.0;
    peak_mm_s = std::max(peak_mm_s, vision::norm(m.velocity_mm_s(t)));
    // The derivatives are the position's (central differences).
    const double h = 1e-5;
    if (t > h && t < m.duration_s - h) {
      const Vec3 v = (1 / (2 * h)) * (m.position_mm(t + h) - m.position_mm(t - h));
      const Vec3 a = (1 / (2 * h)) * (m.velocity_mm_s(t + h) - m.velocity_mm_s(t - h));
      EXPECT_LT(vision::norm(v - m.velocity_mm_s(t)), 1e-4) << t;
      EXPECT_LT(vision::norm(a - m.acceleration_mm_s2(t)), 1e-2) << t;
    }
  }
  EXPECT_NEAR(peak_mm_s, 1.875 * distance_mm / m.duration_s, 1e-6);
}

TEST(SimulatedPath, ReachesKeepTheirRulesAndFollowOneAnother) {
  const Vec3 center{0, 0, 18};
  using L = ReachLimits;
  for (std::uint32_t seed : {1u, 2u, 77u}) {
    double t_s = 0;
    Vec3 at = reach_at(seed, center, 0).move.from_mm;
    for (int i = 0; i < 3 * L::kReachesPerBlock; ++i) {  // three blocks and their joins
      const Reach r = reach_at(seed, center, t_s);
      EXPECT_NEAR(r.start_s, t_s, 1e-6) << seed << " reach " << i;
      EXPECT_LT(vision::norm(r.move.from_mm - at), 1e-9) << "the reach starts where the last ended";
      const double d = vision::norm(r.move.to_mm - r.move.from_mm);
      EXPECT_GE(d, L::kMinDistanceMm) << seed << " reach " << i;
      EXPECT_LE(d, L::kMaxDistanceMm) << seed << " reach " << i;
      EXPECT_GE(r.move.duration_s, L::kMinMoveS);
      EXPECT_LE(r.move.duration_s, L::kMaxMoveS);
      EXPECT_GE(r.hold_s, L::kMinHoldS - 1e-9);
      EXPECT_LE(r.hold_s, L::kMaxHoldS + 1e-9);
      for (const Vec3 p : {r.move.from_mm, r.move.to_mm}) {
        EXPECT_LE(std::abs(p.x - center.x), L::kHalfExtentMm.x);
        EXPECT_LE(std::abs(p.y - center.y), L::kHalfExtentMm.y);
        EXPECT_LE(std::abs(p.z - center.z), L::kHalfExtentMm.z);
      }
      // Holding still at the end until the next reach.
      const double hold_mid_s = r.start_s + r.move.duration_s + 0.5 * r.hold_s;
      EXPECT_EQ(reach_at(seed, center, hold_mid_s).start_s, r.start_s);
      at = r.move.to_mm;
      t_s = r.start_s + (r.move.duration_s + r.hold_s) + 1e-9;  // just into the next reach
    }
    EXPECT_NEAR(t_s, 3 * L::kBlockS, 1e-6) << "the blocks are filled";
  }
}

TEST(SimulatedPath, SeededPathsRepeatWithTheirSeedAndDifferWithAnother) {
  SimulationConfig a;
  a.arrive_s = 0;
  for (const auto path : {SimulationConfig::Path::reach, SimulationConfig::Path::tremor}) {
    a.path = path;
    SimulationConfig b = a;
    SimulationConfig other = a;
    other.seed = a.seed + 1;
    double differs_mm = 0;
    for (int i = 0; i < 1460; ++i) {  // 20 s, at steps that are no period's
      const double t = 0.0137 * i;
      const auto pa = simulated_tip_display(a, t), pb = simulated_tip_display(b, t);
      ASSERT_TRUE(pa && pb);
      EXPECT_EQ(vision::norm(*pa - *pb), 0.0) << t;
      differs_mm = std::max(differs_mm, vision::norm(*pa - *simulated_tip_display(other, t)));
    }
    EXPECT_GT(differs_mm, path == SimulationConfig::Path::reach ? 20.0 : 0.05);
  }
}

TEST(SimulatedPath, TremorIsPhysiologicalItsAmplitudeAndFrequencyInRange) {
  SimulationConfig sim;
  sim.path = SimulationConfig::Path::tremor;
  sim.arrive_s = 0;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    sim.seed = seed;
    const Tremor tremor = tremor_of(seed);
    // 4 s at 5 kHz: the displacement along the tremor's direction.
    double peak_mm = 0, previous = 0;
    int crossings = 0;
    const double duration_s = 4, step_s = 2e-4;
    for (int i = 0; i < int(duration_s / step_s); ++i) {
      const double t = i * step_s;
      const Vec3 d = *simulated_tip_display(sim, t) - sim.center_mm;
      const double along = vision::dot(d, tremor.direction);
      EXPECT_LT(vision::norm(d - along * tremor.direction), 1e-12);  // one direction
      peak_mm = std::max(peak_mm, std::abs(along));
      if (t > 0 && (along > 0) != (previous > 0)) ++crossings;
      previous = along;
    }
    EXPECT_GE(peak_mm, Tremor::kMinAmplitudeMm) << seed;
    EXPECT_LE(peak_mm, Tremor::kMaxAmplitudeMm) << seed;
    const double frequency_hz = crossings / (2 * duration_s);
    EXPECT_GE(frequency_hz, Tremor::kMinHz - 0.25) << seed;
    EXPECT_LE(frequency_hz, Tremor::kMaxHz + 0.25) << seed;
    EXPECT_NEAR(frequency_hz, tremor.frequency_hz, 0.25) << seed;
  }
}

TEST(SimulatedPath, EveryPathComesAndGoesWithTheHand) {
  SimulationConfig sim;
  sim.arrive_s = 1;
  sim.present_s = 1;
  sim.absent_s = 0.5;
  for (const auto path : {SimulationConfig::Path::circle, SimulationConfig::Path::still, SimulationConfig::Path::reach,
                          SimulationConfig::Path::tremor}) {
    sim.path = path;
    EXPECT_FALSE(simulated_tip_display(sim, 0.5));  // not arrived yet
    EXPECT_TRUE(simulated_tip_display(sim, 1.2));
    EXPECT_FALSE(simulated_tip_display(sim, 2.2));  // away
    EXPECT_TRUE(simulated_tip_display(sim, 2.7));   // back
  }
  sim.path = SimulationConfig::Path::still;
  EXPECT_EQ(*simulated_tip_display(sim, 1.2), sim.center_mm);
}

}  // namespace
}  // namespace lippmann::daemon
