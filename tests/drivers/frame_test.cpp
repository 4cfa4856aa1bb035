#include "drivers/frame.h"

#include <gtest/gtest.h>

namespace lippmann::drivers {
namespace {

// The tracker reads camera frames through Frame::view(): it must see the
// driver's own buffer, rows and layout, with no copy.
TEST(Frame, ViewSharesThePixelsStrideAndFormat) {
  Frame f;
  f.width = 4;
  f.height = 2;
  f.stride_bytes = 16;  // padded rows: more than 4 pixels x 3 bytes
  f.format = common::PixelFormat::bgr8;
  f.data.assign(32, 0);
  f.data[16] = 7;
  const common::ImageView v = f.view();
  EXPECT_EQ(v.data, f.data.data());
  EXPECT_EQ(v.width, 4);
  EXPECT_EQ(v.height, 2);
  EXPECT_EQ(v.stride_bytes, 16u);
  EXPECT_EQ(v.format, common::PixelFormat::bgr8);
  EXPECT_EQ(v.row(1)[0], 7);

  f.format = common::PixelFormat::yuyv;
  EXPECT_EQ(f.view().format, common::PixelFormat::yuyv);
}

// What the wire did to the colour reaches the tracker with the view: a
// decoded MJPEG frame is BGR8 like a raw one, and only this tells them apart.
TEST(Frame, ViewCarriesTheChromaOfTheWire) {
  Frame f;
  EXPECT_EQ(f.view().chroma, common::ChromaFidelity::full);
  f.chroma = common::ChromaFidelity::lossy;
  EXPECT_EQ(f.view().chroma, common::ChromaFidelity::lossy);
  common::BgrImage img(2, 2);
  EXPECT_EQ(Frame::from_bgr(std::move(img), 0, 0).view().chroma, common::ChromaFidelity::full);
  common::BgrImage decoded(2, 2);
  EXPECT_EQ(Frame::from_bgr(std::move(decoded), 0, 0, common::ChromaFidelity::lossy).view().chroma,
            common::ChromaFidelity::lossy);
  common::YuyvImage yuyv{2, 2, std::vector<std::uint8_t>(8, 0)};
  EXPECT_EQ(Frame::from_yuyv(std::move(yuyv), 0, 0).view().chroma, common::ChromaFidelity::half_width);
}

TEST(Frame, TheExposureMidpointFollowsWhatTheStampMarks) {
  constexpr std::int64_t ms = 1'000'000;
  Frame f;
  f.timestamp_ns = 1000 * ms;
  EXPECT_EQ(f.exposure_mid_ns(), 1000 * ms);  // nothing known: the stamp itself

  f.frame_period_ns = 33 * ms;
  f.exposure_ns = 10 * ms;
  f.timestamp_source = TimestampSource::start_of_exposure;
  EXPECT_EQ(f.exposure_mid_ns(), 1005 * ms);
  f.exposure_ns = 0;  // unknown: the whole period
  EXPECT_EQ(f.exposure_mid_ns(), 1000 * ms + 33 * ms / 2);

  // The last pixel arrived at the stamp: the middle row was read half a
  // period before, its exposure's midpoint half an exposure before that.
  f.timestamp_source = TimestampSource::end_of_frame;
  f.exposure_ns = 10 * ms;
  EXPECT_EQ(f.exposure_mid_ns(), 1000 * ms - 33 * ms / 2 - 5 * ms);
  f.timestamp_source = TimestampSource::unknown;  // counted as the end of the frame
  EXPECT_EQ(f.exposure_mid_ns(), 1000 * ms - 33 * ms / 2 - 5 * ms);
  EXPECT_STREQ(to_string(TimestampSource::start_of_exposure), "start_of_exposure");
  EXPECT_STREQ(to_string(TimestampSource::end_of_frame), "end_of_frame");
}

}  // namespace
}  // namespace lippmann::drivers
