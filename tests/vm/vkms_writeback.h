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

#include "common/errno_text.h"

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

/// vkms's writeback connector on the output's own fd: captures one frame of
/// what the CRTC composes. vkms's encoders cannot be cloned (the kernel's
/// clone check refuses Virtual-1 and Writeback-1 on one CRTC), so a capture
/// moves the CRTC to the writeback connector for one frame and back.
class Writeback {
 public:
  /// Any output with poll_fd(), crtc_id(), connector_id(), width(), height()
  /// (drivers::KmsOutput, drivers::GbmScanout).
  template <class Output>
  explicit Writeback(const Output& out)
      : Writeback(out.poll_fd(), out.crtc_id(), out.connector_id(), out.width(), out.height()) {}
  /// `fd`: the output's own DRM fd; the output drives `crtc` through
  /// `connector` in a w x h mode.
  Writeback(int fd, std::uint32_t crtc, std::uint32_t connector, int w, int h) : fd_(fd), crtc_(crtc), w_(w), h_(h) {
    // The kernel's reasons for refusing a commit go to its log (atomic + KMS debug).
    std::ofstream("/sys/module/drm/parameters/debug") << "0x1f";
    if (drmSetClientCap(fd_, DRM_CLIENT_CAP_ATOMIC, 1) != 0 ||
        drmSetClientCap(fd_, DRM_CLIENT_CAP_WRITEBACK_CONNECTORS, 1) != 0) {
      error_ = "the device does not offer atomic writeback connectors";
      return;
    }
    drmModeResPtr res = drmModeGetResources(fd_);
    for (int i = 0; res && i < res->count_connectors && !conn_; ++i) {
      drmModeConnectorPtr c = drmModeGetConnector(fd_, res->connectors[i]);
      if (c && c->connector_type == DRM_MODE_CONNECTOR_WRITEBACK) conn_ = c->connector_id;
      if (c) drmModeFreeConnector(c);
    }
    if (res) drmModeFreeResources(res);
    if (!conn_) {
      error_ = "no writeback connector (vkms enable_writeback=1)";
      return;
    }
    drmModeObjectPropertiesPtr props = drmModeObjectGetProperties(fd_, conn_, DRM_MODE_OBJECT_CONNECTOR);
    for (std::uint32_t i = 0; props && i < props->count_props; ++i) {
      drmModePropertyPtr p = drmModeGetProperty(fd_, props->props[i]);
      if (p) prop_[p->name] = p->prop_id;
      if (p) drmModeFreeProperty(p);
    }
    if (props) drmModeFreeObjectProperties(props);
    for (const char* name : {"CRTC_ID", "WRITEBACK_FB_ID", "WRITEBACK_OUT_FENCE_PTR"})
      if (!prop_.contains(name)) error_ = std::string("writeback connector lacks ") + name;
    out_conn_ = connector;
    drmModeObjectPropertiesPtr oprops = drmModeObjectGetProperties(fd_, out_conn_, DRM_MODE_OBJECT_CONNECTOR);
    for (std::uint32_t i = 0; oprops && i < oprops->count_props; ++i) {
      drmModePropertyPtr p = drmModeGetProperty(fd_, oprops->props[i]);
      if (p && std::strcmp(p->name, "CRTC_ID") == 0) out_crtc_prop_ = p->prop_id;
      if (p) drmModeFreeProperty(p);
    }
    if (oprops) drmModeFreeObjectProperties(oprops);
    if (!out_crtc_prop_) error_ = "the output's connector has no CRTC_ID property";
    if (drmModeCreateDumbBuffer(fd_, std::uint32_t(w_), std::uint32_t(h_), 32, 0, &handle_, &pitch_, &size_) != 0) {
      error_ = "cannot create the writeback buffer";
      return;
    }
    const std::uint32_t handles[4] = {handle_}, pitches[4] = {pitch_}, offsets[4] = {0};
    if (drmModeAddFB2(fd_, std::uint32_t(w_), std::uint32_t(h_), DRM_FORMAT_XRGB8888, handles, pitches, offsets, &fb_,
                      0) != 0)
      error_ = "cannot add the writeback framebuffer";
    std::uint64_t off = 0;
    drmModeMapDumbBuffer(fd_, handle_, &off);
    void* m = ::mmap(nullptr, size_, PROT_READ, MAP_SHARED, fd_, off_t(off));
    if (m == MAP_FAILED)
      error_ = "cannot map the writeback buffer";
    else
      map_ = static_cast<const std::uint8_t*>(m);
  }
  ~Writeback() {
    std::ofstream("/sys/module/drm/parameters/debug") << "0";
    if (map_) ::munmap(const_cast<std::uint8_t*>(map_), size_);
    if (fb_) drmModeRmFB(fd_, fb_);
    if (handle_) drmModeDestroyDumbBuffer(fd_, handle_);
  }
  const std::string& error() const { return error_; }

  /// One composed frame (XRGB8888, pitch() per row), or an error text.
  std::optional<std::string> capture() {
    std::int32_t fence = -1;
    drmModeAtomicReqPtr req = drmModeAtomicAlloc();
    drmModeAtomicAddProperty(req, out_conn_, out_crtc_prop_, 0);
    drmModeAtomicAddProperty(req, conn_, prop_["CRTC_ID"], crtc_);
    drmModeAtomicAddProperty(req, conn_, prop_["WRITEBACK_FB_ID"], fb_);
    drmModeAtomicAddProperty(req, conn_, prop_["WRITEBACK_OUT_FENCE_PTR"], std::uint64_t(std::uintptr_t(&fence)));
    const int rc = drmModeAtomicCommit(fd_, req, DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
    drmModeAtomicFree(req);
    if (rc != 0) {
      std::string why = std::string("writeback commit failed: ") + errno_text(errno) + "; kernel log:\n";
      if (FILE* p = ::popen("dmesg | tail -40", "r")) {
        char line[512];
        while (std::fgets(line, sizeof line, p)) why += line;
        ::pclose(p);
      }
      return why;
    }
    if (fence < 0) return std::string("no out-fence");
    pollfd p{fence, POLLIN, 0};
    const int n = ::poll(&p, 1, 5000);
    ::close(fence);
    // Back to the panel's connector.
    drmModeAtomicReqPtr back = drmModeAtomicAlloc();
    drmModeAtomicAddProperty(back, conn_, prop_["CRTC_ID"], 0);
    drmModeAtomicAddProperty(back, out_conn_, out_crtc_prop_, crtc_);
    const int rc2 = drmModeAtomicCommit(fd_, back, DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
    drmModeAtomicFree(back);
    if (n != 1) return std::string("the writeback fence did not signal in 5 s");
    if (rc2 != 0) return std::string("moving the CRTC back to the output failed: ") + errno_text(errno);
    return std::nullopt;
  }
  const std::uint8_t* pixels() const { return map_; }
  std::uint32_t pitch() const { return pitch_; }

 private:
  int fd_;
  std::uint32_t crtc_, conn_ = 0, out_conn_ = 0, out_crtc_prop_ = 0;
  int w_, h_;
  std::map<std::string, std::uint32_t> prop_;
  std::uint32_t handle_ = 0, pitch_ = 0, fb_ = 0;
  std::uint64_t size_ = 0;
  const std::uint8_t* map_ = nullptr;
  std::string error_;
};

}  // namespace lippmann::vmtest
