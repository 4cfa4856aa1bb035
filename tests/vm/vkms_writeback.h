#pragma once
// Shared by the VM's display tests (vm_display_test, vm_gbm_test): the
// environment guest-suite.sh sets, the figures for the suite's report, and
// vkms's writeback connector, through which a test reads back what the CRTC
// really scans out.

#include <drm_fourcc.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/mman.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <string>

#include "drivers/drm_writeback.h"

namespace lippmann::vmtest {

inline std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

/// A figure for the suite's report: on stdout and in RESULTS/figures.txt.
inline void figure(const std::string& name, double value, const std::string& unit) {
  std::printf("FIGURE %s = %.3f %s\n", name.c_str(), value, unit.c_str());
  const std::string dir = env("LIPPMANN_VM_RESULTS");
  if (!dir.empty()) std::ofstream(dir + "/figures.txt", std::ios::app) << name << " = " << value << " " << unit << "\n";
}

/// Waits until no flip is pending (handling the DRM events) on an output with
/// flip_pending(), poll_fd() and handle_events().
template <class Output>
bool settle(Output& out, int timeout_ms = 3000) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (out.flip_pending()) {
    if (std::chrono::steady_clock::now() > end) return false;
    pollfd p{out.poll_fd(), POLLIN, 0};
    ::poll(&p, 1, 100);
    out.handle_events();
  }
  return true;
}

#define NEED_VKMS(var)                                                 \
  const std::string var = ::lippmann::vmtest::env("LIPPMANN_VM_VKMS"); \
  if ((var).empty()) GTEST_SKIP() << "needs a vkms card (set LIPPMANN_VM_VKMS; run by tests/vm/guest-suite.sh)"

/// The driver's writeback capture (drivers/drm_writeback.h), with the
/// kernel's reasons for a refused commit in the message: the test turns on
/// DRM's debug log while it exists and appends the log's tail.
class Writeback : public drivers::DrmWriteback {
 public:
  template <class Output>
  explicit Writeback(const Output& out) : drivers::DrmWriteback(out) {
    std::ofstream("/sys/module/drm/parameters/debug") << "0x1f";
  }
  ~Writeback() { std::ofstream("/sys/module/drm/parameters/debug") << "0"; }
  Writeback(const Writeback&) = delete;
  Writeback& operator=(const Writeback&) = delete;

  std::optional<std::string> capture() {
    std::optional<std::string> why = drivers::DrmWriteback::capture();
    if (why && why->find("refused") != std::string::npos) {
      *why += "; kernel log:\n";
      if (FILE* p = ::popen("dmesg | tail -40", "r")) {
        char line[512];
        while (std::fgets(line, sizeof line, p)) *why += line;
        ::pclose(p);
      }
    }
    return why;
  }
};

}  // namespace lippmann::vmtest
