#include "render/image.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace lippmann::render {

double psnr_rgb(const ImageRGBA8& a, const ImageRGBA8& b) {
  if (a.width != b.width || a.height != b.height) throw std::invalid_argument("psnr_rgb: image sizes differ");
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); i += 4) {
    for (std::size_t c = 0; c < 3; ++c) {
      const double d = double(a.pixels[i + c]) - double(b.pixels[i + c]);
      sum += d * d;
    }
    n += 3;
  }
  if (n == 0 || sum == 0.0) return 99.0;
  const double mse = sum / double(n);
  return std::min(99.0, 10.0 * std::log10(255.0 * 255.0 / mse));
}

int max_abs_diff_rgb(const ImageRGBA8& a, const ImageRGBA8& b) {
  if (a.width != b.width || a.height != b.height) throw std::invalid_argument("max_abs_diff_rgb: image sizes differ");
  int m = 0;
  for (std::size_t i = 0; i < a.pixels.size(); i += 4)
    for (std::size_t c = 0; c < 3; ++c) m = std::max(m, std::abs(int(a.pixels[i + c]) - int(b.pixels[i + c])));
  return m;
}

}  // namespace lippmann::render
