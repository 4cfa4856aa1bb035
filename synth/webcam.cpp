#include "synth/webcam.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "formats/codecs.h"

namespace lippmann::synth {

std::optional<std::optional<WebcamModel>> parse_camera_model(const std::string& name) {
  if (name == "clean") return std::optional<WebcamModel>{};
  WebcamModel m;
  if (name == "webcam") return std::optional<WebcamModel>{m};
  if (name == "webcam-jumping") {
    m.exposure = WebcamExposure::jumping;
    return std::optional<WebcamModel>{m};
  }
  // One effect at a time (what each costs): the others off.
  WebcamModel none = m;
  none.exposure = WebcamExposure::locked;
  none.white_balance_locked = true;
  none.flicker_hz = 0;
  none.vignetting = 0;
  none.blur_px = {0, 0};
  none.wire = WebcamWire::bgr;
  if (name == "webcam-mjpeg") {  // the compression alone, at the worst quality
    none.wire = WebcamWire::mjpeg;
    none.mjpeg_quality = {55, 55};
    return std::optional<WebcamModel>{none};
  }
  if (name == "webcam-yuyv") {
    none.wire = WebcamWire::yuyv;
    return std::optional<WebcamModel>{none};
  }
  if (name == "webcam-blur") {
    none.blur_px = m.blur_px;
    return std::optional<WebcamModel>{none};
  }
  if (name == "webcam-light") {  // exposure, white balance, flicker, vignetting
    m.blur_px = {0, 0};
    m.wire = WebcamWire::bgr;
    return std::optional<WebcamModel>{m};
  }
  return std::nullopt;
}

const char* camera_model_names() {
  return "clean, webcam, webcam-jumping, or one effect alone: webcam-light, webcam-blur, webcam-yuyv, webcam-mjpeg";
}

namespace {

constexpr double kPi = std::numbers::pi;

/// A generator for (seed, a, b): the same numbers for the same triple.
std::mt19937_64 rng_for(std::uint32_t seed, std::uint64_t a, std::uint64_t b) {
  std::seed_seq s{seed, std::uint32_t(a), std::uint32_t(a >> 32), std::uint32_t(b), std::uint32_t(b >> 32), 0x5eedu};
  return std::mt19937_64(s);
}

/// Three sinusoids of periods in [p, 4 p] and random phases whose sum has the
/// standard deviation sigma: a smooth, stateless wander.
struct Waves {
  std::array<double, 3> omega{}, phase{};
  double amplitude = 0;
  Waves(std::mt19937_64& rng, double sigma, double period_s) {
    std::uniform_real_distribution<double> u(0, 1);
    for (std::size_t k = 0; k < 3; ++k) {
      omega[k] = 2 * kPi / (std::max(1e-3, period_s) * (1 + 3 * u(rng)));
      phase[k] = 2 * kPi * u(rng);
    }
    amplitude = sigma * std::sqrt(2.0 / 3.0);  // each sin has variance 1/2
  }
  double at(double t) const {
    double s = 0;
    for (std::size_t k = 0; k < 3; ++k) s += std::sin(omega[k] * t + phase[k]);
    return amplitude * s;
  }
};

double srgb_to_linear(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}
double linear_to_srgb(double v) {
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
}

struct Tables {
  std::array<double, 256> to_linear{};
  std::vector<std::uint8_t> to_srgb;  // kSteps + 1 entries over linear [0, 1]
  static constexpr int kSteps = 4096;
  Tables() {
    for (int i = 0; i < 256; ++i) to_linear[std::size_t(i)] = srgb_to_linear(i / 255.0);
    to_srgb.resize(kSteps + 1);
    for (int i = 0; i <= kSteps; ++i)
      to_srgb[std::size_t(i)] = std::uint8_t(std::lround(255 * linear_to_srgb(double(i) / kSteps)));
  }
};
const Tables& tables() {
  static const Tables t;
  return t;
}

}  // namespace

WebcamFrame webcam_frame(const WebcamModel& model, int camera, std::int64_t frame) {
  // The camera's own parameters: drawn from (seed, camera) in a fixed order.
  std::mt19937_64 cam = rng_for(model.seed, 1000 + std::uint64_t(camera), 0);
  std::uniform_real_distribution<double> u(0, 1);
  const Waves gain(cam, model.exposure_sigma, model.exposure_period_s);
  const Waves red(cam, model.white_balance_sigma, model.exposure_period_s);
  const Waves blue(cam, model.white_balance_sigma, model.exposure_period_s);
  WebcamFrame f;
  f.exposure_ms = model.exposure_ms[0] + (model.exposure_ms[1] - model.exposure_ms[0]) * u(cam);
  f.flicker_phase = 2 * kPi * u(cam);
  const double pick = u(cam);
  f.wire = model.wire != WebcamWire::either ? model.wire : pick < 0.5 ? WebcamWire::yuyv : WebcamWire::mjpeg;
  const double q = u(cam);
  f.quality = std::clamp(
      int(std::lround(model.mjpeg_quality[0] + (model.mjpeg_quality[1] - model.mjpeg_quality[0]) * q)), 1, 100);
  const double t = double(frame) / std::max(1e-3, model.fps);
  switch (model.exposure) {
    case WebcamExposure::locked:
      f.gain = model.locked_gain;
      break;
    case WebcamExposure::smooth:
      f.gain = std::exp(gain.at(t));
      break;
    case WebcamExposure::jumping: {
      std::mt19937_64 fr = rng_for(model.seed, 2000 + std::uint64_t(camera), std::uint64_t(frame));
      f.gain = 1 - model.jump + 2 * model.jump * u(fr);
      break;
    }
  }
  if (!model.white_balance_locked) f.wb = {std::exp(blue.at(t)), 1.0, std::exp(red.at(t))};
  // The blur is the motion's: the same for both cameras of a frame.
  std::mt19937_64 fb = rng_for(model.seed, 3000, std::uint64_t(frame));
  f.blur_px = model.blur_px[0] + (model.blur_px[1] - model.blur_px[0]) * u(fb);
  return f;
}

WebcamWire apply_webcam(const WebcamModel& model, int camera, std::int64_t frame, common::BgrImage& image) {
  if (image.width <= 0 || image.height <= 0) return WebcamWire::bgr;
  const WebcamFrame f = webcam_frame(model, camera, frame);
  const Tables& tb = tables();
  const int w = image.width, h = image.height;
  // The scene's mean colour in linear light (a sparse grid): what the AE and
  // the grey world answer.
  std::array<double, 3> mean{0, 0, 0};
  long n = 0;
  for (int y = 2; y < h; y += 8)
    for (int x = 2; x < w; x += 8, ++n)
      for (std::size_t k = 0; k < 3; ++k) mean[k] += tb.to_linear[image.at(x, y)[k]];
  for (double& m : mean) m = std::max(1e-4, m / double(std::max(1L, n)));
  std::array<double, 3> g = f.wb;
  double exposure = f.gain;
  if (model.exposure != WebcamExposure::locked) {
    const double luma = 0.0722 * mean[0] + 0.7152 * mean[1] + 0.2126 * mean[2];
    exposure *= std::pow(0.18 / luma, std::clamp(model.exposure_response, 0.0, 1.0));
  }
  if (!model.white_balance_locked) {
    const double r = std::clamp(model.white_balance_response, 0.0, 1.0);
    g[0] *= std::pow(mean[1] / mean[0], r);
    g[2] *= std::pow(mean[1] / mean[2], r);
  }
  exposure = std::clamp(exposure, 0.25, 4.0);
  for (double& v : g) v *= exposure;
  // Flicker per row: the light 1 + A cos(2 pi f t + phase) integrated over
  // the exposure T that starts at the row's read-out instant.
  std::vector<double> row_gain(std::size_t(h), 1.0);
  if (model.flicker_hz > 0 && model.flicker_amplitude > 0) {
    const double fl = model.flicker_hz;
    double te = f.exposure_ms / 1000;
    if (model.power_line_locked) te = std::max(1.0, std::round(te * fl)) / fl;
    const double x = kPi * fl * te;
    const double sinc = x > 1e-9 ? std::sin(x) / x : 1.0;
    const double t0 = double(frame) / std::max(1e-3, model.fps);
    for (int y = 0; y < h; ++y) {
      const double ty = t0 + model.readout_ms / 1000 * double(y) / double(std::max(1, h - 1)) + te / 2;
      row_gain[std::size_t(y)] = 1 + model.flicker_amplitude * sinc * std::cos(2 * kPi * fl * ty + f.flicker_phase);
    }
  }
  const double cx = 0.5 * (w - 1), cy = 0.5 * (h - 1), r2max = cx * cx + cy * cy;
  const double v = std::clamp(model.vignetting, 0.0, 1.0);
  for (int y = 0; y < h; ++y) {
    const double dy2 = (y - cy) * (y - cy);
    std::uint8_t* p = image.at(0, y);
    for (int x = 0; x < w; ++x, p += 3) {
      const double s = row_gain[std::size_t(y)] * (1 - v * ((x - cx) * (x - cx) + dy2) / r2max);
      for (std::size_t k = 0; k < 3; ++k) {
        const double lin = tb.to_linear[p[k]] * g[k] * s;
        p[k] = tb.to_srgb[std::size_t(std::lround(std::clamp(lin, 0.0, 1.0) * Tables::kSteps))];
      }
    }
  }
  if (f.wire == WebcamWire::mjpeg) {
    const std::vector<std::uint8_t> jpeg =
        formats::encode_jpeg(image.pixels.data(), w, h, formats::PixelLayout::bgr, f.quality);
    formats::DecodedPixels out;
    formats::DecodeLimits limits;
    limits.expected_width = w;
    limits.expected_height = h;
    if (!jpeg.empty() &&
        formats::decode_jpeg(jpeg.data(), jpeg.size(), formats::PixelLayout::bgr, limits, out).status ==
            formats::DecodeStatus::decoded)
      image.pixels = std::move(out.pixels);
  }
  return f.wire;
}

}  // namespace lippmann::synth
