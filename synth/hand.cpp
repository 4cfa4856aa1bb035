#include "synth/hand.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "synth/webcam.h"
#include "vision/image.h"

namespace lippmann::synth {

using namespace vision;  // the synthetic world is made of vision's types
namespace {

struct Hit {
  double t = -1;
  Vec3 normal;
  int object = -1;  // index into the scene's objects
};

struct Object {
  Capsule shape;
  Vec3 bound_centre;
  double bound_radius;
  std::array<double, 3> rgb;  // 0..255
  PixelRect screen{};         // where it can appear in the camera being rendered
};

struct WallRect {
  double x0, x1, z0, z1;
  std::array<double, 3> rgb;
};

// Where the wall's photo lies: photo pixel (col, row) has its centre at
// X = centre_x + (col - (w - 1) / 2) mm_per_px, Z = centre_z - (row - (h - 1) / 2) mm_per_px.
struct WallPhoto {
  const BgrImage* image = nullptr;
  double centre_x_mm = 0, centre_z_mm = 0, mm_per_px = 1;
};

// Mirrored repeat of a pixel-centre coordinate onto [-0.5, n - 0.5]: the
// photo and its mirror images alternate, so the wall has no seams.
double mirror_coordinate(double u, int n) {
  const double period = 2.0 * n;
  double m = std::fmod(u + 0.5, period);
  if (m < 0) m += period;
  if (m > n) m = period - m;
  return m - 0.5;
}

std::array<double, 3> photo_rgb(const WallPhoto& wp, double x_mm, double z_mm) {
  const BgrImage& img = *wp.image;
  const double u = mirror_coordinate((x_mm - wp.centre_x_mm) / wp.mm_per_px + 0.5 * (img.width - 1), img.width);
  const double v = mirror_coordinate((wp.centre_z_mm - z_mm) / wp.mm_per_px + 0.5 * (img.height - 1), img.height);
  // Bilinear between the four nearest pixel centres (edge pixels repeat out to the half pixel).
  const double uc = std::clamp(u, 0.0, double(img.width - 1)), vc = std::clamp(v, 0.0, double(img.height - 1));
  const int x0 = std::min(int(uc), img.width - 1), y0 = std::min(int(vc), img.height - 1);
  const int x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
  const double fx = uc - x0, fy = vc - y0;
  const std::uint8_t *a = img.at(x0, y0), *b = img.at(x1, y0), *c = img.at(x0, y1), *d = img.at(x1, y1);
  std::array<double, 3> rgb;
  for (int k = 0; k < 3; ++k) {  // BGR in the image
    const int i = 2 - k;
    rgb[std::size_t(k)] = (1 - fy) * ((1 - fx) * a[i] + fx * b[i]) + fy * ((1 - fx) * c[i] + fx * d[i]);
  }
  return rgb;
}

WallPhoto wall_photo(const Rig& rig, const SynthEffects& fx) {
  WallPhoto wp;
  if (!fx.wall_photo || fx.wall_photo->width <= 0 || fx.wall_photo->height <= 0) return wp;
  wp.image = fx.wall_photo.get();
  const Vec3 mid = 0.5 * (camera_pose(rig, 0).center_mm + camera_pose(rig, 1).center_mm);
  wp.centre_x_mm = mid.x;
  wp.centre_z_mm = mid.z;
  wp.mm_per_px = (fx.wall_photo_width_mm > 0 ? fx.wall_photo_width_mm : 2000.0) / fx.wall_photo->width;
  return wp;
}

struct Scene {
  std::vector<Object> objects;
  std::vector<WallRect> rects;
  double wall_y;
  std::array<double, 3> wall_rgb;
  WallPhoto photo;
  Vec3 light_dir;
  std::array<double, 3> gain;  // light level * colour
};

// Ray (unit direction) against a capsule; t > 0 of the first hit or -1.
double capsule_hit(Vec3 ro, Vec3 rd, const Capsule& c) {
  const Vec3 ba = c.b_mm - c.a_mm, oa = ro - c.a_mm;
  const double baba = dot(ba, ba), bard = dot(ba, rd), baoa = dot(ba, oa);
  const double rdoa = dot(rd, oa), oaoa = dot(oa, oa), rr = c.radius_mm * c.radius_mm;
  if (baba > 1e-12) {
    const double a = baba - bard * bard;
    const double b = baba * rdoa - baoa * bard;
    const double cc = baba * oaoa - baoa * baoa - rr * baba;
    const double h = b * b - a * cc;
    if (h < 0) return -1;
    if (a > 1e-12) {
      const double t = (-b - std::sqrt(h)) / a;
      const double y = baoa + t * bard;
      if (y > 0 && y < baba) return t > 0 ? t : -1;
      const Vec3 oc = y <= 0 ? oa : ro - c.b_mm;
      const double b2 = dot(rd, oc), c2 = dot(oc, oc) - rr, h2 = b2 * b2 - c2;
      if (h2 > 0) {
        const double t2 = -b2 - std::sqrt(h2);
        return t2 > 0 ? t2 : -1;
      }
      return -1;
    }
  }
  // Degenerate (a sphere, or a ray along the axis): the nearer cap.
  double best = -1;
  for (const Vec3 centre : {c.a_mm, c.b_mm}) {
    const Vec3 oc = ro - centre;
    const double b2 = dot(rd, oc), c2 = dot(oc, oc) - rr, h2 = b2 * b2 - c2;
    if (h2 > 0) {
      const double t2 = -b2 - std::sqrt(h2);
      if (t2 > 0 && (best < 0 || t2 < best)) best = t2;
    }
  }
  return best;
}

Vec3 capsule_normal(Vec3 p, const Capsule& c) {
  const Vec3 ba = c.b_mm - c.a_mm;
  const double baba = dot(ba, ba);
  const double h = baba > 0 ? std::clamp(dot(p - c.a_mm, ba) / baba, 0.0, 1.0) : 0.0;
  return normalized(p - (c.a_mm + h * ba));
}

std::array<double, 3> trace(const Scene& s, Vec3 ro, Vec3 rd, int px, int py) {
  Hit best;
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const Object& o = s.objects[i];
    if (px < o.screen.x0 || px >= o.screen.x1 || py < o.screen.y0 || py >= o.screen.y1) continue;
    // Cheap rejection with the bounding sphere before the capsule test.
    const Vec3 oc = o.bound_centre - ro;
    const double along = dot(oc, rd);
    if (dot(oc, oc) - along * along > o.bound_radius * o.bound_radius) continue;
    const double t = capsule_hit(ro, rd, o.shape);
    if (t > 0 && (best.t < 0 || t < best.t)) {
      best.t = t;
      best.object = int(i);
    }
  }
  std::array<double, 3> rgb;
  if (best.object >= 0) {
    const Object& o = s.objects[std::size_t(best.object)];
    const Vec3 n = capsule_normal(ro + best.t * rd, o.shape);
    const double shade = 0.55 + 0.45 * std::max(0.0, dot(n, s.light_dir));
    for (int k = 0; k < 3; ++k) rgb[std::size_t(k)] = o.rgb[std::size_t(k)] * shade;
  } else {
    rgb = s.wall_rgb;
    if (rd.y > 1e-9) {
      const double t = (s.wall_y - ro.y) / rd.y;
      const Vec3 p = ro + t * rd;
      if (s.photo.image) rgb = photo_rgb(s.photo, p.x, p.z);
      for (const WallRect& r : s.rects)
        if (p.x >= r.x0 && p.x <= r.x1 && p.z >= r.z0 && p.z <= r.z1) rgb = r.rgb;
    }
  }
  for (int k = 0; k < 3; ++k) rgb[std::size_t(k)] *= s.gain[std::size_t(k)];
  return rgb;
}

bool is_skin_rgb(const std::array<double, 3>& c, int margin) {
  const int r = int(c[0]), g = int(c[1]), b = int(c[2]);
  const int cb = chroma_cb(r, g, b), cr = chroma_cr(r, g, b);
  return cb >= 77 - margin && cb <= 127 + margin && cr >= 133 - margin && cr <= 173 + margin;
}

// Screen rectangle (with margin) covering the objects in one camera; the whole
// image when some object reaches behind the camera.
PixelRect foreground_rect(const CameraPose& pose, const std::vector<Object>& objects, int w, int h) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Object& o : objects) {
    for (const Vec3 end : {o.shape.a_mm, o.shape.b_mm}) {
      const Vec3 q = pose.world_to_camera * (end - pose.center_mm);
      if (q.z <= o.shape.radius_mm + 1) return {0, 0, w, h};
      const auto px = project(pose, end);
      if (!px) return {0, 0, w, h};
      const double r = 1.6 * o.shape.radius_mm * pose.intrinsics.fx_px / (q.z - o.shape.radius_mm) + 3;
      x0 = std::min(x0, px->x - r);
      x1 = std::max(x1, px->x + r);
      y0 = std::min(y0, px->y - r);
      y1 = std::max(y1, px->y + r);
    }
  }
  if (objects.empty()) return {};
  auto clampi = [](double v, int hi) { return int(std::clamp(v, 0.0, double(hi))); };
  return {clampi(std::floor(x0), w), clampi(std::floor(y0), h), clampi(std::ceil(x1) + 1, w),
          clampi(std::ceil(y1) + 1, h)};
}

/// A box blur of length_px along dir (unit) of the float image src (w x h x 3)
/// over the rows and columns [x0, x1) x [y0, y1), bilinear taps clamped to the image.
void blur_along(const std::vector<float>& src, int w, int h, double length_px, Vec2 dir, int x0, int x1, int y0, int y1,
                std::vector<float>& out) {
  const int taps = std::max(2, int(std::ceil(length_px)) + 1);
  out = src;
  auto at = [&](int xx, int yy, int c) {
    return double(src[(std::size_t(std::min(yy, h - 1)) * std::size_t(w) + std::size_t(std::min(xx, w - 1))) * 3 +
                      std::size_t(c)]);
  };
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      double acc[3] = {0, 0, 0};
      for (int k = 0; k < taps; ++k) {
        const double s = (double(k) / double(taps - 1) - 0.5) * length_px;
        const double sx = std::clamp(x + s * dir.x, 0.0, double(w - 1));
        const double sy = std::clamp(y + s * dir.y, 0.0, double(h - 1));
        const int ix = std::min(int(sx), std::max(0, w - 2));
        const int iy = std::min(int(sy), std::max(0, h - 2));
        const double fx = sx - ix, fy = sy - iy;
        for (int c = 0; c < 3; ++c)
          acc[c] += (1 - fy) * ((1 - fx) * at(ix, iy, c) + fx * at(ix + 1, iy, c)) +
                    fy * ((1 - fx) * at(ix, iy + 1, c) + fx * at(ix + 1, iy + 1, c));
      }
      for (int c = 0; c < 3; ++c)
        out[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c)] = float(acc[c] / taps);
    }
}

/// The whole image blurred along dir (a camera that moves).
void motion_blur(BgrImage& img, double length_px, Vec2 dir) {
  const double n = norm(dir);
  if (!(n > 0) || !(length_px > 0)) return;
  std::vector<float> src(img.pixels.begin(), img.pixels.end()), out;
  blur_along(src, img.width, img.height, length_px, (1.0 / n) * dir, 0, img.width, 0, img.height, out);
  for (std::size_t i = 0; i < out.size(); ++i) img.pixels[i] = std::uint8_t(std::lround(out[i]));
}

/// Only what moves blurred (a fixed camera): the wall plus the blurred
/// difference to it, computed where the difference is (grown by the blur).
void blur_moving(BgrImage& img, const BgrImage& wall, double length_px, Vec2 dir) {
  const double n = norm(dir);
  if (!(n > 0) || !(length_px > 0) || wall.width != img.width || wall.height != img.height) return;
  const int w = img.width, h = img.height;
  std::vector<float> diff(img.pixels.size());
  int x0 = w, x1 = 0, y0 = h, y1 = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const std::size_t i = (std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c);
        diff[i] = float(int(img.pixels[i]) - int(wall.pixels[i]));
        if (diff[i] != 0) {
          x0 = std::min(x0, x);
          x1 = std::max(x1, x + 1);
          y0 = std::min(y0, y);
          y1 = std::max(y1, y + 1);
        }
      }
  if (x0 >= x1) return;
  const int grow = int(std::ceil(length_px / 2)) + 1;
  x0 = std::max(0, x0 - grow);
  x1 = std::min(w, x1 + grow);
  y0 = std::max(0, y0 - grow);
  y1 = std::min(h, y1 + grow);
  std::vector<float> out;
  blur_along(diff, w, h, length_px, (1.0 / n) * dir, x0, x1, y0, y1, out);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < 3; ++c) {
        const std::size_t i = (std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c);
        img.pixels[i] = std::uint8_t(std::clamp(std::lround(double(wall.pixels[i]) + double(out[i])), 0L, 255L));
      }
}

}  // namespace

std::vector<Capsule> hand_capsules(const HandPose& pose) {
  const Vec3 d = normalized(pose.direction);
  Vec3 n = pose.palm_facing - dot(pose.palm_facing, d) * d;
  if (norm(n) < 1e-6) n = std::abs(d.z) < 0.9 ? Vec3{0, 0, 1} - d.z * d : Vec3{1, 0, 0} - d.x * d;
  n = normalized(n);
  const Vec3 side = normalized(cross(d, n));
  const double r = pose.finger_radius_mm, s = r / 8.0;  // everything scales with the finger
  std::vector<Capsule> caps;
  const Vec3 tip_centre = pose.tip_mm - r * d;
  const Vec3 knuckle = tip_centre - 72 * s * d;
  caps.push_back({knuckle, tip_centre, r});  // index finger
  for (int i = 0; i < 4; ++i) {
    const Vec3 k = knuckle - (20.0 * s * i) * side;
    caps.push_back({k - 8 * s * d, k - 80 * s * d, 12 * s});  // palm, one strip per finger
    if (i > 0) {                                              // curled middle, ring and little fingers
      const Vec3 m1 = k + 16 * s * d + 14 * s * n;
      const Vec3 m2 = m1 - 14 * s * d + 10 * s * n;
      caps.push_back({k, m1, 8.5 * s});
      caps.push_back({m1, m2, 8 * s});
    }
  }
  const Vec3 thumb_base = knuckle - 50 * s * d + 6 * s * side + 6 * s * n;
  const Vec3 thumb_dir =
      pose.thumb_out ? normalized(0.75 * d + 0.55 * side + 0.35 * n) : normalized(0.8 * d - 0.3 * side + 0.5 * n);
  caps.push_back({thumb_base, thumb_base + 42 * s * thumb_dir, 9.5 * s});
  const Vec3 wrist = knuckle - 30 * s * side - 88 * s * d;
  if (pose.arm) {
    Vec3 a = pose.arm_direction;
    a = norm(a) > 0 ? normalized(a) : -1.0 * d;
    caps.push_back({wrist + 10 * s * d, wrist + pose.arm_length_mm * a, 27 * s});
  } else {
    caps.push_back({wrist + 8 * s * d, wrist - 12 * s * d, 24 * s});
  }
  return caps;
}

std::vector<Capsule> person_capsules(const WalkingPerson& p) {
  const double x = p.x_mm, y = p.depth_mm;
  // About 1.75 m tall with the cameras at chest height: the head at the top
  // of the view, the torso filling its middle at 1.35 m.
  return {
      {{x, y, 450}, {x, y, 450}, 100},              // head
      {{x, y, 320}, {x, y, 380}, 55},               // neck
      {{x, y, -450}, {x, y, 180}, 170},             // torso
      {{x - 205, y, 180}, {x - 225, y, -500}, 45},  // arms, hanging (touching the torso)
      {{x + 205, y, 180}, {x + 225, y, -500}, 45},
  };
}

std::array<double, 3> wall_rgb_at(const Rig& rig, const SynthEffects& fx, double x_mm, double z_mm) {
  const WallPhoto wp = wall_photo(rig, fx);
  if (wp.image) return photo_rgb(wp, x_mm, z_mm);
  return {double(fx.background_rgb[0]), double(fx.background_rgb[1]), double(fx.background_rgb[2])};
}

std::array<BgrImage, 2> render_wall(const Rig& rig, const SynthEffects& effects) {
  SynthEffects fx = effects;
  fx.person.reset();
  fx.distractors = 0;  // drawn after the clutter: the wall's layout stays the same
  fx.noise_sigma = 0;
  fx.motion_blur_px = 0;
  fx.views = {true, true};
  fx.wall.reset();
  fx.webcam.reset();  // the wall as the scene gives it, before any camera
  HandPose nobody;
  nobody.present = false;
  return render_stereo(rig, nobody, fx).image;
}

bool hand_inside_images(const Rig& rig, const HandPose& pose, double margin_px) {
  std::vector<Capsule> caps = hand_capsules(pose);
  if (pose.arm) caps.pop_back();
  for (int c = 0; c < 2; ++c) {
    const CameraPose cp = camera_pose(rig, c);
    for (const Capsule& cap : caps)
      for (const Vec3 end : {cap.a_mm, cap.b_mm}) {
        const Vec3 q = cp.world_to_camera * (end - cp.center_mm);
        const auto px = project(cp, end);
        if (!px || q.z <= cap.radius_mm) return false;
        const double r = cap.radius_mm * cp.intrinsics.fx_px / q.z + margin_px;
        if (px->x - r < 0 || px->y - r < 0 || px->x + r > rig.width_px - 1 || px->y + r > rig.height_px - 1)
          return false;
      }
  }
  return true;
}

StereoFrame render_stereo(const Rig& rig_in, const HandPose& pose, const SynthEffects& fx,
                          const common::ParallelFor& pf) {
  StereoFrame out;
  const bool distorted = std::any_of(fx.distortion.begin(), fx.distortion.end(), [](double v) { return v != 0; });
  out.rig = rig_in;
  if (distorted) {
    if (rig_in.model == Rig::Model::convergent) {
      out.rig = to_calibrated(rig_in, fx.distortion);
    } else {
      for (auto& cam : out.rig.camera) cam.distortion = fx.distortion;
    }
  }
  const Rig& rig = out.rig;
  out.tip_mm = pose.tip_mm;
  out.hand = pose.present;

  Scene scene;
  scene.wall_y = fx.wall_depth_mm;
  scene.photo = wall_photo(rig, fx);
  for (int k = 0; k < 3; ++k) {
    scene.wall_rgb[std::size_t(k)] = fx.background_rgb[std::size_t(k)];
    scene.gain[std::size_t(k)] = fx.light_level * fx.light_rgb[std::size_t(k)];
  }
  scene.light_dir = normalized(Vec3{-0.3, -1.0, 0.6});
  const std::array<double, 3> skin{double(fx.skin_rgb[0]), double(fx.skin_rgb[1]), double(fx.skin_rgb[2])};
  if (pose.present)
    for (const Capsule& c : hand_capsules(pose)) {
      const Vec3 mid = 0.5 * (c.a_mm + c.b_mm);
      scene.objects.push_back({c, mid, 0.5 * norm(c.b_mm - c.a_mm) + c.radius_mm, skin});
    }
  const std::size_t hand_objects = scene.objects.size();

  std::mt19937 layout(fx.layout_seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(layout); };
  for (int i = 0; i < fx.clutter_rects; ++i) {
    std::array<double, 3> rgb;
    // Clutter is not skin as the camera sees it (after the light's gain), with
    // a margin: skin-coloured things are the distractors' job.
    do {
      rgb = {uni(0, 255), uni(0, 255), uni(0, 255)};
    } while (is_skin_rgb({std::min(255.0, rgb[0] * scene.gain[0]), std::min(255.0, rgb[1] * scene.gain[1]),
                          std::min(255.0, rgb[2] * scene.gain[2])},
                         12) ||
             is_skin_rgb(rgb, 12));
    const double cx = uni(-1400, 1500), cz = uni(-1100, 1100), w = uni(60, 500), h = uni(60, 500);
    scene.rects.push_back({cx - w / 2, cx + w / 2, cz - h / 2, cz + h / 2, rgb});
  }
  if (fx.distractors > 0) {
    // Skin-coloured balls in the background, kept off the hand in both views
    // so that they are separate components (a merged blob is another problem).
    std::array<PixelRect, 2> hand_rect;
    std::vector<Object> hand(scene.objects.begin(), scene.objects.end());
    if (pose.arm && !hand.empty()) hand.pop_back();
    for (int c = 0; c < 2; ++c)
      hand_rect[std::size_t(c)] = foreground_rect(camera_pose(rig, c), hand, rig.width_px, rig.height_px);
    for (int i = 0, tries = 0; i < fx.distractors && tries < 200; ++tries) {
      const double radius = uni(22, 38);
      const Vec3 centre{uni(-350, 450), uni(700, 1200), uni(-300, 300)};
      const Object o{{centre, centre, radius},
                     centre,
                     radius,
                     {skin[0] * uni(0.85, 1.05), skin[1] * uni(0.85, 1.0), skin[2] * uni(0.85, 1.0)}};
      bool ok = is_skin_rgb(o.rgb, 0) && is_skin_rgb({o.rgb[0] * 0.55, o.rgb[1] * 0.55, o.rgb[2] * 0.55}, 0);
      for (int c = 0; c < 2 && ok; ++c) {
        const PixelRect r = foreground_rect(camera_pose(rig, c), {o}, rig.width_px, rig.height_px);
        const PixelRect& hr = hand_rect[std::size_t(c)];
        const bool overlap = !(r.x1 < hr.x0 || hr.x1 < r.x0 || r.y1 < hr.y0 || hr.y1 < r.y0);
        const bool inside = r.x0 > 0 && r.y0 > 0 && r.x1 < rig.width_px && r.y1 < rig.height_px;
        ok = !overlap && inside;
      }
      if (!ok) continue;
      scene.objects.push_back(o);
      ++i;
    }
  }
  (void)hand_objects;
  if (fx.person) {
    // Added after the distractors, which keep clear of the hand only: the
    // person may pass behind it (one merged blob is the case it is there for).
    const std::array<double, 3> rgb{double(fx.person->skin_rgb[0]), double(fx.person->skin_rgb[1]),
                                    double(fx.person->skin_rgb[2])};
    for (const Capsule& c : person_capsules(*fx.person)) {
      const Vec3 mid = 0.5 * (c.a_mm + c.b_mm);
      scene.objects.push_back({c, mid, 0.5 * norm(c.b_mm - c.a_mm) + c.radius_mm, rgb});
    }
  }

  const int w = rig.width_px, h = rig.height_px, ss = std::max(1, fx.supersample);
  std::shared_ptr<const std::array<BgrImage, 2>> own_wall;  // the blur's wall when none is cached
  for (int c = 0; c < 2; ++c) {
    const CameraPose cam = camera_pose(rig, c);
    if (pose.present) out.tip_px[std::size_t(c)] = project(cam, pose.tip_mm);
    if (!fx.views[std::size_t(c)]) continue;
    const PixelRect fg = foreground_rect(cam, scene.objects, w, h);
    for (Object& o : scene.objects) o.screen = foreground_rect(cam, {o}, w, h);
    BgrImage& img = out.image[std::size_t(c)];
    // Outside the foreground rectangle no object can be hit: a pixel there
    // is the wall's, traced with one ray, which is what the cached wall holds.
    const BgrImage* wall = fx.wall ? &(*fx.wall)[std::size_t(c)] : nullptr;
    if (wall && (wall->width != w || wall->height != h))
      throw std::invalid_argument("render_stereo: the cached wall is " + std::to_string(wall->width) + "x" +
                                  std::to_string(wall->height) + " pixels, the rig's images " + std::to_string(w) +
                                  "x" + std::to_string(h));
    img = wall ? *wall : BgrImage(w, h);
    const int x_begin = wall ? fg.x0 : 0, x_end = wall ? fg.x1 : w;
    const int y_begin = wall ? fg.y0 : 0, y_end = wall ? fg.y1 : h;
    // Without distortion a pixel's ray direction is affine in (col, row).
    const Mat3 cam_to_rig = transpose(cam.world_to_camera);
    const CameraIntrinsics& k = cam.intrinsics;
    const Vec3 dir_col = (1.0 / k.fx_px) * Vec3{cam_to_rig(0, 0), cam_to_rig(1, 0), cam_to_rig(2, 0)};
    const Vec3 dir_row = (1.0 / k.fy_px) * Vec3{cam_to_rig(0, 1), cam_to_rig(1, 1), cam_to_rig(2, 1)};
    const Vec3 dir_0 =
        Vec3{cam_to_rig(0, 2), cam_to_rig(1, 2), cam_to_rig(2, 2)} - k.cx_px * dir_col - k.cy_px * dir_row;
    common::run_parallel(pf, std::max(0, y_end - y_begin), [&](int row_begin, int row_end) {
      for (int y = y_begin + row_begin; y < y_begin + row_end; ++y)
        for (int x = x_begin; x < x_end; ++x) {
          // Several rays only where some object can be (its screen rectangle).
          bool fine = false;
          if (x >= fg.x0 && x < fg.x1 && y >= fg.y0 && y < fg.y1)
            for (const Object& o : scene.objects)
              fine = fine || (x >= o.screen.x0 && x < o.screen.x1 && y >= o.screen.y0 && y < o.screen.y1);
          const int n = fine ? ss : 1;
          double acc[3] = {0, 0, 0};
          for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
              const Vec2 px{x + (i + 0.5) / n - 0.5, y + (j + 0.5) / n - 0.5};
              std::array<double, 3> rgb = scene.wall_rgb;
              if (!distorted) {
                rgb = trace(scene, cam.center_mm, normalized(dir_0 + px.x * dir_col + px.y * dir_row), x, y);
              } else if (const auto ray = pixel_ray(cam, px)) {
                rgb = trace(scene, ray->origin_mm, normalized(ray->direction), x, y);
              }
              for (int c3 = 0; c3 < 3; ++c3) acc[c3] += rgb[std::size_t(c3)];
            }
          std::uint8_t* p = img.at(x, y);
          for (int c3 = 0; c3 < 3; ++c3)  // BGR order
            p[2 - c3] = std::uint8_t(std::clamp(std::lround(acc[c3] / (n * n)), 0L, 255L));
        }
    });
    if (fx.webcam) {
      // A fixed camera: what moves is blurred, the wall stays sharp.
      const double blur = webcam_frame(*fx.webcam, c, fx.frame_index).blur_px;
      if (blur > 0 && !scene.objects.empty()) {
        if (!wall && !own_wall) own_wall = std::make_shared<const std::array<BgrImage, 2>>(render_wall(rig, fx));
        blur_moving(img, wall ? *wall : (*own_wall)[std::size_t(c)], blur, fx.motion_dir);
      }
    } else if (fx.motion_blur_px > 0) {
      motion_blur(img, fx.motion_blur_px, fx.motion_dir);
    }
    if (fx.noise_sigma > 0) {
      std::mt19937 rng(fx.noise_seed * 2654435761u + std::uint32_t(c) * 40503u + 17u);
      std::normal_distribution<double> noise(0.0, fx.noise_sigma);
      for (std::uint8_t& v : img.pixels) v = std::uint8_t(std::clamp(int(v + noise(rng) + 256.5) - 256, 0, 255));
    }
    if (fx.webcam) {
      const WebcamWire wire = apply_webcam(*fx.webcam, c, fx.frame_index, img);
      if (wire == WebcamWire::yuyv) {
        out.yuyv[std::size_t(c)] = vision::bgr_to_yuyv(img.view());
        out.chroma[std::size_t(c)] = common::ChromaFidelity::half_width;
      } else if (wire == WebcamWire::mjpeg) {
        out.chroma[std::size_t(c)] = common::ChromaFidelity::lossy;
      }
    }
  }
  return out;
}

}  // namespace lippmann::synth
