// Calibration and rig files: non-finite and implausible numbers are refused
// with the file, the key and the value (issue 15: the calibration loader took
// rms_mm = nan, points = 99999999999999 and a translation of 1e308).

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "formats/calibration_file.h"
#include "formats/errors.h"
#include "formats/rig_file.h"
#include "tests/common/test_files.h"

namespace fs = std::filesystem;
using namespace lippmann;

namespace {

struct Case {
  std::string text;     ///< the file, or what replaces `replace` in the good one
  std::string replace;  ///< a line of the good file ("" = text is the whole file)
  /// What the error says, in order; "..." between parts stands for anything
  /// (an array's value is quoted over several lines when it holds nan or a
  /// huge number: toml++'s printer, left to the TOML reader's owner).
  std::string expect;
};

// True when the parts of `pattern` separated by "..." appear in `text` in order.
bool matches(const std::string& text, const std::string& pattern) {
  std::size_t at = 0, from = 0;
  for (;;) {
    const std::size_t dots = pattern.find("...", from);
    const std::string part = pattern.substr(from, dots == std::string::npos ? std::string::npos : dots - from);
    at = text.find(part, at);
    if (at == std::string::npos) return false;
    at += part.size();
    if (dots == std::string::npos) return true;
    from = dots + 3;
  }
}

template <class Load>
void expect_refused(const fs::path& file, const std::string& good, const std::vector<Case>& cases, Load load) {
  for (const Case& c : cases) {
    std::string text = good;
    if (c.replace.empty()) {
      text += c.text;
    } else {
      const std::size_t at = text.find(c.replace);
      ASSERT_NE(at, std::string::npos) << c.replace;
      text.replace(at, c.replace.size(), c.text);
    }
    test::write(file, text);
    try {
      load(file);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const formats::InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
      EXPECT_TRUE(matches(msg, c.expect)) << "want '" << c.expect << "' in: " << msg;
    }
  }
}

const char* kCalibration =
    "version = 1\n"
    "rotation = [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
    "translation_mm = [0, -40, 468]\n"
    "rms_mm = 0.5\n"
    "points = 6\n"
    "fitted_at = \"2026-12-13T00:00:00Z\"\n";

TEST(Plausibility, CalibrationRefusesNonFiniteAndImplausibleValues) {
  const fs::path dir = test::temp_dir("plausible_calibration");
  const fs::path file = dir / "calibration.toml";
  test::write(file, kCalibration);
  EXPECT_EQ(formats::read_calibration(file).points, 6);
  expect_refused(
      file, kCalibration,
      {
          {"rms_mm = nan\n", "rms_mm = 0.5\n", "rms_mm = nan: must be a residual between 0 and 100 mm"},
          {"rms_mm = inf\n", "rms_mm = 0.5\n", "rms_mm = inf: must be"},
          {"rms_mm = -1.0\n", "rms_mm = 0.5\n", "rms_mm = -1.0: must be"},
          {"rms_mm = 1e300\n", "rms_mm = 0.5\n", "rms_mm = 1...e+300: must be"},
          {"points = 99999999999999\n", "points = 6\n", "points = 99999999999999: must be between 0 and 100000"},
          {"points = -3\n", "points = 6\n", "points = -3: must be"},
          {"translation_mm = [1e308, 0, 0]\n", "translation_mm = [0, -40, 468]\n",
           "translation_mm = [...1e+308...]: must be within 5000 mm"},
          {"translation_mm = [0, 6000, 0]\n", "translation_mm = [0, -40, 468]\n",
           "translation_mm = [...6000...]: must be within 5000 mm"},
          {"translation_mm = [0, nan, 0]\n", "translation_mm = [0, -40, 468]\n", "must be finite"},
          {"rotation = [1, 0, 0, 0, 1, 0, 0, 0, nan]\n", "rotation = [1, 0, 0, 0, 1, 0, 0, 0, 1]\n",
           "has a non-finite entry"},
          {"rotation = [1e308, 0, 0, 0, 1, 0, 0, 0, 1]\n", "rotation = [1, 0, 0, 0, 1, 0, 0, 0, 1]\n",
           "is not orthonormal"},
          {"fitted_at = \"2026-12-13\\nT00:00:00Z\"\n", "fitted_at = \"2026-12-13T00:00:00Z\"\n", "fitted_at = "},
          {"[skin]\ncb = [77, 127]\ncr = [133, 173]\nsamples = 99999999999999\n", "",
           "skin.samples = 99999999999999: must be between 0 and"},
      },
      [](const fs::path& f) { formats::read_calibration(f); });
  fs::remove_all(dir);
}

const char* kConvergent =
    "[rig]\n"
    "model = \"convergent\"\n"
    "baseline_mm = 100\n"
    "focal_px = 554\n"
    "principal_px = [319.5, 239.5]\n"
    "image_px = [640, 480]\n"
    "[tracking]\n"
    "depth_range_mm = [50, 3000]\n";

const char* kCalibrated =
    "[rig]\n"
    "model = \"calibrated\"\n"
    "image_px = [640, 480]\n"
    "rotation = [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
    "translation_mm = [-100, 0, 0]\n"
    "[rig.left]\n"
    "focal_px = [554, 554]\n"
    "principal_px = [319.5, 239.5]\n"
    "[rig.right]\n"
    "focal_px = [554, 554]\n"
    "principal_px = [319.5, 239.5]\n";

TEST(Plausibility, RigFileRefusesNonFiniteAndHugeValues) {
  const fs::path dir = test::temp_dir("plausible_rig");
  const fs::path file = dir / "rig.toml";
  auto load = [](const fs::path& f) { formats::load_rig_file(f); };
  test::write(file, kConvergent);
  EXPECT_NO_THROW(load(file));
  test::write(file, kCalibrated);
  EXPECT_NO_THROW(load(file));
  expect_refused(file, kConvergent,
                 {
                     {"baseline_mm = 1e308\n", "baseline_mm = 100\n", "rig.baseline_mm = 1e+308: must be a positive"},
                     {"focal_px = inf\n", "focal_px = 554\n", "rig.focal_px = inf: must be a positive"},
                     {"principal_px = [nan, 239.5]\n", "principal_px = [319.5, 239.5]\n", "rig.principal_px"},
                     {"depth_range_mm = [50, 1e308]\n", "depth_range_mm = [50, 3000]\n",
                      "tracking.depth_range_mm = [...]: must be"},
                     {"max_lateral_mm = 1e308\n", "", "tracking.max_lateral_mm = 1e+308: must be a positive"},
                     {"epipolar_gate_px = 1e308\n", "", "tracking.epipolar_gate_px = 1e+308: must be a positive"},
                 },
                 load);
  expect_refused(file, kCalibrated,
                 {
                     {"translation_mm = [1e308, 0, 0]\n", "translation_mm = [-100, 0, 0]\n",
                      "rig.translation_mm = [...]: must be a finite, nonzero baseline up to 10000 mm"},
                     {"[rig.left]\nfocal_px = [inf, 554]\n", "[rig.left]\nfocal_px = [554, 554]\n",
                      "rig.left.focal_px = [...]: must be positive"},
                     {"[rig.right]\nfocal_px = [554, 554]\nprincipal_px = [nan, 239.5]\n",
                      "[rig.right]\nfocal_px = [554, 554]\nprincipal_px = [319.5, 239.5]\n",
                      "rig.right.principal_px = [...]: must lie inside the image"},
                 },
                 load);
  fs::remove_all(dir);
}

}  // namespace
