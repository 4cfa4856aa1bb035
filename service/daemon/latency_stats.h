#pragma once
// Latency percentiles over a window of the most recent frames, for the status
// and the benchmark. Values in microseconds.

#include <cstddef>
#include <vector>

namespace lippmann::daemon {

class LatencyWindow {
 public:
  explicit LatencyWindow(std::size_t capacity = 1024) : capacity_(capacity) {}

  void add(double value_us);
  std::size_t count() const { return values_.size(); }
  /// The q-quantile (0..1, nearest rank) of the window; 0 when empty.
  double percentile(double q) const;
  void clear() {
    values_.clear();
    next_ = 0;
  }

 private:
  std::size_t capacity_;
  std::vector<double> values_;  // ring once full
  std::size_t next_ = 0;
};

}  // namespace lippmann::daemon
