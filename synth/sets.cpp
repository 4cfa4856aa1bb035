#include "synth/sets.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace lippmann::synth {

using namespace vision;  // the synthetic world is made of vision's types

std::optional<SynthSet> parse_synth_set(const std::string& n) {
  if (n == "easy") return SynthSet::easy;
  if (n == "arm") return SynthSet::arm;
  if (n == "hard") return SynthSet::hard;
  return std::nullopt;
}

std::string to_string(SynthSet s) {
  switch (s) {
    case SynthSet::easy:
      return "easy";
    case SynthSet::arm:
      return "arm";
    case SynthSet::hard:
      return "hard";
  }
  return "easy";
}

std::optional<SynthPath> parse_synth_path(const std::string& n) {
  if (n == "random") return SynthPath::random;
  if (n == "sweep") return SynthPath::sweep;
  if (n == "circle") return SynthPath::circle;
  return std::nullopt;
}

std::vector<SynthSample> synth_sequence(const Rig& rig, SynthSet set, SynthPath path, int frames, std::uint32_t seed) {
  std::mt19937 rng(seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const double mid_x = rig.model == Rig::Model::convergent ? rig.baseline_mm / 2 : 0.5 * norm(rig.translation_mm);
  const std::array<std::array<std::uint8_t, 3>, 3> tones{{{224, 172, 140}, {198, 134, 96}, {141, 85, 57}}};
  std::vector<SynthSample> out;
  for (int f = 0; f < frames; ++f) {
    SynthSample s;
    const double phase = frames > 1 ? double(f) / double(frames - 1) : 0.0;
    for (int attempt = 0; attempt < 200; ++attempt) {
      HandPose p;
      double az, tilt;
      if (path == SynthPath::random || attempt > 0) {
        p.tip_mm = {mid_x + uni(-70, 70), uni(330, 560), uni(-10, 70)};
        az = deg_to_rad(uni(-40, 40));
        tilt = deg_to_rad(uni(-25, 15));
      } else if (path == SynthPath::sweep) {
        p.tip_mm = {mid_x - 60 + 120 * phase, 450, 30 + 25 * std::sin(2 * kPi * 2 * phase)};
        az = deg_to_rad(-25 + 50 * phase);
        tilt = deg_to_rad(-10);
      } else {
        const double a = 2 * kPi * phase;
        p.tip_mm = {mid_x + 45 * std::cos(a), 450 + 40 * std::sin(a), 30 + 30 * std::sin(a)};
        az = deg_to_rad(20 * std::cos(a));
        tilt = deg_to_rad(-10 + 10 * std::sin(a));
      }
      // Pointing up in the image plane, turned by az toward +-X and tilted by
      // tilt toward the cameras (negative) or away (positive).
      p.direction = {std::sin(az) * std::cos(tilt), std::sin(tilt), std::cos(az) * std::cos(tilt)};
      p.finger_radius_mm = set == SynthSet::easy ? 8.0 : uni(7.0, 9.0);
      p.thumb_out = set != SynthSet::easy || (f % 2) == 0;
      if (set != SynthSet::easy) {
        p.arm = true;
        // Toward the user's elbow: down and away from the cameras.
        p.arm_direction = normalized(-1.0 * p.direction + Vec3{uni(-0.2, 0.2), 0.6, -0.5});
      }
      if (hand_inside_images(rig, p, 4)) {
        s.pose = p;
        break;
      }
      s.pose = p;
    }
    SynthEffects& e = s.effects;
    e.noise_seed = seed * 7919u + std::uint32_t(f);
    e.layout_seed = seed;  // one static background per sequence
    if (set == SynthSet::hard) {
      e.skin_rgb = tones[std::size_t(f % 3)];
      e.noise_sigma = 4;
      e.light_level = 0.8;
      e.light_rgb = {1.0, 0.94, 0.86};
      e.clutter_rects = 30;
      e.distractors = 2;
    }
    out.push_back(s);
  }
  return out;
}

std::vector<SynthSample> synth_sequence(const Rig& rig, SynthSet set, SynthPath path, int frames, std::uint32_t seed,
                                        const RoomOptions& room) {
  frames = std::max(frames, 0);
  const int hand_free = room.no_hand ? frames : std::clamp(room.hand_free_frames, 0, frames);
  // The hand frames' path and noise are those of a sequence as long as they
  // are; with no hand frame at all, one is drawn only for its effects.
  std::vector<SynthSample> hands = synth_sequence(rig, set, path, std::max(1, frames - hand_free), seed);
  std::vector<SynthSample> out;
  out.reserve(std::size_t(frames));
  for (int f = 0; f < hand_free; ++f) {
    SynthSample s = hands.front();
    s.pose.present = false;
    // Noise seeds after the hand frames' (seed * 7919 + 0 .. n - 1): none repeats.
    s.effects.noise_seed = seed * 7919u + std::uint32_t(frames + f);
    out.push_back(s);
  }
  for (int f = hand_free; f < frames; ++f) out.push_back(hands[std::size_t(f - hand_free)]);
  for (int f = 0; f < frames; ++f) {
    SynthEffects& e = out[std::size_t(f)].effects;
    e.wall_photo = room.wall_photo;
    e.wall_photo_width_mm = room.wall_photo_width_mm;
    if (room.wall_rgb) e.background_rgb = *room.wall_rgb;
    if (room.noise_sigma) e.noise_sigma = *room.noise_sigma;
    if (room.camera) {
      e.webcam = room.camera;
      e.frame_index = f;
      // The blur's direction: the tip's motion in the left image over the
      // neighbouring frames (a still or lone hand: along the rows).
      const SynthSample& a = out[std::size_t(std::max(0, f - 1))];
      const SynthSample& b = out[std::size_t(std::min(frames - 1, f + 1))];
      if (a.pose.present && b.pose.present) {
        const auto pa = vision::project(rig, 0, a.pose.tip_mm), pb = vision::project(rig, 0, b.pose.tip_mm);
        if (pa && pb && norm(*pb - *pa) > 1e-6) e.motion_dir = *pb - *pa;
      }
    }
    if (room.person) {
      WalkingPerson p;
      const double phase = frames > 1 ? double(f) / double(frames - 1) : 0.5;
      p.x_mm = -900 + 1900 * phase;
      p.depth_mm = e.wall_depth_mm - 150;
      e.person = p;
    }
  }
  return out;
}

}  // namespace lippmann::synth
