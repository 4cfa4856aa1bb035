#pragma once
// Pairs left and right camera frames by the midpoints of their exposures
// (Frame::exposure_mid_ns): the instants the two images show. Pure logic: no
// devices, no clocks; the caller pushes frames as they arrive.

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "drivers/frame.h"

namespace lippmann::drivers {

struct StereoPair {
  Frame left;
  Frame right;
  /// How much later the left image was taken than the right.
  std::int64_t skew_ns() const { return left.exposure_mid_ns() - right.exposure_mid_ns(); }
};

struct PairingStats {
  std::uint64_t pairs = 0;
  std::uint64_t dropped_left = 0;   ///< left frames no right frame matched
  std::uint64_t dropped_right = 0;  ///< right frames no left frame matched
  std::int64_t max_abs_skew_ns = 0;
  double mean_abs_skew_ns = 0;
  /// Over the most recent pairs (a window of kSkewWindow), 0 before any pair.
  std::int64_t median_abs_skew_ns = 0;
  std::int64_t p95_abs_skew_ns = 0;
};

class StereoPairer {
 public:
  static constexpr std::size_t kSkewWindow = 1024;

  /// Frames further apart than `max_skew_ns` are never paired. `max_queue`
  /// bounds how many unpaired frames of one side wait (one camera stalled
  /// must not grow memory): the oldest beyond it is dropped.
  explicit StereoPairer(std::int64_t max_skew_ns, std::size_t max_queue = 8);

  void push_left(Frame frame);
  void push_right(Frame frame);

  /// The oldest pair that can be formed now, if any. A frame is paired with
  /// the other side's closest frame within the skew; a frame that can no
  /// longer find a partner (the other side has moved past it) is dropped.
  std::optional<StereoPair> pop();

  /// Drains every pair that can be formed and returns the newest, counting
  /// the older ones in `superseded` (the daemon wants the freshest pair, not a
  /// queue of latency).
  std::optional<StereoPair> pop_newest(std::uint64_t* superseded = nullptr);

  PairingStats stats() const;
  std::int64_t max_skew_ns() const { return max_skew_ns_; }

 private:
  void push(std::deque<Frame>& queue, std::uint64_t& dropped, Frame frame) const;
  void record_skew(std::int64_t skew_ns);

  std::int64_t max_skew_ns_;
  std::size_t max_queue_;
  std::deque<Frame> left_, right_;
  PairingStats stats_;
  double sum_abs_skew_ns_ = 0;
  std::vector<std::int64_t> window_;  // ring of recent |skew|
  std::size_t window_next_ = 0;
};

}  // namespace lippmann::drivers
