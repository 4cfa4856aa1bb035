// libcamera capture on a real kernel: run by guest-suite.sh in the VM, where
// vimc provides a camera that libcamera's vimc pipeline handler drives.

#include <gtest/gtest.h>
#include <poll.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <vector>

#include "common/clock.h"
#include "drivers/device_error.h"
#include "drivers/gpio_buttons.h"
#include "drivers/libcamera_camera.h"

namespace lippmann::drivers {
namespace {

TEST(LibcameraVimc, CapturesFramesThroughTheEventLoop) {
  LibcameraManager manager;
  const auto ids = manager.camera_ids();
  if (ids.empty())
    GTEST_SKIP() << "needs a libcamera camera: vimc loaded, /run/udev/data entries, the libcamera-ipa package";
  for (const auto& id : ids) std::printf("camera: %s\n", id.c_str());
  LibcameraConfig c;
  c.width = 0;  // the camera's default size
  c.height = 0;
  LibcameraCamera cam(manager, c);
  std::printf("configured %s %dx%d\n", to_string(cam.format()), cam.width(), cam.height());
  // The control policy's vocabulary (docs/daemon.md, "Camera controls"):
  // vimc's pipeline has Brightness, Contrast and Saturation, none of
  // AeEnable, ExposureTime, AnalogueGain, AwbEnable, ColourGains.
  ASSERT_NE(cam.controls(), nullptr);
  for (const ControlInfo& i : cam.controls()->available()) std::printf("control: %s\n", i.native.c_str());
  EXPECT_TRUE(cam.controls()->available().empty());
  EXPECT_NE(cam.controls()->set(Control::exposure, 10'000).find("has no exposure_us control"), std::string::npos);

  const int want = 10;
  int frames = 0;
  std::int64_t first = 0, last = 0;
  std::uint64_t last_seq = 0;
  std::vector<double> gaps_ns;  // from each frame's exposure midpoint to its arrival
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(90);  // a busy host: speed is not the point
  while (frames < want && std::chrono::steady_clock::now() < end) {
    pollfd p{cam.poll_fd(), POLLIN, 0};
    ::poll(&p, 1, 1000);
    for (CaptureEvent e = cam.next(); e.kind != CaptureEvent::Kind::None; e = cam.next()) {
      const std::int64_t arrived_ns = common::monotonic_now_ns();
      ASSERT_EQ(e.kind, CaptureEvent::Kind::Frame) << e.message;
      const Frame& f = e.frame;
      // vimc's pipeline puts SensorTimestamp in every request's metadata (the
      // V4L2 buffer's CLOCK_MONOTONIC stamp: no conversion, no note), and
      // neither ExposureTime nor FrameDuration: the midpoint is the stamp.
      EXPECT_EQ(f.timestamp_source, TimestampSource::start_of_exposure) << "no SensorTimestamp";
      EXPECT_EQ(f.exposure_ns, 0) << "vimc reports ExposureTime now";
      EXPECT_EQ(f.frame_period_ns, 0) << "vimc reports FrameDuration now";
      gaps_ns.push_back(static_cast<double>(arrived_ns - f.exposure_mid_ns()));
      EXPECT_EQ(f.width, cam.width());
      EXPECT_EQ(f.height, cam.height());
      if (frames > 0) {
        EXPECT_GT(f.timestamp_ns, last);
        EXPECT_GT(f.sequence, last_seq);
      } else {
        first = f.timestamp_ns;
        EXPECT_NEAR(static_cast<double>(f.timestamp_ns), static_cast<double>(common::monotonic_now_ns()), 2e9);
        // vimc's sensor draws a test pattern: not a blank image.
        int lo = 255, hi = 0;
        for (int x = 0; x < f.width; x += 7) {
          lo = std::min(lo, luma_at(f, x, f.height / 2));
          hi = std::max(hi, luma_at(f, x, f.height / 2));
        }
        EXPECT_GT(hi - lo, 20) << "flat image";
      }
      last = f.timestamp_ns;
      last_seq = f.sequence;
      ++frames;
    }
  }
  EXPECT_EQ(frames, want);
  EXPECT_TRUE(cam.timestamp_note().empty()) << cam.timestamp_note();
  if (frames > 1) {
    const double fps = (frames - 1) * 1e9 / static_cast<double>(last - first);
    // The midpoint is before the frame's arrival, and for the promptest
    // frame within two of the periods measured (waiting only adds).
    const double period_ns = 1e9 / fps;
    std::sort(gaps_ns.begin(), gaps_ns.end());
    EXPECT_GE(gaps_ns.front(), 0) << "a frame's image shows a time after it arrived";
    EXPECT_LT(gaps_ns.front(), 2 * period_ns);
    std::printf("FIGURE libcamera_vimc_arrival_minus_midpoint_median = %.3f ms\n", gaps_ns[gaps_ns.size() / 2] * 1e-6);
    if (const char* dir = std::getenv("LIPPMANN_VM_RESULTS"))
      std::ofstream(std::string(dir) + "/figures.txt", std::ios::app)
          << "libcamera_vimc_arrival_minus_midpoint_median = " << gaps_ns[gaps_ns.size() / 2] * 1e-6 << " ms\n";
    const std::string name =
        "libcamera_vimc_" + std::to_string(cam.width()) + "x" + std::to_string(cam.height()) + "_fps";
    std::printf("FIGURE %s = %.3f frames/s\n", name.c_str(), fps);
    if (const char* dir = std::getenv("LIPPMANN_VM_RESULTS"))
      std::ofstream(std::string(dir) + "/figures.txt", std::ios::app) << name << " = " << fps << " frames/s\n";
  }
}

TEST(LibcameraVimc, UnsupportedSizeNamesCameraAndFormat) {
  LibcameraManager manager;
  if (manager.camera_ids().empty()) GTEST_SKIP() << "needs a libcamera camera (vimc)";
  LibcameraConfig c;
  c.width = 641;  // odd widths: no sensor pipeline produces them
  c.height = 481;
  try {
    LibcameraCamera cam(manager, c);
    FAIL() << "641x481 accepted";
  } catch (const DeviceError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(manager.camera_ids().front()), std::string::npos) << m;
    EXPECT_NE(m.find("641x481"), std::string::npos) << m;
    std::printf("message: %s\n", m.c_str());
  }
  // The camera was released on the failed open: it can be opened again.
  LibcameraCamera again(manager, LibcameraConfig{.camera = "", .width = 0, .height = 0, .buffer_count = 4});
  EXPECT_GT(again.width(), 0);
}

TEST(LibcameraVimc, UnknownCameraIsAClearError) {
  LibcameraManager manager;
  LibcameraConfig c;
  c.camera = "no-such-camera";
  try {
    LibcameraCamera cam(manager, c);
    FAIL() << "opened a camera that does not exist";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-camera"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lippmann::drivers
