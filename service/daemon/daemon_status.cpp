// The status document (`lippmann ctl status`, OUTPUT_DIR/status.json), built
// from the parts' own reports; its keys are listed in docs/daemon.md.

#include <sys/resource.h>

#include "calibration/session.h"
#include "drivers/gpio_buttons.h"
#include "service/daemon/control_socket.h"
#include "service/daemon/daemon.h"
#include "service/daemon/status_json.h"

namespace lippmann::daemon {

using nlohmann::json;

namespace {

// User + system CPU time of the whole process (every thread): with frames,
// the CPU a frame costs, and so what is left for the tracker.
double process_cpu_s() {
  rusage u{};
  if (::getrusage(RUSAGE_SELF, &u) != 0) return 0.0;
  auto s = [](const timeval& t) { return double(t.tv_sec) + double(t.tv_usec) * 1e-6; };
  return s(u.ru_utime) + s(u.ru_stime);
}

json calibration_report(const formats::Calibration& c, const std::string& warning, const std::string& message,
                        const calibration::CalibrationSession* session) {
  return {{"source", c.source},
          {"rms_mm", c.rms_mm},
          {"points", c.points},
          {"fitted_at", c.fitted_at},
          {"warning", warning},
          {"message", message},
          {"rotation", c.transform.rotation.m},
          {"translation_mm", vec_json(c.transform.translation_mm)},
          {"marker_mm", session ? vec_json(session->marker_mm()) : json(nullptr)}};
}

/// The box in force and where it came from: a calibration's first hold
/// (being tried), the saved calibration, the rig file, or the default.
json skin_report(const vision::SkinParams& k, const formats::Calibration& c, bool rig_file,
                 const calibration::CalibrationSession* session) {
  const bool trying = session && session->renewed_skin();
  json j = {{"cb", {k.cb_min, k.cb_max}},
            {"cr", {k.cr_min, k.cr_max}},
            {"source", trying     ? "calibrating"
                       : c.skin   ? "calibration"
                       : rig_file ? "rig file"
                                  : "default"},
            {"samples", trying   ? session->skin_fit()->samples
                        : c.skin ? c.skin_samples
                                 : 0}};
  if (session && session->sampling_skin()) j["sampling"] = session->skin_samples();
  if (session && session->skin_fit())
    j["last_fit"] = {{"status", vision::to_string(session->skin_fit()->status)},
                     {"message", session->skin_fit()->message}};
  return j;
}

}  // namespace

json Daemon::status() const {
  const DaemonState s = state();
  json j = {
      {"state", to_string(s)},
      {"fingertip",
       {{"track", track_status_},
        {"rig_mm", vec_json(tip_rig_mm_)},
        {"display_mm", vec_json(tip_display_mm_)},
        {"rejected", rejected_}}},
      {"fps", stats_.fps()},
      {"frames", frames_presented_},
      {"pairs", pairs_},
      {"superseded_pairs", superseded_},
      {"latency_ms", stats_.latency_report()},
      {"render", backend_.report()},
      {"degraded", s == DaemonState::degraded ? json(degraded_reason()) : json(nullptr)},
      {"calibration", calibration_report(calibration_, calibration_warning_, calibration_message_, session_.get())},
      {"skin", skin_report(tracker_->config().skin, calibration_, !config_.rig_file.empty(), session_.get())},
      {"config",
       {{"generation", config_generation_},
        {"files",
         [&] {
           json f = json::array();
           for (const auto& p : config_.files) f.push_back(p.string());
           return f;
         }()},
        {"reload_error", reload_error_},
        {"idle_hold_s", config_.follow.idle_hold_s}}},
      {"registration", alignment_.report(scenes_.nominal_display())},
      {"output", output_->describe()},
      {"output_dir_error", output_->dir_error().empty() ? json(nullptr) : json(output_->dir_error())},
      {"uptime_s", double(drivers::monotonic_now_ns() - start_ns_) * 1e-9},
      {"cpu_s", process_cpu_s()},
  };
  j.update(scenes_.report());
  j["scene_loading"] = loader_->busy();
  if (control_) {
    const ControlCounters& c = control_->counters();
    j["control"] = {{"connections", control_->connections()},
                    {"served", c.served},
                    {"refused_busy", c.refused_busy},
                    {"bad_requests", c.bad_requests},
                    {"timed_out", c.timed_out},
                    {"disconnected", c.disconnected},
                    {"throttled", c.throttled}};
  }
  j.update(cameras_->report());
  if (config_.cameras.kind == CameraConfig::Kind::simulated && cameras_->is_open())
    j["simulated"] = {{"truth_display_mm", vec_json(truth_display_mm_)}};
  return j;
}

}  // namespace lippmann::daemon
