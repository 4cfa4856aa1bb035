#pragma once
// Camera-native pixels as every library hands them over: a non-owning view
// (BGR8 or YUYV 4:2:2) and the two small owning images behind it. The
// drivers produce them, the tracker reads them, the files and the synthetic
// rig write them; what the tracker computes from them (masks, rectangles,
// colour arithmetic) stays in vision/image.h. Row 0 is the top row; pixel
// (col, row) has its centre at integer coordinates (col, row), as in OpenCV.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lippmann::common {

enum class PixelFormat {
  bgr8,  ///< 3 bytes per pixel: B, G, R (OpenCV's default order)
  yuyv,  ///< 4:2:2, 4 bytes per 2 pixels: Y0 Cb Y1 Cr (full-range YCbCr, V4L2 YUYV)
};

/// The V4L2 name of the layout ("BGR24", "YUYV"): the name the camera drivers'
/// messages and the device documentation use.
inline const char* to_string(PixelFormat format) {
  switch (format) {
    case PixelFormat::bgr8:
      return "BGR24";
    case PixelFormat::yuyv:
      return "YUYV";
  }
  return "?";
}

/// What the way from the sensor did to the image's colour (its Cb and Cr):
/// the tracker's sub-pixel tip chooses the edges it trusts from it
/// (vision/fingertip.h, EdgeSignal::automatic). The layout alone does not
/// say it: an MJPEG frame arrives as BGR8, decoded.
enum class ChromaFidelity {
  full,        ///< each pixel's own colour (BGR24 from the camera, a rendered image)
  half_width,  ///< 4:2:2, exact otherwise: one colour per two pixels of a row (YUYV)
  /// Through a lossy codec: MJPEG (JPEG, mostly 4:2:0 in 8 x 8 DCT blocks),
  /// whose chroma edges are blurred and shifted by a pixel or more.
  lossy,
};

/// "full", "4:2:2", "lossy": for messages and the evaluations' tables.
inline const char* to_string(ChromaFidelity chroma) {
  switch (chroma) {
    case ChromaFidelity::full:
      return "full";
    case ChromaFidelity::half_width:
      return "4:2:2";
    case ChromaFidelity::lossy:
      return "lossy";
  }
  return "?";
}

/// A view on pixels owned by someone else (a cv::Mat, a V4L2 buffer, a BgrImage).
/// stride_bytes is the distance between rows. YUYV needs an even width.
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  std::size_t stride_bytes = 0;
  PixelFormat format = PixelFormat::bgr8;
  ChromaFidelity chroma = ChromaFidelity::full;  ///< what the wire did to the colour

  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
  const std::uint8_t* row(int r) const { return data + std::size_t(r) * stride_bytes; }
};

/// Owning BGR8 image, tightly packed.
struct BgrImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 3

  BgrImage() = default;
  BgrImage(int w, int h) : width(w), height(h), pixels(std::size_t(w) * std::size_t(h) * 3, 0) {}
  std::uint8_t* at(int col, int r) {
    return pixels.data() + (std::size_t(r) * std::size_t(width) + std::size_t(col)) * 3;
  }
  const std::uint8_t* at(int col, int r) const {
    return pixels.data() + (std::size_t(r) * std::size_t(width) + std::size_t(col)) * 3;
  }
  /// The pixels; `chroma` says where they came from (lossy: decoded from a JPEG).
  ImageView view(ChromaFidelity chroma = ChromaFidelity::full) const {
    return {pixels.data(), width, height, std::size_t(width) * 3, PixelFormat::bgr8, chroma};
  }
};

/// Owning YUYV image (width even), tightly packed.
struct YuyvImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 2

  ImageView view() const {
    return {pixels.data(), width, height, std::size_t(width) * 2, PixelFormat::yuyv, ChromaFidelity::half_width};
  }
};

}  // namespace lippmann::common
