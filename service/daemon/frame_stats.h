#pragma once
// What the loop measures per frame: the latency of each stage (percentiles
// over the recent frames) and the presentation rate over the last 2 s.

#include <cstdint>
#include <deque>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "service/daemon/latency_stats.h"

namespace lippmann::daemon {

struct StageTimes {
  /// The instant the pair's tip is for: the later exposure midpoint (0: no
  /// pair behind this frame).
  std::int64_t capture_ns = 0;
  std::int64_t arrival_ns = 0;  ///< when the loop took the pair from the cameras
  double track_us = 0;          ///< the tracker on the pair
  double follow_us = 0;         ///< following or calibrating, and the renderer's update
};

class FrameStats {
 public:
  /// A pair was taken from the source: how long the poll took, and (simulated
  /// cameras) how long rendering the synthetic pair took.
  void pair_taken(double poll_us, std::optional<double> synthesis_us);
  /// A frame drawn by `backend` ("cpu" or "gpu") was presented at
  /// presented_ns, from t0_ns to then in the renderer's sync and the sink.
  void presented(const StageTimes& t, std::int64_t present_start_ns, std::int64_t presented_ns,
                 const std::string& backend);
  /// The light of a frame whose pair's tip is for capture_ns left the panel
  /// at photon_ns (headless: when it was presented; a panel: its flip plus
  /// half a refresh), presented_ns being when present() returned for it.
  void photon(std::int64_t capture_ns, std::int64_t presented_ns, std::int64_t photon_ns);
  /// A frame reached the screen at scanout_ns (the flip event's time); its
  /// pair was captured at capture_ns (0: no pair behind it).
  void scanned_out(std::int64_t capture_ns, std::int64_t scanout_ns, const std::string& backend);
  /// Frames per second over the last 2 s.
  double fps() const;

  /// The "latency_ms" object of the status document.
  nlohmann::json latency_report() const;
  /// Its "by_backend" member.
  nlohmann::json by_backend() const;

 private:
  LatencyWindow capture_to_present_, track_, follow_, present_, source_, synthesis_;
  LatencyWindow capture_to_photon_, exposure_to_arrival_, present_to_photon_;
  std::map<std::string, LatencyWindow> capture_to_present_by_backend_, present_by_backend_,
      capture_to_scanout_by_backend_;
  std::deque<std::int64_t> scanout_times_ns_;
  std::deque<std::int64_t> present_times_ns_;
};

}  // namespace lippmann::daemon
