#include "drivers/stereo_pairer.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace lippmann::drivers {

StereoPairer::StereoPairer(std::int64_t max_skew_ns, std::size_t max_queue)
    : max_skew_ns_(max_skew_ns), max_queue_(max_queue) {
  if (max_skew_ns < 0) throw std::invalid_argument("StereoPairer: max_skew_ns must be >= 0");
  if (max_queue < 1) throw std::invalid_argument("StereoPairer: max_queue must be >= 1");
}

void StereoPairer::push(std::deque<Frame>& queue, std::uint64_t& dropped, Frame frame) const {
  // A timestamp going backwards (a camera reopened, a driver bug) would break
  // the ordering every decision below relies on: drop what is queued.
  if (!queue.empty() && frame.exposure_mid_ns() < queue.back().exposure_mid_ns()) {
    dropped += queue.size();
    queue.clear();
  }
  queue.push_back(std::move(frame));
  while (queue.size() > max_queue_) {
    queue.pop_front();
    ++dropped;
  }
}

void StereoPairer::push_left(Frame frame) {
  push(left_, stats_.dropped_left, std::move(frame));
}
void StereoPairer::push_right(Frame frame) {
  push(right_, stats_.dropped_right, std::move(frame));
}

std::optional<StereoPair> StereoPairer::pop() {
  while (!left_.empty() && !right_.empty()) {
    const Frame& l = left_.front();
    const Frame& r = right_.front();
    const std::int64_t d = l.exposure_mid_ns() - r.exposure_mid_ns();
    if (std::llabs(d) <= max_skew_ns_) {
      // The earlier of the two may have a successor on its own side that is
      // even closer to the other one: then the earlier frame is the odd one out.
      if (d < 0 && left_.size() > 1 && std::llabs(left_[1].exposure_mid_ns() - r.exposure_mid_ns()) < -d) {
        left_.pop_front();
        ++stats_.dropped_left;
        continue;
      }
      if (d > 0 && right_.size() > 1 && std::llabs(right_[1].exposure_mid_ns() - l.exposure_mid_ns()) < d) {
        right_.pop_front();
        ++stats_.dropped_right;
        continue;
      }
      StereoPair pair{std::move(left_.front()), std::move(right_.front())};
      left_.pop_front();
      right_.pop_front();
      record_skew(pair.skew_ns());
      return pair;
    }
    // Too far apart: the earlier frame can only be matched by frames of the
    // other side that are even later, so it never will be.
    if (d < 0) {
      left_.pop_front();
      ++stats_.dropped_left;
    } else {
      right_.pop_front();
      ++stats_.dropped_right;
    }
  }
  return std::nullopt;
}

std::optional<StereoPair> StereoPairer::pop_newest(std::uint64_t* superseded) {
  std::optional<StereoPair> newest;
  while (auto p = pop()) {
    if (newest && superseded) ++*superseded;
    newest = std::move(p);
  }
  return newest;
}

void StereoPairer::record_skew(std::int64_t skew_ns) {
  const std::int64_t a = std::llabs(skew_ns);
  ++stats_.pairs;
  sum_abs_skew_ns_ += static_cast<double>(a);
  stats_.max_abs_skew_ns = std::max(stats_.max_abs_skew_ns, a);
  if (window_.size() < kSkewWindow) {
    window_.push_back(a);
  } else {
    window_[window_next_] = a;
    window_next_ = (window_next_ + 1) % kSkewWindow;
  }
}

PairingStats StereoPairer::stats() const {
  PairingStats s = stats_;
  if (s.pairs == 0) return s;
  s.mean_abs_skew_ns = sum_abs_skew_ns_ / static_cast<double>(s.pairs);
  std::vector<std::int64_t> sorted = window_;
  std::sort(sorted.begin(), sorted.end());
  s.median_abs_skew_ns = sorted[sorted.size() / 2];
  s.p95_abs_skew_ns = sorted[std::min(sorted.size() - 1, sorted.size() * 95 / 100)];
  return s;
}

}  // namespace lippmann::drivers
