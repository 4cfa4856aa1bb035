// Image files read as BGR for vision and synth (a wall photo): channel order
// and the errors that name the file.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "tests/common/test_files.h"

namespace fs = std::filesystem;
using namespace lippmann;

TEST(ImageIo, BgrImageHasTheFilesColoursInBgrOrder) {
  const fs::path dir = test::temp_dir("image_io");
  render::ImageRGBA8 img(3, 2);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) {
      std::uint8_t* p = img.at(c, r);
      p[0] = std::uint8_t(10 + c);   // R
      p[1] = std::uint8_t(100 + r);  // G
      p[2] = 200;                    // B
      p[3] = 128;                    // alpha: dropped
    }
  formats::save_image(dir / "a.png", img);
  const common::BgrImage bgr = formats::load_bgr_image(dir / "a.png");
  ASSERT_EQ(bgr.width, 3);
  ASSERT_EQ(bgr.height, 2);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(bgr.at(c, r)[0], 200);
      EXPECT_EQ(bgr.at(c, r)[1], 100 + r);
      EXPECT_EQ(bgr.at(c, r)[2], 10 + c);
    }
  std::ofstream(dir / "broken.jpg") << "not a jpeg";
  for (const fs::path& bad : {dir / "broken.jpg", dir / "missing.png"}) {
    try {
      formats::load_bgr_image(bad);
      ADD_FAILURE() << bad;
    } catch (const formats::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}
