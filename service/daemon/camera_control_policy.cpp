#include "service/daemon/camera_control_policy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace lippmann::daemon {

using drivers::CameraControls;
using drivers::Control;
using nlohmann::json;

namespace {

const char* const kSide[2] = {"left", "right"};

std::string number(double v) {
  char buf[32];
  static_cast<void>(std::snprintf(buf, sizeof buf, "%.6g", v));  // fits: %.6g of a double
  return buf;
}

std::string with_unit(Control c, double v) {
  switch (c) {
    case Control::exposure:
      return number(v / 1000) + " ms";
    case Control::white_balance:
      return number(v) + " K";
    default:
      return number(v);
  }
}

double clamp_to(const drivers::ControlInfo* info, double v) {
  if (!info || info->maximum <= info->minimum) return v;
  return std::clamp(v, info->minimum, info->maximum);
}

std::string values_text(const std::vector<std::pair<Control, double>>& values) {
  std::string s;
  for (const auto& [c, v] : values) s += (s.empty() ? "" : ", ") + std::string(to_string(c)) + " " + with_unit(c, v);
  return s;
}

bool exposure_lockable(const CameraControls* c) {
  return c && c->has(Control::auto_exposure) && c->has(Control::exposure);
}

bool kelvin_lockable(const CameraControls* c) {
  return c && c->has(Control::auto_white_balance) && c->has(Control::white_balance);
}

bool gains_lockable(const CameraControls* c) {
  return c && c->has(Control::auto_white_balance) && c->has(Control::red_gain) && c->has(Control::blue_gain);
}

// A camera that refused to be put in auto: in auto anyway (a read-only
// control, a driver that says no to a value it already has), or manual.
std::string refused_auto(CameraControls& cam, Control c, const std::string& why) {
  const CameraControls::Read r = cam.get(c);
  if (r.value && *r.value != 0) return "auto (set refused: " + why + ")";
  return "manual (auto refused: " + why + ")";
}

}  // namespace

std::string to_string(CameraControlPolicy::Phase p) {
  switch (p) {
    case CameraControlPolicy::Phase::closed:
      return "closed";
    case CameraControlPolicy::Phase::off:
      return "off";
    case CameraControlPolicy::Phase::settling:
      return "settling";
    case CameraControlPolicy::Phase::locked:
      return "locked";
  }
  return "?";
}

std::vector<std::string> CameraControlPolicy::open(std::array<CameraControls*, 2> cameras, std::int64_t now_ns) {
  std::vector<std::string> log;
  cams_ = cameras;
  state_ = {};
  exposure_match_.clear();
  white_balance_match_.clear();
  for (int side = 0; side < 2; ++side) {
    CameraControls* cam = cams_[side];
    CameraState& st = state_[side];
    std::string has;
    if (cam)
      for (const drivers::ControlInfo& i : cam->available())
        has += (has.empty() ? "" : ", ") + i.native + " (" + to_string(i.control) + " " + number(i.minimum) + ".." +
               number(i.maximum) + (i.value ? ", now " + number(*i.value) : "") + ")";
    log.push_back(std::string("camera controls: ") + kSide[side] + " has " + (has.empty() ? "none" : has));

    if (cam && cam->has(Control::power_line)) {
      if (config_.power_line_hz == 0) {
        st.power_line = "left as the camera has it";
      } else if (std::string e = cam->set(Control::power_line, config_.power_line_hz); e.empty()) {
        st.power_line = std::to_string(config_.power_line_hz) + " Hz";
        log.push_back(std::string("camera controls: ") + kSide[side] + " power line set to " + st.power_line);
      } else {
        st.power_line = "refused: " + e;
        log.push_back(std::string("camera controls: ") + kSide[side] + " power line " +
                      std::to_string(config_.power_line_hz) + " Hz refused: " + e);
      }
    }

    const bool exposure = exposure_lockable(cam);
    const bool white_balance = kelvin_lockable(cam) || gains_lockable(cam);
    if (!config_.lock) {
      if (exposure) st.exposure.state = "left alone (cameras.lock_controls = false)";
      if (white_balance) st.white_balance.state = "left alone (cameras.lock_controls = false)";
      continue;
    }
    // Back to auto: a V4L2 device keeps the values the last process set.
    if (exposure) {
      const std::string e = cam->set(Control::auto_exposure, 1);
      st.exposure.state = e.empty() ? "auto" : refused_auto(*cam, Control::auto_exposure, e);
      if (!e.empty()) log.push_back(std::string("camera controls: ") + kSide[side] + " auto exposure refused: " + e);
    }
    if (white_balance && config_.white_balance_configured) {
      st.white_balance.state = "left alone (cameras.auto_white_balance is set)";
    } else if (white_balance) {
      const std::string e = cam->set(Control::auto_white_balance, 1);
      st.white_balance.state = e.empty() ? "auto" : refused_auto(*cam, Control::auto_white_balance, e);
      if (!e.empty())
        log.push_back(std::string("camera controls: ") + kSide[side] + " auto white balance refused: " + e);
    }
  }
  phase_ = config_.lock ? Phase::settling : Phase::off;
  since_ns_ = now_ns;
  return log;
}

void CameraControlPolicy::close() {
  // What was locked goes back to auto: the device keeps its controls after
  // the daemon, and the next user of the camera expects it to adapt. A
  // camera already gone just refuses (nothing to say then).
  for (int side = 0; side < 2; ++side) {
    CameraControls* cam = cams_[side];
    if (!cam) continue;
    if (state_[side].exposure.state == "locked") static_cast<void>(cam->set(Control::auto_exposure, 1));
    if (state_[side].white_balance.state == "locked") static_cast<void>(cam->set(Control::auto_white_balance, 1));
  }
  cams_ = {};
  phase_ = Phase::closed;
  for (CameraState& st : state_) {
    st = {};
    st.power_line = "none";
  }
}

std::vector<std::string> CameraControlPolicy::step(const std::array<RoomState, 2>& rooms, std::int64_t now_ns) {
  if (phase_ == Phase::settling) {
    const bool settled = double(now_ns - since_ns_) * 1e-9 >= config_.settle_s;
    if (rooms[0].established && rooms[1].established && settled) {
      relearned_at_lock_ = {rooms[0].relearned, rooms[1].relearned};
      return lock(now_ns);
    }
    return {};
  }
  if (phase_ != Phase::locked) return {};
  // A new room model (the tracker made anew: a reload) counts from 0 again.
  for (int side = 0; side < 2; ++side)
    relearned_at_lock_[side] = std::min(relearned_at_lock_[side], rooms[side].relearned);
  const bool changed = rooms[0].relearned > relearned_at_lock_[0] || rooms[1].relearned > relearned_at_lock_[1];
  if (!changed) return {};
  std::string which;
  for (int side = 0; side < 2; ++side)
    if (rooms[side].relearned > relearned_at_lock_[side])
      which += (which.empty() ? "" : " and ") + std::string(kSide[side]);
  relearned_at_lock_ = {rooms[0].relearned, rooms[1].relearned};
  if (double(now_ns - since_ns_) * 1e-9 < kLockGraceS)
    return {"camera controls: the " + which + " room relearned right after the lock (its own step): the lock stays"};
  return to_auto(now_ns, "the " + which + " room changed (relearned)");
}

std::vector<std::string> CameraControlPolicy::to_auto(std::int64_t now_ns, const std::string& why) {
  std::vector<std::string> log;
  for (int side = 0; side < 2; ++side) {
    CameraControls* cam = cams_[side];
    CameraState& st = state_[side];
    // A lock refused last time is tried again.
    if (st.exposure.state.starts_with("auto (lock refused")) st.exposure = {"auto", {}};
    if (st.white_balance.state.starts_with("auto (lock refused")) st.white_balance = {"auto", {}};
    if (exposure_lockable(cam) && st.exposure.state == "locked") {
      const std::string e = cam->set(Control::auto_exposure, 1);
      st.exposure = {e.empty() ? "auto" : "manual (auto refused: " + e + ")", {}};
    }
    if ((kelvin_lockable(cam) || gains_lockable(cam)) && st.white_balance.state == "locked") {
      const std::string e = cam->set(Control::auto_white_balance, 1);
      st.white_balance = {e.empty() ? "auto" : "manual (auto refused: " + e + ")", {}};
    }
  }
  log.push_back("camera controls: " + why + ": exposure and white balance back to auto, locked again in " +
                number(config_.settle_s) + " s once the room is learned");
  phase_ = Phase::settling;
  since_ns_ = now_ns;
  ++relocks_;
  return log;
}

std::vector<std::string> CameraControlPolicy::lock(std::int64_t now_ns) {
  std::vector<std::string> log;
  lock_exposure(log);
  lock_white_balance(log);
  for (int side = 0; side < 2; ++side) {
    const CameraState& st = state_[side];
    auto say = [&](const char* what, const Lock& l) {
      return std::string(what) + " " + l.state + (l.values.empty() ? "" : " at " + values_text(l.values));
    };
    log.push_back(std::string("camera controls: ") + kSide[side] + " " + say("exposure", st.exposure) + "; " +
                  say("white balance", st.white_balance));
  }
  phase_ = Phase::locked;
  since_ns_ = now_ns;
  ++locks_;
  return log;
}

void CameraControlPolicy::lock_exposure(std::vector<std::string>& log) {
  // The auto values, read while still in auto.
  std::array<std::optional<double>, 2> exposure, gain;
  for (int side = 0; side < 2; ++side) {
    CameraControls* cam = cams_[side];
    Lock& l = state_[side].exposure;
    if (!exposure_lockable(cam) || !l.state.starts_with("auto")) continue;
    const CameraControls::Read e = cam->get(Control::exposure);
    if (!e.value) {
      l.state = "auto (lock refused: " + e.error + ")";
      continue;
    }
    exposure[side] = e.value;
    if (cam->has(Control::gain)) gain[side] = cam->get(Control::gain).value;  // no gain read: left as it is
  }
  // Auto off first: the match is decided among the cameras that took it.
  std::array<bool, 2> manual{};
  for (int side = 0; side < 2; ++side) {
    if (!exposure[side]) continue;
    const std::string e = cams_[side]->set(Control::auto_exposure, 0);
    if (!e.empty()) {
      state_[side].exposure.state = "auto (lock refused: " + e + ")";
      continue;
    }
    manual[side] = true;
  }
  std::array<double, 2> target{exposure[0].value_or(0), exposure[1].value_or(0)};
  if (manual[0] && manual[1]) {
    const double lo = std::min(target[0], target[1]), hi = std::max(target[0], target[1]);
    if (lo > 0 && hi / lo <= kMatchRatio) {
      const double mean = std::sqrt(target[0] * target[1]);
      for (int side = 0; side < 2; ++side) target[side] = clamp_to(cams_[side]->find(Control::exposure), mean);
      exposure_match_ = "matched at " + with_unit(Control::exposure, mean) +
                        " (auto: " + with_unit(Control::exposure, *exposure[0]) + " and " +
                        with_unit(Control::exposure, *exposure[1]) + ")";
    } else {
      exposure_match_ = "unmatched: auto exposures " + with_unit(Control::exposure, *exposure[0]) + " and " +
                        with_unit(Control::exposure, *exposure[1]) + " differ by x" + number(lo > 0 ? hi / lo : 0) +
                        ", more than x" + number(kMatchRatio) + ": each locked at its own";
      log.push_back("camera controls: exposure " + exposure_match_);
    }
  } else {
    exposure_match_ = "unmatched: not both cameras' exposure locked";
  }
  for (int side = 0; side < 2; ++side) {
    if (!manual[side]) continue;
    CameraControls* cam = cams_[side];
    Lock& l = state_[side].exposure;
    if (const std::string e = cam->set(Control::exposure, target[side]); !e.empty()) {
      // A camera that takes manual mode but not the value: back to auto.
      const std::string back = cam->set(Control::auto_exposure, 1);
      l.state = "auto (lock refused: " + e + ")";
      if (!back.empty())
        l.state = std::string("manual at its last value (lock refused: ")
                      .append(e)
                      .append("; auto refused: ")
                      .append(back)
                      .append(")");
      if (manual[1 - side])
        exposure_match_ = "unmatched: the " + std::string(kSide[side]) + " camera refused its exposure";
      continue;
    }
    l.state = "locked";
    const drivers::ControlInfo* info = cam->find(Control::exposure);
    l.values = {{Control::exposure, info && info->value ? *info->value : target[side]}};
    if (gain[side]) {
      if (const std::string e = cam->set(Control::gain, *gain[side]); e.empty())
        l.values.emplace_back(Control::gain, *gain[side]);
      else
        log.push_back(std::string("camera controls: ") + kSide[side] + " gain left as it is: " + e);
    }
  }
}

void CameraControlPolicy::lock_white_balance(std::vector<std::string>& log) {
  struct Read {
    bool ok = false;
    std::vector<std::pair<Control, double>> values;  // white_balance, or red_gain and blue_gain
  };
  std::array<Read, 2> read;
  for (int side = 0; side < 2; ++side) {
    CameraControls* cam = cams_[side];
    Lock& l = state_[side].white_balance;
    if (!l.state.starts_with("auto")) continue;
    const std::vector<Control> wanted =
        kelvin_lockable(cam) ? std::vector{Control::white_balance} : std::vector{Control::red_gain, Control::blue_gain};
    read[side].ok = true;
    for (Control c : wanted) {
      const CameraControls::Read r = cam->get(c);
      if (!r.value) {
        l.state = "auto (lock refused: " + r.error + ")";
        read[side].ok = false;
        break;
      }
      read[side].values.emplace_back(c, *r.value);
    }
  }
  white_balance_match_ = "unmatched: not both cameras' white balance locked";
  if (read[0].ok && read[1].ok && read[0].values.size() == read[1].values.size() &&
      read[0].values[0].first == read[1].values[0].first) {
    bool close = true;
    for (std::size_t k = 0; k < read[0].values.size(); ++k) {
      const double a = read[0].values[k].second, b = read[1].values[k].second;
      if (read[0].values[k].first == Control::white_balance)
        close = close && std::abs(a - b) <= kMatchKelvin;
      else
        close = close && a > 0 && b > 0 && std::max(a, b) / std::min(a, b) <= kMatchColourRatio;
    }
    if (close) {
      white_balance_match_ = "matched at";
      for (std::size_t k = 0; k < read[0].values.size(); ++k) {
        const Control c = read[0].values[k].first;
        const double mean = (read[0].values[k].second + read[1].values[k].second) / 2;
        white_balance_match_ += " " + std::string(to_string(c)) + " " + with_unit(c, mean);
        for (int side = 0; side < 2; ++side) read[side].values[k].second = clamp_to(cams_[side]->find(c), mean);
      }
    } else {
      white_balance_match_ = "unmatched: the cameras' auto white balances differ (" + values_text(read[0].values) +
                             " and " + values_text(read[1].values) + "): each locked at its own";
      log.push_back("camera controls: white balance " + white_balance_match_);
    }
  }
  for (int side = 0; side < 2; ++side) {
    if (!read[side].ok) continue;
    CameraControls* cam = cams_[side];
    Lock& l = state_[side].white_balance;
    std::string e = cam->set(Control::auto_white_balance, 0);
    for (const auto& [c, v] : read[side].values)
      if (e.empty()) e = cam->set(c, v);
    if (!e.empty()) {
      const std::string back = cam->set(Control::auto_white_balance, 1);
      l.state =
          back.empty()
              ? "auto (lock refused: " + e + ")"
              : std::string("manual (lock refused: ").append(e).append("; auto refused: ").append(back).append(")");
      white_balance_match_ = "unmatched: the " + std::string(kSide[side]) + " camera refused its white balance";
      continue;
    }
    l.state = "locked";
    l.values = read[side].values;
  }
}

json CameraControlPolicy::report() const {
  auto lock_json = [](const Lock& l) {
    json values = json::object();
    for (const auto& [c, v] : l.values) values[to_string(c)] = v;
    return json{{"state", l.state}, {"values", values}};
  };
  json j = {{"phase", to_string(phase_)},
            {"locks", locks_},
            {"relocks", relocks_},
            {"settle_s", config_.settle_s},
            {"power_line_hz", config_.power_line_hz},
            {"exposure_match", exposure_match_.empty() ? json(nullptr) : json(exposure_match_)},
            {"white_balance_match", white_balance_match_.empty() ? json(nullptr) : json(white_balance_match_)}};
  for (int side = 0; side < 2; ++side) {
    json controls = json::array();
    if (const CameraControls* cam = cams_[side])
      for (const drivers::ControlInfo& i : cam->available())
        controls.push_back({{"control", to_string(i.control)},
                            {"native", i.native},
                            {"min", i.minimum},
                            {"max", i.maximum},
                            {"default", i.default_value},
                            {"value", i.value ? json(*i.value) : json(nullptr)}});
    const CameraState& st = state_[side];
    j[kSide[side]] = {{"controls", controls},
                      {"exposure", lock_json(st.exposure)},
                      {"white_balance", lock_json(st.white_balance)},
                      {"power_line", st.power_line}};
  }
  return j;
}

}  // namespace lippmann::daemon
