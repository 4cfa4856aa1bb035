#include "service/daemon/frame_stats.h"

namespace lippmann::daemon {

using nlohmann::json;

namespace {
json percentiles(const LatencyWindow& w) {
  return {{"p50", w.percentile(0.5) * 1e-3}, {"p99", w.percentile(0.99) * 1e-3}, {"samples", w.count()}};
}
}  // namespace

void FrameStats::pair_taken(double poll_us, std::optional<double> synthesis_us) {
  source_.add(poll_us);
  if (synthesis_us) synthesis_.add(*synthesis_us);
}

void FrameStats::presented(const StageTimes& t, std::int64_t present_start_ns, std::int64_t presented_ns,
                           const std::string& backend) {
  if (t.capture_ns > 0) {
    capture_to_present_.add(double(presented_ns - t.capture_ns) * 1e-3);
    if (t.arrival_ns > 0) exposure_to_arrival_.add(double(t.arrival_ns - t.capture_ns) * 1e-3);
    track_.add(t.track_us);
    follow_.add(t.follow_us);
    present_.add(double(presented_ns - present_start_ns) * 1e-3);
    capture_to_present_by_backend_[backend].add(double(presented_ns - t.capture_ns) * 1e-3);
    present_by_backend_[backend].add(double(presented_ns - present_start_ns) * 1e-3);
  }
  present_times_ns_.push_back(presented_ns);
  while (!present_times_ns_.empty() && presented_ns - present_times_ns_.front() > 2'000'000'000)
    present_times_ns_.pop_front();
}

void FrameStats::photon(std::int64_t capture_ns, std::int64_t presented_ns, std::int64_t photon_ns) {
  if (capture_ns <= 0 || photon_ns < capture_ns) return;
  capture_to_photon_.add(double(photon_ns - capture_ns) * 1e-3);
  present_to_photon_.add(double(std::max<std::int64_t>(0, photon_ns - presented_ns)) * 1e-3);
}

void FrameStats::scanned_out(std::int64_t capture_ns, std::int64_t scanout_ns, const std::string& backend) {
  if (capture_ns > 0 && scanout_ns > capture_ns)
    capture_to_scanout_by_backend_[backend].add(double(scanout_ns - capture_ns) * 1e-3);
  scanout_times_ns_.push_back(scanout_ns);
  while (!scanout_times_ns_.empty() && scanout_ns - scanout_times_ns_.front() > 2'000'000'000)
    scanout_times_ns_.pop_front();
}

double FrameStats::fps() const {
  if (present_times_ns_.size() < 2) return 0;
  const double span_s = double(present_times_ns_.back() - present_times_ns_.front()) * 1e-9;
  return span_s > 0 ? double(present_times_ns_.size() - 1) / span_s : 0;
}

json FrameStats::latency_report() const {
  // "render" is the stage after tracking: following (or calibrating) and the
  // renderer's update of the frame; the key keeps its name for the tools
  // that read it.
  // capture_to_photon is from the instant the tip is for (the later
  // exposure midpoint) to the light leaving the panel; "budget" splits it by
  // stage at the median (docs/latency.md): the stages' medians need not sum
  // to the whole's.
  return {{"capture_to_present", percentiles(capture_to_present_)},
          {"capture_to_photon", percentiles(capture_to_photon_)},
          {"budget",
           {{"exposure_to_arrival", exposure_to_arrival_.percentile(0.5) * 1e-3},
            {"track", track_.percentile(0.5) * 1e-3},
            {"render", follow_.percentile(0.5) * 1e-3},
            {"present", present_.percentile(0.5) * 1e-3},
            {"present_to_photon", present_to_photon_.percentile(0.5) * 1e-3}}},
          {"track", percentiles(track_)},
          {"render", percentiles(follow_)},
          {"present", percentiles(present_)},
          {"source", percentiles(source_)},
          {"simulated_capture", percentiles(synthesis_)},
          {"by_backend", by_backend()}};
}

json FrameStats::by_backend() const {
  // Per renderer backend, since it changes (a reload, a GPU failure): the
  // capture-to-present latency and the present stage (the GPU's draw and
  // read-back or swap, the sink).
  json j = json::object();
  for (const auto& [name, window] : capture_to_present_by_backend_)
    j[name] = {{"capture_to_present", percentiles(window)}, {"present", percentiles(present_by_backend_.at(name))}};
  // Where the sink reports flips (the GPU's scanout): capture to the flip
  // event, the frame on the glass.
  for (const auto& [name, window] : capture_to_scanout_by_backend_) j[name]["capture_to_scanout"] = percentiles(window);
  return j;
}

}  // namespace lippmann::daemon
