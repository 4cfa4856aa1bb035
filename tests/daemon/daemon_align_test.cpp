// Align mode (docs/alignment.md) in lippmannd as a process, through its
// control socket and `lippmann ctl`: the pattern on the panel is exactly
// alignment_pattern(display + registration); adjustments redraw it, values
// out of range are refused and change nothing; save writes
// display_registration.toml, which the next start loads and renders every
// scene with; a bad file at start is said in status and the daemon runs on
// the nominal display; a long press of next-scene toggles the mode.

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>

#include "formats/image_io.h"
#include "formats/registration_file.h"
#include "formats/scene_file.h"
#include "render/alignment_pattern.h"
#include "render/cpu_renderer.h"
#include "render/registration.h"
#include "tests/daemon/daemon_process.h"

namespace lippmann::daemon::test {
namespace {

using nlohmann::json;

/// What the panel shows now.
render::ImageRGBA8 shown(const DaemonProcess& d) {
  const std::string png = shown_png(d);
  EXPECT_FALSE(png.empty()) << "no screenshot";
  const fs::path f = d.dir() / "shot.png";
  std::ofstream(f, std::ios::binary | std::ios::trunc) << png;
  return formats::load_image(f);
}

/// The still scene rendered by a CpuRenderer of its own, on `registration`
/// applied over its display.
render::ImageRGBA8 scene_frame(const fs::path& scenes, const std::optional<render::Registration>& registration) {
  formats::LoadedScene s = formats::load_scene(scenes / "still" / "scene.toml");
  if (registration) {
    render::apply(*registration, s.scene.display);
    s = formats::finish_scene(std::move(s.scene), s.file);
  }
  render::CpuRenderer r(s.scene, s.effects);
  r.render();
  return r.frame();
}

std::string ctl(const DaemonProcess& d, const std::string& args) {
  const fs::path out = d.dir() / "ctl.out";
  const std::string cmd =
      std::string(LIPPMANN_BIN) + " ctl --socket " + d.socket().string() + " " + args + " >" + out.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::string text = read_text(out);
  EXPECT_EQ(rc, 0) << args << ": " << text;
  return text;
}

json wait_loaded(const DaemonProcess& d) {
  return d.wait_for([](const json& j) { return j["frames"].get<int>() >= 2 && !j["scene_loading"].get<bool>(); }, 30);
}

TEST(LippmanndAlign, ThePatternIsShownAdjustedSavedAndTheNextStartRendersTheSceneWithIt) {
  DaemonProcess d("align");
  const fs::path scenes = still_scenes(d);
  d.write_config(d.config_text("", scenes.string()));
  d.start({"--simulate"});
  json s = wait_loaded(d);
  ASSERT_FALSE(s.is_null()) << d.log();
  const fs::path file = formats::registration_path(d.dir() / "state");
  EXPECT_EQ(s["registration"]["source"], "none");
  EXPECT_EQ(s["registration"]["align"], "off");
  EXPECT_EQ(s["registration"]["saved"], true);
  EXPECT_EQ(s["registration"]["load_error"], nullptr);
  EXPECT_EQ(s["registration"]["file"], file.string());
  EXPECT_EQ(s["registration"]["rotation_deg"], 0.0);
  const render::DisplayParams nominal;  // the scene's (all [display] keys at their defaults)
  EXPECT_EQ(shown(d).pixels, scene_frame(scenes, std::nullopt).pixels);

  // Adjusting is done on the pattern.
  json r = d.request("align rotation +0.1");
  EXPECT_EQ(r["ok"], false) << r;
  EXPECT_NE(r["error"].get<std::string>().find("align on"), std::string::npos) << r;

  r = d.request("align on");
  ASSERT_EQ(r["ok"], true) << r;
  EXPECT_EQ(d.status()["registration"]["align"], "on");
  const render::ImageRGBA8 pattern0 = render::alignment_pattern(nominal, false);
  EXPECT_EQ(shown(d).pixels, pattern0.pixels);
  EXPECT_EQ(d.request("recalibrate")["ok"], false);  // not while aligning

  // Relative and absolute, through the socket and through lippmann ctl (a negative value is a value).
  render::Registration want;
  EXPECT_EQ(d.request("align rotation +0.3")["ok"], true);
  want.rotation_deg = 0.0 + 0.3;
  const std::string said = ctl(d, "align rotation -0.1");
  want.rotation_deg = want.rotation_deg + -0.1;
  EXPECT_NE(said.find("rotation_deg = 0.2"), std::string::npos) << said;
  r = d.request("align pitch-x +0.01");
  EXPECT_EQ(r["ok"], true) << r;
  want.lens_pitch_px = std::array<double, 2>{1.08 / 0.15875 + 0.01, 1.08 / 0.15875};
  EXPECT_EQ(d.request("align offset-y = 0.05")["ok"], true);
  want.offset_y_mm = 0.05;
  // Out of range: refused with the reason, nothing changed.
  r = d.request("align rotation = 50");
  EXPECT_EQ(r["ok"], false);
  EXPECT_NE(r["error"].get<std::string>().find("rotation_deg = 50: must be between -45 and 45"), std::string::npos)
      << r;
  r = d.request("align pitch = 0.5");
  EXPECT_EQ(r["ok"], false);
  EXPECT_NE(r["error"].get<std::string>().find("lens_pitch_px[0] = 0.5"), std::string::npos) << r;
  EXPECT_EQ(d.request("align rotation +nan")["ok"], false);
  // Within +-10 m but beside the panel (issue 26: it blanked the panel and
  // was saved): refused live, naming the overlap.
  r = d.request("align offset-x = 10000");
  EXPECT_EQ(r["ok"], false);
  EXPECT_NE(r["error"].get<std::string>().find("covers 0 % of the panel"), std::string::npos) << r;
  s = d.status();
  EXPECT_EQ(s["registration"]["rotation_deg"], want.rotation_deg);
  EXPECT_EQ(s["registration"]["lens_pitch_px"], json({(*want.lens_pitch_px)[0], (*want.lens_pitch_px)[1]}));
  EXPECT_EQ(s["registration"]["panel_offset_mm"], json({0.0, 0.05}));
  EXPECT_EQ(s["registration"]["saved"], false);
  EXPECT_EQ(s["registration"]["state"], "unsaved");
  const render::ImageRGBA8 pattern1 = render::alignment_pattern(render::registered(nominal, want), false);
  EXPECT_NE(pattern1.pixels, pattern0.pixels);
  EXPECT_EQ(shown(d).pixels, pattern1.pixels) << "the adjustments redraw the pattern";

  // Save: atomically, says where.
  const std::string saved = ctl(d, "align save");
  EXPECT_NE(saved.find("saved to " + file.string()), std::string::npos) << saved;
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(formats::read_registration(file), want);
  s = d.status();
  EXPECT_EQ(s["registration"]["source"], file.string());
  EXPECT_EQ(s["registration"]["saved"], true);

  // Reset goes back to the file.
  EXPECT_EQ(d.request("align rotation +1")["ok"], true);
  EXPECT_EQ(d.status()["registration"]["saved"], false);
  EXPECT_EQ(d.request("align reset")["ok"], true);
  EXPECT_EQ(d.status()["registration"]["rotation_deg"], want.rotation_deg);
  EXPECT_EQ(d.status()["registration"]["saved"], true);

  // Off: the scene, rendered with the registration.
  EXPECT_EQ(d.request("align off")["ok"], true);
  s = wait_loaded(d);
  ASSERT_FALSE(s.is_null());
  EXPECT_EQ(s["registration"]["align"], "off");
  const render::ImageRGBA8 registered_scene = scene_frame(scenes, want);
  EXPECT_NE(registered_scene.pixels, scene_frame(scenes, std::nullopt).pixels);
  EXPECT_EQ(shown(d).pixels, registered_scene.pixels);
  d.signal(SIGTERM);
  ASSERT_EQ(d.wait(20), 0) << d.log();

  // The next start loads the file and renders the scene with it.
  d.start({"--simulate"});
  s = wait_loaded(d);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["registration"]["source"], file.string());
  EXPECT_EQ(s["registration"]["saved"], true);
  EXPECT_EQ(s["registration"]["rotation_deg"], want.rotation_deg);
  EXPECT_EQ(shown(d).pixels, registered_scene.pixels);
  EXPECT_NE(d.log().find("display registration loaded from " + file.string()), std::string::npos);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

TEST(LippmanndAlign, ABadRegistrationFileAtStartIsSaidAndTheDaemonRunsOnTheNominalDisplay) {
  DaemonProcess d("align_bad");
  const fs::path scenes = still_scenes(d);
  const fs::path file = formats::registration_path(d.dir() / "state");
  fs::create_directories(file.parent_path());
  const std::string bad = "[registration]\nrotation_deg = 50.0\npanel_offset_mm = [0.0, 0.0]\n";
  std::ofstream(file) << bad;
  d.write_config(d.config_text("", scenes.string()));
  d.start({"--simulate"});
  const json s = wait_loaded(d);
  ASSERT_FALSE(s.is_null()) << d.log();
  const std::string error = s["registration"]["load_error"].is_string() ? s["registration"]["load_error"] : "";
  EXPECT_NE(error.find(file.string() + ": registration.rotation_deg = 50: must be between -45 and 45"),
            std::string::npos)
      << s["registration"];
  EXPECT_EQ(s["registration"]["source"], "none");
  EXPECT_NE(d.log().find("registration.rotation_deg = 50"), std::string::npos) << d.log();
  EXPECT_EQ(shown(d).pixels, scene_frame(scenes, std::nullopt).pixels);
  EXPECT_EQ(read_text(file), bad) << "the file stays as it was until a save";
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

TEST(LippmanndAlign, ALongPressOfNextSceneTogglesAlignModeAShortOneChangesTheScene) {
  DaemonProcess d("align_button");
  const fs::path scenes = still_scenes(d);
  fs::copy(fs::path(LIPPMANN_SOURCE_DIR) / "scenes" / "text", scenes / "text");
  d.write_config(d.config_text("", scenes.string()));
  d.start({"--simulate"});
  json s = wait_loaded(d);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["scene"], "still");
  EXPECT_EQ(d.request("test-button next_scene long")["ok"], true);
  EXPECT_EQ(d.status()["registration"]["align"], "on");
  EXPECT_EQ(shown(d).pixels, render::alignment_pattern(render::DisplayParams{}, false).pixels);
  EXPECT_EQ(d.request("test-button next_scene long")["ok"], true);
  EXPECT_EQ(d.status()["registration"]["align"], "off");
  EXPECT_EQ(d.request("test-button next_scene short")["ok"], true);
  EXPECT_FALSE(d.wait_for([](const json& j) { return j["scene"] == "text"; }, 20).is_null()) << d.log();
  EXPECT_EQ(d.status()["registration"]["align"], "off");
  EXPECT_NE(d.log().find("button next_scene (long press)"), std::string::npos);
  EXPECT_EQ(d.request("test-button bogus long")["ok"], false);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

}  // namespace
}  // namespace lippmann::daemon::test
