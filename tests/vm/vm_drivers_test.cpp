// The drivers on a real kernel: run by tests/vm/guest-suite.sh inside the VM,
// where vivid, v4l2loopback and gpio-sim exist. Each test needs its device
// named in the environment by the suite and skips loudly without it, so a
// run outside the VM says what it lacks instead of passing.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "common/clock.h"
#include "drivers/device_error.h"
#include "drivers/gpio_buttons.h"
#include "drivers/stereo_pairer.h"
#include "drivers/v4l2_camera.h"
#include "formats/image_io.h"
#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "service/control/control_client.h"
#include "service/daemon/camera_control_policy.h"
#include "tests/common/test_files.h"
#include "tests/vm/frame_writer.h"
#include "tests/vm/test_pattern.h"
#include "vision/tracker.h"

namespace lippmann::drivers {
namespace {

using namespace std::chrono_literals;

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

#define NEED_ENV(var, name, what)      \
  const std::string var = env((name)); \
  if ((var).empty()) GTEST_SKIP() << "needs " << (what) << " (set " << (name) << "; run by tests/vm/guest-suite.sh)"

// A figure for the closing note: on stdout and in the results directory.
void figure(const std::string& name, double value, const std::string& unit) {
  std::printf("FIGURE %s = %.3f %s\n", name.c_str(), value, unit.c_str());
  const std::string dir = env("LIPPMANN_VM_RESULTS");
  if (!dir.empty()) std::ofstream(dir + "/figures.txt", std::ios::app) << name << " = " << value << " " << unit << "\n";
}

// Waits for the source's fd and returns its next event (None on timeout).
CaptureEvent wait_event(CameraSource& cam, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    CaptureEvent e = cam.next();
    if (e.kind != CaptureEvent::Kind::None) return e;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) return e;
    pollfd p{cam.poll_fd(), POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(left.count()));
  }
}

struct CaptureStats {
  int frames = 0;
  double fps = 0;
};

CaptureStats capture_frames(V4l2Camera& cam, int n, common::PixelFormat expect) {
  CaptureStats s;
  std::int64_t first_ts = 0, last_ts = 0;
  std::uint64_t last_seq = 0;
  for (int i = 0; i < n; ++i) {
    CaptureEvent e = wait_event(cam, 3000ms);
    EXPECT_EQ(e.kind, CaptureEvent::Kind::Frame) << cam.path() << ": " << e.message;
    if (e.kind != CaptureEvent::Kind::Frame) break;
    const Frame& f = e.frame;
    EXPECT_EQ(f.format, expect);
    EXPECT_EQ(f.width, cam.width());
    EXPECT_EQ(f.height, cam.height());
    EXPECT_GE(f.data.size(), static_cast<std::size_t>(f.stride_bytes * f.height));
    if (i > 0) {
      EXPECT_GT(f.timestamp_ns, last_ts) << "timestamps must increase";
      // Non-decreasing only: vivid, starved of CPU under emulation, was seen
      // handing out two frames with one sequence number.
      EXPECT_GE(f.sequence, last_seq);
    } else {
      first_ts = f.timestamp_ns;
      // Driver timestamps are CLOCK_MONOTONIC: close to our monotonic now.
      EXPECT_NEAR(static_cast<double>(f.timestamp_ns), static_cast<double>(common::monotonic_now_ns()), 2e9);
    }
    last_ts = f.timestamp_ns;
    last_seq = f.sequence;
    ++s.frames;
  }
  if (s.frames > 1) s.fps = (s.frames - 1) * 1e9 / static_cast<double>(last_ts - first_ts);
  return s;
}

// Streams `n` frames from vivid in the given format and size, checks the
// wire format the driver agreed to and reports the rate as a figure.
void stream_vivid(V4l2FormatChoice format, int width, int height, const char* fourcc, common::PixelFormat expect,
                  int n) {
  NEED_ENV(dev, "LIPPMANN_VM_VIVID", "a vivid capture node");
  V4l2Config c;
  c.device = dev;
  c.width = width;
  c.height = height;
  c.format = format;
  V4l2Camera cam(c);
  EXPECT_EQ(fourcc_to_string(cam.wire_fourcc()), fourcc);
  const auto s = capture_frames(cam, n, expect);
  EXPECT_EQ(s.frames, n);
  figure(
      "vivid_" + std::string(to_string(expect)) + "_" + std::to_string(width) + "x" + std::to_string(height) + "_fps",
      s.fps, "frames/s");
}

// vivid offers YUYV: Auto must pick it.
TEST(VividCapture, StreamsYuyvWithMonotonicTimestamps) {
  stream_vivid(V4l2FormatChoice::Auto, 640, 480, "YUYV", common::PixelFormat::yuyv, 30);
}

// 640x360: a size of vivid's webcam input.
TEST(VividCapture, StreamsBgr24) {
  stream_vivid(V4l2FormatChoice::Bgr24, 640, 360, "BGR3", common::PixelFormat::bgr8, 15);
}

TEST(VividCapture, OpensByStablePathName) {
  NEED_ENV(name, "LIPPMANN_VM_VIVID_BY_PATH", "a /dev/v4l/by-path name for vivid");
  V4l2Config c;
  c.device = name;  // a bare name, looked up in /dev/v4l/by-id and by-path
  V4l2Camera cam(c);
  EXPECT_EQ(cam.path().rfind("/dev/v4l/by-path/", 0), 0u) << cam.path();
  EXPECT_EQ(capture_frames(cam, 3, common::PixelFormat::yuyv).frames, 3);
}

TEST(VividCapture, WrongSizeNamesDeviceAndFormat) {
  NEED_ENV(dev, "LIPPMANN_VM_VIVID", "a vivid capture node");
  V4l2Config c;
  c.device = dev;
  c.width = 4000;
  c.height = 3000;
  try {
    V4l2Camera cam(c);
    FAIL() << "4000x3000 was accepted";
  } catch (const DeviceError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(dev), std::string::npos) << m;
    EXPECT_NE(m.find("YUYV 4000x3000"), std::string::npos) << m;
    std::printf("message: %s\n", m.c_str());
  }
}

TEST(VividCapture, MissingFormatNamesWhatIsOffered) {
  NEED_ENV(dev, "LIPPMANN_VM_VIVID", "a vivid capture node");
  V4l2Config c;
  c.device = dev;
  c.format = V4l2FormatChoice::Mjpeg;  // vivid has no MJPEG
  try {
    V4l2Camera cam(c);
    FAIL() << "MJPEG was accepted by vivid";
  } catch (const DeviceError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("MJPG not offered"), std::string::npos) << m;
    EXPECT_NE(m.find("YUYV"), std::string::npos) << m;
  }
}

TEST(VividCapture, ControlsAreSetOrNamedWhenMissing) {
  NEED_ENV(dev, "LIPPMANN_VM_VIVID", "a vivid capture node");
  V4l2Config c;
  c.device = dev;
  {
    V4l2Camera cam(c);
    cam.set_control(V4L2_CID_BRIGHTNESS, 200);
    EXPECT_EQ(cam.get_control(V4L2_CID_BRIGHTNESS), 200);
  }
  // vivid has no white balance: locking it must say so, naming the control.
  V4l2Config awb = c;
  awb.auto_white_balance = false;
  try {
    V4l2Camera locked(awb);
    SUCCEED() << "this vivid has auto white balance";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("white_balance_automatic"), std::string::npos) << e.what();
  }
}

// The control policy's vocabulary on vivid (docs/daemon.md, "Camera
// controls"): of exposure, gain, white balance and power line vivid has
// gain alone (0..255, default 100, in a cluster with autogain); it is read
// and set through drivers::CameraControls, and the policy finds nothing to
// lock and says so.
TEST(VividCapture, OffersGainAloneOfThePolicysControlsAndThePolicyLocksNothing) {
  NEED_ENV(dev, "LIPPMANN_VM_VIVID", "a vivid capture node");
  V4l2Config c;
  c.device = dev;
  V4l2Camera cam(c);
  CameraControls* controls = cam.controls();
  ASSERT_NE(controls, nullptr);
  ASSERT_EQ(controls->available().size(), 1u);
  const ControlInfo& gain = controls->available()[0];
  EXPECT_EQ(gain.control, Control::gain);
  EXPECT_EQ(gain.native, "gain");
  EXPECT_EQ(gain.minimum, 0);
  EXPECT_EQ(gain.maximum, 255);
  EXPECT_EQ(gain.default_value, 100);
  EXPECT_FALSE(controls->has(Control::exposure));
  EXPECT_FALSE(controls->has(Control::power_line));
  cam.set_control(V4L2_CID_AUTOGAIN, 0);  // the gain is the autogain's while that is on
  EXPECT_EQ(controls->set(Control::gain, 150), "");
  const CameraControls::Read read = controls->get(Control::gain);
  ASSERT_TRUE(read.value) << read.error;
  EXPECT_EQ(*read.value, 150);
  const std::string refused = controls->set(Control::gain, 300);
  EXPECT_NE(refused.find("out of range"), std::string::npos) << refused;
  EXPECT_NE(controls->set(Control::exposure, 10'000).find("has no exposure_us control"), std::string::npos);

  daemon::CameraControlPolicy policy({.power_line_hz = 50});
  policy.open({controls, controls}, 0);
  policy.step({daemon::RoomState{true, 0}, daemon::RoomState{true, 0}}, 5'000'000'000);
  EXPECT_EQ(policy.camera(0).exposure.state, "none");
  EXPECT_EQ(policy.camera(0).white_balance.state, "none");
  EXPECT_EQ(policy.camera(0).power_line, "none");
  EXPECT_EQ(*controls->get(Control::gain).value, 150);  // gain alone is never touched
  const nlohmann::json report = policy.report();
  EXPECT_EQ(report["left"]["controls"].size(), 1u);
  EXPECT_EQ(report["left"]["controls"][0]["native"], "gain");
}

// vivid's "Timestamp Source" control (VIVID_CID_TSTAMP_SRC in the kernel's
// vivid-ctrls.c): 0 "End of Frame" (the default), 1 "Start of Exposure".
constexpr std::uint32_t kVividTimestampSource = 0x00f0f000 + 24;

// Takes `n` frames and checks what they carry of their timing: `source`, no
// exposure (vivid has no exposure_time_absolute), the negotiated period, and
// a midpoint near the time each frame was taken from the driver: never more
// than a period after it, and for the promptest frame at most two periods
// before (waiting in the queue only adds). Returns the median gap in ms.
double check_vivid_timing(V4l2Camera& cam, TimestampSource source, int n) {
  const auto period_ns = static_cast<double>(cam.frame_period_ns());
  EXPECT_NEAR(period_ns, 1e9 / cam.fps(), 1.0);
  std::vector<double> gaps_ns;
  for (int i = 0; i < n + 2; ++i) {
    CaptureEvent e = wait_event(cam, 3000ms);
    const std::int64_t dequeued_ns = common::monotonic_now_ns();
    EXPECT_EQ(e.kind, CaptureEvent::Kind::Frame) << e.message;
    if (e.kind != CaptureEvent::Kind::Frame) break;
    // Frames drawn before a change of the control reach us after it: skip two.
    if (i < 2) continue;
    const Frame& f = e.frame;
    EXPECT_EQ(f.timestamp_source, source) << "frame " << f.sequence;
    EXPECT_EQ(f.exposure_ns, 0);
    EXPECT_EQ(f.frame_period_ns, cam.frame_period_ns());
    const auto gap_ns = static_cast<double>(dequeued_ns - f.exposure_mid_ns());
    EXPECT_GT(gap_ns, -period_ns) << "frame " << f.sequence << ": its image shows a time after it arrived";
    gaps_ns.push_back(gap_ns);
  }
  if (gaps_ns.empty()) return 0;
  std::sort(gaps_ns.begin(), gaps_ns.end());
  EXPECT_LT(gaps_ns.front(), 2 * period_ns) << "no frame's midpoint within two periods of its arrival";
  return gaps_ns[gaps_ns.size() / 2] * 1e-6;
}

// What vivid says of its frames' times: monotonic stamps of the end of the
// frame (0.9 of a period after it draws it), or of the start of exposure (the
// instant it draws it) with its control; the midpoint derived from either.
TEST(VividCapture, FramesCarryWhatTheirExposureMidpointNeeds) {
  NEED_ENV(dev, "LIPPMANN_VM_VIVID", "a vivid capture node");
  V4l2Config c;
  c.device = dev;
  V4l2Camera cam(c);
  EXPECT_EQ(cam.exposure_ns(), 0) << "vivid has grown an exposure control";
  EXPECT_TRUE(cam.timestamp_note().empty()) << cam.timestamp_note();
  cam.set_control(kVividTimestampSource, 0);
  figure("vivid_eof_arrival_minus_midpoint_median", check_vivid_timing(cam, TimestampSource::end_of_frame, 10), "ms");
  struct Restore {  // vivid keeps the control for every later open
    V4l2Camera& cam;
    ~Restore() {
      try {
        cam.set_control(kVividTimestampSource, 0);
      } catch (const DeviceError& e) {
        ADD_FAILURE() << e.what();
      }
    }
  } restore{cam};
  cam.set_control(kVividTimestampSource, 1);
  figure("vivid_soe_arrival_minus_midpoint_median", check_vivid_timing(cam, TimestampSource::start_of_exposure, 10),
         "ms");
  figure("vivid_frame_period", static_cast<double>(cam.frame_period_ns()) * 1e-6, "ms");

  // What one control read costs (vivid's: an ioctl into its control
  // framework; a UVC camera's is a USB control transfer on top, which is why
  // the exposure is read at most once a second).
  const int reads = 200;
  const std::int64_t t0 = common::monotonic_now_ns();
  for (int i = 0; i < reads; ++i) static_cast<void>(cam.get_control(V4L2_CID_BRIGHTNESS));
  figure("vivid_control_read", static_cast<double>(common::monotonic_now_ns() - t0) * 1e-3 / reads, "us");
}

void write_sysfs(const std::string& path, const std::string& value) {
  std::ofstream f(path);
  f << value;
  f.flush();
  ASSERT_TRUE(f.good()) << "cannot write '" << value << "' to " << path;
}

TEST(VividHotplug, RemovedMidStreamIsReportedAndReopensWhenBack) {
  NEED_ENV(dev, "LIPPMANN_VM_VIVID", "a vivid capture node");
  NEED_ENV(platform, "LIPPMANN_VM_VIVID_PLATFORM", "vivid's platform device name");
  V4l2Config c;
  c.device = dev;
  auto cam = std::make_unique<V4l2Camera>(c);
  ASSERT_EQ(capture_frames(*cam, 3, common::PixelFormat::yuyv).frames, 3);

  // Unbinding the driver unregisters the video node, as unplugging a USB
  // camera does: the node goes away under the open fd.
  const auto t0 = std::chrono::steady_clock::now();
  write_sysfs("/sys/bus/platform/drivers/vivid/unbind", platform);
  CaptureEvent e;
  for (int i = 0; i < 100 && e.kind != CaptureEvent::Kind::Lost; ++i) e = wait_event(*cam, 100ms);
  ASSERT_EQ(e.kind, CaptureEvent::Kind::Lost) << "removal not reported";
  std::printf("lost: %s\n", e.message.c_str());
  EXPECT_NE(e.message.find(dev), std::string::npos);
  figure("vivid_removal_detected_ms",
         std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(), "ms");
  cam.reset();
  EXPECT_NE(::access(dev.c_str(), F_OK), 0) << dev << " still exists after unbind";

  // While it is gone, opening fails with a clear error; once it is back, a
  // reopen with backoff succeeds and frames flow again.
  EXPECT_THROW(V4l2Camera{c}, DeviceError);
  write_sysfs("/sys/bus/platform/drivers/vivid/bind", platform);
  std::unique_ptr<V4l2Camera> back;
  auto delay = 10ms;
  for (int attempt = 0; attempt < 12 && !back; ++attempt) {
    try {
      back = std::make_unique<V4l2Camera>(c);
    } catch (const DeviceError&) {
      std::this_thread::sleep_for(delay);
      delay = std::min(delay * 2, std::chrono::milliseconds(1000));
    }
  }
  ASSERT_TRUE(back) << dev << " did not come back";
  EXPECT_EQ(capture_frames(*back, 5, common::PixelFormat::yuyv).frames, 5);
}

// --- two v4l2loopback cameras fed by a writer process ------------------------

struct Writer {
  pid_t pid = -1;
  Writer(const std::string& l, const std::string& r, int fps, int frames, bool mjpeg,
         const vmtest::StereoImages& images) {
    std::fflush(nullptr);  // NOLINT(cert-err33-c): so the child does not repeat buffered output; best effort
    pid = ::fork();
    if (pid == 0) {
      ::_exit(vmtest::write_stereo_frames(l, r, fps, frames, mjpeg, images));
    }
  }
  ~Writer() {
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

// With exclusive_caps the loopback node turns into a capture device only once
// the writer has set its format: retry the open until then.
std::unique_ptr<V4l2Camera> open_when_ready(const V4l2Config& c) {
  for (int i = 0; i < 100; ++i) {
    try {
      return std::make_unique<V4l2Camera>(c);
    } catch (const DeviceError& e) {
      if (i == 99) ADD_FAILURE() << e.what();
      std::this_thread::sleep_for(50ms);
    }
  }
  return nullptr;
}

// The synthetic hand frames rendered on the host (render_hand_frames.cpp).
struct HandFrames {
  std::vector<std::array<std::vector<std::uint8_t>, 2>> images;
  std::vector<vision::Vec3> truth_mm;
  std::array<std::vector<std::uint8_t>, 2> room;  ///< the same room without the hand
};

std::vector<std::uint8_t> read_yuyv_frame(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> img(static_cast<std::size_t>(vmtest::kWidth) * vmtest::kHeight * 2);
  in.read(reinterpret_cast<char*>(img.data()), static_cast<std::streamsize>(img.size()));
  EXPECT_TRUE(in.good()) << "short or missing frame file " << path;
  return img;
}

HandFrames load_hand_frames(const std::string& dir) {
  HandFrames h;
  h.room = {read_yuyv_frame(dir + "/room_left.yuyv"), read_yuyv_frame(dir + "/room_right.yuyv")};
  std::ifstream truth(dir + "/truth.txt");
  int k = 0;
  vision::Vec3 t;
  while (truth >> k >> t.x >> t.y >> t.z) {
    h.images.push_back({read_yuyv_frame(dir + "/left_" + std::to_string(k) + ".yuyv"),
                        read_yuyv_frame(dir + "/right_" + std::to_string(k) + ".yuyv")});
    h.truth_mm.push_back(t);
  }
  return h;
}

enum class Feed { Disk, DiskMjpeg, Hand };

void run_stereo(Feed feed) {
  const bool mjpeg = feed == Feed::DiskMjpeg;
  const char* left_var = feed == Feed::Hand ? "LIPPMANN_VM_LOOP_HAND_LEFT"
                         : mjpeg            ? "LIPPMANN_VM_LOOP_MJPEG_LEFT"
                                            : "LIPPMANN_VM_LOOP_LEFT";
  const char* right_var = feed == Feed::Hand ? "LIPPMANN_VM_LOOP_HAND_RIGHT"
                          : mjpeg            ? "LIPPMANN_VM_LOOP_MJPEG_RIGHT"
                                             : "LIPPMANN_VM_LOOP_RIGHT";
  NEED_ENV(left, left_var, "a v4l2loopback node (left)");
  NEED_ENV(right, right_var, "a v4l2loopback node (right)");
  HandFrames hand;
  if (feed == Feed::Hand) {
    NEED_ENV(dir, "LIPPMANN_VM_HAND_FRAMES", "the synthetic hand frames rendered on the host");
    hand = load_hand_frames(dir);
    ASSERT_FALSE(hand.images.empty()) << "no frames in " << dir;
  }
  // The capture path is under test, not the room model: the recorded frames
  // show the hand from the first one, which the background model would take
  // as `learning`; colour alone tracks them as before.
  vision::TrackerConfig colour_only;
  colour_only.background.enabled = false;
  vision::StereoTracker tracker(vision::Rig{}, colour_only);
  int tracked = 0;
  double max_tip_err_mm = 0;
  // MJPEG: encoding and decoding two JPEGs a frame under emulation cannot keep
  // 30 frames a second; the rate is the emulator's, the pairing is the test.
  // The hand: tracking a pair takes a good part of a second under emulation.
  // YUYV: 15 frames a second is what two emulated CPUs shared with the host's
  // other work sustain for a writer and a reader of two 640x480 streams.
  const int fps = feed == Feed::Disk ? 15 : feed == Feed::DiskMjpeg ? 5 : 4;
  const int frames = feed == Feed::Disk ? 90 : feed == Feed::DiskMjpeg ? 30 : 24;
  vmtest::StereoImages images = vmtest::disk_pattern;
  if (feed == Feed::Hand) {
    images = [&hand](std::uint32_t index) {
      auto both = hand.images[index % hand.images.size()];
      for (auto& img : both) vmtest::stamp_index(img, index);
      return both;
    };
  }
  Writer writer(left, right, fps, frames, mjpeg, images);
  ASSERT_GT(writer.pid, 0) << "cannot fork the frame writer";
  V4l2Config lc;
  lc.device = left;
  lc.fps = 0;
  V4l2Config rc = lc;
  rc.device = right;
  auto lcam = open_when_ready(lc);
  auto rcam = open_when_ready(rc);
  ASSERT_TRUE(lcam && rcam);
  EXPECT_EQ(fourcc_to_string(lcam->wire_fourcc()), mjpeg ? "MJPG" : "YUYV");
  const common::PixelFormat expect = mjpeg ? common::PixelFormat::bgr8 : common::PixelFormat::yuyv;

  // A third of the frame period: clear of the neighbouring frames' instants.
  // The writer's two writes (each a 600 KB copy into the kernel, under
  // emulation) put 5 to 15 ms between left and right stamps.
  const std::int64_t max_skew_ns = 1'000'000'000LL / fps / 3;
  StereoPairer pairer(max_skew_ns);
  int pairs = 0, mismatched_index = 0, checked_blobs = 0;
  double max_err_px = 0;
  std::int64_t first_ts = 0, last_ts = 0;
  const double tolerance_px = mjpeg ? 1.0 : 0.5;
  // Generous: the host may be busy, and speed is not what this test is about.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3 * frames / fps + 30);
  int captured[2] = {0, 0};
  bool lost = false;
  while (std::chrono::steady_clock::now() < end && !lost) {
    pollfd p[2] = {{lcam->poll_fd(), POLLIN, 0}, {rcam->poll_fd(), POLLIN, 0}};
    if (::poll(p, 2, 500) == 0 && writer.pid < 0) break;
    for (int side = 0; side < 2; ++side) {
      V4l2Camera& cam = side == 0 ? *lcam : *rcam;
      for (CaptureEvent e = cam.next(); e.kind != CaptureEvent::Kind::None; e = cam.next()) {
        if (e.kind == CaptureEvent::Kind::Lost) {
          ADD_FAILURE() << e.message;
          lost = true;
          break;
        }
        EXPECT_EQ(e.frame.format, expect);
        // v4l2loopback 0.12 sets no timestamp flag: no clock named, nothing
        // of what the stamp marks (its write() time, in CLOCK_MONOTONIC).
        EXPECT_EQ(e.frame.timestamp_source, TimestampSource::unknown);
        EXPECT_NEAR(static_cast<double>(e.frame.timestamp_ns), static_cast<double>(common::monotonic_now_ns()), 2e9);
        ++captured[side];
        (side == 0 ? static_cast<void>(pairer.push_left(std::move(e.frame)))
                   : static_cast<void>(pairer.push_right(std::move(e.frame))));
      }
    }
    while (auto pair = pairer.pop()) {
      ++pairs;
      const std::uint32_t li = vmtest::decode_index(pair->left), ri = vmtest::decode_index(pair->right);
      if (li != ri) {
        ++mismatched_index;
        continue;
      }
      if (pairs == 1) first_ts = pair->left.timestamp_ns;
      last_ts = pair->left.timestamp_ns;
      if (feed == Feed::Hand) {
        const vision::StereoResult r = tracker.track(pair->left.view(), pair->right.view());
        const vision::Vec3 truth = hand.truth_mm[li % hand.truth_mm.size()];
        EXPECT_EQ(r.status, vision::TrackStatus::ok) << "frame " << li << ": " << vision::to_string(r.status);
        if (r.tip_mm) {
          const double err = vision::norm(*r.tip_mm - truth);
          max_tip_err_mm = std::max(max_tip_err_mm, err);
          EXPECT_LT(err, 8.0) << "frame " << li;  // the tracker's own bound on these frames
          ++tracked;
        }
        continue;
      }
      for (int side = 0; side < 2; ++side) {
        const Frame& f = side == 0 ? pair->left : pair->right;
        const vmtest::Point got = vmtest::blob_centroid(f), want = vmtest::ground_truth(li, side);
        const double err = std::hypot(got.x_px - want.x_px, got.y_px - want.y_px);
        max_err_px = std::max(max_err_px, err);
        EXPECT_LE(err, tolerance_px) << "frame " << li << " side " << side << ": blob at " << got.x_px << ","
                                     << got.y_px << ", truth " << want.x_px << "," << want.y_px;
        ++checked_blobs;
      }
    }
    if (writer.pid > 0) {
      int status = 0;
      if (::waitpid(writer.pid, &status, WNOHANG) == writer.pid) {
        writer.pid = -1;
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "frame writer failed";
      }
    }
  }
  const auto s = pairer.stats();
  for (const V4l2Camera* cam : {lcam.get(), rcam.get()})
    EXPECT_NE(cam->timestamp_note().find("are CLOCK_MONOTONIC: used as they are"), std::string::npos)
        << cam->timestamp_note();
  const std::string tag = feed == Feed::Hand ? "loopback_hand" : mjpeg ? "loopback_mjpeg" : "loopback_yuyv";
  figure(tag + "_max_skew_allowed", static_cast<double>(max_skew_ns) / 1e6, "ms");
  // Pairs joining frames of different instants. Timestamp pairing is right
  // while the two cameras' skew stays below the limit; under a heavily loaded
  // emulator one side's write can lag by most of a period, and then the
  // neighbouring frame really is the closest one, which no timestamp pairing
  // can tell apart. Allowed: a few percent, reported as a figure.
  figure(tag + "_mispaired", mismatched_index, "pairs");
  EXPECT_LE(mismatched_index * 20, pairs) << "pairs that joined frames of different instants";
  // How many frames get through depends on how fast the emulated reader is
  // (the loopback keeps only the newest when it falls behind): reported, not
  // asserted. What is asserted: pairs form, join frames of one instant, and
  // every frame is either paired or counted as dropped.
  EXPECT_GE(pairs, 5) << "too few pairs to judge";
  EXPECT_LE(2 * static_cast<std::uint64_t>(pairs) + s.dropped_left + s.dropped_right,
            static_cast<std::uint64_t>(captured[0] + captured[1]));
  figure(tag + "_frames_written", frames, "per camera");
  figure(tag + "_captured_left", captured[0], "frames");
  figure(tag + "_captured_right", captured[1], "frames");
  if (feed == Feed::Hand) {
    EXPECT_EQ(tracked, pairs - mismatched_index) << "pairs the tracker lost";
    figure(tag + "_tracked_pairs", tracked, "pairs");
    figure(tag + "_tip_max_error", max_tip_err_mm, "mm");
  } else {
    EXPECT_GT(checked_blobs, 0);
  }
  figure(tag + "_pairs", pairs, "pairs");
  figure(tag + "_dropped_left", static_cast<double>(s.dropped_left), "frames");
  figure(tag + "_dropped_right", static_cast<double>(s.dropped_right), "frames");
  if (pairs > 1) figure(tag + "_pair_rate", (pairs - 1) * 1e9 / static_cast<double>(last_ts - first_ts), "pairs/s");
  figure(tag + "_skew_median", static_cast<double>(s.median_abs_skew_ns) / 1e6, "ms");
  figure(tag + "_skew_p95", static_cast<double>(s.p95_abs_skew_ns) / 1e6, "ms");
  figure(tag + "_skew_max", static_cast<double>(s.max_abs_skew_ns) / 1e6, "ms");
  if (feed != Feed::Hand) figure(tag + "_blob_max_error", max_err_px, "px");
}

TEST(LoopbackStereo, YuyvPairsMatchAndBlobsSitOnTheGroundTruth) {
  run_stereo(Feed::Disk);
}
TEST(LoopbackStereo, MjpegIsDecodedAndPairs) {
  run_stereo(Feed::DiskMjpeg);
}
TEST(LoopbackStereo, SyntheticHandIsTrackedToTheGroundTruth) {
  run_stereo(Feed::Hand);
}

// --- GPIO buttons on gpio-sim -------------------------------------------------

struct SimLine {
  std::string pull_path;
  void set(bool high) const { write_sysfs(pull_path, high ? "pull-up" : "pull-down"); }
};

std::vector<ButtonEvent> collect(GpioButtons& b, std::chrono::milliseconds during) {
  std::vector<ButtonEvent> out;
  const auto end = std::chrono::steady_clock::now() + during;
  for (;;) {
    for (auto& e : b.read()) out.push_back(e);
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) return out;
    pollfd p{b.poll_fd(), POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(left.count()));
  }
}

TEST(GpioSim, DebouncedShortAndLongPresses) {
  NEED_ENV(label, "LIPPMANN_VM_GPIO_LABEL", "a gpio-sim chip label");
  NEED_ENV(sysfs, "LIPPMANN_VM_GPIO_SYSFS", "the gpio-sim chip's sysfs directory");
  SimLine next{sysfs + "/sim_gpio1/pull"}, recal{sysfs + "/sim_gpio2/pull"};
  next.set(true);  // active-low buttons: pulled up is released
  recal.set(true);
  GpioButtonsConfig c;
  c.chip = label;
  c.buttons = {{"next_scene", "BTN_NEXT"}, {"recalibrate", "2"}};
  c.active_low = true;
  // Debounce and long press are generous so that a busy host (the writes to
  // sysfs are what the "button" is) cannot turn a glitch into a press.
  c.debounce_ns = 50'000'000;
  c.long_press_ns = 1'500'000'000;
  GpioButtons buttons(c);
  EXPECT_EQ(buttons.offsets(), (std::vector<unsigned>{1, 2}));
  EXPECT_TRUE(collect(buttons, 100ms).empty());

  // A bouncing short press: three quick contacts, then held 200 ms.
  for (int i = 0; i < 3; ++i) {
    next.set(false);
    next.set(true);
  }
  next.set(false);
  std::this_thread::sleep_for(200ms);
  next.set(true);
  auto events = collect(buttons, 1000ms);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].name, "next_scene");
  EXPECT_EQ(events[0].press.kind, PressKind::Short);
  figure("gpio_short_press_measured", static_cast<double>(events[0].press.duration_ns) / 1e6, "ms (held 200)");

  // A long press is reported while still held.
  recal.set(false);
  events = collect(buttons, 2500ms);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].name, "recalibrate");
  EXPECT_EQ(events[0].press.kind, PressKind::Long);
  recal.set(true);
  EXPECT_TRUE(collect(buttons, 500ms).empty()) << "the release of a long press reported again";

  // A glitch shorter than the debounce is no press.
  next.set(false);
  next.set(true);
  EXPECT_TRUE(collect(buttons, 500ms).empty());
}

// Opening `config` must fail with a DeviceError whose message contains `needle`.
void expect_gpio_error(const GpioButtonsConfig& config, const std::string& needle) {
  try {
    GpioButtons b(config);
    ADD_FAILURE() << "opened " << config.chip << " line " << config.buttons.at(0).line;
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(GpioSim, MissingChipOrLineIsAClearError) {
  NEED_ENV(label, "LIPPMANN_VM_GPIO_LABEL", "a gpio-sim chip label");
  expect_gpio_error({.chip = "no-such-chip", .buttons = {{"next_scene", "0"}}}, "no-such-chip");
  expect_gpio_error({.chip = label, .buttons = {{"next_scene", "NO_SUCH_LINE"}}}, "NO_SUCH_LINE");
  expect_gpio_error({.chip = label, .buttons = {{"next_scene", "99"}}}, "the chip has 4 lines");
}

// --- lippmannd itself on the real drivers ----------------------------------------

// The daemon as the appliance runs it: two v4l2loopback cameras fed with the
// synthetic hand, the panel on vkms, the buttons on gpio-sim; driven and
// observed only through its control socket and its log.
// lippmannd's control socket, as the daemon pieces ask it.
struct DaemonClient {
  std::string socket;
  /// The status document, or null while the daemon does not answer.
  nlohmann::json status() const {
    try {
      return nlohmann::json::parse(daemon::control_request(socket, "status", 10.0).json);
    } catch (const std::exception&) {
      return nullptr;
    }
  }
  /// The first status within `seconds` that `pred` accepts, or null.
  nlohmann::json wait_for(const std::function<bool(const nlohmann::json&)>& pred, int seconds) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < end) {
      nlohmann::json j = status();
      if (!j.is_null() && pred(j)) return j;
      std::this_thread::sleep_for(250ms);
    }
    return nullptr;
  }
};

TEST(LippmanndOnDevices, TracksThroughV4l2ShowsOnKmsAndObeysTheButtons) {
  NEED_ENV(left, "LIPPMANN_VM_LOOP_HAND_LEFT", "a v4l2loopback node (left)");
  NEED_ENV(right, "LIPPMANN_VM_LOOP_HAND_RIGHT", "a v4l2loopback node (right)");
  NEED_ENV(frames_dir, "LIPPMANN_VM_HAND_FRAMES", "the synthetic hand frames rendered on the host");
  NEED_ENV(card, "LIPPMANN_VM_VKMS", "a vkms card");
  NEED_ENV(label, "LIPPMANN_VM_GPIO_LABEL", "a gpio-sim chip label");
  NEED_ENV(sysfs, "LIPPMANN_VM_GPIO_SYSFS", "the gpio-sim chip's sysfs directory");
  NEED_ENV(daemon, "LIPPMANN_VM_LIPPMANND", "the lippmannd binary");
  NEED_ENV(scenes, "LIPPMANN_VM_SCENES", "the scenes directory");
  NEED_ENV(results, "LIPPMANN_VM_RESULTS", "the results directory");
  const HandFrames hand = load_hand_frames(frames_dir);
  ASSERT_FALSE(hand.images.empty());
  SimLine next{sysfs + "/sim_gpio1/pull"}, recal{sysfs + "/sim_gpio2/pull"};
  next.set(true);  // active low: released
  recal.set(true);

  const std::string dir = results + "/daemon";
  std::filesystem::create_directories(dir);
  const std::string config = dir + "/lippmann.toml";
  // The control socket lives on the guest's own tmpfs (9p cannot hold a socket).
  const std::string run = "/run/lippmann-vm-daemon";
  auto write_config = [&](const std::string& output_extra) {
    std::ofstream(config) << "[cameras]\nsource = \"v4l2\"\nleft = \"" << left << "\"\nright = \"" << right
                          << "\"\nsize_px = [640, 480]\nfps = 0\nmax_skew_ms = 80\n"
                          << "[buttons]\nchip = \"" << label
                          << "\"\nnext_scene_line = \"BTN_NEXT\"\nrecalibrate_line = \"BTN_RECAL\"\n"
                          << "active_low = true\ndebounce_ms = 50\n"
                          << "[output]\nkind = \"kms\"\ndevice = \"" << card << "\"\ndir = \"" << dir << "/out\"\n"
                          << output_extra << "[render]\nbackend = \"cpu\"\n"  // the dumb-buffer path; the GPU's below
                          << "[calibration]\ntimeout_s = 4\n"
                          << "[scenes]\ndir = \"" << scenes << "\"\n"
                          << "[state]\ndir = \"" << dir << "/state\"\n[control]\ndir = \"" << run << "\"\n"
                          << "[retry]\ninitial_s = 0.5\nmax_s = 30\n";
  };
  write_config("");
  // The cameras: the empty room until the test puts the hand in (the file
  // hand_in: the writer is another process), then the hand's poses in turn;
  // 4 pairs a second, for up to 2.5 min. An appliance boots in front of an
  // empty room; a hand there from the first frame is a hard case of the
  // room model, tested on the host (RoomHardCases).
  const std::string hand_in = dir + "/hand_in";
  std::filesystem::remove(hand_in);
  const vmtest::StereoImages hand_images = [&hand, hand_in](std::uint32_t index) {
    auto both = std::filesystem::exists(hand_in) ? hand.images[index % hand.images.size()] : hand.room;
    for (auto& img : both) vmtest::stamp_index(img, index);
    return both;
  };
  auto writer = std::make_unique<Writer>(left, right, 4, 600, false, hand_images);
  ASSERT_GT(writer->pid, 0);

  std::fflush(nullptr);  // NOLINT(cert-err33-c): as in Writer
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int log = ::open((dir + "/lippmannd.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(log, 2);
    ::setenv("LIPPMANN_DEBUG", "1", 1);  // NOLINT(concurrency-mt-unsafe): the forked child has one thread
    ::execl(daemon.c_str(), daemon.c_str(), "--config", config.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ASSERT_GT(pid, 0);
  auto log_text = [&] {
    // With what the daemon's threads are blocked in, should it be stuck.
    std::string t = lippmann::test::read_text(dir + "/lippmannd.log");
    std::error_code ec;
    if (writer)
      t += "writer " + std::to_string(writer->pid) + ": " +
           lippmann::test::read_text("/proc/" + std::to_string(writer->pid) + "/wchan") + " " +
           lippmann::test::read_text("/proc/" + std::to_string(writer->pid) + "/stat").substr(0, 60) + "\n";
    for (const auto& task : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec))
      t += "thread " + task.path().filename().string() + ": " + lippmann::test::read_text(task.path() / "wchan") + " " +
           lippmann::test::read_text(task.path() / "stat").substr(0, 60) + "\n";
    return t;
  };
  const DaemonClient client{run + "/control.sock"};
  auto status = [&] { return client.status(); };
  auto wait_for = [&](const std::function<bool(const nlohmann::json&)>& pred, int seconds) {
    return client.wait_for(pred, seconds);
  };
  struct Reap {
    pid_t pid;
    ~Reap() {
      if (pid > 0) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, nullptr, 0);
      }
    }
  } reap{pid};

  // Tracking through the real capture path, shown on the real panel.
  // Three frames presented: the first page flip has completed, so the panel's
  // front buffer is the scene and no longer the black one the modeset showed
  // (a screenshot right after the first "ok" raced that flip: 5470 bytes).
  // The room learned (no longer `learning`), the hand comes.
  nlohmann::json s = wait_for(
      [](const nlohmann::json& j) {
        return j["fingertip"]["track"].is_string() && j["fingertip"]["track"] != "learning" &&
               j["fingertip"]["track"] != "none" && j["frames"].get<int>() >= 1;
      },
      120);
  ASSERT_FALSE(s.is_null()) << "the room was never learned: " << status().dump() << "\n" << log_text();
  EXPECT_EQ(s["fingertip"]["track"], "no_hand") << s["fingertip"];
  std::ofstream(hand_in) << "1\n";
  s = wait_for([](const nlohmann::json& j) { return j["fingertip"]["track"] == "ok" && j["frames"].get<int>() >= 3; },
               120);
  ASSERT_FALSE(s.is_null()) << log_text();
  EXPECT_NE(s["output"].get<std::string>().find("kms " + card + " Virtual-1"), std::string::npos) << s["output"];
  EXPECT_NE(s["cameras"].get<std::string>().find(left), std::string::npos) << s["cameras"];
  // The tip (raw, rig frame) is one of the poses the cameras show.
  double best = 1e9;
  const vision::Vec3 tip{s["fingertip"]["rig_mm"][0].get<double>(), s["fingertip"]["rig_mm"][1].get<double>(),
                         s["fingertip"]["rig_mm"][2].get<double>()};
  for (const vision::Vec3& t : hand.truth_mm) best = std::min(best, vision::norm(tip - t));
  EXPECT_LT(best, 8.0) << s["fingertip"];
  figure("daemon_tip_error_mm", best, "mm (nearest pose)");

  // A screenshot is the buffer on screen, read back from the panel.
  {
    const daemon::ControlReply shot = daemon::control_request(run + "/control.sock", "screenshot", 10.0);
    const nlohmann::json j = nlohmann::json::parse(shot.json);
    EXPECT_EQ(j["width"], 1024) << shot.json;
    EXPECT_EQ(j["height"], 768) << shot.json;
    EXPECT_GT(shot.payload.size(), 10000u);  // a PNG of the scene, not of a black panel
  }

  // next-scene: the button on gpio-sim.
  const int scene_before = s["scene_index"];
  next.set(false);
  std::this_thread::sleep_for(200ms);
  next.set(true);
  s = wait_for([&](const nlohmann::json& j) { return j["scene_index"].get<int>() != scene_before; }, 20);
  ASSERT_FALSE(s.is_null()) << log_text();
  EXPECT_NE(log_text().find("button next_scene"), std::string::npos);

  // recalibrate: the other button starts the procedure (which times out:
  // the recorded hand does not move to the markers) and the old calibration stays.
  recal.set(false);
  std::this_thread::sleep_for(200ms);
  recal.set(true);
  s = wait_for([](const nlohmann::json& j) { return j["state"] == "calibrating"; }, 20);
  ASSERT_FALSE(s.is_null()) << log_text();
  s = wait_for([](const nlohmann::json& j) { return j["state"] != "calibrating"; }, 30);
  ASSERT_FALSE(s.is_null()) << "last status: " << status().dump() << "\n" << log_text();
  EXPECT_NE(s["calibration"]["message"].get<std::string>().find("timed out"), std::string::npos) << s["calibration"];

  // SIGHUP with a changed output: the panel is released and opened again (a
  // DRM card has one master: opening it while the old output holds it fails).
  write_config("connector = \"Virtual-1\"\nmode = [1024, 768]\n");
  const int frames_before = status()["frames"];
  ::kill(pid, SIGHUP);
  s = wait_for(
      [&](const nlohmann::json& j) {
        return j["config"]["generation"] == 2 && j["frames"].get<int>() > frames_before + 4;
      },
      30);
  ASSERT_FALSE(s.is_null()) << log_text();
  EXPECT_NE(s["state"], "degraded") << s["degraded"];
  EXPECT_NE(s["output"].get<std::string>().find("Virtual-1 1024x768"), std::string::npos) << s["output"];
  // Not even for a moment (a retry would hide it in the state).
  EXPECT_EQ(log_text().find("display unavailable"), std::string::npos) << log_text();

  s = status();
  ASSERT_FALSE(s.is_null());
  figure("daemon_fps", s["fps"].get<double>(), "frames/s (4 pairs/s written)");
  EXPECT_GT(s["frames"].get<int>(), 5);
  figure("daemon_capture_to_present_p50", s["latency_ms"]["capture_to_present"]["p50"].get<double>(), "ms");
  figure("daemon_track_p50", s["latency_ms"]["track"]["p50"].get<double>(), "ms");
  figure("daemon_render_p50", s["latency_ms"]["render"]["p50"].get<double>(), "ms");
  // The cameras' pairing as the daemon reports it.
  ASSERT_TRUE(s["pairing"].is_object()) << s.dump();
  EXPECT_GE(s["pairing"]["pairs"].get<int>(), s["pairs"].get<int>());
  figure("daemon_pairing_skew_median", s["pairing"]["skew_ms"]["median"].get<double>(), "ms");
  figure("daemon_pairing_dropped",
         s["pairing"]["dropped_left"].get<double>() + s["pairing"]["dropped_right"].get<double>(), "frames");
  // Each camera's timing as its last frame said it: v4l2loopback names no
  // clock (its stamps are found to be CLOCK_MONOTONIC, and the log says so
  // once) and so nothing of what they mark; no exposure control; the period
  // v4l2loopback's timeperframe reports.
  for (const char* side : {"left", "right"}) {
    const nlohmann::json& t = s["pairing"]["timing"][side];
    ASSERT_TRUE(t.is_object()) << side << ": " << s["pairing"].dump();
    EXPECT_EQ(t["timestamp_source"], "unknown") << side;
    EXPECT_TRUE(t["exposure_ms"].is_null()) << side;
    EXPECT_GT(t["period_ms"].get<double>(), 0) << side;
  }
  EXPECT_NE(log_text().find("timestamps of no named clock (no V4L2_BUF_FLAG_TIMESTAMP_ flag) are CLOCK_MONOTONIC"),
            std::string::npos)
      << log_text();

  // The cameras stop delivering (the writer goes away, as a stuck USB camera
  // would: no error, no frames): degraded after cameras.stall_s, the scene
  // stays on, the cameras are retried. (Their return is not tested here:
  // v4l2loopback 0.12 then refuses a new writer's format with EINVAL; the
  // reopen itself is tested with vivid, VividHotplug.)
  writer.reset();
  s = wait_for([](const nlohmann::json& j) { return j["state"] == "degraded"; }, 20);
  ASSERT_FALSE(s.is_null()) << log_text();
  EXPECT_NE(s["degraded"].dump().find("no stereo pair"), std::string::npos) << s["degraded"];
  const int frames_degraded = s["frames"];
  std::this_thread::sleep_for(1500ms);
  s = status();
  EXPECT_GT(s["frames"].get<int>(), frames_degraded) << "the scene is still presented while degraded";
  EXPECT_NE(log_text().find("cameras unavailable"), std::string::npos) << "no reopen attempt";

  // A device appearing (the kernel's uevent for the left camera's node, as a
  // replug sends) makes the daemon retry at once, not at the end of its
  // backoff, which has grown to 8 s by now.
  auto count = [&](const std::string& what) {
    const std::string t = log_text();
    std::size_t n = 0;
    for (std::size_t p = 0; (p = t.find(what, p)) != std::string::npos; ++p) ++n;
    return n;
  };
  for (int i = 0; i < 100 && count("retrying in 8") == 0; ++i) std::this_thread::sleep_for(200ms);
  ASSERT_GT(count("retrying in 8"), 0u) << log_text();
  const std::size_t attempts = count("cameras unavailable");
  const auto t0 = std::chrono::steady_clock::now();
  write_sysfs("/sys/class/video4linux/" + std::filesystem::path(left).filename().string() + "/uevent", "add");
  while (count("cameras unavailable") == attempts && std::chrono::steady_clock::now() - t0 < 4s)
    std::this_thread::sleep_for(50ms);
  EXPECT_GT(count("cameras unavailable"), attempts) << log_text();
  EXPECT_GT(count("device added (video4linux"), 0u) << log_text();
  figure("daemon_uevent_to_retry_ms",
         std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(), "ms");

  ::kill(pid, SIGTERM);
  int wstatus = 0;
  for (int i = 0; i < 200 && ::waitpid(pid, &wstatus, WNOHANG) == 0; ++i) std::this_thread::sleep_for(100ms);
  reap.pid = -1;
  EXPECT_TRUE(WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0) << log_text();
}

// lippmannd on the panel with the GPU (issue 11): render.backend = auto on a
// kms output opens GBM scanout, the GPU draws straight into the panel's
// framebuffer, flips report capture-to-scanout; what the panel scans out
// (the daemon's screenshot, through vkms's writeback connector) is the CPU
// renderer's frame of the default scene; a reload to the CPU reopens the
// panel with dumb buffers; a GPU
// lost while drawing hands over to the CPU and dumb buffers, and the frames
// go on.
TEST(LippmanndOnDevices, DrawsWithTheGpuStraightIntoThePanel) {
  NEED_ENV(card, "LIPPMANN_VM_VKMS", "a vkms card");
  NEED_ENV(daemon, "LIPPMANN_VM_LIPPMANND", "the lippmannd binary");
  NEED_ENV(scenes, "LIPPMANN_VM_SCENES", "the scenes directory");
  NEED_ENV(results, "LIPPMANN_VM_RESULTS", "the results directory");
  const std::string dir = results + "/daemon_gpu";
  std::filesystem::create_directories(dir);
  const std::string config = dir + "/lippmann.toml";
  const std::string run = "/run/lippmann-vm-daemon-gpu";
  auto write_config = [&](const std::string& backend, const std::string& test_table = "") {
    std::ofstream(config, std::ios::trunc)
        // No user comes: the boat stays at home, so the frame on the panel is
        // known (the boat moved is compared in the scanout piece, and by the
        // host's daemon_backend_test: under emulation a still hand is learnt
        // into the room model before the boat has moved).
        << "[cameras]\nsource = \"simulated\"\n[simulation]\nfps = 4\narrive_s = 100000\n"
        << "[output]\nkind = \"kms\"\ndevice = \"" << card << "\"\n"
        << "[render]\nbackend = \"" << backend << "\"\n"
        << "[scenes]\ndir = \"" << scenes << "\"\n[state]\ndir = \"" << dir << "/state\"\n"
        << "[control]\ndir = \"" << run << "\"\n"
        << test_table;
  };
  const DaemonClient client{run + "/control.sock"};
  auto status = [&] { return client.status(); };
  auto wait_for = [&](const std::function<bool(const nlohmann::json&)>& pred, int seconds) {
    return client.wait_for(pred, seconds);
  };
  auto start = [&] {
    std::fflush(nullptr);  // NOLINT(cert-err33-c)
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int log = ::open((dir + "/lippmannd.log").c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(log, 2);
      ::execl(daemon.c_str(), daemon.c_str(), "--config", config.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  };
  struct Reap {
    pid_t pid;
    ~Reap() {
      if (pid > 0) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, nullptr, 0);
      }
    }
  };
  auto log_text = [&] { return lippmann::test::read_text(dir + "/lippmannd.log"); };
  auto figures = [&](const nlohmann::json& j, const std::string& backend, int frames0, double cpu0) {
    const nlohmann::json& b = j["latency_ms"]["by_backend"][backend];
    figure("daemon_" + backend + "_present_p50", b["present"]["p50"].get<double>(), "ms (draw + swap / copy)");
    if (b.contains("capture_to_scanout")) {
      figure("daemon_" + backend + "_capture_to_scanout_p50", b["capture_to_scanout"]["p50"].get<double>(), "ms");
      figure("daemon_" + backend + "_capture_to_scanout_p99", b["capture_to_scanout"]["p99"].get<double>(), "ms");
    }
    // From the tip's instant to the light leaving the panel (the flip plus
    // half a refresh, docs/latency.md), and the stages' medians.
    const nlohmann::json& l = j["latency_ms"];
    EXPECT_GT(l["capture_to_photon"]["samples"].get<int>(), 0) << backend << ": no photon time from the flips";
    figure("daemon_" + backend + "_capture_to_photon_p50", l["capture_to_photon"]["p50"].get<double>(), "ms");
    figure("daemon_" + backend + "_capture_to_photon_p99", l["capture_to_photon"]["p99"].get<double>(), "ms");
    const std::string budget = "daemon_" + backend + "_budget_";
    for (const auto& [stage, ms] : l["budget"].items()) figure(budget + stage, ms.get<double>(), "ms (median)");
    figure("daemon_" + backend + "_fps", j["fps"].get<double>(), "frames/s (4 simulated pairs/s)");
    const int frames = j["frames"].get<int>() - frames0;
    if (frames > 0)
      figure("daemon_" + backend + "_cpu_ms_per_frame", (j["cpu_s"].get<double>() - cpu0) * 1e3 / frames,
             "ms CPU per frame, simulated cameras included");
  };

  write_config("auto");
  Reap reap{start()};
  ASSERT_GT(reap.pid, 0);
  nlohmann::json s = wait_for([](const nlohmann::json& j) { return j["frames"].get<int>() >= 3; }, 180);
  ASSERT_FALSE(s.is_null()) << log_text();
  EXPECT_EQ(s["render"]["backend"], "gpu") << s["render"] << "\n" << log_text();
  EXPECT_NE(s["render"]["reason"].get<std::string>().find("GBM scanout"), std::string::npos) << s["render"];
  EXPECT_NE(s["output"].get<std::string>().find("gbm " + card), std::string::npos) << s["output"];
  const int gpu_frames0 = s["frames"].get<int>();
  const double gpu_cpu0 = s["cpu_s"].get<double>();
  s = wait_for(
      [&](const nlohmann::json& j) {
        const auto& b = j["latency_ms"]["by_backend"];
        return j["frames"].get<int>() >= gpu_frames0 + 5 && b.contains("gpu") &&
               b["gpu"].contains("capture_to_scanout") && b["gpu"]["capture_to_scanout"]["samples"].get<int>() >= 3;
      },
      180);
  ASSERT_FALSE(s.is_null()) << "no scanouts reported: " << status().dump() << "\n" << log_text();
  figures(s, "gpu", gpu_frames0, gpu_cpu0);

  // The scanned-out frame against the CPU renderer's, the boat at rest (the
  // same place in the statuses around the screenshot).
  {
    render::ImageRGBA8 shot;
    nlohmann::json before, after;
    for (int k = 0; k < 30; ++k) {
      before = status();
      const daemon::ControlReply r = daemon::control_request(run + "/control.sock", "screenshot", 20.0);
      after = status();
      if (before.is_null() || after.is_null() || before["layer_mm"] != after["layer_mm"] ||
          !before["layer_mm"].is_array() || r.payload.empty()) {
        std::this_thread::sleep_for(1s);
        continue;
      }
      std::ofstream(dir + "/shot.png", std::ios::binary | std::ios::trunc) << r.payload;
      shot = formats::load_image(dir + "/shot.png");
      break;
    }
    ASSERT_FALSE(shot.empty()) << "the boat never came to rest: " << status().dump() << "\n" << log_text();
    formats::LoadedScene def = formats::load_scene(scenes + "/default/scene.toml");
    const int boat = render::interactive_layer(def.scene);
    ASSERT_GE(boat, 0);
    render::Layer& l = def.scene.layers[std::size_t(boat)];
    l.center_x_mm = after["layer_mm"][0].get<double>();
    l.center_y_mm = after["layer_mm"][1].get<double>();
    l.depth_mm = after["layer_mm"][2].get<double>();
    render::CpuRenderer cpu(def.scene, def.effects);
    cpu.render();
    ASSERT_EQ(shot.width, cpu.frame().width);
    const double psnr = render::psnr_rgb(shot, cpu.frame());
    figure("daemon_gpu_scanout_psnr_vs_cpu", psnr, "dB (default scene, read back through writeback)");
    EXPECT_GE(psnr, 40.0);
    EXPECT_LE(render::max_abs_diff_rgb(shot, cpu.frame()), 1);
  }

  // A reload to the CPU: the panel reopened with dumb buffers, the frames go on.
  write_config("cpu");
  ::kill(reap.pid, SIGHUP);
  s = wait_for([](const nlohmann::json& j) { return j["render"]["backend"] == "cpu"; }, 60);
  ASSERT_FALSE(s.is_null()) << log_text();
  EXPECT_NE(s["output"].get<std::string>().find("kms " + card), std::string::npos) << s["output"];
  const int cpu_frames0 = s["frames"].get<int>();
  const double cpu_cpu0 = s["cpu_s"].get<double>();
  s = wait_for([&](const nlohmann::json& j) { return j["frames"].get<int>() >= cpu_frames0 + 8; }, 120);
  ASSERT_FALSE(s.is_null()) << log_text();
  figures(s, "cpu", cpu_frames0, cpu_cpu0);
  EXPECT_EQ(log_text().find("display unavailable"), std::string::npos) << log_text();
  ::kill(reap.pid, SIGTERM);
  ::waitpid(reap.pid, nullptr, 0);
  reap.pid = -1;

  // The GPU lost while drawing (the test hook: on its 10th frame): the CPU
  // draws into dumb buffers from then on, the reason in status.
  write_config("auto", "[test]\nhooks = true\ngpu_fail = \"draw\"\n");
  Reap again{start()};
  s = wait_for([](const nlohmann::json& j) { return j["render"]["backend"] == "cpu" && j["frames"].get<int>() >= 14; },
               240);
  ASSERT_FALSE(s.is_null()) << status().dump() << "\n" << log_text();
  EXPECT_NE(s["render"]["reason"].get<std::string>().find("the GPU failed"), std::string::npos) << s["render"];
  EXPECT_NE(s["output"].get<std::string>().find("kms " + card), std::string::npos) << s["output"];
  EXPECT_NE(s["state"], "degraded") << s["degraded"];
}

}  // namespace
}  // namespace lippmann::drivers
