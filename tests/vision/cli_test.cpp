// The vision commands end to end through the real `lippmann` binary: synth
// writes a sequence, track reads it back, calibrate-stereo recovers a known
// rig from chessboard views rendered with it; bad input exits 2 with a message
// that names the file, key and value.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "formats/rig_file.h"
#include "synth/chessboard.h"
#include "tests/common/test_files.h"
#include "vision/triangulate.h"

namespace fs = std::filesystem;
using namespace lippmann::vision;
namespace synth = lippmann::synth;

namespace {

const std::string kBin = std::string(LIPPMANN_BINARY_DIR) + "/bin/lippmann";
const std::string kRig = std::string(LIPPMANN_SOURCE_DIR) + "/rigs/default.toml";

struct Output {
  int status;
  std::string out;
};

Output run(const std::string& args) {
  Output o{-1, ""};
  FILE* p = popen((kBin + " " + args + " 2>&1").c_str(), "r");
  if (!p) return o;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), int(buf.size()), p)) o.out += buf.data();
  const int st = pclose(p);
  o.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return o;
}

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("lippmann_vision_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

}  // namespace

// A folder of unrelated pairs (each its own scene: three walls in turn)
// never lets the room settle: track says so, and what to do.
TEST(VisionCli, UnrelatedPairsGetAHintToTrackOnColourAlone) {
  const fs::path dir = temp_dir("unrelated");
  const char* walls[3] = {"70,90,110", "200,200,190", "30,60,30"};
  for (int w = 0; w < 3; ++w) {
    const fs::path part = dir / ("wall" + std::to_string(w));
    ASSERT_EQ(run("synth --rig " + kRig + " --out " + part.string() + " --frames 3 --set arm --path random --seed " +
                  std::to_string(w + 3) + " --wall-rgb " + walls[w] + " --threads 2")
                  .status,
              0);
    for (int f = 0; f < 3; ++f)
      for (const char* side : {"left", "right"}) {
        char from[32], to[32];
        static_cast<void>(std::snprintf(from, sizeof from, "%06d.png", f));      // any int fits
        static_cast<void>(std::snprintf(to, sizeof to, "%06d.png", 3 * f + w));  // any int fits
        fs::create_directories(dir / side);
        fs::copy_file(part / side / from, dir / side / to);
      }
  }
  const Output t = run("track --rig " + kRig + " --left " + (dir / "left").string() + " --right " +
                       (dir / "right").string() + " --json");
  ASSERT_EQ(t.status, 0) << t.out;
  EXPECT_NE(t.out.find("the pairs look unrelated"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("--no-background tracks each pair on colour alone"), std::string::npos) << t.out;
  // On colour alone: no hint, and the hands are found.
  const Output c = run("track --rig " + kRig + " --left " + (dir / "left").string() + " --right " +
                       (dir / "right").string() + " --json --no-background");
  ASSERT_EQ(c.status, 0) << c.out;
  EXPECT_EQ(c.out.find("look unrelated"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("\"ok\":9"), std::string::npos) << c.out;
}

TEST(VisionCli, SynthThenTrack) {
  const fs::path dir = temp_dir("synth");
  const Output s =
      run("synth --rig " + kRig + " --out " + dir.string() + " --frames 6 --set arm --path sweep --threads 2");
  ASSERT_EQ(s.status, 0) << s.out;
  ASSERT_TRUE(fs::exists(dir / "left" / "000005.png"));
  ASSERT_TRUE(fs::exists(dir / "truth.jsonl"));
  std::vector<nlohmann::json> truth;
  std::ifstream tf(dir / "truth.jsonl");
  for (std::string line; std::getline(tf, line);) truth.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(truth.size(), 6u);

  // The same room without the hand: the background model starts from it.
  const fs::path room = temp_dir("synth_room");
  ASSERT_EQ(run("synth --rig " + kRig + " --out " + room.string() + " --frames 1 --no-hand --set arm").status, 0);
  const std::string room_pair =
      (room / "left" / "000000.png").string() + "," + (room / "right" / "000000.png").string();
  // Without it the sequence's first frames teach the model the room (the hand included): no tip.
  const Output learning = run("track --rig " + kRig + " --left " + (dir / "left").string() + " --right " +
                              (dir / "right").string() + " --json");
  ASSERT_EQ(learning.status, 0) << learning.out;
  EXPECT_NE(learning.out.find("\"status\":\"learning\""), std::string::npos) << learning.out;
  EXPECT_NE(learning.out.find("every pair was learning"), std::string::npos) << learning.out;
  EXPECT_NE(learning.out.find("--no-background"), std::string::npos) << learning.out;

  const Output t = run("track --rig " + kRig + " --left " + (dir / "left").string() + " --right " +
                       (dir / "right").string() + " --json --background " + room_pair);
  ASSERT_EQ(t.status, 0) << t.out;
  std::istringstream lines(t.out);
  std::vector<nlohmann::json> rows;
  for (std::string line; std::getline(lines, line);) rows.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(rows.size(), 7u);  // six pairs and the summary
  for (int i = 0; i < 6; ++i) {
    const auto& r = rows[std::size_t(i)];
    EXPECT_EQ(r["frame"], i);
    ASSERT_EQ(r["status"], "ok");
    for (const char* k : {"left", "right", "tip_mm", "candidates", "track_us"}) EXPECT_TRUE(r.contains(k)) << k;
    double err = 0;
    for (int k = 0; k < 3; ++k)
      err += std::pow(r["tip_mm"][k].get<double>() - truth[std::size_t(i)]["tip_mm"][k].get<double>(), 2);
    EXPECT_LT(std::sqrt(err), 8.0) << "frame " << i;
    EXPECT_LE(r["candidates"]["left"].size(), 5u);
  }
  EXPECT_EQ(rows[6]["summary"], true);
  EXPECT_EQ(rows[6]["ok"], 6);

  // The same frames as two MJPEG videos (OpenCV's built-in writer).
  for (const char* side : {"left", "right"}) {
    cv::VideoWriter w((dir / (std::string(side) + ".avi")).string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30,
                      cv::Size(640, 480));
    if (!w.isOpened()) GTEST_SKIP() << "needs OpenCV's MJPEG video writer";
    for (int i = 0; i < 6; ++i) {
      char name[32];
      static_cast<void>(std::snprintf(name, sizeof name, "%06d.png", i));  // any int fits
      w.write(cv::imread((dir / side / name).string()));
    }
  }
  const Output v = run("track --rig " + kRig + " --left " + (dir / "left.avi").string() + " --right " +
                       (dir / "right.avi").string() + " --json --background " + room_pair);
  ASSERT_EQ(v.status, 0) << v.out;
  EXPECT_NE(v.out.find("\"ok\":6"), std::string::npos) << v.out;

  // A single image pair works too; mismatched inputs are exit 2.
  const Output one = run("track --rig " + kRig + " --left " + (dir / "left" / "000000.png").string() + " --right " +
                         (dir / "right" / "000000.png").string() + " --json");
  EXPECT_EQ(one.status, 0) << one.out;
  const Output mismatch = run("track --rig " + kRig + " --left " + (dir / "left").string() + " --right " +
                              (dir / "right" / "000000.png").string());
  EXPECT_EQ(mismatch.status, 2);
  EXPECT_NE(mismatch.out.find("frames"), std::string::npos) << mismatch.out;
  write_file(dir / "broken.png", "not a png");
  const Output broken = run("track --rig " + kRig + " --left " + (dir / "broken.png").string() + " --right " +
                            (dir / "right" / "000000.png").string());
  EXPECT_EQ(broken.status, 2) << broken.out;
  const Output missing = run("track --rig " + kRig + " --left /nonexistent --right " + (dir / "right").string());
  EXPECT_EQ(missing.status, 2);
  // A PNG whose header claims 30000 x 30000 pixels (33 bytes) is refused from its header, naming the limit.
  const std::string bomb_header =
      std::string("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\x75\x30\0\0\x75\x30\x08\x02\0\0\0", 29);
  write_file(dir / "bomb.png", bomb_header + std::string(4, '\0'));
  const Output bomb = run("track --rig " + kRig + " --left " + (dir / "bomb.png").string() + " --right " +
                          (dir / "right" / "000000.png").string());
  EXPECT_EQ(bomb.status, 2) << bomb.out;
  EXPECT_NE(bomb.out.find("30000 x 30000"), std::string::npos) << bomb.out;
  fs::remove_all(dir);
}

// A recorded sequence tracked with its real timing (--timestamps): a still
// hand gives the same tips as when the views are taken as simultaneous, and
// each tip says the instant it is for. A file that does not fit the sequence
// is refused naming the file, the line and the value, before any pair.
TEST(VisionCli, TrackWithTheTimesOfARecording) {
  const fs::path dir = temp_dir("times");
  ASSERT_EQ(
      run("synth --rig " + kRig + " --out " + (dir / "one").string() + " --frames 1 --set arm --path sweep --threads 2")
          .status,
      0);
  ASSERT_EQ(run("synth --rig " + kRig + " --out " + (dir / "room").string() + " --frames 1 --no-hand --set arm").status,
            0);
  // A still hand: one pair, four times.
  for (const char* side : {"left", "right"}) {
    fs::create_directories(dir / "still" / side);
    for (int i = 0; i < 4; ++i)
      fs::copy_file(dir / "one" / side / "000000.png", dir / "still" / side / ("00000" + std::to_string(i) + ".png"));
  }
  const std::string track = "track --rig " + kRig + " --left " + (dir / "still" / "left").string() + " --right " +
                            (dir / "still" / "right").string() + " --json --background " +
                            (dir / "room" / "left" / "000000.png").string() + "," +
                            (dir / "room" / "right" / "000000.png").string();
  auto rows = [](const std::string& out) {
    std::vector<nlohmann::json> r;
    std::istringstream lines(out);
    for (std::string line; std::getline(lines, line);) r.push_back(nlohmann::json::parse(line));
    return r;
  };
  const Output simultaneous = run(track);
  ASSERT_EQ(simultaneous.status, 0) << simultaneous.out;
  // 30 frames a second, the right camera 15 ms behind the left.
  const fs::path times = dir / "times.txt";
  write_file(times,
             "# left_ns right_ns\n"
             "5000000000 5015000000\n"
             "5033333333 5048333333  # a comment\n"
             "\n"
             "5066666667 5081666667\n"
             "5100000000 5115000000\n");
  const Output timed = run(track + " --timestamps " + times.string());
  ASSERT_EQ(timed.status, 0) << timed.out;
  const auto a = rows(simultaneous.out), b = rows(timed.out);
  ASSERT_EQ(a.size(), 5u);
  ASSERT_EQ(b.size(), 5u);
  const std::int64_t left_ns[] = {5'000'000'000, 5'033'333'333, 5'066'666'667, 5'100'000'000};
  for (std::size_t i = 0; i < 4; ++i) {
    ASSERT_EQ(a[i]["status"], "ok") << i;
    ASSERT_EQ(b[i]["status"], "ok") << i;
    // Within 0.1 mm: the first pair is found on the full frame and the next
    // ones in the region of interest, whose tips differ by up to 0.07 px, and
    // the right view's motion through them is interpolated 15 ms back.
    for (std::size_t k = 0; k < 3; ++k)
      EXPECT_NEAR(b[i]["tip_mm"][k].get<double>(), a[i]["tip_mm"][k].get<double>(), 0.1) << i;
    // Without times, both views at frame / fps; with them, an instant of the pair's.
    EXPECT_EQ(a[i]["tip_time_ns"].get<std::int64_t>(), std::llround(double(i) * 1e9 / 30)) << i;
    const auto t = b[i]["tip_time_ns"].get<std::int64_t>();
    EXPECT_GE(t, left_ns[i]) << i;
    EXPECT_LE(t, left_ns[i] + 15'000'000) << i;
  }

  auto refused = [&](const std::string& name, const std::string& text, const std::string& expected) {
    write_file(dir / name, text);
    const Output r = run(track + " --timestamps " + (dir / name).string());
    EXPECT_EQ(r.status, 2) << name << ": " << r.out;
    EXPECT_NE(r.out.find((dir / name).string() + ": " + expected), std::string::npos) << name << ": " << r.out;
    EXPECT_EQ(r.out.find("\"frame\""), std::string::npos) << name << ": a pair was tracked first\n" << r.out;
  };
  refused("short.txt", "1 2\n3 4\n# the end\n5 6\n",
          "line 4: the last of the file's 3 pairs of times, but the sequence has 4 pairs");
  refused("long.txt", "1 2\n3 4\n5 6\n7 8\n9 10\n",
          "line 5: pair 5 of the file's 5 pairs of times, but the sequence has only 4 pairs");
  refused("word.txt", "1 2\n3 four\n5 6\n7 8\n", "line 2 = four: not a time");
  refused("backwards.txt", "1 2\n3 4\n2 6\n7 8\n", "line 3 = 2: the left time does not increase (line 2 has 3)");
  refused("empty.txt", "# no pairs\n", "no times");
  const Output none = run(track + " --timestamps " + (dir / "nonexistent.txt").string());
  EXPECT_EQ(none.status, 2) << none.out;
  EXPECT_NE(none.out.find("nonexistent.txt: cannot be read"), std::string::npos) << none.out;
  fs::remove_all(dir);
}

TEST(VisionCli, SynthInARoom) {
  // A photo on the wall, two hand-free frames first: those frames say so and carry no truth.
  const fs::path dir = temp_dir("room");
  const std::string photo = "/usr/share/doc/opencv-doc/examples/data/fruits.jpg";
  const Output s = run("synth --rig " + kRig + " --out " + dir.string() + " --frames 4 --set arm --path sweep" +
                       " --background " + photo + " --hand-free 2 --noise 2 --threads 2");
  ASSERT_EQ(s.status, 0) << s.out;
  std::vector<nlohmann::json> truth;
  std::ifstream tf(dir / "truth.jsonl");
  for (std::string line; std::getline(tf, line);) truth.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(truth.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const auto& t = truth[std::size_t(i)];
    EXPECT_EQ(t["hand"], i >= 2) << i;
    for (const char* k : {"tip_mm", "left", "right", "direction"}) EXPECT_EQ(t[k].is_null(), i < 2) << i << " " << k;
  }
  EXPECT_NE(lippmann::test::read_text(dir / "rig.toml").find("--background " + photo), std::string::npos);
  // The photo is on the wall: the hand-free frame is mostly not the plain wall's colour.
  const cv::Mat left = cv::imread((dir / "left" / "000000.png").string());
  ASSERT_FALSE(left.empty());
  EXPECT_GT(cv::norm(left, cv::Mat(left.size(), left.type(), cv::Scalar(110, 90, 70)), cv::NORM_L1) / left.total(),
            60.0);

  // No hand at all, someone walking past.
  const fs::path none = temp_dir("room_none");
  const Output n =
      run("synth --rig " + kRig + " --out " + none.string() + " --frames 3 --no-hand --person --threads 2");
  ASSERT_EQ(n.status, 0) << n.out;
  std::ifstream nf(none / "truth.jsonl");
  int lines = 0;
  for (std::string line; std::getline(nf, line); ++lines) {
    const auto t = nlohmann::json::parse(line);
    EXPECT_EQ(t["hand"], false);
    EXPECT_TRUE(t.contains("person_x_mm"));
  }
  EXPECT_EQ(lines, 3);

  // Errors name the file or the value; exit 2.
  const Output missing =
      run("synth --rig " + kRig + " --out " + none.string() + " --frames 1 --background /nonexistent.jpg");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.out.find("/nonexistent.jpg"), std::string::npos) << missing.out;
  write_file(none / "broken.jpg", "not a jpeg");
  const Output broken = run("synth --rig " + kRig + " --out " + none.string() + " --frames 1 --background " +
                            (none / "broken.jpg").string());
  EXPECT_EQ(broken.status, 2);
  EXPECT_NE(broken.out.find("broken.jpg"), std::string::npos) << broken.out;
  const Output rgb = run("synth --rig " + kRig + " --out " + none.string() + " --frames 1 --wall-rgb 300,1,1");
  EXPECT_EQ(rgb.status, 2);
  EXPECT_NE(rgb.out.find("--wall-rgb 300,1,1"), std::string::npos) << rgb.out;
  const Output both = run("synth --rig " + kRig + " --out " + none.string() + " --frames 1 --no-hand --hand-free 1");
  EXPECT_EQ(both.status, 2) << both.out;
  fs::remove_all(dir);
  fs::remove_all(none);
}

TEST(VisionCli, RigFileErrorsNameFileKeyAndValue) {
  const fs::path dir = temp_dir("rigerr");
  struct Case {
    std::string text, expect;
  };
  for (const Case& c : {Case{"[rig]\nmodel = \"stereo\"\n", "rig.model = 'stereo'"},
                        Case{"[rig]\nbaseline_mm = 0\n", "rig.baseline_mm = 0"},
                        Case{"[rig]\nconverge_deg = [5, 80]\n", "rig.converge_deg"},
                        Case{"[rig]\n[skin]\ncr = [180, 140]\n", "skin.cr"},
                        Case{"[rig]\n[skin]\nmedian_px = 4\n", "skin.median_px = 4"},
                        Case{"[rig]\n[tracking]\nroi_half_px = 2\n", "tracking.roi_half_px = 2"},
                        Case{"[rig]\n[tracking]\nedge_chords = 2\n", "tracking.edge_chords = 2"},
                        Case{"[rig]\nfocal = 554\n", "rig.focal = 554: unknown key"},
                        Case{"[rig]\nmodel = \"calibrated\"\n", "rig.left"}, Case{"[camera]\n", "rig"}}) {
    write_file(dir / "bad.toml", c.text);
    const Output o = run("track --rig " + (dir / "bad.toml").string() + " --left x --right y");
    EXPECT_EQ(o.status, 2) << c.text;
    EXPECT_NE(o.out.find((dir / "bad.toml").string()), std::string::npos) << o.out;
    EXPECT_NE(o.out.find(c.expect), std::string::npos) << "want '" << c.expect << "' in: " << o.out;
  }
  fs::remove_all(dir);
}

TEST(VisionCli, CalibrateStereoRecoversAKnownRig) {
  // The seed's rig renders a 9x6 board (25 mm squares) in 14 poses.
  Rig truth;
  const fs::path dir = temp_dir("calib");
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  const int cols = 9, rows = 6;
  const double sq = 25;
  int views = 0;
  for (int i = 0; i < 14; ++i) {
    const double yaw = deg_to_rad(-25 + 50.0 * (i % 5) / 4), pitch = deg_to_rad(-20 + 40.0 * (i % 3) / 2);
    const double roll = deg_to_rad((i % 2 ? 8 : -8));
    const Vec3 centre{50 + 40.0 * ((i % 4) - 1.5), 520 + 40.0 * (i % 3), 25.0 * ((i % 3) - 1)};
    auto rot = [&](Vec3 p) {
      // roll about Y, pitch about X, yaw about Z
      Vec3 q{p.x * std::cos(roll) + p.z * std::sin(roll), p.y, -p.x * std::sin(roll) + p.z * std::cos(roll)};
      q = {q.x, q.y * std::cos(pitch) - q.z * std::sin(pitch), q.y * std::sin(pitch) + q.z * std::cos(pitch)};
      return Vec3{q.x * std::cos(yaw) - q.y * std::sin(yaw), q.x * std::sin(yaw) + q.y * std::cos(yaw), q.z};
    };
    synth::BoardPose pose;
    pose.axis_u = rot({1, 0, 0});
    pose.axis_v = rot({0, 0, -1});
    pose.origin_mm = centre - ((cols + 3) * sq / 2) * pose.axis_u - ((rows + 3) * sq / 2) * pose.axis_v;
    char name[32];
    static_cast<void>(std::snprintf(name, sizeof name, "view%02d.png", i));  // any int fits
    for (int c = 0; c < 2; ++c) {
      BgrImage img = synth::render_chessboard(truth, c, pose, cols, rows, sq, 3);
      cv::Mat m(img.height, img.width, CV_8UC3, img.pixels.data());
      ASSERT_TRUE(cv::imwrite((dir / (c ? "right" : "left") / name).string(), m));
    }
    ++views;
  }
  const fs::path out = dir / "calibrated.toml";
  const Output o = run("calibrate-stereo --pattern 9x6 --square-mm 25 --left " + (dir / "left").string() + " --right " +
                       (dir / "right").string() + " --out " + out.string());
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("reprojection RMS"), std::string::npos) << o.out;
  std::cout << o.out.substr(o.out.find("reprojection RMS"));
  const lippmann::formats::RigFile rf = lippmann::formats::load_rig_file(out);
  ASSERT_EQ(rf.rig.model, Rig::Model::calibrated);
  EXPECT_NEAR(norm(rf.rig.translation_mm), 100.0, 1.0) << o.out;
  for (int c = 0; c < 2; ++c) {
    EXPECT_NEAR(rf.rig.camera[std::size_t(c)].fx_px, 554, 554 * 0.01);
    EXPECT_NEAR(rf.rig.camera[std::size_t(c)].cx_px, 319.5, 3.0);
  }
  // Points triangulated through the calibration land where they are, up to
  // the small rotation of the rig frame that the estimated baseline direction
  // brings (the frame is built from it): distances between them are kept to
  // 1 mm, positions to 1% of the depth.
  const std::vector<Vec3> pts{{50, 450, 30}, {0, 350, -40}, {120, 600, 60}, {-30, 500, 80}};
  std::vector<Vec3> got;
  for (const Vec3 p : pts) {
    const Triangulation t = triangulate(rf.rig, *project(truth, 0, p), *project(truth, 1, p));
    ASSERT_EQ(t.status, TriangulationStatus::ok);
    EXPECT_LT(norm(*t.point_mm - p), 0.01 * p.y) << p.x << " " << p.y << " " << p.z;
    got.push_back(*t.point_mm);
  }
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = i + 1; j < pts.size(); ++j) EXPECT_NEAR(norm(got[i] - got[j]), norm(pts[i] - pts[j]), 1.0);

  // Too few usable views: a clear error, exit 2.
  const fs::path few = dir / "few";
  fs::create_directories(few / "l");
  fs::create_directories(few / "r");
  for (int i = 0; i < 3; ++i) {
    char name[32];
    static_cast<void>(std::snprintf(name, sizeof name, "view%02d.png", i));  // any int fits
    fs::copy_file(dir / "left" / name, few / "l" / name);
    fs::copy_file(dir / "right" / name, few / "r" / name);
  }
  const Output f = run("calibrate-stereo --pattern 9x6 --square-mm 25 --left " + (few / "l").string() + " --right " +
                       (few / "r").string() + " --out " + (dir / "x.toml").string());
  EXPECT_EQ(f.status, 2) << f.out;
  EXPECT_NE(f.out.find("at least"), std::string::npos) << f.out;
  fs::remove_all(dir);
}
