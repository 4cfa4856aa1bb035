#include "synth/scene_art.h"

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

namespace lippmann::synth {
namespace {

using Canvas = cv::Mat;  // CV_8UC4, RGBA

Canvas canvas(int w, int h, const cv::Scalar& rgba = {0, 0, 0, 0}) {
  return {h, w, CV_8UC4, rgba};
}

std::shared_ptr<const render::ImageRGBA8> to_image(const Canvas& c) {
  auto img = std::make_shared<render::ImageRGBA8>(c.cols, c.rows);
  for (int r = 0; r < c.rows; ++r) std::memcpy(img->row(r), c.ptr(r), std::size_t(c.cols) * 4);
  return img;
}

void poly(Canvas& c, std::vector<cv::Point> pts, const cv::Scalar& rgba) {
  cv::fillPoly(c, std::vector<std::vector<cv::Point>>{std::move(pts)}, rgba, cv::LINE_AA);
}

render::Layer layer(std::string name, const Canvas& c, double z, double w_mm, double cx = 0, double cy = 0,
                    bool interactive = false) {
  render::Layer l;
  l.name = std::move(name);
  l.image = to_image(c);
  l.depth_mm = z;
  l.width_mm = w_mm;
  l.height_mm = w_mm * c.rows / double(c.cols);
  l.center_x_mm = cx;
  l.center_y_mm = cy;
  l.interactive = interactive;
  return l;
}

Canvas draw_boat() {
  Canvas c = canvas(240, 160);
  poly(c, {{10, 112}, {230, 112}, {196, 150}, {44, 150}}, {150, 40, 30, 255});  // hull
  cv::rectangle(c, {10, 106}, {230, 114}, {235, 200, 60, 255}, cv::FILLED);     // gunwale
  cv::line(c, {118, 10}, {118, 108}, {70, 45, 25, 255}, 6, cv::LINE_AA);        // mast
  poly(c, {{124, 14}, {124, 100}, {210, 100}}, {250, 250, 245, 255});           // mainsail
  poly(c, {{112, 26}, {112, 100}, {42, 100}}, {230, 80, 70, 255});              // jib
  poly(c, {{118, 4}, {150, 12}, {118, 20}}, {40, 90, 200, 255});                // flag
  for (int i = 0; i < 4; ++i) cv::circle(c, {70 + 34 * i, 130}, 6, {250, 240, 200, 255}, cv::FILLED);
  return c;
}

Canvas draw_beach() {
  const int w = 516, h = 396;  // 0.333 mm per texel over 172 x 132 mm
  Canvas c = canvas(w, h, {0, 0, 0, 255});
  for (int r = 0; r < h; ++r) {
    cv::Scalar col;
    if (r < 170) {  // sky: light at the horizon
      const double t = r / 170.0;
      col = {60 + 110 * t, 130 + 90 * t, 235, 255};
    } else if (r < 270) {  // sea: darker far out
      const double t = (r - 170) / 100.0;
      col = {20, 90 + 60 * t, 170 + 40 * t, 255};
    } else {  // sand
      col = {235, 205, 140, 255};
    }
    cv::line(c, {0, r}, {w - 1, r}, col);
  }
  cv::circle(c, {400, 70}, 34, {255, 230, 90, 255}, cv::FILLED, cv::LINE_AA);  // sun
  for (int k = 0; k < 6; ++k) {                                                // waves
    std::vector<cv::Point> pts;
    const int y0 = 185 + 15 * k;
    for (int x = 0; x < w; x += 4) pts.emplace_back(x, y0 + int(std::lround(4 * std::sin(x * 0.05 + k))));
    cv::polylines(c, pts, false, {200, 235, 250, 255}, 2, cv::LINE_AA);
  }
  cv::RNG rng(1908);  // pebbles: deterministic texture on the sand
  for (int k = 0; k < 260; ++k) {
    // One draw per statement: the order of a call's arguments is unspecified,
    // and GCC evaluates them right to left on x86-64 but left to right on
    // aarch64 (the pebbles moved on arm64). The order is x86-64's, the one the
    // shipped scenes and the golden images were made with.
    const int py = rng.uniform(278, h);
    const int px = rng.uniform(0, w);
    const cv::Point p(px, py);
    const double g = rng.uniform(120, 200);
    cv::circle(c, p, rng.uniform(1, 4), {g, g - 20, g - 50, 255}, cv::FILLED, cv::LINE_AA);
  }
  poly(c, {{0, 270}, {90, 258}, {180, 270}}, {230, 195, 130, 255});  // a dune
  return c;
}

Canvas draw_star(const cv::Scalar& rgba) {
  Canvas c = canvas(200, 200);
  std::vector<cv::Point> pts;
  for (int k = 0; k < 10; ++k) {
    const double a = -M_PI / 2 + k * M_PI / 5, rad = k % 2 ? 38 : 95;
    pts.emplace_back(int(100 + rad * std::cos(a)), int(100 + rad * std::sin(a)));
  }
  poly(c, pts, rgba);
  return c;
}

Canvas draw_moon() {
  Canvas c = canvas(200, 200);
  cv::circle(c, {100, 100}, 90, {245, 245, 225, 255}, cv::FILLED, cv::LINE_AA);
  cv::circle(c, {140, 80}, 78, {0, 0, 0, 0}, cv::FILLED, cv::LINE_8);
  return c;
}

Canvas draw_ring(const cv::Scalar& rgba, int thickness) {
  Canvas c = canvas(240, 240);
  cv::rectangle(c, {thickness / 2, thickness / 2}, {239 - thickness / 2, 239 - thickness / 2}, rgba, thickness,
                cv::LINE_8);
  return c;
}

Canvas draw_text(const std::string& text, const cv::Scalar& rgba, int w, int h, double scale) {
  Canvas c = canvas(w, h);
  int base = 0;
  const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_DUPLEX, scale, 4, &base);
  cv::putText(c, text, {(w - sz.width) / 2, (h + sz.height) / 2}, cv::FONT_HERSHEY_DUPLEX, scale, rgba, 4, cv::LINE_AA);
  return c;
}

Canvas draw_paper() {
  Canvas c = canvas(480, 360, {238, 228, 200, 255});
  for (int y = 20; y < 360; y += 24) cv::line(c, {0, y}, {479, y}, {170, 190, 225, 255}, 2);
  cv::line(c, {60, 0}, {60, 359}, {220, 120, 120, 255}, 2);
  return c;
}

}  // namespace

render::Scene default_scene() {
  render::Scene s;
  s.layers.push_back(layer("boat", draw_boat(), 18.0, 36.0, 0.0, 0.0, true));
  s.layers.push_back(layer("beach", draw_beach(), -15.0, 172.0));
  return s;
}

std::vector<ShippedScene> shipped_scenes() {
  std::vector<ShippedScene> out;
  out.push_back(
      {"default", "The seed's experiment: a boat at z = +18 mm over a beach at z = -15 mm.", default_scene()});
  {
    render::Scene s;
    s.layers.push_back(layer("star", draw_star({250, 200, 40, 255}), 12.0, 40.0, -30.0, 12.0, true));
    s.layers.push_back(layer("ring", draw_ring({90, 220, 120, 255}, 14), 0.0, 50.0));
    s.layers.push_back(layer("moon", draw_moon(), -12.0, 40.0, 30.0, -12.0));
    out.push_back(
        {"fields", "A star in the real field, a ring on the lens plane, a moon in the virtual field.", std::move(s)});
  }
  {
    render::Scene s;
    const int n = 9;
    for (int k = 0; k < n; ++k) {
      const double z = -20.0 + 40.0 * k / (n - 1);
      const double t = k / double(n - 1);
      s.layers.push_back(layer("ring" + std::to_string(k),
                               draw_ring({40 + 210 * t, 80 + 100 * (1 - t), 250 - 200 * t, 255}, 10), z, 44.0));
    }
    out.push_back({"tunnel", "One object spanning depth: nine square frames from z = -20 to +20 mm.", std::move(s)});
  }
  {
    render::Scene s;
    s.layers.push_back(
        layer("title", draw_text("LIPPMANN", {200, 30, 40, 255}, 560, 120, 2.6), 8.0, 90.0, 0.0, 10.0, true));
    s.layers.push_back(layer("year", draw_text("1908", {30, 60, 160, 255}, 300, 120, 2.6), -8.0, 50.0, 0.0, -25.0));
    s.layers.push_back(layer("paper", draw_paper(), -16.0, 172.0));
    out.push_back({"text", "Text at two depths over a sheet of lined paper.", std::move(s)});
  }
  return out;
}

}  // namespace lippmann::synth
