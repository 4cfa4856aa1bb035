#pragma once
// One captured image as every camera driver hands it over, whatever the
// interface (V4L2, libcamera) it came through.

#include <cstdint>
#include <vector>

#include "common/image.h"

namespace lippmann::drivers {

/// What a driver's timestamp marks: V4L2_BUF_FLAG_TSTAMP_SRC_SOE (the start
/// of exposure; libcamera's SensorTimestamp too) or _EOF (the last pixel
/// received); unknown when the driver does not say.
enum class TimestampSource { unknown, start_of_exposure, end_of_frame };
const char* to_string(TimestampSource s);

struct Frame {
  int width = 0;
  int height = 0;
  int stride_bytes = 0;  ///< bytes from one row to the next in `data`
  /// MJPEG from a camera is decoded to bgr8 by the driver, so a Frame carries
  /// only the two layouts the tracker reads.
  common::PixelFormat format = common::PixelFormat::yuyv;
  /// What the wire did to the colour, set by whoever fills `data`: lossy for
  /// a decoded MJPEG frame (the tracker then finds the tip's edges on luma),
  /// half_width for YUYV.
  common::ChromaFidelity chroma = common::ChromaFidelity::full;
  /// CLOCK_MONOTONIC time the driver stamped the frame with: what it marks
  /// is timestamp_source. The instant the image shows is exposure_mid_ns().
  std::int64_t timestamp_ns = 0;
  TimestampSource timestamp_source = TimestampSource::unknown;
  /// How long the sensor exposed the frame (0: unknown).
  std::int64_t exposure_ns = 0;
  /// The camera's frame period (0: unknown): a rolling shutter reads its
  /// rows out over about this long.
  std::int64_t frame_period_ns = 0;
  /// The driver's frame counter: a gap means frames were dropped.
  std::uint64_t sequence = 0;
  std::vector<std::uint8_t> data;

  /// The midpoint of the frame's exposure, CLOCK_MONOTONIC (docs/latency.md):
  /// start of exposure + exposure / 2; from an end-of-frame (or unknown)
  /// stamp, minus half the readout of a rolling shutter (the middle row:
  /// half a frame period) and half the exposure. An unknown exposure counts
  /// as the whole period (a webcam's auto exposure indoors uses most of it).
  /// With neither known it is the stamp itself.
  std::int64_t exposure_mid_ns() const;

  /// The tracker's view on these pixels; valid while the frame lives.
  common::ImageView view() const {
    return {data.data(), width, height, static_cast<std::size_t>(stride_bytes), format, chroma};
  }

  /// A frame of `image`'s pixels (moved, not copied): what a simulated
  /// camera hands over; `chroma` lossy for pixels that came through a JPEG.
  static Frame from_bgr(common::BgrImage&& image, std::int64_t timestamp_ns, std::uint64_t sequence,
                        common::ChromaFidelity chroma = common::ChromaFidelity::full) {
    Frame f =
        packed(std::move(image.pixels), image.width, image.height, common::PixelFormat::bgr8, timestamp_ns, sequence);
    f.chroma = chroma;
    return f;
  }
  /// The same for a camera that sends YUYV.
  static Frame from_yuyv(common::YuyvImage&& image, std::int64_t timestamp_ns, std::uint64_t sequence) {
    Frame f =
        packed(std::move(image.pixels), image.width, image.height, common::PixelFormat::yuyv, timestamp_ns, sequence);
    f.chroma = common::ChromaFidelity::half_width;
    return f;
  }

 private:
  static Frame packed(std::vector<std::uint8_t>&& pixels, int width, int height, common::PixelFormat format,
                      std::int64_t timestamp_ns, std::uint64_t sequence) {
    Frame f;
    f.width = width;
    f.height = height;
    f.stride_bytes = width * (format == common::PixelFormat::bgr8 ? 3 : 2);
    f.format = format;
    f.timestamp_ns = timestamp_ns;
    f.sequence = sequence;
    f.data = std::move(pixels);
    return f;
  }
};

/// Luma of pixel (x, y) for either format (Bgr24: Rec. 601 weights).
int luma_at(const Frame& frame, int x, int y);

}  // namespace lippmann::drivers
