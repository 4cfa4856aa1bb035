// lippmann calibrate-stereo --pattern 9x6 --square-mm S --left DIR --right DIR --out RIG.toml
// OpenCV chessboard calibration: each camera first, then the stereo extrinsics
// with the intrinsics fixed. Images are paired by sorted file name.

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "formats/image_io_any.h"
#include "formats/rig_file.h"
#include "service/cli/commands.h"

namespace lippmann::cli {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> images_in(const std::string& option, const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw formats::InputError(option + " " + dir + ": not a directory");
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp"))
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw formats::InputError(option + " " + dir + ": no PNG, JPEG or BMP images");
  return out;
}

bool find_corners(const fs::path& file, cv::Size pattern, cv::Size& size, std::vector<cv::Point2f>& corners) {
  common::BgrImage bgr = formats::load_any_bgr_image(file);  // within the image limits
  cv::Mat grey;
  cv::cvtColor(cv::Mat(bgr.height, bgr.width, CV_8UC3, bgr.pixels.data()), grey, cv::COLOR_BGR2GRAY);
  if (size.width == 0) size = grey.size();
  if (grey.size() != size)
    throw formats::InputError(file.string() + ": image is " + std::to_string(grey.cols) + "x" +
                              std::to_string(grey.rows) + ", the first one was " + std::to_string(size.width) + "x" +
                              std::to_string(size.height));
  if (!cv::findChessboardCorners(grey, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return false;
  cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-4));
  return true;
}

}  // namespace

void add_calibrate_stereo(CLI::App& app) {
  auto* cmd = app.add_subcommand("calibrate-stereo", "Calibrate the stereo rig from chessboard views (OpenCV)");
  struct Opts {
    std::string pattern = "9x6", left, right, out;
    double square_mm = 0;
    int min_views = 6;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--pattern", o->pattern, "Inner corners per row x per column, e.g. 9x6");
  cmd->add_option("--square-mm", o->square_mm, "Side of one square (mm)")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--left", o->left, "Directory of left-camera views")->required();
  cmd->add_option("--right", o->right, "Directory of right-camera views (same count, paired by sorted name)")
      ->required();
  cmd->add_option("--out", o->out, "Rig file to write (model = \"calibrated\")")->required();
  cmd->add_option("--min-views", o->min_views, "Fewest usable pairs accepted")->check(CLI::Range(3, 1000));
  cmd->callback([o] {
    std::smatch m;
    const std::regex re("([0-9]+)x([0-9]+)");
    if (!std::regex_match(o->pattern, m, re) || std::stoi(m[1]) < 2 || std::stoi(m[2]) < 2)
      throw formats::InputError("--pattern " + o->pattern + ": expected COLSxROWS inner corners, e.g. 9x6");
    const cv::Size pattern(std::stoi(m[1]), std::stoi(m[2]));
    const auto lf = images_in("--left", o->left), rf = images_in("--right", o->right);
    if (lf.size() != rf.size())
      throw formats::InputError("--left " + o->left + " has " + std::to_string(lf.size()) + " images but --right " +
                                o->right + " has " + std::to_string(rf.size()) + ": views are paired by name");
    std::vector<cv::Point3f> board;
    for (int j = 0; j < pattern.height; ++j)
      for (int i = 0; i < pattern.width; ++i)
        board.emplace_back(float(i * o->square_mm), float(j * o->square_mm), 0.0f);
    std::vector<std::vector<cv::Point3f>> object;
    std::vector<std::vector<cv::Point2f>> left_pts, right_pts;
    cv::Size size(0, 0);
    for (std::size_t i = 0; i < lf.size(); ++i) {
      std::vector<cv::Point2f> a, b;
      const bool fa = find_corners(lf[i], pattern, size, a);
      const bool fb = find_corners(rf[i], pattern, size, b);
      std::cout << lf[i].filename().string() << " / " << rf[i].filename().string() << ": "
                << (fa && fb ? "used"
                    : fa     ? "no board in the right view"
                    : fb     ? "no board in the left view"
                             : "no board")
                << "\n";
      if (fa && fb) {
        object.push_back(board);
        left_pts.push_back(a);
        right_pts.push_back(b);
      }
    }
    if (int(object.size()) < o->min_views)
      throw formats::InputError("--left " + o->left + ", --right " + o->right + ": only " +
                                std::to_string(object.size()) + " of " + std::to_string(lf.size()) +
                                " pairs show the " + o->pattern + " chessboard in both views; at least " +
                                std::to_string(o->min_views) + " are needed (vary the board's position and tilt)");
    // k3 stays zero: webcam lenses do not need it and it overfits few views.
    const int flags = cv::CALIB_FIX_K3;
    cv::Mat k1, d1, k2, d2, r, t, e, f;
    std::vector<cv::Mat> rv, tv;
    const double rms1 = cv::calibrateCamera(object, left_pts, size, k1, d1, rv, tv, flags);
    const double rms2 = cv::calibrateCamera(object, right_pts, size, k2, d2, rv, tv, flags);
    const double rms =
        cv::stereoCalibrate(object, left_pts, right_pts, k1, d1, k2, d2, size, r, t, e, f, cv::CALIB_FIX_INTRINSIC,
                            cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-9));
    vision::Rig rig;
    rig.model = vision::Rig::Model::calibrated;
    rig.width_px = size.width;
    rig.height_px = size.height;
    const cv::Mat* ks[2] = {&k1, &k2};
    const cv::Mat* ds[2] = {&d1, &d2};
    for (int c = 0; c < 2; ++c) {
      vision::CameraIntrinsics& k = rig.camera[std::size_t(c)];
      k.fx_px = ks[c]->at<double>(0, 0);
      k.fy_px = ks[c]->at<double>(1, 1);
      k.cx_px = ks[c]->at<double>(0, 2);
      k.cy_px = ks[c]->at<double>(1, 2);
      for (int i = 0; i < 5; ++i) k.distortion[std::size_t(i)] = ds[c]->at<double>(0, i);
    }
    for (int i = 0; i < 9; ++i) rig.rotation.m[std::size_t(i)] = r.at<double>(i / 3, i % 3);
    rig.translation_mm = {t.at<double>(0), t.at<double>(1), t.at<double>(2)};
    std::ostringstream note;
    note.precision(4);
    note << "lippmann calibrate-stereo --pattern " << o->pattern << " --square-mm " << o->square_mm << ": "
         << object.size() << " of " << lf.size() << " pairs used\nreprojection RMS: left " << rms1 << " px, right "
         << rms2 << " px, stereo " << rms << " px; baseline " << vision::norm(rig.translation_mm) << " mm";
    formats::save_rig_file(o->out, rig, note.str());
    std::cout << note.str() << "\nwrote " << o->out << "\n";
  });
}

}  // namespace lippmann::cli
