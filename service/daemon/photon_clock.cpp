#include "service/daemon/photon_clock.h"

#include <algorithm>
#include <limits>
#include <vector>

namespace lippmann::daemon {

namespace {

/// A flip interval shorter than this is no refresh (two events at one
/// vblank); one longer is no panel's (a stall, a paused loop).
constexpr std::int64_t kMinPeriodNs = 4'000'000, kMaxPeriodNs = 100'000'000;
constexpr std::size_t kFlipsKept = 32;
/// The costs whose median is the next frame's: about half a second.
constexpr std::size_t kCostsKept = 15;

void keep(std::deque<std::int64_t>& v, std::int64_t ns) {
  v.push_back(std::max<std::int64_t>(0, ns));
  while (v.size() > kCostsKept) v.pop_front();
}

}  // namespace

std::int64_t PhotonClock::median(const std::deque<std::int64_t>& v) {
  if (v.empty()) return 0;
  std::vector<std::int64_t> s(v.begin(), v.end());
  std::nth_element(s.begin(), s.begin() + std::ptrdiff_t(s.size() / 2), s.end());
  return s[s.size() / 2];
}

void PhotonClock::presented(std::int64_t start_ns, std::int64_t end_ns) {
  keep(costs_, end_ns - start_ns);
}

void PhotonClock::moved(std::int64_t ns) {
  keep(moves_, ns);
}

void PhotonClock::flipped(std::int64_t flip_ns) {
  if (!flips_.empty() && flip_ns <= flips_.back()) flips_.clear();  // a clock that went back: start afresh
  flips_.push_back(flip_ns);
  while (flips_.size() > kFlipsKept) flips_.pop_front();
}

void PhotonClock::restart() {
  flips_.clear();
}

std::int64_t PhotonClock::period_ns() const {
  std::int64_t best = std::numeric_limits<std::int64_t>::max();
  for (std::size_t i = 1; i < flips_.size(); ++i) {
    const std::int64_t d = flips_[i] - flips_[i - 1];
    if (d >= kMinPeriodNs && d <= kMaxPeriodNs) best = std::min(best, d);
  }
  return best == std::numeric_limits<std::int64_t>::max() ? 0 : best;
}

std::int64_t PhotonClock::photon_of_ready(std::int64_t ready) const {
  const std::int64_t period = period_ns();
  if (period == 0) return ready;  // headless, or the panel's refresh not known yet
  const std::int64_t last = flips_.back();
  const std::int64_t k = ready <= last ? 1 : (ready - last + period - 1) / period;
  return last + std::max<std::int64_t>(k, 1) * period + period / 2;
}

}  // namespace lippmann::daemon
