#include "synth/chessboard.h"

#include <algorithm>
#include <cmath>

namespace lippmann::synth {

using namespace vision;  // the synthetic world is made of vision's types

BgrImage render_chessboard(const Rig& rig, int camera, const BoardPose& pose, int inner_cols, int inner_rows,
                           double square_mm, int supersample) {
  const CameraPose cam = camera_pose(rig, camera);
  const Vec3 normal = cross(pose.axis_u, pose.axis_v);
  const double total_u = (inner_cols + 3) * square_mm, total_v = (inner_rows + 3) * square_mm;
  const int n = std::max(1, supersample);
  BgrImage img(rig.width_px, rig.height_px);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      double acc = 0;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          double v = 90;  // the room behind the board
          const auto ray = pixel_ray(cam, {x + (i + 0.5) / n - 0.5, y + (j + 0.5) / n - 0.5});
          if (ray) {
            const double den = dot(ray->direction, normal);
            if (std::abs(den) > 1e-12) {
              const double t = dot(pose.origin_mm - ray->origin_mm, normal) / den;
              if (t > 0) {
                const Vec3 p = ray->origin_mm + t * ray->direction - pose.origin_mm;
                const double u = dot(p, pose.axis_u), w = dot(p, pose.axis_v);
                if (u >= 0 && w >= 0 && u <= total_u && w <= total_v) {
                  v = 235;  // white margin
                  const int su = int(std::floor(u / square_mm)) - 1, sv = int(std::floor(w / square_mm)) - 1;
                  if (su >= 0 && sv >= 0 && su <= inner_cols && sv <= inner_rows && ((su + sv) % 2 == 0)) v = 20;
                }
              }
            }
          }
          acc += v;
        }
      const auto g = std::uint8_t(std::lround(acc / (n * n)));
      std::uint8_t* p = img.at(x, y);
      p[0] = p[1] = p[2] = g;
    }
  return img;
}

}  // namespace lippmann::synth
