#include "formats/image_io_any.h"

#include <cstring>
#include <opencv2/imgcodecs.hpp>

#include "formats/errors.h"
#include "formats/image_io.h"

namespace lippmann::formats {

common::BgrImage load_any_bgr_image(const std::filesystem::path& file, const ImageLimits& limits) {
  const std::vector<std::uint8_t> bytes = read_image_file(file, limits);
  // PNG and JPEG by their signatures, so that a broken header is refused as load_image refuses it.
  const bool png = bytes.size() >= 4 && bytes[0] == 0x89 && bytes[1] == 'P' && bytes[2] == 'N' && bytes[3] == 'G';
  const bool jpeg = bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8;
  if (png || jpeg) return bgr_of(decode_image(file, bytes, limits));
  cv::Mat m;
  try {
    m = cv::imdecode(bytes, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw InputError(file.string() + ": not a readable image (" + e.err + ")");
  }
  if (m.empty()) throw InputError(file.string() + ": not a readable image");
  check_image_header(file, ImageHeader{"image", std::uint32_t(m.cols), std::uint32_t(m.rows)}, limits);
  common::BgrImage out(m.cols, m.rows);
  for (int r = 0; r < m.rows; ++r) std::memcpy(out.at(0, r), m.ptr(r), std::size_t(m.cols) * 3);
  return out;
}

}  // namespace lippmann::formats
