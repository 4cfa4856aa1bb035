#include "service/daemon/simulated_stereo.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "common/clock.h"
#include "formats/image_io.h"

namespace lippmann::daemon {

using vision::Vec3;

calibration::RigToDisplay simulated_mount(const SimulationConfig& sim) {
  calibration::RigToDisplay t = calibration::default_rig_to_display();
  const vision::Mat3 err =
      calibration::rotation_from_degrees(sim.mount_error_deg.x, sim.mount_error_deg.y, sim.mount_error_deg.z);
  t.rotation = err * t.rotation;
  t.translation_mm = err * t.translation_mm + sim.mount_error_mm;
  return t;
}

std::optional<Vec3> simulated_tip_display(const SimulationConfig& sim, double t_s) {
  if (t_s < sim.arrive_s) return std::nullopt;
  t_s -= sim.arrive_s;
  if (sim.absent_s > 0) {
    const double cycle = sim.present_s + sim.absent_s;
    if (std::fmod(t_s, cycle) >= sim.present_s) return std::nullopt;
  }
  if (sim.path == SimulationConfig::Path::still) return sim.center_mm;
  const double a = 2 * vision::kPi * t_s / sim.period_s;
  return Vec3{sim.center_mm.x + sim.radius_mm * std::cos(a), sim.center_mm.y + sim.radius_mm * std::sin(a),
              sim.center_mm.z + sim.depth_amplitude_mm * std::sin(2 * a)};
}

SimulatedStereo::SimulatedStereo(const SimulationConfig& sim, const vision::Rig& rig, std::int64_t start_ns)
    : sim_(sim), rig_(rig), mount_(simulated_mount(sim)), start_ns_(start_ns) {
  if (!sim.background.empty())  // an InputError naming the file: the cameras' supervisor reports and retries
    wall_photo_ = std::make_shared<const common::BgrImage>(formats::load_bgr_image(sim.background));
  event_.reset(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK));
  if (!event_.valid()) throw std::runtime_error("simulated cameras: eventfd failed");
  thread_ = std::thread([this] { camera_loop(); });
}

SimulatedStereo::~SimulatedStereo() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void SimulatedStereo::marker_shown(std::optional<Vec3> display_mm) {
  std::lock_guard<std::mutex> lock(mutex_);
  user_target_ = display_mm;
}

namespace {

/// Sensor noise, cheaply: a triangular distribution (sum of two uniforms from
/// a xorshift generator) with standard deviation sigma. The synthetic
/// renderer's Gaussian noise (std::normal_distribution per channel) costs as
/// much as the ray tracing itself, too much for a 30 fps camera.
void add_sensor_noise(std::vector<std::uint8_t>& pixels, double sigma, std::uint32_t seed) {
  if (sigma <= 0) return;
  std::uint32_t x = seed * 2654435761u + 0x9e3779b9u;
  if (x == 0) x = 1;
  // Two uniforms on [0, 256) summed: variance 2 * 256^2 / 12; scaled to sigma
  // in 16-bit fixed point (no float or libm call per sample).
  const int scale_fx = int(std::lround(65536.0 * sigma / (256.0 * std::sqrt(2.0 / 12.0))));
  for (std::uint8_t& v : pixels) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    const int tri = int(x & 255u) + int((x >> 8) & 255u) - 255;
    const int n = (tri * scale_fx + 32768) >> 16;
    v = std::uint8_t(std::clamp(int(v) + n, 0, 255));
  }
}

drivers::Frame to_frame(common::BgrImage&& img, std::int64_t t_ns, std::uint64_t seq) {
  drivers::Frame f;
  f.width = img.width;
  f.height = img.height;
  f.stride_bytes = img.width * 3;
  f.format = common::PixelFormat::bgr8;
  f.timestamp_ns = t_ns;
  f.sequence = seq;
  f.data = std::move(img.pixels);
  return f;
}

}  // namespace

void SimulatedStereo::camera_loop() {
  // The camera's clock: a pair every 1 / fps. When rendering takes longer
  // than a period the simulated camera runs slower (the next pair is due at
  // once), as an overloaded sensor pipeline would.
  const std::int64_t period_ns = sim_.fps > 0 ? std::int64_t(std::llround(1e9 / sim_.fps)) : 0;
  std::int64_t due_ns = common::monotonic_now_ns();
  for (std::uint64_t seq = 0;; ++seq) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      const auto wait = std::chrono::nanoseconds(std::max<std::int64_t>(0, due_ns - common::monotonic_now_ns()));
      if (wake_.wait_for(lock, wait, [&] { return stop_; })) return;
    }
    Shot shot = capture(seq);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
      if (slot_) ++superseded_;  // the loop did not take the previous pair in time
      slot_ = std::move(shot);
    }
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t w = ::write(event_.get(), &one, sizeof one);
    // fps 0 (benchmarks): the next pair at once.
    due_ns = period_ns > 0 ? std::max(due_ns + period_ns, common::monotonic_now_ns()) : 0;
  }
}

SourceEvent SimulatedStereo::poll() {
  std::uint64_t count = 0;
  [[maybe_unused]] const ssize_t r = ::read(event_.get(), &count, sizeof count);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!slot_) return {};
  Shot shot = std::move(*slot_);
  slot_.reset();
  shot.event.superseded = std::exchange(superseded_, 0);
  truth_display_mm_ = shot.truth_display_mm;
  synthesis_us_ = shot.synthesis_us;
  return std::move(shot.event);
}

SimulatedStereo::Shot SimulatedStereo::capture(std::uint64_t sequence) {
  Shot shot;
  SourceEvent& ev = shot.event;
  const std::int64_t now_ns = common::monotonic_now_ns();
  const double t_s = double(now_ns - start_ns_) * 1e-9;
  std::optional<Vec3> target;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    target = user_target_;
  }
  const std::optional<Vec3> tip_d = target ? target : simulated_tip_display(sim_, t_s);

  synth::HandPose pose;
  if (tip_d) {
    pose.tip_mm = mount_.inverse(*tip_d);
    // The finger points up (display +y), seen side-on by both cameras.
    pose.direction = vision::normalized(vision::transpose(mount_.rotation) * Vec3{0, 1, 0});
  } else {
    pose.present = false;  // nobody there: the room alone
  }
  synth::SynthEffects fx;
  fx.skin_rgb = sim_.skin_rgb;
  fx.light_rgb = sim_.light_rgb;
  fx.wall_photo = wall_photo_;
  fx.wall_photo_width_mm = sim_.background_width_mm;
  synth::StereoFrame f = synth::render_stereo(rig_, pose, fx);
  for (int c = 0; c < 2; ++c)
    add_sensor_noise(f.image[std::size_t(c)].pixels, sim_.noise_sigma,
                     std::uint32_t(2 * sequence + std::uint64_t(c) + 1));
  // Timestamp at the end of the "exposure and transfer", as a driver would.
  const std::int64_t t_ns = common::monotonic_now_ns();
  ev.kind = SourceEvent::Kind::pair;
  ev.pair.left = to_frame(std::move(f.image[0]), t_ns, sequence);
  ev.pair.right = to_frame(std::move(f.image[1]), t_ns, sequence);
  shot.truth_display_mm = tip_d;
  shot.synthesis_us = double(t_ns - now_ns) * 1e-3;
  return shot;
}

}  // namespace lippmann::daemon
