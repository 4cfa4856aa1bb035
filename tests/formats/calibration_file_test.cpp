// The calibration file: round trip, a bad skin box, missing or corrupt files,
// and saves that a kill -9 at any instant leaves whole.

#include "formats/calibration_file.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <random>
#include <thread>

#include "formats/errors.h"
#include "tests/common/test_files.h"

namespace lippmann::formats {
namespace {

namespace fs = std::filesystem;
using test::read_text;
using test::temp_dir;
using test::write;

// ------------------------------------------------------------------ calibration file

Calibration sample_calibration(double angle_deg) {
  Calibration c;
  c.transform.rotation = calibration::rotation_from_degrees(angle_deg, 2 * angle_deg, -angle_deg) *
                         calibration::default_rig_to_display().rotation;
  c.transform.translation_mm = {angle_deg, -40, 468 + angle_deg};
  c.rms_mm = 0.5 + angle_deg;
  c.points = 6;
  c.fitted_at = "2026-12-13T00:00:00Z";
  return c;
}

TEST(CalibrationStore, RoundTripsExactly) {
  const fs::path d = temp_dir("roundtrip");
  const Calibration c = sample_calibration(3);
  save_calibration(calibration_path(d), c);
  const Calibration r = read_calibration(calibration_path(d));
  for (std::size_t i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(r.transform.rotation.m[i], c.transform.rotation.m[i]);
  EXPECT_DOUBLE_EQ(r.transform.translation_mm.z, c.transform.translation_mm.z);
  EXPECT_EQ(r.points, 6);
  EXPECT_EQ(r.source, calibration_path(d).string());
  EXPECT_FALSE(r.skin.has_value());  // none fitted: none saved, the rig file's box applies
  // No temporary file is left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(d)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);

  // With a renewed skin box: its chroma ranges come back; the rest of the
  // tracker's skin settings are not the calibration's and stay the base's.
  Calibration k = c;
  k.skin = vision::SkinParams{71, 119, 133, 188, 99, 99};
  k.skin_samples = 41234;
  save_calibration(calibration_path(d), k);
  const Calibration rk = read_calibration(calibration_path(d));
  ASSERT_TRUE(rk.skin.has_value());
  EXPECT_EQ(rk.skin_samples, 41234);
  vision::SkinParams base;
  base.median_px = 7;
  const vision::SkinParams applied = skin_with_calibration(base, rk);
  EXPECT_EQ(applied.cb_min, 71);
  EXPECT_EQ(applied.cb_max, 119);
  EXPECT_EQ(applied.cr_min, 133);
  EXPECT_EQ(applied.cr_max, 188);
  EXPECT_EQ(applied.median_px, 7);
  EXPECT_EQ(skin_with_calibration(base, c).cr_max, base.cr_max);
}

TEST(CalibrationStore, ABadSkinBoxNamesTheKeyAndTheValueAndMeansDefaults) {
  const fs::path d = temp_dir("badskin");
  const std::string head = calibration_text(sample_calibration(1));
  struct Case {
    std::string skin, key, fragment;
  };
  for (const Case& k : {Case{"[skin]\ncb = [120, 80]\ncr = [133, 173]\n", "cb", "min <= max"},
                        Case{"[skin]\ncb = [77, 127]\ncr = [133, 300]\n", "cr", "0..255"},
                        Case{"[skin]\ncb = [77, 127]\n", "cr", "is required"},
                        Case{"[skin]\ncb = [77, 127]\ncr = [133, 173]\nhue = 3\n", "hue", "unknown"}}) {
    write(d / "calibration.toml", head + k.skin);
    std::string warning;
    const Calibration c = load_calibration_or_default(d / "calibration.toml", warning);
    EXPECT_EQ(c.source, "default") << k.skin;
    EXPECT_FALSE(c.skin.has_value());
    EXPECT_NE(warning.find("calibration.toml"), std::string::npos) << warning;
    EXPECT_NE(warning.find(k.key), std::string::npos) << warning;
    EXPECT_NE(warning.find(k.fragment), std::string::npos) << warning;
  }
}

TEST(CalibrationStore, MissingOrCorruptMeansDefaultsAndAWarning) {
  const fs::path d = temp_dir("corrupt");
  std::string warning;
  Calibration c = load_calibration_or_default(d / "calibration.toml", warning);
  EXPECT_EQ(c.source, "default");
  EXPECT_NE(warning.find("no calibration saved"), std::string::npos);

  write(d / "calibration.toml", "version = 1\nrotation = [1, 0, 0, 0, 1");  // torn
  c = load_calibration_or_default(d / "calibration.toml", warning);
  EXPECT_EQ(c.source, "default");
  EXPECT_NE(warning.find("calibration.toml"), std::string::npos) << warning;

  write(d / "calibration.toml", "version = 1\nrotation = [2, 0, 0, 0, 1, 0, 0, 0, 1]\ntranslation_mm = [0, 0, 0]\n");
  c = load_calibration_or_default(d / "calibration.toml", warning);
  EXPECT_EQ(c.source, "default");
  EXPECT_NE(warning.find("rotation = [ 2, 0, 0"), std::string::npos) << warning;
  EXPECT_NE(warning.find("not orthonormal"), std::string::npos) << warning;
}

TEST(CalibrationStore, KillNineDuringSavesLeavesTheOldOrTheNewFileNeverATornOne) {
  const fs::path d = temp_dir("kill9");
  const fs::path file = calibration_path(d);
  const Calibration a = sample_calibration(1), b = sample_calibration(2);
  save_calibration(file, a);
  const std::string text_a = calibration_text(a), text_b = calibration_text(b);
  // Kill times up to 60 ms: an instrumented build (ASan) saves several times slower.
  std::mt19937 rng(42);
  int saw_b = 0;
  for (int round = 0; round < 25; ++round) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // Saves alternately, as fast as it can, until killed.
      for (long i = 0;; ++i) save_calibration(file, i % 2 ? a : b);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(200, 60000)(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    const std::string now = read_text(file);
    ASSERT_TRUE(now == text_a || now == text_b) << "round " << round << ": torn file:\n" << now;
    saw_b += now == text_b;
    EXPECT_NO_THROW(read_calibration(file));
    // The killed writer's temporary file may remain; it is never the file
    // read, and remove_stale_temporaries (at the daemon's start) removes it.
    remove_stale_temporaries(file);
    for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path(), file) << "left after the cleanup";
  }
  EXPECT_GT(saw_b, 0) << "the child never completed a save: the test did not exercise anything";
}

TEST(CalibrationStore, StaleTemporariesOfDeadWritersAreRemovedOthersKept) {
  // Issue 15: 120 calibration.toml.tmp.PID files stayed after 300 kills.
  const fs::path d = temp_dir("stale");
  const fs::path file = calibration_path(d);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // a PID that is no process now
  const std::string dead = std::to_string(child), live = std::to_string(::getppid()), own = std::to_string(::getpid());
  for (const std::string& name :
       {std::string("calibration.toml"), "calibration.toml.tmp." + dead, "calibration.toml.tmp." + own,
        "calibration.toml.tmp." + live, std::string("calibration.toml.tmp.12ab"), std::string("calibration.toml.tmp."),
        "status.json.tmp." + dead, std::string("notes.txt")})
    write(d / name, "x");
  EXPECT_EQ(remove_stale_temporaries(file), 2u);
  EXPECT_FALSE(fs::exists(d / ("calibration.toml.tmp." + dead)));
  EXPECT_FALSE(fs::exists(d / ("calibration.toml.tmp." + own)));  // an earlier process's, with this PID
  EXPECT_TRUE(fs::exists(d / ("calibration.toml.tmp." + live)));  // a live writer's, maybe saving now
  EXPECT_TRUE(fs::exists(d / "calibration.toml.tmp.12ab"));       // not a PID: not a temporary of ours
  EXPECT_TRUE(fs::exists(d / "calibration.toml.tmp."));
  EXPECT_TRUE(fs::exists(d / ("status.json.tmp." + dead)));  // another file's: its own call
  EXPECT_TRUE(fs::exists(file));
  EXPECT_EQ(remove_stale_temporaries(d / "status.json"), 1u);
  EXPECT_EQ(remove_stale_temporaries(d / "missing-dir" / "x.toml"), 0u);  // no directory: nothing, no throw
  fs::remove_all(d);
}

}  // namespace
}  // namespace lippmann::formats
