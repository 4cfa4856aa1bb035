// Writes the seed corpora of the fuzz targets: the shipped files (scenes,
// rigs, the default configuration) copied, and what the project itself
// writes (calibration files, rig files, PNG and JPEG images, MJPEG frames,
// YUYV frames) generated, so that no binary seed is committed.
//
// Usage: fuzz_seeds SOURCE_DIR OUT_DIR   (OUT_DIR/TARGET/NAME)

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/mjpeg_decoder.h"
#include "formats/calibration_file.h"
#include "formats/image_io.h"
#include "formats/registration_file.h"
#include "formats/rig_file.h"
#include "tests/common/test_files.h"
#include "tests/fuzz/fuzz_support.h"

namespace fs = std::filesystem;
namespace formats = lippmann::formats;

namespace {

fs::path out_dir;
int written = 0;

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(out_dir / target);
  std::ofstream(out_dir / target / name, std::ios::binary) << bytes;
  ++written;
}

void put(const std::string& target, const std::string& name, const std::vector<std::uint8_t>& bytes) {
  put(target, name, std::string(bytes.begin(), bytes.end()));
}

void copy(const std::string& target, const std::string& name, const fs::path& from) {
  put(target, name, lippmann::test::read_text(from));
}

lippmann::render::ImageRGBA8 pattern(int w, int h, bool alpha) {
  lippmann::render::ImageRGBA8 img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &img.pixels[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 4];
      p[0] = std::uint8_t(x * 255 / w), p[1] = std::uint8_t(y * 255 / h), p[2] = 128;
      p[3] = alpha ? std::uint8_t((x + y) * 16) : 255;
    }
  return img;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    static_cast<void>(std::fprintf(stderr, "usage: fuzz_seeds SOURCE_DIR OUT_DIR\n"));
    return 2;
  }
  const fs::path src = argv[1];
  out_dir = argv[2];

  // TOML: every shipped file for the reader; each loader its own kind.
  for (const auto& s : fs::directory_iterator(src / "scenes")) {
    const fs::path f = s.path() / "scene.toml";
    if (!fs::exists(f)) continue;
    const std::string name = s.path().filename().string() + ".toml";
    copy("scene_file", name, f);
    copy("toml_reader", "scene-" + name, f);
  }
  for (const auto& r : fs::directory_iterator(src / "rigs")) {
    copy("rig_file", r.path().filename().string(), r.path());
    copy("toml_reader", "rig-" + r.path().filename().string(), r.path());
  }
  const lippmann::vision::Rig calibrated = lippmann::vision::to_calibrated(lippmann::vision::Rig{});
  put("rig_file", "calibrated.toml", formats::rig_file_text(calibrated, "calibrated"));
  copy("config", "lippmann.toml", src / "packaging/lippmann.toml");
  copy("toml_reader", "lippmann.toml", src / "packaging/lippmann.toml");
  put("config", "simulated.toml",
      "[cameras]\nsource = \"simulated\"\n[simulation]\npath = \"still\"\nfps = 0\n[output]\nkind = \"headless\"\n");

  formats::Calibration c;
  c.source = "fuzz";
  c.rms_mm = 0.8;
  c.points = 12;
  c.fitted_at = "2026-01-01T00:00:00Z";
  put("calibration_file", "plain.toml", formats::calibration_text(c));
  c.skin = lippmann::vision::SkinParams{71, 119, 133, 188, 5, 300};
  c.skin_samples = 5000;
  put("calibration_file", "skin.toml", formats::calibration_text(c));
  put("toml_reader", "calibration.toml", formats::calibration_text(c));

  const lippmann::render::Registration reg{
      .rotation_deg = 0.35, .lens_pitch_px = {}, .offset_x_mm = -0.02, .offset_y_mm = 0.01};
  put("registration_file", "plain.toml", formats::registration_text(reg));
  lippmann::render::Registration measured = reg;
  measured.lens_pitch_px = std::array<double, 2>{6.803, 6.7991};
  put("registration_file", "pitch.toml", formats::registration_text(measured));
  put("toml_reader", "registration.toml", formats::registration_text(measured));

  // Images: PNG (RGBA, opaque) and JPEG written by the project, one shipped PNG.
  const fs::path tmp = out_dir / "tmp";
  fs::create_directories(tmp);
  formats::save_image(tmp / "a.png", pattern(16, 12, true));
  formats::save_image(tmp / "b.png", pattern(9, 7, false));
  formats::save_image(tmp / "c.jpg", pattern(16, 16, false));
  for (const char* n : {"a.png", "b.png", "c.jpg"}) put("image", n, lippmann::test::read_text(tmp / n));
  fs::remove_all(tmp);
  copy("image", "ring.png", src / "scenes/fields/ring.png");

  // MJPEG frames as a camera sends them: baseline JPEG, BGR source.
  for (const auto& [w, h, q] : std::vector<std::array<int, 3>>{{16, 8, 50}, {80, 60, 90}, {33, 17, 75}}) {
    std::vector<std::uint8_t> bgr(std::size_t(w) * std::size_t(h) * 3);
    for (std::size_t i = 0; i < bgr.size(); ++i) bgr[i] = std::uint8_t((i * 7) ^ (i / 97));
    put("mjpeg", std::to_string(w) + "x" + std::to_string(h) + ".jpg",
        lippmann::drivers::encode_jpeg_bgr(bgr.data(), w, h, q));
  }

  // YUYV: stride byte, then room left/right (grey) and frame left/right
  // (a band of skin chroma), 4 rows of 80 pixels each, repeated by the target.
  std::string yuyv(1, '\0');
  for (int part = 0; part < 4; ++part)
    for (int i = 0; i < 80 * 2 * 4; ++i) {
      const int x = (i / 2) % 80;
      const bool skin = part >= 2 && x >= 30 && x < 50;
      const char y = char(90 + i % 7), cb = char(skin ? 100 : 128), cr = char(skin ? 150 : 128);
      yuyv += i % 2 == 0 ? y : (i / 2) % 2 == 0 ? cb : cr;
    }
  put("yuyv_frame", "band.yuyv", yuyv);

  // Control requests: flags byte, then pieces (length byte, bytes).
  for (const std::string req :
       {"status\n", "next-scene\n", "screenshot /tmp/x.png\r\n", "calibrate\n", "align\n", "align on\n", "align off\n",
        "align save\n", "align reset\n", "align rotation +0.02\n", "align rotation = 0.1\n", "align pitch-x +0.001\n",
        "align pitch-y -1e-4\n", "align pitch =6.8\n", "align offset-x +0.01\n", "align offset-y -.5\n"}) {
    std::string in(1, '\1');
    for (std::size_t k = 0; k < req.size(); k += 5) {
      const std::string piece = req.substr(k, 5);
      in += char(piece.size());
      in += piece;
    }
    std::string name = req.substr(0, req.find_first_of("\r\n"));
    for (char& ch : name)
      if (ch == ' ' || ch == '/' || ch == '=') ch = '_';
    put("control_protocol", name, in);
  }

  std::printf("fuzz_seeds: %d files in %s\n", written, out_dir.c_str());
  return 0;
}
