// Skin segmentation: the fast 16-bit classifier equals the full-range BT.601
// formula for every colour, BGR and YUYV give the same mask, the binary median
// equals OpenCV's medianBlur.

#include "vision/skin.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

using namespace lippmann::vision;

namespace {

bool reference_skin(int r, int g, int b, const SkinParams& p) {
  const int cb = chroma_cb(r, g, b), cr = chroma_cr(r, g, b);
  return cb >= p.cb_min && cb <= p.cb_max && cr >= p.cr_min && cr <= p.cr_max;
}

BgrImage random_image(int w, int h, unsigned seed, bool pairs_share_colour) {
  std::mt19937 rng(seed);
  BgrImage img(w, h);
  // Mostly skin-like colours so both outcomes are frequent.
  std::uniform_int_distribution<int> r(60, 255), g(30, 200), b(20, 200);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = img.at(x, y);
      if (pairs_share_colour && (x % 2) == 1) {
        std::copy(p - 3, p, p);
        continue;
      }
      p[0] = std::uint8_t(b(rng));
      p[1] = std::uint8_t(g(rng));
      p[2] = std::uint8_t(r(rng));
    }
  return img;
}

}  // namespace

TEST(Skin, EveryColourMatchesTheFormula) {
  // All 2^24 colours as a 4096 x 4096 image, for the default box and boxes at
  // the range limits (0 and 255 included).
  BgrImage img(4096, 4096);
  for (int i = 0; i < (1 << 24); ++i) {
    std::uint8_t* p = img.pixels.data() + std::size_t(i) * 3;
    p[0] = std::uint8_t(i & 255);
    p[1] = std::uint8_t((i >> 8) & 255);
    p[2] = std::uint8_t(i >> 16);
  }
  std::vector<SkinParams> boxes(3);
  boxes[1].cb_min = 0;
  boxes[1].cb_max = 255;
  boxes[1].cr_min = 200;
  boxes[1].cr_max = 255;
  boxes[2].cb_min = 128;
  boxes[2].cb_max = 128;
  boxes[2].cr_min = 0;
  boxes[2].cr_max = 127;
  Mask m;
  for (const SkinParams& p : boxes) {
    classify_skin(img.view(), {0, 0, 4096, 4096}, p, m);
    long long mismatches = 0, skin = 0;
    for (int i = 0; i < (1 << 24); ++i) {
      const bool want = reference_skin(i >> 16, (i >> 8) & 255, i & 255, p);
      mismatches += (m.data[std::size_t(i)] != 0) != want;
      skin += want;
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_GT(skin, 0);
  }
}

TEST(Skin, BgrAndYuyvGiveTheSameMask) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const BgrImage bgr = random_image(64 + 2 * int(seed), 48 + int(seed), seed, true);
    const YuyvImage yuyv = bgr_to_yuyv(bgr.view());
    Mask a, b;
    const SkinParams p;
    classify_skin(bgr.view(), {0, 0, bgr.width, bgr.height}, p, a);
    classify_skin(yuyv.view(), {0, 0, yuyv.width, yuyv.height}, p, b);
    ASSERT_EQ(a.width, b.width);
    EXPECT_EQ(a.data, b.data);
    long long ones = 0;
    for (auto v : a.data) ones += v;
    EXPECT_GT(ones, 0);
    EXPECT_LT(ones, static_cast<long long>(a.data.size()));
    // The same for a window (odd start widened to the pair) and at half resolution.
    classify_skin(bgr.view(), {10, 3, 40, 30}, p, a);
    classify_skin(yuyv.view(), {10, 3, 40, 30}, p, b);
    EXPECT_EQ(a.data, b.data);
    classify_skin_half(bgr.view(), {0, 0, bgr.width, bgr.height}, p, a);
    classify_skin_half(yuyv.view(), {0, 0, yuyv.width, yuyv.height}, p, b);
    EXPECT_EQ(a.data, b.data);
  }
}

TEST(Skin, YuyvOfAGeneralImageDiffersOnlyWhereChromaChangesInsideAPair) {
  const BgrImage bgr = random_image(80, 40, 9, false);
  const YuyvImage yuyv = bgr_to_yuyv(bgr.view());
  Mask a, b;
  classify_skin(bgr.view(), {0, 0, 80, 40}, {}, a);
  classify_skin(yuyv.view(), {0, 0, 80, 40}, {}, b);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 80; x += 2)
      if (a.row(y)[x] == a.row(y)[x + 1] && a.row(y)[x] != b.row(y)[x]) {
        // Both pixels agree but the pair's mean colour does not: only possible
        // when the mean crosses the box, i.e. the two colours differ.
        EXPECT_NE(std::vector<std::uint8_t>(bgr.at(x, y), bgr.at(x, y) + 3),
                  std::vector<std::uint8_t>(bgr.at(x + 1, y), bgr.at(x + 1, y) + 3));
      }
}

TEST(Skin, MedianEqualsOpenCvMedianBlur) {
  std::mt19937 rng(3);
  for (int window : {3, 5, 7, 9}) {
    for (auto [w, h] : {std::pair{37, 23}, std::pair{64, 48}, std::pair{5, 3}, std::pair{1, 1}}) {
      Mask in;
      in.resize(w, h);
      for (auto& v : in.data) v = std::uint8_t(rng() % 100 < 45);
      Mask out;
      std::vector<std::uint16_t> scratch;
      median_binary(in, window, out, scratch);
      cv::Mat src(h, w, CV_8UC1, in.data.data()), dst;
      // medianBlur on 0/255 and back (it needs 8-bit for any window size).
      cv::Mat src255 = src * 255;
      cv::medianBlur(src255, dst, window);
      long long diff = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) diff += (dst.at<std::uint8_t>(y, x) != 0) != (out.row(y)[x] != 0);
      EXPECT_EQ(diff, 0) << "window " << window << " size " << w << "x" << h;
    }
  }
}

TEST(Skin, EmptyAndAllSkinFrames) {
  BgrImage black(32, 16), skin(32, 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      std::uint8_t* p = skin.at(x, y);
      p[0] = 140;
      p[1] = 172;
      p[2] = 224;
    }
  Mask m;
  classify_skin(black.view(), {0, 0, 32, 16}, {}, m);
  for (auto v : m.data) EXPECT_EQ(v, 0);
  classify_skin(skin.view(), {0, 0, 32, 16}, {}, m);
  for (auto v : m.data) EXPECT_EQ(v, 1);
  classify_skin(skin.view(), {5, 5, 5, 9}, {}, m);  // an empty window
  EXPECT_EQ(m.data.size(), 0u);
}
