#pragma once
// The writer side of the VM's stereo tests: feeds synthetic stereo frames
// (test_pattern.h) into two v4l2loopback output nodes at a fixed rate, the way
// a pair of cameras would deliver them. The test runs it in a forked child
// process, which starts writing at once.

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <string>

#include "common/errno_text.h"
#include "drivers/mjpeg_decoder.h"
#include "tests/vm/test_pattern.h"

namespace lippmann::vmtest {

namespace writer_detail {

inline int open_output(const char* path, bool mjpeg) {
  const int fd = ::open(path, O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    // NOLINTNEXTLINE(cert-err33-c): why on stderr, and -1 says it failed regardless
    std::fprintf(stderr, "frame_writer: %s: %s\n", path, errno_text(errno).c_str());
    return -1;
  }
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  fmt.fmt.pix.width = kWidth;
  fmt.fmt.pix.height = kHeight;
  fmt.fmt.pix.pixelformat = mjpeg ? V4L2_PIX_FMT_MJPEG : V4L2_PIX_FMT_YUYV;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  fmt.fmt.pix.bytesperline = mjpeg ? 0 : kWidth * 2;
  fmt.fmt.pix.sizeimage = kWidth * kHeight * 2;
  if (::ioctl(fd, VIDIOC_S_FMT, &fmt) != 0) {
    // NOLINTNEXTLINE(cert-err33-c): as above
    std::fprintf(stderr, "frame_writer: %s: VIDIOC_S_FMT output: %s\n", path, errno_text(errno).c_str());
    return -1;
  }
  return fd;
}

inline std::vector<std::uint8_t> encode(const std::vector<std::uint8_t>& yuyv, bool mjpeg) {
  if (!mjpeg) return yuyv;
  // The pattern is grey (U = V = 128): BGR is the luma three times.
  constexpr std::size_t pixels = static_cast<std::size_t>(kWidth) * kHeight;
  std::vector<std::uint8_t> bgr(pixels * 3);
  for (std::size_t i = 0; i < pixels; ++i) bgr[i * 3] = bgr[i * 3 + 1] = bgr[i * 3 + 2] = yuyv[i * 2];
  std::vector<std::uint8_t> jpeg = drivers::encode_jpeg_bgr(bgr.data(), kWidth, kHeight, 90);
  // v4l2loopback hands out fixed-size buffers: pad (JPEG decoders stop at EOI).
  jpeg.resize(pixels * 2, 0);
  return jpeg;
}

}  // namespace writer_detail

/// The YUYV images of frame `index` for the left and the right camera.
using StereoImages = std::function<std::array<std::vector<std::uint8_t>, 2>(std::uint32_t index)>;

inline std::array<std::vector<std::uint8_t>, 2> disk_pattern(std::uint32_t index) {
  return {make_yuyv(index, 0), make_yuyv(index, 1)};
}

/// Writes `frames` frames to each device at `fps`; returns 0 or 1 (and says why
/// on stderr).
inline int write_stereo_frames(const std::string& left_dev, const std::string& right_dev, int fps, long frames,
                               bool mjpeg, const StereoImages& images = disk_pattern) {
  using namespace writer_detail;
  const char* names[2] = {left_dev.c_str(), right_dev.c_str()};
  const int fds[2] = {open_output(names[0], mjpeg), open_output(names[1], mjpeg)};
  if (fds[0] < 0 || fds[1] < 0) return 1;
  const long period_ns = 1'000'000'000L / fps;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (long i = 0; i < frames; ++i) {
    // Both images are ready before either is written: the skew between the
    // two writes is what the pairing sees, as with two synchronised cameras.
    const auto index = static_cast<std::uint32_t>(i);
    const auto both = images(index);
    const auto left = encode(both[0], mjpeg);
    const auto right = encode(both[1], mjpeg);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    // The next frame starts a full period after this one really started: a
    // writer that fell behind (a busy host) must not burst frames closer
    // together than a camera would, or neighbouring frames fall within the
    // pairing skew of each other.
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (int side = 0; side < 2; ++side) {
      const auto& img = side == 0 ? left : right;
      if (::write(fds[side], img.data(), img.size()) != static_cast<ssize_t>(img.size())) {
        // NOLINTNEXTLINE(cert-err33-c): as in open_output
        std::fprintf(stderr, "frame_writer: write %s: %s\n", names[side], errno_text(errno).c_str());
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

}  // namespace lippmann::vmtest
