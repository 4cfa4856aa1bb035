#include "service/daemon/config_values.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "formats/image_io.h"
#include "synth/webcam.h"

namespace lippmann::daemon::values {

namespace fs = std::filesystem;

std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      static_cast<void>(std::snprintf(buf, sizeof buf, "\\u%04X", unsigned(u)));  // fits: 6 characters
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string toml_number(double v) {
  if (v == 0) return "0";  // -0 too: the same for every key, and "-0" would read back as 0
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // the shortest form that reads back
  // Digits alone are a TOML integer, 64 bits at most: a larger one takes the exponent form.
  if (std::string_view(buf, std::size_t(r.ptr - buf)).find_first_of(".e") == std::string_view::npos &&
      std::abs(v) >= 1e15)
    r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  return {buf, r.ptr};
}

std::string toml_numbers(std::span<const double> v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out.append(i ? ", " : "").append(toml_number(v[i]));
  return out + "]";
}

std::string toml_integers(long long a, long long b) {
  std::string out = "[";
  out.append(std::to_string(a)).append(", ").append(std::to_string(b));
  return out + "]";
}

std::optional<std::string> Text::read(TomlReader& t, const std::string& key) const {
  auto v = t.string(key);
  if (v && v->empty() && if_empty) t.fail(key, if_empty);
  return v;
}

std::optional<fs::path> FilePath::read(TomlReader& t, const std::string& key) {
  const auto v = t.string(key);
  if (!v) return std::nullopt;
  if (v->empty()) return fs::path();
  const fs::path p(*v);
  return p.is_absolute() ? p : t.file().parent_path() / p;
}

std::optional<fs::path> ImageFile::read(TomlReader& t, const std::string& key) {
  auto p = FilePath::read(t, key);
  if (p && !p->empty()) {
    try {
      static_cast<void>(formats::load_bgr_image(*p));
    } catch (const std::exception& e) {
      t.fail(key, e.what());
    }
  }
  return p;
}

std::optional<double> Positive::read(TomlReader& t, const std::string& key) const {
  const auto v = t.number(key);
  if (v && (!std::isfinite(*v) || *v < 0 || (!zero_ok && *v == 0)))
    t.fail(key, zero_ok ? "must be zero or positive" : "must be positive");
  return v;
}

std::optional<double> NumberIn::read(TomlReader& t, const std::string& key) const {
  const auto v = t.number(key);
  if (v && (!std::isfinite(*v) || *v < lo || *v > hi))
    t.fail(key, "must be between " + toml_number(lo) + " and " + toml_number(hi));
  return v;
}

std::optional<long long> IntIn::read(TomlReader& t, const std::string& key) const {
  const auto v = t.integer(key);
  if (v && (*v < lo || *v > hi)) t.fail(key, "must be between " + std::to_string(lo) + " and " + std::to_string(hi));
  return v;
}

namespace {
std::string one_of(const std::vector<long long>& allowed) {
  std::string s;
  for (std::size_t i = 0; i < allowed.size(); ++i)
    s += (i == 0 ? "" : i + 1 == allowed.size() ? " or " : ", ") + std::to_string(allowed[i]);
  return s;
}
}  // namespace

std::optional<long long> IntOneOf::read(TomlReader& t, const std::string& key) const {
  const auto v = t.integer(key);
  if (v && std::find(allowed.begin(), allowed.end(), *v) == allowed.end()) t.fail(key, "must be " + one_of(allowed));
  return v;
}

std::string IntOneOf::accepts() const {
  return one_of(allowed);
}

std::optional<vision::Vec3> Point3::read(TomlReader& t, const std::string& key) {
  const auto v = t.numbers(key, 3, 3);
  if (!v) return std::nullopt;
  for (double x : *v)
    if (!std::isfinite(x)) t.fail(key, "must be finite");
  return vision::Vec3{(*v)[0], (*v)[1], (*v)[2]};
}

std::optional<std::string> Point3::print(const vision::Vec3& v) {
  return toml_numbers(std::array<double, 3>{v.x, v.y, v.z});
}

std::optional<std::pair<int, int>> CameraSize::read(TomlReader& t, const std::string& key) {
  const auto v = t.integer_pair(key);
  if (!v) return std::nullopt;
  if ((*v)[0] < 16 || (*v)[1] < 16 || (*v)[0] > 8192 || (*v)[1] > 8192 || (*v)[0] % 2)
    t.fail(key, "must be [w, h] with 16..8192 pixels and an even width");
  return std::pair{int((*v)[0]), int((*v)[1])};
}

std::optional<std::pair<int, int>> PanelMode::read(TomlReader& t, const std::string& key) {
  const auto m = t.numbers(key, 2, 2);
  if (!m) return std::nullopt;
  const double w = (*m)[0], h = (*m)[1];
  if (w != std::floor(w) || h != std::floor(h) || w < 1 || h < 1 || w > 8192 || h > 8192)
    t.fail(key,
           "must be [width, height] in pixels, 1..8192 (the largest panel a display may have, docs/scenes.md "
           "\"Limits\")");
  return std::pair{int(w), int(h)};
}

std::optional<std::pair<double, double>> DepthRange::read(TomlReader& t, const std::string& key) {
  const auto v = t.numbers(key, 2, 2);
  if (!v) return std::nullopt;
  const double near = (*v)[0], far = (*v)[1];
  if (!std::isfinite(near) || !std::isfinite(far) || near >= far || std::abs(near) > 1000 || std::abs(far) > 1000)
    t.fail(key, "must be [near, far] with near < far, within +-1000 mm");
  return std::pair{near, far};
}

std::optional<std::vector<vision::Vec3>> Targets::read(TomlReader& t, const std::string& key) {
  const auto v = t.numbers(key, 12, 3 * std::size_t{64});
  if (!v) return std::nullopt;
  if (v->size() % 3 != 0) t.fail(key, "must be a flat list of x, y, z triples");
  std::vector<vision::Vec3> out;
  for (std::size_t i = 0; i < v->size(); i += 3) {
    const vision::Vec3 p{(*v)[i], (*v)[i + 1], (*v)[i + 2]};
    if (!vision::finite(p) || p.z <= 0) t.fail(key, "every target must be finite and in front of the array (z > 0)");
    out.push_back(p);
  }
  return out;
}

std::optional<std::string> Targets::print(const std::vector<vision::Vec3>& v) {
  std::vector<double> flat;
  for (const vision::Vec3& p : v) flat.insert(flat.end(), {p.x, p.y, p.z});
  return toml_numbers(flat);
}

std::optional<std::array<std::uint8_t, 3>> Rgb8::read(TomlReader& t, const std::string& key) {
  const auto v = t.numbers(key, 3, 3);
  if (!v) return std::nullopt;
  std::array<std::uint8_t, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    const double x = (*v)[i];
    if (x != std::floor(x) || x < 0 || x > 255) t.fail(key, "must be [r, g, b], integers 0..255");
    out[i] = std::uint8_t(x);
  }
  return out;
}

std::optional<std::string> Rgb8::print(const std::array<std::uint8_t, 3>& v) {
  return toml_numbers(std::array<double, 3>{double(v[0]), double(v[1]), double(v[2])});
}

std::optional<std::array<double, 3>> RgbGains::read(TomlReader& t, const std::string& key) {
  const auto v = t.numbers(key, 3, 3);
  if (!v) return std::nullopt;
  for (const double x : *v)
    if (!(x > 0 && x <= 4)) t.fail(key, "must be [r, g, b] gains, each in (0, 4]");
  return std::array<double, 3>{(*v)[0], (*v)[1], (*v)[2]};
}

std::optional<std::string> CameraModelName::read(TomlReader& t, const std::string& key) {
  auto v = t.string(key);
  if (v && !synth::parse_camera_model(*v)) t.fail(key, std::string("must be ") + synth::camera_model_names());
  return v;
}

std::string CameraModelName::accepts() {
  return synth::camera_model_names();
}

}  // namespace lippmann::daemon::values
