// Image files and in-memory PNG: what is encoded decodes to the same RGBA.

#include "formats/image_io.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>

#include "tests/common/test_files.h"

namespace lippmann::formats {
namespace {

namespace fs = std::filesystem;

// Every channel differs from the others and from pixel to pixel, so that a
// swapped channel, a lost alpha or a wrong row would show.
render::ImageRGBA8 gradient(int w, int h) {
  render::ImageRGBA8 img(w, h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      std::uint8_t* p = img.at(c, r);
      p[0] = std::uint8_t(10 + 20 * c);
      p[1] = std::uint8_t(200 - 30 * r);
      p[2] = std::uint8_t(7 * c + 11 * r);
      p[3] = std::uint8_t(255 - 40 * c);
    }
  return img;
}

TEST(ImageIo, EncodePngDecodesToTheSamePixels) {
  const render::ImageRGBA8 img = gradient(5, 3);
  const std::vector<std::uint8_t> png = encode_png(img);
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[2], 'N');
  EXPECT_EQ(png[3], 'G');

  const cv::Mat bgra = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgra.type(), CV_8UC4);
  ASSERT_EQ(bgra.cols, img.width);
  ASSERT_EQ(bgra.rows, img.height);
  for (int r = 0; r < img.height; ++r)
    for (int c = 0; c < img.width; ++c) {
      const std::uint8_t* want = img.at(c, r);
      const auto& got = bgra.at<cv::Vec4b>(r, c);
      EXPECT_EQ(got[0], want[2]) << c << "," << r;
      EXPECT_EQ(got[1], want[1]) << c << "," << r;
      EXPECT_EQ(got[2], want[0]) << c << "," << r;
      EXPECT_EQ(got[3], want[3]) << c << "," << r;
    }
}

TEST(ImageIo, SaveImageWritesTheEncodedPngAndLoadsBack) {
  const fs::path dir = fs::temp_directory_path() / ("lippmann_image_io_" + std::to_string(::getpid()));
  const fs::path file = dir / "sub" / "img.png";
  const render::ImageRGBA8 img = gradient(6, 4);
  save_image(file, img);
  std::ifstream in(file, std::ios::binary);
  const std::vector<std::uint8_t> written{std::istreambuf_iterator<char>(in), {}};
  EXPECT_EQ(written, encode_png(img));
  EXPECT_EQ(load_image(file).pixels, img.pixels);
  fs::remove_all(dir);
}

// A write the kernel stops part way (here RLIMIT_FSIZE: write(2) fails with
// EFBIG past the limit, as it fails with ENOSPC on a full disk) leaves no
// file, and the error names the file and the reason. Before, the frame files
// of a full disk stayed behind as 0-byte PNGs. Run in a child, whose limit
// and SIGXFSZ disposition are its own.
TEST(ImageIo, AWriteThatFailsPartWayLeavesNoFile) {
  const fs::path dir = fs::temp_directory_path() / ("lippmann_image_io_full_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "frame_000001.png";
  const fs::path report = dir / "report.txt";
  const render::ImageRGBA8 img = gradient(64, 64);  // a PNG of some KB
  ASSERT_GT(encode_png(img).size(), 2048U);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    static_cast<void>(std::signal(SIGXFSZ, SIG_IGN));
    const rlimit lim{1024, 1024};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    std::string what = "no error";
    try {
      save_image(file, img);
    } catch (const std::exception& e) {
      what = e.what();
    }
    const rlimit unlimited{RLIM_INFINITY, RLIM_INFINITY};
    ::setrlimit(RLIMIT_FSIZE, &unlimited);
    std::ofstream(report) << what;
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string what = test::read_text(report);
  EXPECT_EQ(what, file.string() + ": cannot write image: File too large");
  EXPECT_FALSE(fs::exists(file));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lippmann::formats
