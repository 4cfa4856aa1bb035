// The renderer's float -> byte step: the vector path of the build's
// architecture (SSE2 on amd64, NEON on arm64, run under qemu-user there:
// docs/arm64.md) against the portable path, bit for bit, over the values where
// rounding, clamping and the tail handling can go wrong.
#include "render/store_row.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace lippmann::render::detail {
namespace {

// Values v with v * 255 * scale + 0.5 at and around each integer boundary
// (the x.5 of v * 255), the ends of [0, 1], beyond 1 (clamped) and tiny ones.
std::vector<float> adversarial_values(float scale) {
  std::vector<float> v = {0.0f,
                          1e-30f,
                          1e-10f,
                          std::nextafter(0.0f, 1.0f),
                          1.0f / 510.0f,
                          1.0f,
                          std::nextafter(1.0f, 0.0f),
                          std::nextafter(1.0f, 2.0f),
                          1.0001f,
                          1.5f,
                          2.0f,
                          255.0f,
                          1e6f};
  const float k = 255.0f * scale;
  for (int n = 0; n <= 256; ++n) {
    // The value whose product lands on n + 0.5 (the rounding boundary), and
    // its float neighbours: either side must round as the portable path does.
    const float b = (float(n) + 0.5f) / k;
    float x = b;
    for (int i = 0; i < 3; ++i) x = std::nextafter(x, 0.0f);
    for (int i = 0; i < 7; ++i) {
      v.push_back(x);
      x = std::nextafter(x, 2.0f * b + 1.0f);
    }
    v.push_back(float(n) / k);
  }
  return v;
}

// Rows of `pixels` colours cut from `values` (alpha any value, it is forced to
// 255), run through both paths.
void expect_paths_agree(const std::vector<float>& values, float scale, int pixels) {
  std::vector<RGBAf> src(std::size_t(pixels) + 1);
  // Bytes past the row must stay untouched: one guard pixel, preset.
  std::vector<std::uint8_t> vec(4 * (std::size_t(pixels) + 1), 0xa5), ref(vec);
  for (std::size_t start = 0; start < values.size(); start += std::size_t(4 * pixels + 1)) {
    for (int c = 0; c < pixels; ++c)
      for (int ch = 0; ch < 4; ++ch)
        src[std::size_t(c)][ch] = values[(start + std::size_t(4 * c + ch)) % values.size()];
    store_row(src.data(), pixels, scale, vec.data());
    store_row_portable(src.data(), pixels, scale, ref.data());
    ASSERT_EQ(0, std::memcmp(vec.data(), ref.data(), vec.size()))
        << "path " << kStoreRowPath << ", " << pixels << " pixels, scale " << scale << ", from value " << start;
    for (int c = 0; c < pixels; ++c) ASSERT_EQ(vec[std::size_t(4 * c + 3)], 255) << "alpha of pixel " << c;
    for (std::size_t b = 4 * std::size_t(pixels); b < vec.size(); ++b) ASSERT_EQ(vec[b], 0xa5) << "past the row";
  }
}

TEST(StoreRow, TheArchitecturesVectorPathIsCompiledIn) {
#if defined(__x86_64__)
  EXPECT_STREQ(kStoreRowPath, "sse2");
#elif defined(__aarch64__)
  EXPECT_STREQ(kStoreRowPath, "neon");
#else
  GTEST_SKIP() << "no vector path for this architecture (" << kStoreRowPath << "): the comparison is trivial";
#endif
}

TEST(StoreRow, VectorPathEqualsPortablePathOnBoundaries) {
  // The supersampling scales of 1, 2x2, 3x3 and 4x4 samples as render() passes them.
  for (const float scale : {1.0f, 1.0f / 4.0f, 1.0f / 9.0f, 1.0f / 16.0f}) {
    const std::vector<float> values = adversarial_values(scale);
    for (int pixels = 0; pixels <= 23; ++pixels) expect_paths_agree(values, scale, pixels);  // tails 0..7
  }
}

TEST(StoreRow, VectorPathEqualsPortablePathOnRandomColours) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<float> u(0.0f, 1.2f);
  std::vector<float> values(4096);
  for (float& x : values) x = u(rng);
  for (const int pixels : {1, 4, 7, 64, 1027}) expect_paths_agree(values, 1.0f / 9.0f, pixels);
}

TEST(StoreRow, KnownBytes) {
  // What the portable path (and so every path) must give, worked by hand.
  const std::vector<RGBAf> src = {RGBAf{0.0f, 1.0f, 0.5f, 0.0f},                     // 0, 255, 127.5 + 0.5 = 128
                                  RGBAf{2.0f, 1.0f / 255.0f, 0.49f / 255.0f, 1.0f},  // clamped, 1, 0.49 + 0.5 -> 0
                                  RGBAf{0.125f, 0.375f, 511.0f / 512.0f, 0.3f},  // 32.375, 96.125, 255.002: 32, 96, 255
                                  RGBAf{100.0f, 0.25f, 0.75f, 0.0f},             // 255, 64.25 -> 64, 191.75 -> 191
                                  RGBAf{0.2f, 0.2f, 0.2f, 0.2f}};                // the tail pixel: 51.5 -> 51
  std::vector<std::uint8_t> out(4 * src.size());
  store_row(src.data(), int(src.size()), 1.0f, out.data());
  const std::vector<std::uint8_t> want = {0,   255, 128, 255, 255, 1,   0,  255, 32, 96,
                                          255, 255, 255, 64,  191, 255, 51, 51,  51, 255};
  EXPECT_EQ(out, want) << "path " << kStoreRowPath;
}

}  // namespace
}  // namespace lippmann::render::detail
