// The YUYV frame path: what a camera driver hands over (drivers/frame.h, a
// YUYV buffer of the negotiated size and stride, as v4l2_camera builds it)
// through what vision makes of it: the stereo tracker, with a room learned
// first, and luma_at. Input: one byte of stride padding, then four equal
// parts (room left, room right, frame left, frame right), each repeated to
// fill its frame, so that any input is a whole frame as the driver checks.

#include <algorithm>
#include <vector>

#include "drivers/frame.h"
#include "tests/fuzz/fuzz_support.h"
#include "vision/tracker.h"

namespace {

constexpr int kWidth = 80, kHeight = 60;  // the default rig at 1/8 scale

lippmann::vision::Rig small_rig() {
  lippmann::vision::Rig r;
  r.width_px = kWidth;
  r.height_px = kHeight;
  r.focal_px = 554.0 / 8;
  r.cx_px = (kWidth - 1) / 2.0;
  r.cy_px = (kHeight - 1) / 2.0;
  return r;
}

lippmann::drivers::Frame frame_of(const std::uint8_t* part, std::size_t size, int stride) {
  lippmann::drivers::Frame f;
  f.width = kWidth;
  f.height = kHeight;
  f.stride_bytes = stride;
  f.format = lippmann::common::PixelFormat::yuyv;
  f.data.assign(std::size_t(stride) * kHeight, 0);
  if (size > 0)
    for (std::size_t i = 0; i < f.data.size(); ++i) f.data[i] = part[i % size];
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int stride = kWidth * 2 + (data[0] & 3) * 16;  // bytesperline may pad a row
  ++data, --size;
  const std::size_t part = size / 4;
  std::vector<lippmann::drivers::Frame> f;
  f.reserve(4);
  for (int k = 0; k < 4; ++k) f.push_back(frame_of(data + std::size_t(k) * part, part, stride));

  lippmann::vision::TrackerConfig config;
  config.skin.min_area_px = 8;
  config.skin.median_px = 3;
  lippmann::vision::StereoTracker tracker(small_rig(), config);
  static_cast<void>(tracker.learn_background(f[0].view(), f[1].view()));
  for (int i = 0; i < 3; ++i) static_cast<void>(tracker.track(f[2].view(), f[3].view()));
  int sum = 0;
  for (int y = 0; y < kHeight; y += 7)
    for (int x = 0; x < kWidth; x += 5) sum += lippmann::drivers::luma_at(f[2], x, y);
  static_cast<void>(sum);
  return 0;
}
