// The display driver on a real kernel: drivers::KmsOutput on vkms, run by
// tests/vm/guest-suite.sh inside the VM. What the CRTC really scans out is
// read back through vkms's writeback connector (an atomic commit on the same
// fd, with an out-fence), so the test checks the kernel's composed pixels,
// not our own buffer. Skips loudly outside the VM.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "drivers/device_error.h"
#include "drivers/kms_output.h"
#include "tests/vm/vkms_writeback.h"

namespace lippmann::drivers {
namespace {

using vmtest::figure;
using vmtest::settle;
using vmtest::Writeback;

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
