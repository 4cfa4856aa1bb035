#include "service/daemon/gpu_crash_guard.h"

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <system_error>

#include "common/clock.h"
#include "formats/calibration_file.h"
#include "service/daemon/build_info.h"
#include "service/daemon/log.h"

namespace lippmann::daemon {

namespace {

// This process: its pid and a time taken at the guard's first use (pids come
// again after a reboot: the pid alone does not tell a marker this process
// wrote from one a crashed process of an earlier boot left).
const std::string& process_tag() {
  static const std::string tag =
      std::to_string(::getpid()) + "@" +
      std::to_string(std::chrono::system_clock::now().time_since_epoch() / std::chrono::nanoseconds(1));
  return tag;
}

struct Marker {
  long pid = 0;
  std::string process;
  std::string identity;
  std::string since;
  std::string driver;
};

// The marker's lines: "pid N", "process TAG", "identity TEXT", "since TIME",
// "driver TEXT". A line that is not one of them is ignored; a file without a
// pid is no marker.
bool read_marker(const std::filesystem::path& file, Marker& m) {
  std::ifstream in(file);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    const auto sp = line.find(' ');
    if (sp == std::string::npos) continue;
    const std::string key = line.substr(0, sp), value = line.substr(sp + 1);
    if (key == "pid") {
      try {
        m.pid = std::stol(value);
      } catch (const std::exception&) {
        m.pid = 0;
      }
    } else if (key == "process") {
      m.process = value;
    } else if (key == "identity") {
      m.identity = value;
    } else if (key == "since") {
      m.since = value;
    } else if (key == "driver") {
      m.driver = value;
    }
  }
  return m.pid > 0;
}

}  // namespace

std::string gpu_guard_identity() {
  return "lippmannd " + build_report().value("version", std::string("?"));
}

std::string GpuCrashGuard::previous_crash(const std::string& identity) {
  if (file_.empty()) return "";
  Marker m;
  if (!read_marker(file_, m)) return "";
  if (m.process == process_tag()) return "";
  if (m.identity != identity) {
    std::error_code ec;
    std::filesystem::remove(file_, ec);
    log_info("GPU crash marker " + file_.string() + " was for another driver or daemon (" + m.identity +
             "): removed, the GPU is tried again");
    return "";
  }
  return "pid " + std::to_string(m.pid) + " at " + m.since + ", " + m.identity + ", " +
         (m.driver.empty() ? std::string("driver unknown") : m.driver) + "; the marker " + file_.string();
}

void GpuCrashGuard::begin(const std::string& identity, const std::string& driver) {
  armed_ = false;
  frames_ = 0;
  if (file_.empty()) return;
  std::ostringstream text;
  text << "# lippmannd: the GPU renderer is being made or drawing its first frames (docs/gpu.md)\n"
       << "pid " << ::getpid() << "\nprocess " << process_tag() << "\nidentity " << identity << "\nsince "
       << common::utc_now_iso8601() << "\ndriver " << driver << "\n";
  try {
    std::filesystem::create_directories(file_.parent_path());
    formats::write_file_atomically(file_, text.str());
    armed_ = true;
  } catch (const std::exception& e) {
    if (!warned_)
      log_warning("GPU crash marker not written (a driver crash would repeat at every start): " +
                  std::string(e.what()));
    warned_ = true;
  }
}

void GpuCrashGuard::frame_drawn() {
  if (!armed_) return;
  if (++frames_ >= kTrustedFrames) end();
}

void GpuCrashGuard::end() {
  if (armed_) forget();
}

void GpuCrashGuard::forget() {
  armed_ = false;
  if (file_.empty()) return;
  std::error_code ec;
  std::filesystem::remove(file_, ec);
}

}  // namespace lippmann::daemon
