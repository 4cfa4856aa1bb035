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

}  // namespace
}  // namespace lippmann::drivers
