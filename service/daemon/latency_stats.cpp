#include "service/daemon/latency_stats.h"

#include <algorithm>
#include <cmath>

namespace lippmann::daemon {

void LatencyWindow::add(double value_us) {
  if (!std::isfinite(value_us)) return;
  if (values_.size() < capacity_) {
    values_.push_back(value_us);
    return;
  }
  values_[next_] = value_us;
  next_ = (next_ + 1) % capacity_;
}

double LatencyWindow::percentile(double q) const {
  if (values_.empty()) return 0;
  std::vector<double> v = values_;
  const std::size_t k =
      std::min(v.size() - 1, std::size_t(std::ceil(std::clamp(q, 0.0, 1.0) * double(v.size()))) - (q > 0 ? 1 : 0));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

}  // namespace lippmann::daemon
