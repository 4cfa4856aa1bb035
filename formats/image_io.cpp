#include "formats/image_io.h"

#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <system_error>

#include "formats/errors.h"

namespace lippmann::formats {

render::ImageRGBA8 load_image(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(file.string() + ": image file not found");
  cv::Mat m = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw InputError(file.string() + ": not a readable PNG or JPEG image");
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  if (m.depth() != CV_8U) throw InputError(file.string() + ": unsupported pixel depth (8 or 16 bit expected)");
  cv::Mat rgba;
  switch (m.channels()) {
    case 1:
      cv::cvtColor(m, rgba, cv::COLOR_GRAY2RGBA);
      break;
    case 3:
      cv::cvtColor(m, rgba, cv::COLOR_BGR2RGBA);
      break;
    case 4:
      cv::cvtColor(m, rgba, cv::COLOR_BGRA2RGBA);
      break;
    default:
      throw InputError(file.string() + ": unsupported channel count");
  }
  render::ImageRGBA8 out(rgba.cols, rgba.rows);
  for (int r = 0; r < rgba.rows; ++r) std::memcpy(out.row(r), rgba.ptr(r), std::size_t(rgba.cols) * 4);
  return out;
}

namespace {

// The image in the codec a file extension names (".png", ".jpg"); false when
// the codec fails. OpenCV's encoders take B, G, R, A order.
bool encode(const render::ImageRGBA8& image, const std::string& extension, std::vector<std::uint8_t>& bytes) {
  cv::Mat rgba(image.height, image.width, CV_8UC4, const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat bgra;
  cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
  return cv::imencode(extension, bgra, bytes);
}

}  // namespace

std::vector<std::uint8_t> encode_png(const render::ImageRGBA8& image) {
  std::vector<std::uint8_t> bytes;
  if (!encode(image, ".png", bytes)) throw std::runtime_error("cannot encode the image as PNG");
  return bytes;
}

void save_image(const std::filesystem::path& file, const render::ImageRGBA8& image) {
  const std::string failed = file.string() + ": cannot write image";
  std::vector<std::uint8_t> bytes;
  if (!encode(image, file.extension().string(), bytes)) throw std::runtime_error(failed);
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  if (!out.flush()) throw std::runtime_error(failed);
}

vision::BgrImage load_bgr_image(const std::filesystem::path& file) {
  const render::ImageRGBA8 rgba = load_image(file);
  vision::BgrImage out(rgba.width, rgba.height);
  for (int r = 0; r < rgba.height; ++r)
    for (int c = 0; c < rgba.width; ++c) {
      const std::uint8_t* s = rgba.at(c, r);
      std::uint8_t* d = out.at(c, r);
      d[0] = s[2];
      d[1] = s[1];
      d[2] = s[0];
    }
  return out;
}

}  // namespace lippmann::formats
