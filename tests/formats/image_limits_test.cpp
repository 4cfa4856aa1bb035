// Image limits: a file is refused from its size and its header's width and
// height before anything is decoded, with an error naming the file, the size
// found and the limit (issue 15: a 1 MB PNG of 30000 x 30000 pixels took
// 11 s and 8 GB to decode before the loader looked at it).

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "formats/image_io_any.h"
#include "tests/common/test_files.h"

namespace fs = std::filesystem;
using namespace lippmann;

namespace {

void put32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(std::uint8_t(v >> s));
}

// A PNG signature and IHDR (grey, 8 bits) declaring w x h, then a few bytes
// of a cut IDAT: all a decoder needs to allocate the image.
std::vector<std::uint8_t> png_header(std::uint32_t w, std::uint32_t h) {
  std::vector<std::uint8_t> b = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  put32(b, 13);
  for (char c : std::string("IHDR")) b.push_back(std::uint8_t(c));
  put32(b, w);
  put32(b, h);
  for (std::uint8_t v : {8, 0, 0, 0, 0}) b.push_back(v);
  put32(b, 0);  // CRC, wrong: never reached
  put32(b, 100);
  for (char c : std::string("IDATxx")) b.push_back(std::uint8_t(c));
  return b;
}

// SOI, an APP0 segment, a baseline SOF0 declaring w x h with 3 components.
std::vector<std::uint8_t> jpeg_header(std::uint16_t w, std::uint16_t h) {
  std::vector<std::uint8_t> b = {0xff, 0xd8, 0xff, 0xe0, 0, 16, 'J', 'F', 'I', 'F', 0, 1, 1, 0, 0, 1, 0, 1, 0, 0};
  for (std::uint8_t v : {0xff, 0xc0, 0, 17, 8}) b.push_back(v);  // SOF0, length 17, 8 bits
  for (std::uint16_t v : {h, w}) {
    b.push_back(std::uint8_t(v >> 8));
    b.push_back(std::uint8_t(v));
  }
  for (std::uint8_t v : {3, 1, 0x22, 0, 2, 0x11, 1, 3, 0x11, 1}) b.push_back(v);  // Y 2x2, Cb, Cr
  return b;
}

fs::path write_bytes(const fs::path& file, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  return file;
}

std::string load_error(const fs::path& file, const formats::ImageLimits& limits = {}) {
  try {
    formats::load_image(file, limits);
  } catch (const formats::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ImageLimits, PngHeaderOf30000x30000IsRefusedBeforeDecoding) {
  const fs::path dir = test::temp_dir("image_limits_png");
  const fs::path file = write_bytes(dir / "huge.png", png_header(30000, 30000));
  const std::string e = load_error(file);
  EXPECT_NE(e.find(file.string()), std::string::npos) << e;
  EXPECT_NE(e.find("PNG of 30000 x 30000 pixels"), std::string::npos) << e;
  EXPECT_NE(e.find("limit of 16384 pixels a side"), std::string::npos) << e;
  // The same from probe_image, and from the BGR loader.
  EXPECT_THROW(formats::probe_image(file), formats::InputError);
  EXPECT_THROW(formats::load_bgr_image(file), formats::InputError);
  fs::remove_all(dir);
}

TEST(ImageLimits, PixelCountIsCheckedAsWellAsEachSide) {
  const fs::path dir = test::temp_dir("image_limits_px");
  const fs::path file = write_bytes(dir / "wide.png", png_header(16000, 9000));
  const std::string e = load_error(file);
  EXPECT_NE(e.find("16000 x 9000 pixels (144000000), more than the limit of 67108864 pixels"), std::string::npos) << e;
  fs::remove_all(dir);
}

TEST(ImageLimits, JpegHeaderIsReadFromItsFrameMarker) {
  const fs::path dir = test::temp_dir("image_limits_jpeg");
  const fs::path file = write_bytes(dir / "huge.jpg", jpeg_header(32776, 2179));
  const std::string e = load_error(file);
  EXPECT_NE(e.find("JPEG of 32776 x 2179 pixels"), std::string::npos) << e;
  EXPECT_NE(e.find("16384 pixels a side"), std::string::npos) << e;

  // A real JPEG's header gives the size it decodes to.
  render::ImageRGBA8 img(37, 23);
  formats::save_image(dir / "real.jpg", img);
  const formats::ImageHeader h = formats::probe_image(dir / "real.jpg");
  EXPECT_STREQ(h.format, "JPEG");
  EXPECT_EQ(h.width, 37u);
  EXPECT_EQ(h.height, 23u);
  fs::remove_all(dir);
}

TEST(ImageLimits, LimitsCanBeRaisedOrLowered) {
  const fs::path dir = test::temp_dir("image_limits_custom");
  render::ImageRGBA8 img(8, 4);
  formats::save_image(dir / "a.png", img);
  formats::ImageLimits small;
  small.max_pixels = 31;
  EXPECT_NE(load_error(dir / "a.png", small).find("PNG of 8 x 4 pixels (32), more than the limit of 31 pixels"),
            std::string::npos);
  small.max_pixels = 32;
  EXPECT_EQ(formats::load_image(dir / "a.png", small).width, 8);

  small.max_file_bytes = 10;
  const std::string e = load_error(dir / "a.png", small);
  EXPECT_NE(e.find(" bytes, more than the limit of 10 bytes"), std::string::npos) << e;
  EXPECT_NE(e.find((dir / "a.png").string()), std::string::npos) << e;
  fs::remove_all(dir);
}

TEST(ImageLimits, FileSizeLimitDefaultsTo64MiB) {
  const fs::path dir = test::temp_dir("image_limits_size");
  const fs::path file = dir / "big.png";
  {
    std::ofstream out(file, std::ios::binary);
    const std::vector<std::uint8_t> h = png_header(100, 100);
    out.write(reinterpret_cast<const char*>(h.data()), std::streamsize(h.size()));
  }
  fs::resize_file(file, (std::uint64_t(64) << 20) + 1);  // sparse: no 64 MiB written
  const std::string e = load_error(file);
  EXPECT_NE(e.find("67108865 bytes, more than the limit of 67108864 bytes (64 MiB)"), std::string::npos) << e;
  fs::remove_all(dir);
}

TEST(ImageLimits, HeadersThatAreNeitherFormatOrCutShortAreNamed) {
  std::string why;
  const std::vector<std::uint8_t> text = {'h', 'e', 'l', 'l', 'o'};
  EXPECT_FALSE(formats::parse_image_header(text.data(), text.size(), why));
  EXPECT_EQ(why, "not a PNG or JPEG file");
  std::vector<std::uint8_t> png = png_header(10, 10);
  EXPECT_FALSE(formats::parse_image_header(png.data(), 20, why));
  EXPECT_NE(why.find("IHDR"), std::string::npos);
  std::vector<std::uint8_t> jpeg = jpeg_header(10, 10);
  EXPECT_FALSE(formats::parse_image_header(jpeg.data(), 24, why));
  EXPECT_NE(why.find("SOF"), std::string::npos);
  const auto h = formats::parse_image_header(jpeg.data(), jpeg.size(), why);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->width, 10u);
  // An empty frame (height 0: a DNL marker would say it) is refused.
  jpeg = jpeg_header(10, 0);
  EXPECT_FALSE(formats::parse_image_header(jpeg.data(), jpeg.size(), why));
  // Any length field: never read past the end.
  for (std::size_t n = 0; n <= jpeg.size(); ++n) static_cast<void>(formats::parse_image_header(jpeg.data(), n, why));
}

// The command-line tools' reader (lippmann track, calibrate-stereo): PNG and
// JPEG checked from the header as load_image checks them, the other formats
// OpenCV reads decoded within the file-size limit and refused past the pixel limits.
TEST(ImageLimits, TheToolsReaderKeepsTheLimitsForEveryFormat) {
  const fs::path dir = test::temp_dir("image_limits_any");
  const fs::path huge = write_bytes(dir / "huge.png", png_header(30000, 30000));
  try {
    formats::load_any_bgr_image(huge);
    ADD_FAILURE() << "a 30000 x 30000 PNG header was decoded";
  } catch (const formats::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("PNG of 30000 x 30000 pixels"), std::string::npos) << e.what();
  }
  // A binary PPM of 3 x 2 (R, G, B in the file; B, G, R out).
  std::vector<std::uint8_t> ppm = {'P', '6', '\n', '3', ' ', '2', '\n', '2', '5', '5', '\n'};
  for (int i = 0; i < 6; ++i)
    ppm.insert(ppm.end(), {std::uint8_t(10 * i), std::uint8_t(100 + i), std::uint8_t(200 + i)});
  const fs::path small = write_bytes(dir / "small.ppm", ppm);
  const common::BgrImage img = formats::load_any_bgr_image(small);
  ASSERT_EQ(img.width, 3);
  ASSERT_EQ(img.height, 2);
  EXPECT_EQ(img.at(2, 1)[0], 205);  // B of the sixth pixel
  EXPECT_EQ(img.at(2, 1)[2], 50);   // its R
  formats::ImageLimits side;
  side.max_side_px = 2;
  try {
    formats::load_any_bgr_image(small, side);
    ADD_FAILURE() << "a 3 x 2 PPM passed a limit of 2 pixels a side";
  } catch (const formats::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(small.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3 x 2"), std::string::npos) << e.what();
  }
  formats::ImageLimits bytes;
  bytes.max_file_bytes = 16;
  EXPECT_THROW(formats::load_any_bgr_image(small, bytes), formats::InputError);
  EXPECT_THROW(formats::load_any_bgr_image(write_bytes(dir / "junk.bmp", {'B', 'M', 1, 2})), formats::InputError);
  fs::remove_all(dir);
}
