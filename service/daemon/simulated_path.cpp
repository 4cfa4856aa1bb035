#include "service/daemon/simulated_path.h"

#include <algorithm>
#include <cmath>

namespace lippmann::daemon {

using vision::Vec3;

namespace {

/// Uniform numbers from (seed, stream, index) alone, with a generator whose
/// output is fixed by its definition (splitmix64), not by a library's
/// distributions: a seed gives the same path on every machine.
class Draws {
 public:
  Draws(std::uint32_t seed, std::uint64_t stream, std::int64_t index)
      : state_(std::uint64_t(seed) * 0x9e3779b97f4a7c15ULL ^ stream * 0xc2b2ae3d27d4eb4fULL ^
               std::uint64_t(index) * 0x165667b19e3779f9ULL) {}

  double uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::uint64_t state_;
};

// The streams a seed's numbers are drawn from.
constexpr std::uint64_t kBlockStartStream = 1, kBlockStream = 2, kTremorStream = 3;

using L = ReachLimits;
constexpr int kReaches = L::kReachesPerBlock;
constexpr int kTries = 256;  // rejection sampling; each try succeeds with a probability of 1/4 or more

Vec3 point_in_box(Draws& d, const Vec3& center_mm) {
  const Vec3 h = L::kHalfExtentMm;
  return {center_mm.x + d.uniform(-h.x, h.x), center_mm.y + d.uniform(-h.y, h.y), center_mm.z + d.uniform(-h.z, h.z)};
}

bool reach_length_ok(const Vec3& a, const Vec3& b) {
  const double n = vision::norm(b - a);
  return n >= L::kMinDistanceMm && n <= L::kMaxDistanceMm;
}

/// The box's corner farthest from p: at least its half-diagonal (76 mm) away.
Vec3 farthest_corner(const Vec3& p, const Vec3& center_mm) {
  const Vec3 h = L::kHalfExtentMm;
  return {center_mm.x + (p.x > center_mm.x ? -h.x : h.x), center_mm.y + (p.y > center_mm.y ? -h.y : h.y),
          center_mm.z + (p.z > center_mm.z ? -h.z : h.z)};
}

/// Where block b starts; the previous block ends there, so both draw it from b alone.
Vec3 block_start(std::uint32_t seed, const Vec3& center_mm, std::int64_t block) {
  Draws d(seed, kBlockStartStream, block);
  return point_in_box(d, center_mm);
}

struct ReachBlock {
  std::array<Vec3, kReaches + 1> point;
  std::array<double, kReaches> move_s{}, hold_s{};
};

ReachBlock reach_block(std::uint32_t seed, const Vec3& center_mm, std::int64_t block) {
  ReachBlock b;
  b.point[0] = block_start(seed, center_mm, block);
  b.point[kReaches] = block_start(seed, center_mm, block + 1);
  Draws d(seed, kBlockStream, block);
  for (int i = 1; i < kReaches; ++i) {
    const Vec3& from = b.point[std::size_t(i - 1)];
    const bool last = i == kReaches - 1;  // must also reach the next block's start
    Vec3 p = farthest_corner(from, center_mm);
    for (int tries = 0; tries < kTries; ++tries) {
      const Vec3 q = point_in_box(d, center_mm);
      if (reach_length_ok(from, q) && (!last || reach_length_ok(q, b.point[kReaches]))) {
        p = q;
        break;
      }
    }
    b.point[std::size_t(i)] = p;
  }
  double moves_s = 0;
  for (double& m : b.move_s) moves_s += m = d.uniform(L::kMinMoveS, L::kMaxMoveS);
  // The holds fill the block: drawn in their range, then stretched about
  // its minimum to the time left, drawn again when one would leave the range.
  // The time left is between 1 and 1.5 s a reach, so equal holds always fit.
  const double holds_s = L::kBlockS - moves_s, spare_s = holds_s - kReaches * L::kMinHoldS;
  b.hold_s.fill(holds_s / kReaches);
  for (int tries = 0; tries < kTries; ++tries) {
    std::array<double, kReaches> h{};
    double drawn_spare_s = 0;
    for (double& x : h) drawn_spare_s += (x = d.uniform(L::kMinHoldS, L::kMaxHoldS)) - L::kMinHoldS;
    const double stretch = spare_s / drawn_spare_s;
    for (double& x : h) x = L::kMinHoldS + (x - L::kMinHoldS) * stretch;
    if (std::all_of(h.begin(), h.end(), [](double x) { return x <= L::kMaxHoldS; })) {
      b.hold_s = h;
      break;
    }
  }
  return b;
}

}  // namespace

Vec3 MinimumJerk::position_mm(double t_s) const {
  const double u = std::clamp(t_s / duration_s, 0.0, 1.0);
  const double s = u * u * u * (10 - 15 * u + 6 * u * u);
  return from_mm + s * (to_mm - from_mm);
}

Vec3 MinimumJerk::velocity_mm_s(double t_s) const {
  if (t_s <= 0 || t_s >= duration_s) return {};
  const double u = t_s / duration_s;
  return (30 * u * u * (1 - u) * (1 - u) / duration_s) * (to_mm - from_mm);
}

Vec3 MinimumJerk::acceleration_mm_s2(double t_s) const {
  if (t_s <= 0 || t_s >= duration_s) return {};
  const double u = t_s / duration_s;
  return (60 * u * (1 - u) * (1 - 2 * u) / (duration_s * duration_s)) * (to_mm - from_mm);
}

Reach reach_at(std::uint32_t seed, const Vec3& center_mm, double t_s) {
  t_s = std::max(t_s, 0.0);
  const auto block = std::int64_t(std::floor(t_s / L::kBlockS));
  const ReachBlock b = reach_block(seed, center_mm, block);
  double start_s = double(block) * L::kBlockS;
  for (std::size_t i = 0;; ++i) {
    const double reach_s = b.move_s[i] + b.hold_s[i];
    // The last reach also takes what rounding left of the block.
    if (t_s < start_s + reach_s || i + 1 == std::size_t(kReaches))
      return {start_s, {b.point[i], b.point[i + 1], b.move_s[i]}, b.hold_s[i]};
    start_s += reach_s;
  }
}

Vec3 Tremor::offset_mm(double t_s) const {
  const double mid = 0.5 * (amplitude_lo_mm + amplitude_hi_mm), wander = 0.5 * (amplitude_hi_mm - amplitude_lo_mm);
  const double amplitude = mid + wander * std::sin(2 * vision::kPi * kWanderHz * t_s + wander_phase_rad);
  return (amplitude * std::sin(2 * vision::kPi * frequency_hz * t_s + phase_rad)) * direction;
}

Tremor tremor_of(std::uint32_t seed) {
  Draws d(seed, kTremorStream, 0);
  Tremor t;
  const double z = d.uniform(-1, 1), azimuth = d.uniform(0, 2 * vision::kPi);  // uniform on the sphere
  const double r = std::sqrt(1 - z * z);
  t.direction = {r * std::cos(azimuth), r * std::sin(azimuth), z};
  t.frequency_hz = d.uniform(Tremor::kMinHz, Tremor::kMaxHz);
  t.phase_rad = d.uniform(0, 2 * vision::kPi);
  t.wander_phase_rad = d.uniform(0, 2 * vision::kPi);
  const double a = d.uniform(Tremor::kMinAmplitudeMm, Tremor::kMaxAmplitudeMm);
  const double b = d.uniform(Tremor::kMinAmplitudeMm, Tremor::kMaxAmplitudeMm);
  t.amplitude_lo_mm = std::min(a, b);
  t.amplitude_hi_mm = std::max(a, b);
  return t;
}

std::optional<Vec3> simulated_tip_display(const SimulationConfig& sim, double t_s) {
  if (t_s < sim.arrive_s) return std::nullopt;
  t_s -= sim.arrive_s;
  if (sim.absent_s > 0) {
    const double cycle = sim.present_s + sim.absent_s;
    if (std::fmod(t_s, cycle) >= sim.present_s) return std::nullopt;
  }
  switch (sim.path) {
    case SimulationConfig::Path::still:
      return sim.center_mm;
    case SimulationConfig::Path::tremor:
      return sim.center_mm + tremor_of(sim.seed).offset_mm(t_s);
    case SimulationConfig::Path::reach: {
      const Reach r = reach_at(sim.seed, sim.center_mm, t_s);
      return r.move.position_mm(t_s - r.start_s);
    }
    case SimulationConfig::Path::circle:
      break;
  }
  const double a = 2 * vision::kPi * t_s / sim.period_s;
  return Vec3{sim.center_mm.x + sim.radius_mm * std::cos(a), sim.center_mm.y + sim.radius_mm * std::sin(a),
              sim.center_mm.z + sim.depth_amplitude_mm * std::sin(2 * a)};
}

}  // namespace lippmann::daemon
