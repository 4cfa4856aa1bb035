// display_registration.toml: round trip, every way a file can be bad (each
// key, NaN, out of range, unknown, truncated) refused naming the file, the
// key and the value, and an atomic save.

#include "formats/registration_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "formats/errors.h"
#include "tests/common/test_files.h"

namespace lippmann::formats {
namespace {

namespace fs = std::filesystem;
using test::read_text;
using test::temp_dir;
using test::write;

const std::string kHeader = "[registration]\n";

std::string error_of(const fs::path& f) {
  try {
    read_registration(f);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RegistrationFile, RoundTripsExactlyWithAndWithoutAMeasuredPitch) {
  const fs::path dir = temp_dir("registration_round_trip");
  const fs::path f = registration_path(dir);
  EXPECT_EQ(f.filename(), "display_registration.toml");
  render::Registration r{.rotation_deg = 0.1 + 0.2,  // no short decimal: 17 digits needed
                         .lens_pitch_px = std::array<double, 2>{6.803, 6.8031496062992129},
                         .offset_x_mm = -0.01,
                         .offset_y_mm = 1.0 / 3};
  save_registration(f, r);
  EXPECT_EQ(read_registration(f), r);
  const std::string text = read_text(f);
  EXPECT_EQ(text.rfind("# Lens sheet registration, written by `lippmann ctl align save`", 0), 0u) << text;
  EXPECT_NE(text.find("lens_pitch_px = [6.803, "), std::string::npos) << text;
  r.lens_pitch_px.reset();
  r.rotation_deg = -2;
  save_registration(f, r);
  EXPECT_EQ(read_registration(f), r);
  EXPECT_EQ(read_text(f).find("lens_pitch_px"), std::string::npos);
  EXPECT_NE(read_text(f).find("rotation_deg = -2.0\n"), std::string::npos) << read_text(f);
  // No temporary left beside it.
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(RegistrationFile, BadFilesAreRefusedNamingTheFileTheKeyAndTheValue) {
  const fs::path dir = temp_dir("registration_bad");
  const fs::path f = dir / "display_registration.toml";
  const std::string good_rest = "panel_offset_mm = [0.0, 0.0]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      // {file text, what the message must contain}
      {kHeader + "rotation_deg = 50.0\n" + good_rest, "registration.rotation_deg = 50: must be between -45 and 45"},
      {kHeader + "rotation_deg = nan\n" + good_rest, "registration.rotation_deg = nan: must be a finite number"},
      {kHeader + "rotation_deg = inf\n" + good_rest, "registration.rotation_deg = inf: must be a finite number"},
      {kHeader + "rotation_deg = \"0.1\"\n" + good_rest, "registration.rotation_deg = '0.1': must be a number"},
      {kHeader + good_rest, "registration.rotation_deg: is required"},
      {kHeader + "rotation_deg = 0.0\nlens_pitch_px = [0.0, 6.8]\n" + good_rest,
       "registration.lens_pitch_px[0] = 0: must be between 1 and 8192 pixels"},
      {kHeader + "rotation_deg = 0.0\nlens_pitch_px = [6.8, nan]\n" + good_rest,
       "registration.lens_pitch_px[1] = nan: must be a finite number"},
      {kHeader + "rotation_deg = 0.0\nlens_pitch_px = [6.8]\n" + good_rest,
       "registration.lens_pitch_px = [ 6.8 ]: must be an array of 2"},
      {kHeader + "rotation_deg = 0.0\npanel_offset_mm = [1e9, 0.0]\n",
       "registration.panel_offset_mm[0] = 1000000000: magnitude must be at most 10000 mm"},
      // Within +-10 m, and the grid beside the panel: every start would show
      // a black panel (issue 26).
      {kHeader + "rotation_deg = 0.0\npanel_offset_mm = [10000.0, -10000.0]\n",
       "registration.panel_offset_mm = [10000, -10000]: the lens grid (rotated 0 degrees) covers 0 % of the panel"},
      {kHeader + "rotation_deg = 30.0\npanel_offset_mm = [120.0, 0.0]\n", "% of the panel, less than the 50 %"},
      {kHeader + "rotation_deg = 0.0\npanel_offset_mm = [0.0, nan]\n",
       "registration.panel_offset_mm[1] = nan: must be a finite number"},
      {kHeader + "rotation_deg = 0.0\n", "registration.panel_offset_mm: is required"},
      {kHeader + "rotation_deg = 0.0\n" + good_rest + "pitch = 6.8\n", "registration.pitch = 6.8: unknown key"},
      {"rotation_deg = 0.0\n" + kHeader + "rotation_deg = 0.0\n" + good_rest, "rotation_deg = 0.0: unknown key"},
      {"[other]\n" + kHeader + "rotation_deg = 0.0\n" + good_rest, "other"},
      {"# nothing\n", "registration: the [registration] table is required"},
      {kHeader + "rotation_deg = 0.0\npanel_offset_mm = [0.0, ", f.string() + ":"},  // truncated mid-value
      {"[registrat", f.string() + ":"},                                              // truncated header
  };
  for (const auto& [text, want] : cases) {
    write(f, text);
    const std::string e = error_of(f);
    EXPECT_NE(e.find(want), std::string::npos) << "file:\n" << text << "\nerror: " << e;
    EXPECT_EQ(e.rfind(f.string(), 0), 0u) << e;  // the file first
  }
  EXPECT_NE(error_of(dir / "missing.toml").find("missing.toml"), std::string::npos);
}

TEST(RegistrationFile, ASaveThatFailsLeavesTheOldFile) {
  const fs::path dir = temp_dir("registration_save_fail");
  const fs::path f = dir / "display_registration.toml";
  const render::Registration old{.rotation_deg = 0.25, .lens_pitch_px = {}, .offset_x_mm = 0, .offset_y_mm = 0};
  save_registration(f, old);
  // A directory where the temporary would go: the save fails, the old file stays.
  fs::create_directories(f.string() + ".tmp." + std::to_string(::getpid()) + "/x");
  EXPECT_THROW(save_registration(
                   f, render::Registration{.rotation_deg = 1, .lens_pitch_px = {}, .offset_x_mm = 0, .offset_y_mm = 0}),
               std::runtime_error);
  EXPECT_EQ(read_registration(f), old);
}

TEST(Registration, ApplyReplacesTheFourFieldsAndValidatesOverTheNominal) {
  render::DisplayParams d;
  d.lens_pitch_px = std::array<double, 2>{7, 7};
  const render::Registration r{.rotation_deg = 0.5, .lens_pitch_px = {}, .offset_x_mm = 0.1, .offset_y_mm = -0.2};
  const render::DisplayParams a = render::registered(d, r);
  EXPECT_EQ(a.rotation_deg, 0.5);
  EXPECT_FALSE(a.lens_pitch_px) << "no measured pitch in the registration: the nominal pitch";
  EXPECT_EQ(a.panel_offset_x_mm, 0.1);
  EXPECT_EQ(a.panel_offset_y_mm, -0.2);
  EXPECT_EQ(render::registration_of(a), r);
  EXPECT_EQ(render::registered(a, r), a);
  EXPECT_TRUE(render::validate_registration(r, d).empty());
  const auto issues = render::validate_registration(
      render::Registration{.rotation_deg = -46, .lens_pitch_px = {}, .offset_x_mm = 0, .offset_y_mm = 0}, d, "align.");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "align.rotation_deg");
  EXPECT_EQ(render::lens_pitch_px_of(render::DisplayParams{})[1], 1.08 / 0.15875);
}

}  // namespace
}  // namespace lippmann::formats
