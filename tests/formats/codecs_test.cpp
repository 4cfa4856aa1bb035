// formats/codecs against OpenCV's imgcodecs, the decoder the project used
// before (its pixels are the oracle: the scenes' pictures and the golden
// images must not change), on every PNG colour type, bit depth and
// interlacing, and on grey, colour, progressive and CMYK JPEGs; and the
// refusals: truncated and corrupt data, sizes over the limits.
#include "formats/codecs.h"

#include <gtest/gtest.h>
#include <jpeglib.h>
#include <png.h>

#include <array>
#include <csetjmp>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace lippmann::formats {
namespace {

struct PngSpec {
  int color_type;
  int depth;
  bool interlaced;
  bool trns;
};

std::string name_of(const PngSpec& s) {
  return "type " + std::to_string(s.color_type) + ", " + std::to_string(s.depth) + " bit" +
         (s.interlaced ? ", interlaced" : "") + (s.trns ? ", tRNS" : "");
}

void write_to_vector(png_structp png, png_bytep data, std::size_t n) {
  auto* v = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  v->insert(v->end(), data, data + n);
}

// A PNG of random samples in the given layout, written with libpng itself.
std::vector<std::uint8_t> make_png(const PngSpec& s, int w, int h, std::uint32_t seed) {
  std::vector<std::uint8_t> bytes;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    ADD_FAILURE() << "libpng could not write " << name_of(s);
    return {};
  }
  png_set_write_fn(png, &bytes, write_to_vector, nullptr);
  png_set_IHDR(png, info, png_uint_32(w), png_uint_32(h), s.depth, s.color_type,
               s.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  std::mt19937 rng(seed);
  const int entries = 1 << std::min(s.depth, 8);
  std::vector<png_color> palette(std::size_t(std::min(entries, 256)));
  for (auto& c : palette) c = {std::uint8_t(rng()), std::uint8_t(rng()), std::uint8_t(rng())};
  if (s.color_type == PNG_COLOR_TYPE_PALETTE) png_set_PLTE(png, info, palette.data(), int(palette.size()));
  std::vector<std::uint8_t> alpha(palette.size());
  for (auto& a : alpha) a = std::uint8_t(rng());
  png_color_16 key{};
  key.gray = 1;
  key.red = 2, key.green = 3, key.blue = 1;
  if (s.trns) png_set_tRNS(png, info, alpha.data(), int(alpha.size() / 2), &key);
  png_write_info(png, info);
  const int channels = s.color_type == PNG_COLOR_TYPE_RGB_ALPHA ? 4
                       : s.color_type == PNG_COLOR_TYPE_RGB     ? 3
                       : s.color_type == PNG_COLOR_TYPE_GA      ? 2
                                                                : 1;
  const std::size_t row_bytes = (std::size_t(w) * std::size_t(channels * s.depth) + 7) / 8;
  std::vector<std::uint8_t> image(row_bytes * std::size_t(h));
  for (auto& b : image) b = std::uint8_t(rng());
  // Small sample values often, so that the tRNS keys (1, 2, 3) occur.
  for (std::size_t i = 0; i < image.size(); i += 7) image[i] &= 3;
  if (s.color_type == PNG_COLOR_TYPE_PALETTE && s.depth == 8)
    for (auto& b : image) b = std::uint8_t(b % palette.size());
  std::vector<png_bytep> rows(static_cast<std::size_t>(h));
  for (int y = 0; y < h; ++y) rows[std::size_t(y)] = image.data() + row_bytes * std::size_t(y);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return bytes;
}

// What the project's image loader made of the bytes with OpenCV: RGBA8,
// 16-bit rounded by convertTo(1 / 257).
cv::Mat opencv_rgba(const std::vector<std::uint8_t>& bytes) {
  cv::Mat m = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (m.empty()) return m;
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  cv::Mat rgba;
  const int code = m.channels() == 1   ? cv::COLOR_GRAY2RGBA
                   : m.channels() == 3 ? cv::COLOR_BGR2RGBA
                                       : cv::COLOR_BGRA2RGBA;
  cv::cvtColor(m, rgba, code);
  return rgba;
}

int max_difference(const cv::Mat& expected, const DecodedPixels& px, int channels) {
  int worst = 0;
  for (int y = 0; y < expected.rows; ++y)
    for (int x = 0; x < expected.cols * channels; ++x)
      worst = std::max(
          worst,
          std::abs(int(expected.ptr(y)[x]) -
                   int(px.pixels[(std::size_t(y) * std::size_t(px.width) * std::size_t(channels)) + std::size_t(x)])));
  return worst;
}

TEST(Codecs, PngOfEveryColourTypeAndDepthDecodesAsOpenCvDecodedIt) {
  const std::vector<std::pair<int, std::vector<int>>> types = {{PNG_COLOR_TYPE_GRAY, {1, 2, 4, 8, 16}},
                                                               {PNG_COLOR_TYPE_PALETTE, {1, 2, 4, 8}},
                                                               {PNG_COLOR_TYPE_RGB, {8, 16}},
                                                               {PNG_COLOR_TYPE_GA, {8, 16}},
                                                               {PNG_COLOR_TYPE_RGB_ALPHA, {8, 16}}};
  int cases = 0;
  for (const auto& [type, depths] : types)
    for (const int depth : depths)
      for (const bool interlaced : {false, true})
        for (const bool trns : {false, true}) {
          if (trns && (type & PNG_COLOR_MASK_ALPHA)) continue;  // tRNS is not allowed with an alpha channel
          const PngSpec spec{type, depth, interlaced, trns};
          const std::vector<std::uint8_t> bytes = make_png(spec, 37, 23, std::uint32_t(cases));
          const cv::Mat expected = opencv_rgba(bytes);
          ASSERT_FALSE(expected.empty()) << name_of(spec);
          DecodedPixels px;
          const DecodeReport r = decode_png(bytes.data(), bytes.size(), {}, px);
          ASSERT_EQ(r.status, DecodeStatus::decoded) << name_of(spec) << ": " << r.detail;
          ASSERT_EQ(px.width, 37);
          ASSERT_EQ(px.height, 23);
          ASSERT_EQ(px.pixels.size(), 37u * 23 * 4);
          if (trns && !(type & PNG_COLOR_MASK_PALETTE)) {
            // OpenCV drops a grey or RGB image's tRNS key; the PNG spec makes
            // that sample value transparent, and so does decode_png: R, G, B
            // as OpenCV's, alpha 0 exactly where the colour is the key's.
            const int key = type == PNG_COLOR_TYPE_GRAY && depth <= 8 ? 255 / ((1 << depth) - 1) : -1;
            int transparent = 0, wrong = 0;
            for (int y = 0; y < 23; ++y)
              for (int x = 0; x < 37; ++x) {
                const std::uint8_t* e = expected.ptr(y) + std::ptrdiff_t(4) * x;
                const std::uint8_t* d = px.pixels.data() + 4 * (std::size_t(y) * 37 + std::size_t(x));
                if (e[0] != d[0] || e[1] != d[1] || e[2] != d[2]) ++wrong;
                if (d[3] == 0) ++transparent;
                if (key >= 0 && (d[3] == 0) != (d[0] == key)) ++wrong;
                if (d[3] != 0 && d[3] != 255) ++wrong;
              }
            EXPECT_EQ(wrong, 0) << name_of(spec);
            if (key >= 0) {
              EXPECT_GT(transparent, 0) << name_of(spec) << ": the key never occurred";
            }
          } else {
            EXPECT_EQ(max_difference(expected, px, 4), 0) << name_of(spec);
          }
          ++cases;
        }
  EXPECT_EQ(cases, 52);
}

TEST(Codecs, SixteenBitSamplesRoundToTheNearestEightBitValue) {
  // Every 16-bit value once: (v + 128) / 257 is round(v / 257), which is
  // what the decoder writes for each.
  const int w = 256, h = 256;
  std::vector<std::uint8_t> bytes;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_set_write_fn(png, &bytes, write_to_vector, nullptr);
  png_set_IHDR(png, info, w, h, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  std::vector<std::uint8_t> row(std::size_t(w) * 2);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const auto v = unsigned(y * w + x);
      row[2 * std::size_t(x)] = std::uint8_t(v >> 8);
      row[2 * std::size_t(x) + 1] = std::uint8_t(v);
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  DecodedPixels px;
  ASSERT_EQ(decode_png(bytes.data(), bytes.size(), {}, px).status, DecodeStatus::decoded);
  int wrong = 0;
  for (unsigned v = 0; v < 65536; ++v) {
    const long expected = std::lround(double(v) / 257.0);
    const std::uint8_t* p = px.pixels.data() + 4 * std::size_t(v);
    if (p[0] != expected || p[1] != expected || p[2] != expected || p[3] != 255) ++wrong;
  }
  EXPECT_EQ(wrong, 0);
}

cv::Mat noise_bgr(int w, int h, std::uint32_t seed) {
  cv::Mat m(h, w, CV_8UC3);
  cv::randu(m, 0, 256);
  cv::GaussianBlur(m, m, cv::Size(5, 5), 1.5);  // photograph-like: smooth with detail
  m.at<cv::Vec3b>(0, 0) = {std::uint8_t(seed), 0, 255};
  return m;
}

TEST(Codecs, JpegGreyColourAndProgressiveDecodeAsOpenCvDecodedThem) {
  cv::setRNGSeed(7);
  const cv::Mat colour = noise_bgr(61, 47, 1);
  cv::Mat grey;
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  const std::vector<std::pair<const char*, std::vector<int>>> options = {
      {"baseline", {cv::IMWRITE_JPEG_QUALITY, 90}},
      {"progressive", {cv::IMWRITE_JPEG_QUALITY, 80, cv::IMWRITE_JPEG_PROGRESSIVE, 1}},
      {"optimized", {cv::IMWRITE_JPEG_QUALITY, 60, cv::IMWRITE_JPEG_OPTIMIZE, 1}}};
  for (const auto& [name, params] : options)
    for (const cv::Mat* src : std::array<const cv::Mat*, 2>{&colour, &grey}) {
      std::vector<std::uint8_t> bytes;
      ASSERT_TRUE(cv::imencode(".jpg", *src, bytes, params));
      const std::string what = std::string(name) + (src == &grey ? " grey" : " colour");
      const cv::Mat expected = opencv_rgba(bytes);
      DecodedPixels rgba;
      DecodeReport r = decode_jpeg(bytes.data(), bytes.size(), PixelLayout::rgba, {}, rgba);
      ASSERT_EQ(r.status, DecodeStatus::decoded) << what << ": " << r.detail;
      EXPECT_EQ(max_difference(expected, rgba, 4), 0) << what;
      DecodedPixels bgr;
      r = decode_jpeg(bytes.data(), bytes.size(), PixelLayout::bgr, {}, bgr);
      ASSERT_EQ(r.status, DecodeStatus::decoded) << what;
      cv::Mat expected_bgr;
      cv::cvtColor(expected, expected_bgr, cv::COLOR_RGBA2BGR);
      EXPECT_EQ(max_difference(expected_bgr, bgr, 3), 0) << what;
    }
}

// libjpeg's error exit for the CMYK writer below.
struct WriterErrors {
  jpeg_error_mgr base;
  std::jmp_buf jump;
};

TEST(Codecs, CmykJpegConvertsAsOpenCvConvertsIt) {
  const int w = 19, h = 13;
  std::vector<std::uint8_t> cmyk(std::size_t(w) * h * 4);
  std::mt19937 rng(3);
  for (auto& b : cmyk) b = std::uint8_t(rng());
  jpeg_compress_struct info{};
  WriterErrors err{};
  info.err = jpeg_std_error(&err.base);
  err.base.error_exit = [](j_common_ptr i) { std::longjmp(reinterpret_cast<WriterErrors*>(i->err)->jump, 1); };
  unsigned char* buffer = nullptr;
  unsigned long length = 0;
  if (setjmp(err.jump)) {
    jpeg_destroy_compress(&info);
    FAIL() << "libjpeg could not write a CMYK JPEG";
  }
  jpeg_create_compress(&info);
  jpeg_mem_dest(&info, &buffer, &length);
  info.image_width = w;
  info.image_height = h;
  info.input_components = 4;
  info.in_color_space = JCS_CMYK;
  jpeg_set_defaults(&info);
  jpeg_set_quality(&info, 95, TRUE);
  jpeg_start_compress(&info, TRUE);
  while (info.next_scanline < info.image_height) {
    JSAMPROW p = cmyk.data() + std::size_t(w) * 4 * info.next_scanline;
    jpeg_write_scanlines(&info, &p, 1);
  }
  jpeg_finish_compress(&info);
  jpeg_destroy_compress(&info);
  const std::vector<std::uint8_t> bytes(buffer, buffer + length);
  std::free(buffer);  // NOLINT(cppcoreguidelines-no-malloc): libjpeg's malloc'd buffer
  const cv::Mat expected = opencv_rgba(bytes);
  ASSERT_FALSE(expected.empty());
  DecodedPixels px;
  const DecodeReport r = decode_jpeg(bytes.data(), bytes.size(), PixelLayout::rgba, {}, px);
  ASSERT_EQ(r.status, DecodeStatus::decoded) << r.detail;
  EXPECT_EQ(max_difference(expected, px, 4), 0);
}

TEST(Codecs, EncodedImagesDecodeBack) {
  std::vector<std::uint8_t> rgba(std::size_t(33) * 17 * 4);
  std::mt19937 rng(5);
  for (auto& b : rgba) b = std::uint8_t(rng());
  const std::vector<std::uint8_t> png = encode_png_rgba(rgba.data(), 33, 17);
  DecodedPixels px;
  ASSERT_EQ(decode_png(png.data(), png.size(), {}, px).status, DecodeStatus::decoded);
  EXPECT_EQ(px.pixels, rgba) << "PNG is lossless";
  const std::vector<std::uint8_t> jpeg = encode_jpeg(rgba.data(), 33, 17, PixelLayout::rgba, 90);
  ASSERT_FALSE(jpeg.empty());
  ASSERT_EQ(decode_jpeg(jpeg.data(), jpeg.size(), PixelLayout::rgba, {}, px).status, DecodeStatus::decoded);
  EXPECT_EQ(px.width, 33);
  EXPECT_EQ(px.height, 17);
  EXPECT_TRUE(encode_png_rgba(rgba.data(), 0, 17).empty());
}

TEST(Codecs, TruncatedCorruptAndOversizedDataAreRefusedWithAReason) {
  cv::setRNGSeed(9);
  const cv::Mat m = noise_bgr(40, 30, 2);
  std::vector<std::uint8_t> png, jpeg;
  ASSERT_TRUE(cv::imencode(".png", m, png));
  ASSERT_TRUE(cv::imencode(".jpg", m, jpeg));
  DecodedPixels px;
  for (const std::size_t keep : {std::size_t(0), std::size_t(8), std::size_t(30), png.size() / 2, png.size() - 1}) {
    const DecodeReport r = decode_png(png.data(), keep, {}, px);
    EXPECT_EQ(r.status, DecodeStatus::failed) << "PNG cut to " << keep << " bytes";
    EXPECT_NE(r.detail[0], '\0');
  }
  std::vector<std::uint8_t> bad = png;
  bad[bad.size() / 2] ^= 0x55;  // a flipped byte in the image data: the chunk's CRC fails
  EXPECT_EQ(decode_png(bad.data(), bad.size(), {}, px).status, DecodeStatus::failed);
  const DecodeReport j = decode_jpeg(jpeg.data(), 100, PixelLayout::bgr, {}, px);
  EXPECT_TRUE(j.status == DecodeStatus::decoded || j.status == DecodeStatus::failed);  // libjpeg pads a cut scan
  EXPECT_EQ(decode_jpeg(jpeg.data(), 2, PixelLayout::bgr, {}, px).status, DecodeStatus::failed);
  const DecodeLimits tight{.max_side = 39};
  DecodeReport r = decode_png(png.data(), png.size(), tight, px);
  EXPECT_EQ(r.status, DecodeStatus::over_limit);
  EXPECT_EQ(r.width, 40u);
  EXPECT_EQ(r.height, 30u);
  r = decode_jpeg(jpeg.data(), jpeg.size(), PixelLayout::rgba, {.expected_width = 40, .expected_height = 31}, px);
  EXPECT_EQ(r.status, DecodeStatus::unexpected_size);
  r = decode_png(png.data(), png.size(), {.max_pixels = 40 * 30 - 1}, px);
  EXPECT_EQ(r.status, DecodeStatus::over_limit);
}

}  // namespace
}  // namespace lippmann::formats
