#pragma once
// Any still image OpenCV's imgcodecs reads, for the command-line tools only
// (library lippmann_formats_any): the daemon's library, lippmann_formats,
// does not link imgcodecs, which pulls GDAL, poppler and some 150 packages
// (docs/packaging.md).

#include <filesystem>

#include "common/image.h"
#include "formats/limits.h"

namespace lippmann::formats {

/// Any still image OpenCV reads, as BGR8, for the command-line tools'
/// photographs and camera frames (`lippmann track`, `calibrate-stereo`): PNG
/// and JPEG exactly as load_bgr_image; BMP, PPM/PGM, TIFF and the rest after
/// the file-size limit, with the pixel limits checked on what OpenCV decoded
/// (their headers are not parsed here; OpenCV's own cap, 2^30 pixels, bounds
/// what it allocates for them). InputError naming the file.
common::BgrImage load_any_bgr_image(const std::filesystem::path& file, const ImageLimits& limits = {});

}  // namespace lippmann::formats
