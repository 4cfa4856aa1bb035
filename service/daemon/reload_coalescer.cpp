#include "service/daemon/reload_coalescer.h"

#include <algorithm>
#include <utility>

#include "common/clock.h"

namespace lippmann::daemon {

ReloadCoalescer::ReloadCoalescer(EventLoop& loop, std::function<void(const std::string& why)> reload,
                                 double min_interval_s)
    : reload_(std::move(reload)),
      min_interval_s_(min_interval_s),
      watch_(loop.add_timer(timer_, [this] { on_timer(); })) {}

double ReloadCoalescer::delay_s(std::int64_t now_ns, std::int64_t last_reload_ns, double min_interval_s) {
  const double since_s = last_reload_ns > 0 ? double(now_ns - last_reload_ns) * 1e-9 : min_interval_s;
  return std::max(0.01, min_interval_s - since_s);
}

double ReloadCoalescer::wait_s() const {
  if (last_reload_ns_ == 0) return 0;
  return std::max(0.0, min_interval_s_ - double(common::monotonic_now_ns() - last_reload_ns_) * 1e-9);
}

void ReloadCoalescer::request(const std::string& source) {
  ++requests_;
  ++waiting_;
  if (sources_.find(source) == std::string::npos) sources_ += (sources_.empty() ? "" : ", ") + source;
  if (scheduled_) return;
  scheduled_ = true;
  timer_.arm(delay_s(common::monotonic_now_ns(), last_reload_ns_, min_interval_s_));
}

void ReloadCoalescer::on_timer() {
  if (!scheduled_) return;
  scheduled_ = false;
  const int n = waiting_;
  reload_now(std::exchange(sources_, {}) + (n > 1 ? " (" + std::to_string(n) + " coalesced)" : std::string()));
}

void ReloadCoalescer::reload_now(const std::string& why) {
  // Stamped first: requests that arrive during the reload wait for its end.
  last_reload_ns_ = common::monotonic_now_ns();
  waiting_ = 0;
  sources_.clear();
  ++reloads_;
  reload_(why);
}

nlohmann::json ReloadCoalescer::report() const {
  return {{"reloads", reloads_}, {"requests", requests_}, {"pending", scheduled_}};
}

}  // namespace lippmann::daemon
