#include "service/daemon/simulated_stereo.h"

#include <sys/eventfd.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "drivers/gpio_buttons.h"

namespace lippmann::daemon {

using vision::Vec3;

RigToDisplay simulated_mount(const SimulationConfig& sim) {
  RigToDisplay t = default_rig_to_display();
  const vision::Mat3 err =
      rotation_from_degrees(sim.mount_error_deg.x, sim.mount_error_deg.y, sim.mount_error_deg.z);
  t.rotation = err * t.rotation;
  t.translation_mm = err * t.translation_mm + sim.mount_error_mm;
  return t;
}

std::optional<Vec3> simulated_tip_display(const SimulationConfig& sim, double t_s) {
  if (sim.absent_s > 0) {
    const double cycle = sim.present_s + sim.absent_s;
    if (std::fmod(t_s, cycle) >= sim.present_s) return std::nullopt;
  }
  if (sim.path == SimulationConfig::Path::still) return sim.center_mm;
  const double a = 2 * vision::kPi * t_s / sim.period_s;
  return Vec3{sim.center_mm.x + sim.radius_mm * std::cos(a), sim.center_mm.y + sim.radius_mm * std::sin(a),
              sim.center_mm.z + sim.depth_amplitude_mm * std::sin(2 * a)};
}

SimulatedStereo::SimulatedStereo(const SimulationConfig& sim, const vision::Rig& rig,
                                 render::ParallelFor parallel, std::int64_t start_ns)
    : sim_(sim), rig_(rig), parallel_(std::move(parallel)), mount_(simulated_mount(sim)), start_ns_(start_ns) {
  if (sim.fps <= 0) {
    // As fast as the loop runs (benchmarks): an eventfd that is never drained
    // stays readable.
    free_running_ = true;
    fd_.reset(::eventfd(1, EFD_CLOEXEC | EFD_NONBLOCK));
    if (!fd_.valid()) throw std::runtime_error("simulated cameras: eventfd failed");
    return;
  }
  fd_.reset(::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK));
  if (!fd_.valid()) throw std::runtime_error("simulated cameras: timerfd_create failed");
  const long period_ns = long(std::llround(1e9 / sim.fps));
  itimerspec spec{};
  spec.it_interval.tv_sec = period_ns / 1000000000L;
  spec.it_interval.tv_nsec = period_ns % 1000000000L;
  spec.it_value = spec.it_interval;
  ::timerfd_settime(fd_.get(), 0, &spec, nullptr);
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

drivers::Frame to_frame(vision::BgrImage&& img, std::int64_t t_ns, std::uint64_t seq) {
  drivers::Frame f;
  f.width = img.width;
  f.height = img.height;
  f.stride_bytes = img.width * 3;
  f.format = drivers::PixelFormat::Bgr24;
  f.timestamp_ns = t_ns;
  f.sequence = seq;
  f.data = std::move(img.pixels);
  return f;
}

}  // namespace

SourceEvent SimulatedStereo::poll() {
  SourceEvent ev;
  std::uint64_t expirations = 1;
  if (!free_running_) {
    if (::read(fd_.get(), &expirations, sizeof expirations) != ssize_t(sizeof expirations)) return ev;
    // The camera ran while the loop was busy: those frames are gone, as a
    // real camera's would be overwritten in its ring; only the newest counts.
    if (expirations > 1) ev.superseded = expirations - 1;
  }
  const std::int64_t now_ns = drivers::monotonic_now_ns();
  const double t_s = double(now_ns - start_ns_) * 1e-9;
  const std::optional<Vec3> tip_d = user_target_ ? user_target_ : simulated_tip_display(sim_, t_s);

  vision::HandPose pose;
  // The finger points up (display +y, rig +Z), seen side-on by both cameras.
  pose.direction = {0, 0, 1};
  if (tip_d) {
    pose.tip_mm = mount_.inverse(*tip_d);
    pose.direction = vision::normalized(vision::transpose(mount_.rotation) * Vec3{0, 1, 0});
  } else {
    pose.tip_mm = {50, -800, 0};  // behind the cameras: out of both views
  }
  vision::SynthEffects fx;
  vision::StereoFrame f = vision::render_stereo(rig_, pose, fx, parallel_);
  for (int c = 0; c < 2; ++c)
    add_sensor_noise(f.image[std::size_t(c)].pixels, sim_.noise_sigma, std::uint32_t(2 * sequence_ + std::uint64_t(c) + 1));
  // Timestamp at the end of the "exposure and transfer", as a driver would.
  const std::int64_t t_ns = drivers::monotonic_now_ns();
  ev.kind = SourceEvent::Kind::pair;
  ev.pair.left = to_frame(std::move(f.image[0]), t_ns, sequence_);
  ev.pair.right = to_frame(std::move(f.image[1]), t_ns, sequence_);
  ++sequence_;
  ev.truth_display_mm = tip_d;
  return ev;
}

}  // namespace lippmann::daemon
