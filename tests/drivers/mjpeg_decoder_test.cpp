#include "drivers/mjpeg_decoder.h"

#include <gtest/gtest.h>

#include <cstdlib>

namespace lippmann::drivers {
namespace {

TEST(MjpegDecoder, RoundTripsAnImageWithinJpegError) {
  const int w = 64, h = 48;
  std::vector<std::uint8_t> bgr(static_cast<std::size_t>(w * h * 3));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &bgr[(static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)) * 3];
      p[0] = static_cast<std::uint8_t>(x * 4);  // blue ramps with x
      p[1] = 128;
      p[2] = static_cast<std::uint8_t>(y * 5);  // red ramps with y
    }
  const auto jpeg = encode_jpeg_bgr(bgr.data(), w, h, 95);
  ASSERT_GT(jpeg.size(), 100u);
  DecodedImage out;
  std::string error;
  ASSERT_TRUE(decode_mjpeg(jpeg.data(), jpeg.size(), out, error)) << error;
  EXPECT_EQ(out.width, w);
  EXPECT_EQ(out.height, h);
  ASSERT_EQ(out.bgr.size(), bgr.size());
  int max_diff = 0;
  for (std::size_t i = 0; i < bgr.size(); ++i) max_diff = std::max(max_diff, std::abs(out.bgr[i] - bgr[i]));
  EXPECT_LE(max_diff, 12) << "channel order or colour conversion wrong";
}

TEST(MjpegDecoder, CorruptDataIsRejectedNotACrash) {
  std::vector<std::uint8_t> junk(1000, 0x55);
  DecodedImage out;
  std::string error;
  EXPECT_FALSE(decode_mjpeg(junk.data(), junk.size(), out, error));
  EXPECT_FALSE(error.empty());
  EXPECT_FALSE(decode_mjpeg(junk.data(), 0, out, error));
}

}  // namespace
}  // namespace lippmann::drivers
