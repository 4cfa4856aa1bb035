#include "service/daemon/simulated_stereo.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <utility>

#include "common/clock.h"
#include "formats/image_io.h"

namespace lippmann::daemon {

using vision::Vec3;

namespace {

/// Frames of one camera the loop keeps the truth of while they wait in the
/// pairer (its own queue bound, with room to spare).
constexpr std::size_t kTruthsKept = 16;
/// The marker changes kept for truth_at: a calibration shows a handful.
constexpr std::size_t kMarkersKept = 64;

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

std::chrono::nanoseconds until(std::int64_t t_ns) {
  return std::chrono::nanoseconds(std::max<std::int64_t>(0, t_ns - common::monotonic_now_ns()));
}

}  // namespace

calibration::RigToDisplay simulated_mount(const SimulationConfig& sim) {
  calibration::RigToDisplay t = calibration::default_rig_to_display();
  const vision::Mat3 err =
      calibration::rotation_from_degrees(sim.mount_error_deg.x, sim.mount_error_deg.y, sim.mount_error_deg.z);
  t.rotation = err * t.rotation;
  t.translation_mm = err * t.translation_mm + sim.mount_error_mm;
  return t;
}

synth::HandPose simulated_pose(const calibration::RigToDisplay& mount, const std::optional<Vec3>& tip_display_mm) {
  synth::HandPose pose;
  if (!tip_display_mm) {
    pose.present = false;  // nobody there: the room alone
    return pose;
  }
  pose.tip_mm = mount.inverse(*tip_display_mm);
  pose.direction = vision::normalized(vision::transpose(mount.rotation) * Vec3{0, 1, 0});
  return pose;
}

SimulatedStereo::SimulatedStereo(const SimulationConfig& sim, double max_skew_ms, const vision::Rig& rig,
                                 std::int64_t start_ns)
    : sim_(sim),
      rig_(rig),
      mount_(simulated_mount(sim)),
      start_ns_(start_ns),
      clocks_start_ns_(common::monotonic_now_ns()),
      pairer_(std::int64_t(std::llround(max_skew_ms * 1e6))) {
  if (!sim.background.empty())  // an InputError naming the file: the cameras' supervisor reports and retries
    wall_photo_ = std::make_shared<const common::BgrImage>(formats::load_bgr_image(sim.background));
  // Webcams (simulation.camera) have controls the daemon's policy locks.
  if (const auto model = synth::parse_camera_model(sim.camera); model && *model) {
    synth::WebcamModel m = **model;
    m.seed = sim.seed;
    if (sim.fps > 0) m.fps = sim.fps;
    for (int c = 0; c < 2; ++c) controls_[std::size_t(c)] = std::make_unique<SimulatedControls>(m, c);
  }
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

std::optional<Vec3> SimulatedStereo::truth_at(std::int64_t t_ns) const {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto after = std::upper_bound(markers_.begin(), markers_.end(), t_ns,
                                        [](std::int64_t t, const auto& change) { return t < change.first; });
    if (after != markers_.begin() && std::prev(after)->second) return std::prev(after)->second;
  }
  return simulated_tip_display(sim_, double(t_ns - start_ns_) * 1e-9);
}

void SimulatedStereo::marker_shown(std::optional<Vec3> display_mm) {
  std::lock_guard<std::mutex> lock(mutex_);
  markers_.emplace_back(common::monotonic_now_ns(), display_mm);
  if (markers_.size() > kMarkersKept) markers_.erase(markers_.begin());
}

std::pair<int, std::int64_t> SimulatedStereo::next_exposure(const std::array<Clock, 2>& clocks, std::int64_t now_ns) {
  if (clocks[0].timing.fps <= 0) {
    // Free-running: the left exposes when the thread is free for it (its
    // exposure just ended), but not before its previous exposure ended (a
    // sensor exposes one frame at a time); the right its skew after the
    // left's frame.
    if (clocks[0].next <= clocks[1].next) {
      const std::int64_t exposure_ns = clocks[0].timing.exposure_ns;
      const std::int64_t earliest_ns = clocks[0].next > 0 ? clocks[0].free_running_start_ns + exposure_ns : 0;
      return {0, std::max(now_ns - exposure_ns, earliest_ns)};
    }
    return {1, clocks[1].free_running_start_ns};
  }
  std::array<std::int64_t, 2> start{};
  for (std::size_t c = 0; c < 2; ++c) start[c] = clocks[c].timing.exposure_start_ns(clocks[c].next);
  const int c = start[1] + clocks[1].timing.exposure_ns < start[0] + clocks[0].timing.exposure_ns ? 1 : 0;
  return {c, start[std::size_t(c)]};
}

std::size_t SimulatedStereo::buffers_in_use(int camera, const std::vector<Shot>& in_flight) const {
  std::size_t n = 0;
  for (const Shot& s : in_flight) n += s.camera == camera ? 1 : 0;
  std::lock_guard<std::mutex> lock(mutex_);
  return n + arrived_[std::size_t(camera)].size();
}

void SimulatedStereo::hand_over_arrived(std::vector<Shot>& in_flight, std::int64_t now_ns) {
  std::sort(in_flight.begin(), in_flight.end(),
            [](const Shot& a, const Shot& b) { return a.arrival_ns < b.arrival_ns; });
  const auto due =
      std::find_if(in_flight.begin(), in_flight.end(), [&](const Shot& s) { return s.arrival_ns > now_ns; });
  if (due == in_flight.begin()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto s = in_flight.begin(); s != due; ++s) arrived_[std::size_t(s->camera)].push_back(std::move(*s));
  }
  in_flight.erase(in_flight.begin(), due);
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t w = ::write(event_.get(), &one, sizeof one);
}

void SimulatedStereo::camera_loop() {
  synth::SynthEffects fx;
  fx.skin_rgb = sim_.skin_rgb;
  fx.light_rgb = sim_.light_rgb;
  fx.wall_photo = wall_photo_;
  fx.wall_photo_width_mm = sim_.background_width_mm;
  // The room does not change: its wall is traced once, not for every frame.
  fx.wall = std::make_shared<const std::array<common::BgrImage, 2>>(synth::render_wall(rig_, fx));

  const std::array<CameraClock, 2> timings = camera_timings(sim_, clocks_start_ns_);
  std::array<Clock, 2> clocks{Clock{timings[0], StampJitter(sim_, 0)}, Clock{timings[1], StampJitter(sim_, 1)}};
  const bool free_running = timings[0].fps <= 0;
  const std::int64_t skew_ns = timings[1].first_exposure_ns - timings[0].first_exposure_ns;
  std::vector<Shot> in_flight;  // rendered, still "in transfer"
  for (;;) {
    const std::int64_t now = common::monotonic_now_ns();
    hand_over_arrived(in_flight, now);
    const auto [c, start_ns] = next_exposure(clocks, now);
    Clock& clock = clocks[std::size_t(c)];
    std::int64_t next_event_ns = start_ns + clock.timing.exposure_ns;  // a frame can be read out once exposed
    for (const Shot& s : in_flight) next_event_ns = std::min(next_event_ns, s.arrival_ns);
    if (next_event_ns > now) {
      std::unique_lock<std::mutex> lock(mutex_);
      if (wake_.wait_for(lock, until(next_event_ns), [&] { return stop_; })) return;
      continue;
    }
    if (!free_running && !clock.catching_up && clock.timing.newest_exposed(now).value_or(0) > clock.next) {
      // Behind (the rendering took longer than a period): the frames exposed
      // meanwhile are lost, as a driver loses them; the sequences show the gap.
      catch_up(clocks, c, now);
      continue;
    }
    if (buffers_in_use(c, in_flight) >= kBuffers) {
      if (!free_running) {
        ++clock.next;  // no free buffer: the driver drops the frame (never rendered)
        clock.catching_up = false;
        continue;
      }
      // Free-running: the camera waits for the loop to take frames.
      std::unique_lock<std::mutex> lock(mutex_);
      const std::uint64_t takings = takings_;
      std::int64_t wait_until_ns = std::numeric_limits<std::int64_t>::max();
      for (const Shot& s : in_flight) wait_until_ns = std::min(wait_until_ns, s.arrival_ns);
      const auto woken = [&] { return stop_ || takings_ != takings; };
      if (wait_until_ns == std::numeric_limits<std::int64_t>::max())
        wake_.wait(lock, woken);
      else
        wake_.wait_for(lock, until(wait_until_ns), woken);
      if (stop_) return;
      continue;
    }
    const FrameTimes times = clock.timing.frame_times(start_ns);
    Shot shot = render(c, clock.next, times, fx);
    clock.timing.stamp(shot.frame, times, clock.jitter.next_ns());
    shot.arrival_ns = std::max(times.arrival_ns, common::monotonic_now_ns());
    if (free_running && c == 0) {
      clocks[0].free_running_start_ns = start_ns;
      clocks[1].free_running_start_ns = start_ns + skew_ns;
    }
    ++clock.next;
    clock.catching_up = false;
    clock.last_start_ns = start_ns;
    in_flight.push_back(std::move(shot));
  }
}

void SimulatedStereo::catch_up(std::array<Clock, 2>& clocks, int behind, std::int64_t now_ns) {
  // Skipping each camera to its own newest frame would leave them out of
  // step whenever rendering one view takes longer than the other camera's
  // next frame: no frame would ever pair.
  Clock& late = clocks[std::size_t(behind)];
  const Clock& other = clocks[std::size_t(1 - behind)];
  if (other.last_start_ns && (!late.last_start_ns || *other.last_start_ns > *late.last_start_ns)) {
    // The other camera's last frame waits for its partner: this one's nearest.
    const auto newest = late.timing.newest_exposed(now_ns);
    late.next = std::clamp(late.timing.nearest_frame(*other.last_start_ns), late.next,
                           std::max(late.next, newest.value_or(late.next)));
    late.catching_up = true;
    return;
  }
  // One camera's newest exposure is the older; both go to their frames nearest it.
  std::int64_t target_ns = std::numeric_limits<std::int64_t>::max();
  for (const Clock& clock : clocks)
    if (const auto newest = clock.timing.newest_exposed(now_ns))
      target_ns = std::min(target_ns, clock.timing.exposure_start_ns(*newest));
  for (Clock& clock : clocks) {
    const auto newest = clock.timing.newest_exposed(now_ns);
    if (!newest) continue;  // its first frame is not exposed yet: nothing to skip
    clock.next = std::clamp(clock.timing.nearest_frame(target_ns), clock.next, std::max(clock.next, *newest));
    clock.catching_up = true;
  }
}

SimulatedStereo::Shot SimulatedStereo::render(int camera, std::uint64_t sequence, const FrameTimes& times,
                                              const synth::SynthEffects& effects) {
  const std::int64_t t0_ns = common::monotonic_now_ns();
  synth::SynthEffects fx = effects;
  fx.views = {camera == 0, camera == 1};
  const auto c = std::size_t(camera);
  if (const auto& controls = controls_[c]) {
    // A webcam (simulation.camera) as its controls leave it: the sensor's
    // noise before the camera's gains and its wire; each frame its sequence number's.
    fx.webcam = std::make_shared<const synth::WebcamModel>(controls->model_for(std::int64_t(sequence)));
    fx.noise_sigma = sim_.noise_sigma;
    fx.noise_seed = std::uint32_t(2 * sequence + c + 1);
    fx.frame_index = std::int64_t(sequence);
  }
  synth::StereoFrame f = synth::render_stereo(rig_, simulated_pose(mount_, truth_at(times.exposure_mid_ns)), fx);
  if (!fx.webcam) add_sensor_noise(f.image[c].pixels, sim_.noise_sigma, std::uint32_t(2 * sequence + c + 1));
  Shot shot;
  shot.camera = camera;
  shot.frame = f.yuyv[c].pixels.empty() ? drivers::Frame::from_bgr(std::move(f.image[c]), 0, sequence, f.chroma[c])
                                        : drivers::Frame::from_yuyv(std::move(f.yuyv[c]), 0, sequence);
  shot.truth = {sequence, times.exposure_mid_ns, f.tip_px[c], double(common::monotonic_now_ns() - t0_ns) * 1e-3};
  return shot;
}

SourceEvent SimulatedStereo::poll() {
  std::uint64_t count = 0;
  [[maybe_unused]] const ssize_t r = ::read(event_.get(), &count, sizeof count);
  std::array<std::deque<Shot>, 2> taken;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::swap(taken, arrived_);
    ++takings_;
  }
  wake_.notify_all();
  for (std::size_t c = 0; c < 2; ++c)
    for (Shot& s : taken[c]) {
      waiting_[c].push_back(s.truth);
      if (waiting_[c].size() > kTruthsKept) waiting_[c].pop_front();
      if (c == 0)
        pairer_.push_left(std::move(s.frame));
      else
        pairer_.push_right(std::move(s.frame));
    }
  SourceEvent ev;
  auto pair = pairer_.pop_newest(&ev.superseded);
  if (!pair) return ev;
  ev.kind = SourceEvent::Kind::pair;
  ev.pair = std::move(*pair);
  const std::array<std::uint64_t, 2> sequence{ev.pair.left.sequence, ev.pair.right.sequence};
  for (std::size_t c = 0; c < 2; ++c) {
    std::deque<ViewTruth>& w = waiting_[c];
    const auto it = std::find_if(w.begin(), w.end(), [&](const ViewTruth& v) { return v.sequence == sequence[c]; });
    last_views_[c] = it != w.end() ? *it : ViewTruth{sequence[c], 0, std::nullopt, 0};
    // Frames before a paired one never pair any more.
    w.erase(w.begin(), it != w.end() ? std::next(it) : w.begin());
  }
  // At the tip's instant (StereoResult::tip_time_ns): the middle of the pair's.
  truth_display_mm_ =
      truth_at(last_views_[0].exposure_mid_ns + (last_views_[1].exposure_mid_ns - last_views_[0].exposure_mid_ns) / 2);
  synthesis_us_ = last_views_[0].render_us + last_views_[1].render_us;
  return ev;
}

}  // namespace lippmann::daemon
