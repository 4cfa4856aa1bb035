// The display driver on a real kernel: drivers::KmsOutput on vkms, run by
// tests/vm/guest-suite.sh inside the VM. What the CRTC really scans out is
// read back through vkms's writeback connector (an atomic commit on the same
// fd, with an out-fence), so the test checks the kernel's composed pixels,
// not our own buffer. Skips loudly outside the VM.

#include <drm_fourcc.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/mman.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/errno_text.h"
#include "drivers/device_error.h"
#include "drivers/kms_output.h"

namespace lippmann::drivers {
namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

#define NEED_VKMS(var)                             \
  const std::string var = env("LIPPMANN_VM_VKMS"); \
  if ((var).empty()) GTEST_SKIP() << "needs a vkms card (set LIPPMANN_VM_VKMS; run by tests/vm/guest-suite.sh)"

void figure(const std::string& name, double value, const std::string& unit) {
  std::printf("FIGURE %s = %.3f %s\n", name.c_str(), value, unit.c_str());
  const std::string dir = env("LIPPMANN_VM_RESULTS");
  if (!dir.empty()) std::ofstream(dir + "/figures.txt", std::ios::app) << name << " = " << value << " " << unit << "\n";
}

/// An RGBA test frame whose every pixel differs from its neighbours' (so an
/// offset, a swapped channel or a stale frame shows) and from frame `seed`'s.
std::vector<std::uint8_t> pattern(int w, int h, int seed) {
  std::vector<std::uint8_t> p(std::size_t(w) * std::size_t(h) * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* q = p.data() + (std::size_t(y) * std::size_t(w) + std::size_t(x)) * 4;
      q[0] = std::uint8_t(x * 3 + seed * 50);
      q[1] = std::uint8_t(y * 5 + seed * 17);
      q[2] = std::uint8_t((x ^ y) + seed * 91);
      q[3] = 255;
    }
  return p;
}

/// Waits until no flip is pending (handling the DRM events).
bool settle(KmsOutput& out, int timeout_ms = 3000) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (out.flip_pending()) {
    if (std::chrono::steady_clock::now() > end) return false;
    pollfd p{out.poll_fd(), POLLIN, 0};
    ::poll(&p, 1, 100);
    out.handle_events();
  }
  return true;
}

/// vkms's writeback connector on the output's own fd: captures one frame of
/// what the CRTC composes. vkms's encoders cannot be cloned (the kernel's
/// clone check refuses Virtual-1 and Writeback-1 on one CRTC), so a capture
/// moves the CRTC to the writeback connector for one frame and back.
class Writeback {
 public:
  explicit Writeback(const KmsOutput& out)
      : fd_(out.poll_fd()), crtc_(out.crtc_id()), w_(out.width()), h_(out.height()) {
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
    out_conn_ = out.connector_id();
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

/// Pixels where the XRGB buffer differs from the RGBA frame centred on it
/// (outside the frame it must be black).
long mismatches(const std::uint8_t* xrgb, std::uint32_t pitch, int w, int h, const std::vector<std::uint8_t>& rgba,
                int fw, int fh) {
  const int ox = (w - fw) / 2, oy = (h - fh) / 2;
  long bad = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* d = xrgb + std::size_t(y) * pitch + std::size_t(x) * 4;
      const int sx = x - ox, sy = y - oy;
      std::uint8_t r = 0, g = 0, b = 0;
      if (sx >= 0 && sy >= 0 && sx < fw && sy < fh) {
        const std::uint8_t* s = rgba.data() + (std::size_t(sy) * std::size_t(fw) + std::size_t(sx)) * 4;
        r = s[0];
        g = s[1];
        b = s[2];
      }
      bad += d[0] != b || d[1] != g || d[2] != r;
    }
  return bad;
}

TEST(Vkms, PresentedFramesAreWhatTheCrtcScansOut) {
  NEED_VKMS(card);
  KmsOutput out({card, "", 0, 0});
  std::printf("output: %s\n", out.describe().c_str());
  EXPECT_EQ(out.connector_name(), "Virtual-1");
  EXPECT_GT(out.width(), 0);
  Writeback wb(out);
  if (!wb.error().empty()) GTEST_SKIP() << "needs vkms's writeback connector: " << wb.error();
  const int w = out.width(), h = out.height();
  for (int seed = 1; seed <= 3; ++seed) {
    const std::vector<std::uint8_t> f = pattern(w, h, seed);
    const auto t0 = std::chrono::steady_clock::now();
    out.present({f.data(), w, h, std::size_t(w) * 4});
    ASSERT_TRUE(settle(out)) << "the page flip did not complete";
    if (seed == 1)
      figure("vkms_present_to_flip_ms",
             std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(), "ms");
    EXPECT_EQ(mismatches(out.front_pixels(), out.pitch(), w, h, f, w, h), 0);
    const auto err = wb.capture();
    ASSERT_FALSE(err) << *err;
    EXPECT_EQ(mismatches(wb.pixels(), wb.pitch(), w, h, f, w, h), 0) << "frame " << seed << " as scanned out";
  }
  EXPECT_EQ(out.flips_completed(), 3u);
}

TEST(Vkms, AFrameOfAnotherSizeIsCentredNotScaled) {
  NEED_VKMS(card);
  KmsOutput out({card, "Virtual-1", 0, 0});
  Writeback wb(out);
  if (!wb.error().empty()) GTEST_SKIP() << "needs vkms's writeback connector: " << wb.error();
  const int w = out.width(), h = out.height();
  for (const auto& [fw, fh] : {std::pair{w - 100, h - 60}, std::pair{w + 40, h + 30}}) {
    const std::vector<std::uint8_t> f = pattern(fw, fh, 4);
    out.present({f.data(), fw, fh, std::size_t(fw) * 4});
    ASSERT_TRUE(settle(out));
    ASSERT_FALSE(wb.capture());
    EXPECT_EQ(mismatches(wb.pixels(), wb.pitch(), w, h, f, fw, fh), 0) << fw << "x" << fh;
  }
}

TEST(Vkms, WhileAFlipIsPendingTheNewestFrameWaitsAndOlderOnesAreReplaced) {
  NEED_VKMS(card);
  KmsOutput out({card, "", 0, 0});
  const int w = out.width(), h = out.height();
  std::vector<std::vector<std::uint8_t>> frames;
  frames.reserve(4);
  for (int k = 0; k < 4; ++k) frames.push_back(pattern(w, h, 10 + k));
  // Four frames in a row without handling events: the first flips, the next
  // three take turns in the waiting buffer.
  for (const auto& f : frames) out.present({f.data(), w, h, std::size_t(w) * 4});
  EXPECT_TRUE(out.flip_pending());
  EXPECT_EQ(out.frames_replaced(), 2u);
  ASSERT_TRUE(settle(out));
  // The first flip completed, then the waiting (newest) frame was flipped to.
  EXPECT_EQ(out.flips_completed(), 2u);
  EXPECT_EQ(mismatches(out.front_pixels(), out.pitch(), w, h, frames.back(), w, h), 0);
}

TEST(Vkms, AMissingConnectorOrModeIsAClearError) {
  NEED_VKMS(card);
  auto message = [&](const KmsOutputConfig& c) {
    try {
      KmsOutput out(c);
    } catch (const DeviceError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string no_conn = message({card, "HDMI-A-9", 0, 0});
  EXPECT_NE(no_conn.find(card), std::string::npos) << no_conn;
  EXPECT_NE(no_conn.find("HDMI-A-9"), std::string::npos) << no_conn;
  const std::string no_mode = message({card, "", 123, 45});
  EXPECT_NE(no_mode.find("no mode 123x45"), std::string::npos) << no_mode;
  EXPECT_NE(no_mode.find("1024x768"), std::string::npos) << no_mode;  // what is offered
  const std::string no_card = message({"/dev/dri/card9", "", 0, 0});
  EXPECT_NE(no_card.find("/dev/dri/card9"), std::string::npos) << no_card;
  // And after those, the output opens fine (nothing was left half set up).
  KmsOutput out({card, "", 0, 0});
  EXPECT_GT(out.width(), 0);
}

}  // namespace
}  // namespace lippmann::drivers
