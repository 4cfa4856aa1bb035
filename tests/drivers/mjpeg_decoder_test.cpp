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
  EXPECT_EQ(out.view().chroma, common::ChromaFidelity::lossy);  // the tracker's cue for luma edges
  EXPECT_EQ(out.view().data, out.bgr.data());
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

// A frame cut short (a USB transfer that ended early) or damaged in the
// middle: libjpeg decodes it with the rest filled in and a warning; a camera
// frame like that is refused (a status, never a tip from half an image).
TEST(MjpegDecoder, ATruncatedOrDamagedFrameIsRefused) {
  std::vector<std::uint8_t> bgr(std::size_t(64) * 48 * 3);
  for (std::size_t i = 0; i < bgr.size(); ++i) bgr[i] = std::uint8_t((i * 7) % 251);
  const std::vector<std::uint8_t> jpeg = encode_jpeg_bgr(bgr.data(), 64, 48, 80);
  DecodedImage out;
  std::string error;
  ASSERT_TRUE(decode_mjpeg(jpeg.data(), jpeg.size(), out, error, 64, 48)) << error;
  const std::vector<std::uint8_t> cut(jpeg.begin(), jpeg.begin() + std::ptrdiff_t(jpeg.size() * 6 / 10));
  EXPECT_FALSE(decode_mjpeg(cut.data(), cut.size(), out, error, 64, 48));
  EXPECT_NE(error.find("corrupt JPEG data"), std::string::npos) << error;
  std::vector<std::uint8_t> damaged = jpeg;
  for (std::size_t i = damaged.size() / 2; i < damaged.size() / 2 + 40; ++i) damaged[i] = 0xff;
  error.clear();
  EXPECT_FALSE(decode_mjpeg(damaged.data(), damaged.size(), out, error, 64, 48));
  EXPECT_FALSE(error.empty());
}

// A real JPEG whose frame header (SOF0) is rewritten to claim another size:
// the rest of the file is a valid 16 x 8 image, so a decoder that trusted
// the header would allocate for the claimed size and decode garbage.
std::vector<std::uint8_t> jpeg_claiming(int w, int h) {
  std::vector<std::uint8_t> bgr(std::size_t(16) * 8 * 3, 100);
  std::vector<std::uint8_t> jpeg = encode_jpeg_bgr(bgr.data(), 16, 8, 10);
  for (std::size_t i = 2; i + 9 < jpeg.size(); ++i)
    if (jpeg[i] == 0xff && jpeg[i + 1] == 0xc0) {
      jpeg[i + 5] = std::uint8_t(h >> 8);
      jpeg[i + 6] = std::uint8_t(h);
      jpeg[i + 7] = std::uint8_t(w >> 8);
      jpeg[i + 8] = std::uint8_t(w);
      return jpeg;
    }
  ADD_FAILURE() << "no SOF0 in the encoded JPEG";
  return jpeg;
}

TEST(MjpegDecoder, HeaderOfAnotherSizeThanTheFormatIsRefusedBeforeDecoding) {
  // Issue 15: a 232-byte frame decoded to 32776 x 2179 (204 MB, 1 s) before
  // the camera compared it with its 640 x 480 format.
  const auto jpeg = jpeg_claiming(32776, 2179);
  EXPECT_LT(jpeg.size(), 1000u);
  DecodedImage out;
  std::string error;
  EXPECT_FALSE(decode_mjpeg(jpeg.data(), jpeg.size(), out, error, 640, 480));
  EXPECT_EQ(error, "JPEG header says 32776x2179, the format is 640x480");
  EXPECT_TRUE(out.bgr.empty());
  // The same frame at its true size decodes.
  const auto right = jpeg_claiming(16, 8);
  EXPECT_TRUE(decode_mjpeg(right.data(), right.size(), out, error, 16, 8)) << error;
  EXPECT_EQ(out.bgr.size(), 16u * 8 * 3);
}

TEST(MjpegDecoder, HugeHeaderIsARejectedFrameNotAnException) {
  // 65500 x 65500 (12.9 GB as BGR) threw std::bad_alloc out of the frame loop.
  const auto jpeg = jpeg_claiming(65500, 65500);
  DecodedImage out;
  std::string error;
  bool ok = true;
  EXPECT_NO_THROW(ok = decode_mjpeg(jpeg.data(), jpeg.size(), out, error, 640, 480));
  EXPECT_FALSE(ok);
  EXPECT_EQ(error, "JPEG header says 65500x65500, the format is 640x480");
  // Without an expected size the limit applies.
  EXPECT_NO_THROW(ok = decode_mjpeg(jpeg.data(), jpeg.size(), out, error));
  EXPECT_FALSE(ok);
  EXPECT_NE(error.find("65500x65500, more than the limit of 16384 a side"), std::string::npos) << error;
}

}  // namespace
}  // namespace lippmann::drivers
