// lippmann_vm_frame_writer: feeds synthetic stereo frames (test_pattern.h) into
// two v4l2loopback output nodes at a fixed rate, the way a pair of cameras
// would deliver them. A test fixture for the VM suite, not a product program.
//
// Usage: lippmann_vm_frame_writer LEFT_DEV RIGHT_DEV FPS FRAMES [mjpeg]

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "tests/vm/test_pattern.h"

using namespace lippmann;

namespace {

int open_output(const char* path, bool mjpeg) {
  const int fd = ::open(path, O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    std::fprintf(stderr, "frame_writer: %s: %s\n", path, std::strerror(errno));
    std::exit(1);
  }
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  fmt.fmt.pix.width = vmtest::kWidth;
  fmt.fmt.pix.height = vmtest::kHeight;
  fmt.fmt.pix.pixelformat = mjpeg ? V4L2_PIX_FMT_MJPEG : V4L2_PIX_FMT_YUYV;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  fmt.fmt.pix.bytesperline = mjpeg ? 0 : vmtest::kWidth * 2;
  fmt.fmt.pix.sizeimage = vmtest::kWidth * vmtest::kHeight * 2;
  if (::ioctl(fd, VIDIOC_S_FMT, &fmt) != 0) {
    std::fprintf(stderr, "frame_writer: %s: VIDIOC_S_FMT output: %s\n", path, std::strerror(errno));
    std::exit(1);
  }
  return fd;
}

std::vector<std::uint8_t> encode(const std::vector<std::uint8_t>& yuyv, bool mjpeg) {
  if (!mjpeg) return yuyv;
  cv::Mat src(vmtest::kHeight, vmtest::kWidth, CV_8UC2, const_cast<std::uint8_t*>(yuyv.data()));
  cv::Mat bgr;
  cv::cvtColor(src, bgr, cv::COLOR_YUV2BGR_YUYV);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
  // v4l2loopback hands out fixed-size buffers: pad (JPEG decoders stop at EOI).
  jpeg.resize(static_cast<std::size_t>(vmtest::kWidth * vmtest::kHeight * 2), 0);
  return jpeg;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s LEFT_DEV RIGHT_DEV FPS FRAMES [mjpeg]\n", argv[0]);
    return 2;
  }
  const bool mjpeg = argc > 5 && std::string(argv[5]) == "mjpeg";
  const int fds[2] = {open_output(argv[1], mjpeg), open_output(argv[2], mjpeg)};
  const long period_ns = 1'000'000'000L / std::atol(argv[3]);
  const long frames = std::atol(argv[4]);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (long i = 0; i < frames; ++i) {
    // Both images are ready before either is written: the skew between the
    // two writes is what the pairing sees, as with two synchronised cameras.
    const auto index = static_cast<std::uint32_t>(i);
    const auto left = encode(vmtest::make_yuyv(index, 0), mjpeg);
    const auto right = encode(vmtest::make_yuyv(index, 1), mjpeg);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    for (int side = 0; side < 2; ++side) {
      const auto& img = side == 0 ? left : right;
      if (::write(fds[side], img.data(), img.size()) != static_cast<ssize_t>(img.size())) {
        std::fprintf(stderr, "frame_writer: write %s: %s\n", argv[1 + side], std::strerror(errno));
        return 1;
      }
    }
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1'000'000'000L) {
      next.tv_nsec -= 1'000'000'000L;
      ++next.tv_sec;
    }
  }
  ::close(fds[0]);
  ::close(fds[1]);
  return 0;
}
