// lippmannd against hostile or merely slow clients and careless operators
// (issue 15): the loop keeps its frame rate while clients trickle, hold
// connections open or storm it with SIGHUPs, and what it prints and serves
// stays well-formed with a scene whose name is not UTF-8.
//
// Frame rates are compared as ratios within one run (the unloaded rate is
// measured first, on the same machine, seconds before); the bound is loose
// (half) because the machine is shared, while the defect it guards against
// took the loop to 0.07 frames a second.

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>

#include <atomic>
#include <cstring>
#include <fstream>
#include <iostream>

#include "common/errno_text.h"
#include "common/utf8.h"
#include "formats/calibration_file.h"
#include "formats/image_io.h"
#include "formats/scene_file.h"
#include "tests/daemon/daemon_process.h"
#include "tests/daemon/notify_sink.h"

namespace lippmann::daemon::test {
namespace {

using nlohmann::json;

/// Frames presented, from the status file the daemon writes every second
/// (read from the file: a storm of clients may keep the socket busy).
long frames_of(const fs::path& status_file) {
  try {
    return json::parse(read_text(status_file))["frames"].get<long>();
  } catch (const std::exception&) {
    return -1;
  }
}

/// Frames per second over `seconds`, from the status file.
double rate_over(const fs::path& status_file, double seconds) {
  const long f0 = frames_of(status_file);
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const long f1 = frames_of(status_file);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return f0 < 0 || f1 < 0 ? -1 : double(f1 - f0) / dt;
}

int connect_to(const fs::path& socket) {
  // Non-blocking: a connect to a full backlog fails (EAGAIN) instead of waiting.
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, socket.c_str(), sizeof a.sun_path - 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

TEST(LippmanndHostile, SlowAndHalfOpenClientsDoNotSlowTheLoop) {
  DaemonProcess d("hostile_clients");
  d.write_config(d.config_text("[output]\nevery = 0\n"));
  const fs::path out = d.dir() / "out";
  d.start({"--simulate", "--output-dir", out.string()});
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["frames"].get<int>() >= 20; }, 30).is_null()) << d.log();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // a status file with frames in it
  const double unloaded = rate_over(out / "status.json", 3.0);
  ASSERT_GT(unloaded, 1.0) << d.log();

  // Three slowloris clients (a byte every 150 ms, never a newline,
  // reconnecting when dropped) and 100 connections that never send anything.
  std::atomic<bool> stop{false};
  std::vector<std::thread> slow;
  slow.reserve(3);
  for (int k = 0; k < 3; ++k)
    slow.emplace_back([&] {
      int fd = -1;
      while (!stop) {
        if (fd < 0) fd = connect_to(d.socket());
        if (fd >= 0 && ::send(fd, "s", 1, MSG_NOSIGNAL) != 1) {
          ::close(fd);
          fd = -1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(150));
      }
      if (fd >= 0) ::close(fd);
    });
  std::vector<int> idle;
  idle.reserve(100);
  for (int k = 0; k < 100; ++k) idle.push_back(connect_to(d.socket()));
  const double loaded = rate_over(out / "status.json", 4.0);
  stop = true;
  for (auto& t : slow) t.join();
  for (const int fd : idle)
    if (fd >= 0) ::close(fd);

  EXPECT_GT(loaded, 0.5 * unloaded) << "unloaded " << unloaded << " fps, loaded " << loaded << " fps";
  // The socket serves again, and says what it refused.
  const json s = d.wait_for([](const json& j) { return j["control"]["connections"].get<int>() <= 1; }, 10);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_GT(s["control"]["refused_busy"].get<int>(), 0) << s["control"];
  EXPECT_GT(s["control"]["timed_out"].get<int>(), 0) << s["control"];
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

TEST(LippmanndHostile, ASighupStormIsOneReloadASecondAndTheLoopGoesOn) {
  DaemonProcess d("sighup_storm");
  d.write_config(d.config_text("[output]\nevery = 0\n"));
  const fs::path out = d.dir() / "out";
  d.start({"--simulate", "--output-dir", out.string()});
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["frames"].get<int>() >= 20; }, 30).is_null()) << d.log();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const double unloaded = rate_over(out / "status.json", 3.0);
  ASSERT_GT(unloaded, 1.0) << d.log();
  const long f0 = frames_of(out / "status.json");
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 1000; ++k) {  // 1000 in 4 s
    d.signal(SIGHUP);
    std::this_thread::sleep_for(std::chrono::milliseconds(4));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the last reload, and a status file after it
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double loaded = double(frames_of(out / "status.json") - f0) / dt;
  EXPECT_GT(loaded, 0.5 * unloaded) << "unloaded " << unloaded << " fps, storm " << loaded << " fps";
  const std::string log = d.log();
  std::size_t reloads = 0;
  for (auto p = log.find("configuration reloaded"); p != std::string::npos;
       p = log.find("configuration reloaded", p + 1))
    ++reloads;
  EXPECT_GE(reloads, 1U) << log;
  EXPECT_LE(double(reloads), dt + 2) << log;  // about one a second
  EXPECT_NE(log.find("coalesced"), std::string::npos) << log;
  EXPECT_FALSE(d.status().is_null());
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

/// How often `text` occurs in `log`.
std::size_t count_of(const std::string& log, const std::string& text) {
  std::size_t n = 0;
  for (auto p = log.find(text); p != std::string::npos; p = log.find(text, p + 1)) ++n;
  return n;
}

// Issue 26: the reload verb bypassed the SIGHUP coalescing (674 reloads in
// 10 s, the tracked share 0.91 -> 0.06). Now a storm of verbs from two
// clients is one reload a second, and `lippmannd --reload` (the unit's
// ExecReload) asked in the middle of it still gets a real answer.
TEST(LippmanndHostile, AReloadVerbStormIsCoalescedAndExecReloadStillGetsAnAnswer) {
  DaemonProcess d("reload_verb_storm");
  d.write_config(d.config_text("[output]\nevery = 0\n"));
  d.start({"--simulate"});
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["frames"].get<int>() >= 10; }, 30).is_null()) << d.log();
  std::atomic<bool> stop{false};
  std::atomic<int> answered{0}, retry{0};
  auto storm = [&] {
    while (!stop) {
      const json r = d.request_once("reload");
      if (r.is_null()) continue;
      ++answered;
      if (r.contains("retry_after_ms")) {
        ++retry;
        EXPECT_EQ(r["busy"], true) << r;
        EXPECT_EQ(r["retry"].get<std::string>().rfind("reload since ", 0), 0U) << r;
      }
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  std::thread a(storm), b(storm);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const std::string cmd = std::string(LIPPMANND_BIN) + " --reload --config " + d.config_file().string() + " >'" +
                          (d.dir() / "reload.out").string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  stop = true;
  a.join();
  b.join();
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc, 0) << read_text(d.dir() / "reload.out");
  EXPECT_NE(read_text(d.dir() / "reload.out").find("configuration reloaded"), std::string::npos)
      << read_text(d.dir() / "reload.out");
  const std::string log = d.log();
  const std::size_t reloads = count_of(log, "configuration reloaded (generation");
  EXPECT_GE(answered.load(), 20) << "the storm was not a storm";
  EXPECT_GT(retry.load(), answered.load() / 2) << answered << " answered";
  EXPECT_GE(reloads, 2U) << log;
  EXPECT_LE(double(reloads), dt + 2) << answered << " verbs in " << dt << " s\n" << log;  // about one a second
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

// Issue 26 (found by the soak): a peer connecting faster than control.sock
// accepts (64 a second) kept its backlog full, and root's status waited
// behind it: 1 of 6 seconds got an answer. Root and the daemon's user now
// ask through admin.sock. A thread floods control.sock with non-blocking
// connects; `lippmannd --reload` (as systemctl reload runs it) and
// `lippmann ctl status`, both given control.sock, answer meanwhile.
TEST(LippmanndHostile, AConnectionFloodOnControlSockDoesNotStopReloadOrRootsStatus) {
  DaemonProcess d("connection_flood");
  d.write_config(d.config_text("[output]\nevery = 0\n"));
  d.start({"--simulate"});
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["frames"].get<int>() >= 10; }, 30).is_null()) << d.log();
  const fs::path admin = d.socket().parent_path() / "admin.sock";
  struct stat st {};
  ASSERT_EQ(::stat(admin.c_str(), &st), 0) << d.log();
  EXPECT_EQ(st.st_mode & 0777, 0600U);
  std::atomic<bool> stop{false};
  std::atomic<long> flooded{0};
  std::thread flood([&] {
    std::vector<int> open;
    while (!stop) {
      if (const int fd = connect_to(d.socket()); fd >= 0) {
        static_cast<void>(::send(fd, "status\n", 7, MSG_NOSIGNAL));
        open.push_back(fd);
        ++flooded;
      } else {
        std::this_thread::yield();
      }
      if (open.size() > 400) {
        for (std::size_t i = 0; i < 200; ++i) ::close(open[i]);
        open.erase(open.begin(), open.begin() + 200);
      }
    }
    for (const int fd : open) ::close(fd);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const fs::path out = d.dir() / "flood.out";
  const std::string reload =
      std::string(LIPPMANND_BIN) + " --reload --socket " + d.socket().string() + " >'" + out.string() + "' 2>&1";
  const int reload_rc = std::system(reload.c_str());
  const std::string reload_said = read_text(out);
  const std::string status =
      std::string(LIPPMANN_BIN) + " ctl --socket " + d.socket().string() + " status >'" + out.string() + "' 2>&1";
  const int status_rc = std::system(status.c_str());
  const std::string status_said = read_text(out);
  // Root's status with a deadline of 1 s, as the soak's sampler asks: behind
  // control.sock's full backlog (64 at 64 a second) most would miss it.
  int prompt = 0;
  std::string missed;
  for (int i = 0; i < 10; ++i) {
    try {
      prompt += json::parse(control_request(preferred_socket(d.socket()), "status", 1.0).json).contains("frames");
    } catch (const std::exception& e) {
      missed = e.what();
    }
  }
  stop = true;
  flood.join();
  EXPECT_GT(flooded.load(), 200) << "the flood was not a flood";
  EXPECT_EQ(reload_rc, 0) << reload_said;
  EXPECT_NE(reload_said.find("configuration reloaded"), std::string::npos) << reload_said;
  EXPECT_EQ(status_rc, 0) << status_said;
  EXPECT_GE(prompt, 9) << "of 10 statuses within 1 s; " << missed;
  const json s = d.status();
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_GE(s["control"]["throttled"].get<int>(), 5) << "control.sock's budget was spent during the flood: " << s;
  EXPECT_NE(d.log().find("admin.sock"), std::string::npos) << "the log names both sockets";
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

// Issue 26: every reload rebuilt the tracker (one SIGHUP: 59 frames of
// `learning`, the boat at home). A reload that changes nothing the tracker
// is made from keeps it; one that does (the skew model) makes a new one.
TEST(LippmanndHostile, AReloadThatChangesNothingTheTrackerUsesKeepsTheLearnedRoom) {
  DaemonProcess d("reload_keeps_tracker");
  d.write_config(d.config_text("[output]\nevery = 0\n"));
  d.start({"--simulate"});
  ASSERT_FALSE(d.wait_for_room(30).is_null()) << d.log();
  // Status polled every 50 ms from each SIGHUP on, for 1.2 s (each SIGHUP
  // its own reload): how many polls said `learning`.
  auto learning_after = [&](int sighups) {
    int learning = 0;
    for (int k = 0; k < sighups; ++k) {
      d.signal(SIGHUP);
      for (int i = 0; i < 24; ++i) {
        const json s = d.status();
        if (!s.is_null() && s["fingertip"]["track"] == "learning") ++learning;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
    return learning;
  };
  const std::size_t before = count_of(d.log(), "configuration reloaded");
  EXPECT_EQ(learning_after(3), 0) << d.log();
  EXPECT_EQ(count_of(d.log(), "configuration reloaded"), before + 3) << d.log();
  EXPECT_EQ(count_of(d.log(), "the tracker is new"), 0U) << d.log();
  // The skew model reaches the tracker: a new one, which learns the room.
  d.write_config(d.config_text("[output]\nevery = 0\n[filter]\nskew_model = \"velocity\"\n"));
  EXPECT_GT(learning_after(1), 0) << d.log();
  EXPECT_EQ(count_of(d.log(), "the tracker is new"), 1U) << d.log();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

// Issue 26: a loop of next-scene requests held the frame rate at 0.66-0.76
// of quiet. Now at most two a second start a load; the rest are told when
// to ask again.
TEST(LippmanndHostile, NextSceneIsRateLimitedWithARetryAndTheLoopKeepsItsRate) {
  DaemonProcess d("next_scene_storm");
  d.write_config(d.config_text("[output]\nevery = 0\n"));
  const fs::path out = d.dir() / "out";
  d.start({"--simulate", "--output-dir", out.string()});
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["frames"].get<int>() >= 20; }, 30).is_null()) << d.log();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const double quiet = rate_over(out / "status.json", 3.0);
  std::atomic<bool> stop{false};
  std::atomic<int> ok{0}, retry{0};
  std::thread storm([&] {
    while (!stop) {
      const json r = d.request_once("next-scene");
      if (r.is_null()) continue;
      if (r["ok"] == true) ++ok;
      if (r.contains("retry_after_ms")) {
        ++retry;
        EXPECT_LE(r["retry_after_ms"].get<int>(), 500) << r;
      }
    }
  });
  const double loaded = rate_over(out / "status.json", 4.0);
  stop = true;
  storm.join();
  EXPECT_GE(ok.load(), 4) << retry;
  EXPECT_LE(ok.load(), 12) << "at most two a second over about 5 s; " << retry << " told to retry";
  EXPECT_GT(retry.load(), ok.load());
  EXPECT_GT(loaded, 0.5 * quiet) << "quiet " << quiet << " fps, storm " << loaded << " fps";
  const json s = d.status();
  EXPECT_GT(s["control"]["rate_limited"]["next-scene"].get<int>(), 0) << s["control"];
  // `lippmann ctl next-scene` retries by itself: asked right after a load
  // started, it is told to wait, waits, and succeeds.
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  ASSERT_EQ(d.request_once("next-scene")["ok"], true);
  EXPECT_EQ(d.request_once("next-scene")["busy"], true);
  const std::string cmd = std::string(LIPPMANN_BIN) + " ctl --socket " + d.socket().string() + " next-scene >/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

// Issue 26, defect 6: on an 8192 x 5120 panel a screenshot's PNG took the
// loop 1.26 s, and four clients asking in a loop held the frame rate at
// 0.30 of quiet. Encoded off the loop (and at most four PNG replies a
// second): the loop never stops for an encode. Measured by the longest gap
// between watchdog kicks (a 400 ms watchdog: kicks every 100 ms while
// frames flow); on this 2-core machine the frame rate itself also pays for
// the clients' and the encoder's CPU, so it is reported, not asserted.
TEST(LippmanndHostile, AScreenshotStormOnTheLargestPanelNeverStopsTheLoop) {
  DaemonProcess d("screenshot_storm");
  NotifySink sink(d.dir() / "notify.sock");
  d.write_config(d.config_text("[output]\nevery = 0\n[display]\npanel_px = [8192, 5120]\n"));
  const fs::path out = d.dir() / "out";
  d.start({"--simulate", "--output-dir", out.string()},
          {"NOTIFY_SOCKET=" + (d.dir() / "notify.sock").string(), "WATCHDOG_USEC=400000"});
  // One screenshot first: its copy faults in the snapshot buffer (160 MiB,
  // 0.37 s here, once in the daemon's life); the storm's copies are then
  // memcpy into warm pages (9 ms). The notifications are read all along (a
  // full socket would hold the loop).
  std::thread warm_up([&] {
    std::string png;
    d.request("screenshot", &png);
  });
  sink.collect(3.0);
  warm_up.join();
  const long f0 = frames_of(out / "status.json");
  const double quiet_gap = longest_kick_gap(sink.collect(4.0));
  const double quiet = double(frames_of(out / "status.json") - f0) / 4.0;
  // The measure needs a loop that draws the largest panel at speed: the
  // sanitizer build draws 8 frames a second here (a 0.22 s gap quiet, and
  // its four clients' own copies of 20 MB PNGs contend for the 2 cores).
  if (quiet < 12) {
    d.signal(SIGTERM);
    sink.collect(1.0);
    d.wait(30);
    GTEST_SKIP() << "SKIP: NEEDS the loop at >= 12 fps on the 8192 x 5120 panel (here " << quiet
                 << " fps): a sanitizer build or a loaded machine";
  }
  std::atomic<bool> stop{false};
  std::atomic<int> pngs{0};
  std::vector<std::thread> clients;
  clients.reserve(4);
  for (int c = 0; c < 4; ++c)
    clients.emplace_back([&] {
      while (!stop) {
        std::string png;
        if (d.request("screenshot", &png)["ok"] == true && png.size() > 8) ++pngs;
      }
    });
  const std::vector<std::pair<double, std::string>> m = sink.collect(5.0);
  stop = true;
  for (std::thread& t : clients) t.join();
  const double worst_gap = longest_kick_gap(m), bound = std::max(0.3, 2 * quiet_gap);
  const int stops = kick_gaps_over(m, bound);
  std::cout << "quiet " << quiet << " fps, longest gap between watchdog kicks " << quiet_gap << " s; during the "
            << "storm " << pngs << " screenshots, longest gap " << worst_gap << " s, " << stops << " gaps over "
            << bound << " s\n";
  EXPECT_GE(pngs.load(), 1) << "the clients got their screenshots (3-14 here, fewer under load)";
  // Before: a gap of 0.35-0.41 s (the encode's 0.25-0.3 s on the loop, at
  // this machine's speed; 1.26 s in the issue) at every encode, one a
  // second; quiet 0.13 s. After: 0.14 s, and once in six runs one gap of
  // 0.42 s (the reply's copies of the PNG into fresh pages, still on the
  // loop): at most one gap over the bound.
  EXPECT_LE(stops, 1) << "the loop stopped at each encode (the encode on it?)";
  d.signal(SIGTERM);
  sink.collect(1.0);
  EXPECT_EQ(d.wait(30), 0) << d.log();
}

TEST(LippmanndHostile, ASceneNamedInLatin1KeepsStatusAndLogWellFormed) {
  DaemonProcess d("latin1");
  const fs::path scenes = d.dir() / "scenes";
  fs::create_directories(scenes);
  fs::copy(fs::path(LIPPMANN_SOURCE_DIR) / "scenes" / "default", scenes / "default");
  fs::copy(fs::path(LIPPMANN_SOURCE_DIR) / "scenes" / "default", scenes / "caf\xe9");  // Latin-1 "café"
  d.write_config(d.config_text("[output]\nevery = 0\n", scenes.string()));
  const fs::path out = d.dir() / "out";
  d.start({"--simulate", "--output-dir", out.string()});
  json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 2; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["scenes"], json::array({"default", "caf\xef\xbf\xbd"})) << s["scenes"];  // U+FFFD for the bad byte
  EXPECT_EQ(d.request("next-scene")["ok"], true);
  s = d.wait_for([](const json& j) { return j["scene_index"] == 1; }, 20);
  ASSERT_FALSE(s.is_null()) << d.log();
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  EXPECT_TRUE(json::accept(read_text(out / "status.json")));
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
  const std::string log = d.log();
  EXPECT_EQ(common::utf8_valid_prefix(log), log.size()) << "the log is not valid UTF-8";
  EXPECT_NE(log.find("caf\\xE9"), std::string::npos) << log;
  EXPECT_EQ(log.find("type_error"), std::string::npos) << log;
}

TEST(LippmanndHostile, AnOutputDirectoryThatCannotBeWrittenIsSaidAndTheLoopRuns) {
  DaemonProcess d("readonly_out");
  // A regular file where the directory should be: what a read-only or
  // mistyped output.dir gives (root writes through 0555, so a mode would not do).
  std::ofstream(d.dir() / "in_the_way") << "x";
  const fs::path out = d.dir() / "in_the_way" / "out";
  d.write_config(d.config_text("[output]\nevery = 1\ndir = \"" + out.string() + "\"\n"));
  d.start({"--simulate"});
  const json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 10; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  ASSERT_TRUE(s["output_dir_error"].is_string()) << s;
  EXPECT_NE(s["output_dir_error"].get<std::string>().find("output.dir = \"" + out.string() + "\""), std::string::npos)
      << s["output_dir_error"];
  EXPECT_NE(d.log().find("output.dir"), std::string::npos) << d.log();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

/// `lippmann ctl screenshot TARGET` against the daemon: its exit status, and
/// what it printed on stderr.
std::pair<int, std::string> ctl_screenshot(const DaemonProcess& d, const fs::path& target) {
  const fs::path err = d.dir() / "ctl.err";
  const std::string cmd = std::string(LIPPMANN_BIN) + " ctl --socket " + d.socket().string() + " screenshot '" +
                          target.string() + "' >/dev/null 2>'" + err.string() + "'";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, read_text(err)};
}

TEST(LippmanndHostile, AScreenshotTargetStaysWhatItIsAndAMissingDirectoryIsNotCreated) {
  DaemonProcess d("screenshot_targets");
  d.write_config(d.config_text("[output]\nevery = 0\n"));
  d.start({"--simulate"});
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["frames"].get<int>() >= 2; }, 30).is_null()) << d.log();
  // Someone who may write the directory plants a link to a file the user
  // owns, a link to a device node, and a FIFO: each is refused, named, and
  // left exactly as it was (before, a link was replaced by a PNG file).
  const fs::path victim = d.dir() / "victim.txt";
  std::ofstream(victim) << "precious";
  const fs::path to_file = d.dir() / "to_file.png", to_node = d.dir() / "to_node.png", fifo = d.dir() / "fifo.png";
  fs::create_symlink(victim, to_file);
  fs::create_symlink("/dev/null", to_node);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  for (const fs::path& t : {to_file, to_node}) {
    const auto [rc, err] = ctl_screenshot(d, t);
    EXPECT_NE(rc, 0) << t;
    EXPECT_NE(err.find(t.string() + ": exists and is a symbolic link, not a regular file"), std::string::npos) << err;
    EXPECT_TRUE(fs::is_symlink(t)) << t;
  }
  EXPECT_EQ(fs::read_symlink(to_node), "/dev/null");
  EXPECT_EQ(read_text(victim), "precious");
  {
    const auto [rc, err] = ctl_screenshot(d, fifo);
    EXPECT_NE(rc, 0);
    EXPECT_NE(err.find("is a FIFO, not a regular file"), std::string::npos) << err;
    EXPECT_TRUE(fs::is_fifo(fifo));
  }
  // A real character device node where this machine lets the test make one
  // (root outside a user namespace): the same refusal.
  const fs::path node = d.dir() / "null_node.png";
  if (::mknod(node.c_str(), S_IFCHR | 0666, ::makedev(1, 3)) == 0) {
    const auto [rc, err] = ctl_screenshot(d, node);
    EXPECT_NE(rc, 0);
    EXPECT_NE(err.find("is a character device, not a regular file"), std::string::npos) << err;
    EXPECT_TRUE(fs::is_character_file(node));
  } else {
    std::cout << "NOTE: mknod not permitted here (" << errno_text(errno)
              << "): the device-node case is covered by the link to /dev/null only\n";
  }
  // A missing directory is an error naming it, and stays missing.
  {
    const auto [rc, err] = ctl_screenshot(d, d.dir() / "no" / "such" / "dir" / "shot.png");
    EXPECT_NE(rc, 0);
    EXPECT_NE(err.find((d.dir() / "no" / "such" / "dir").string() + ": no such directory"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(d.dir() / "no"));
  }
  // An existing regular file is replaced, and no temporary is left.
  const fs::path shot = d.dir() / "shot.png";
  std::ofstream(shot) << "old";
  {
    const auto [rc, err] = ctl_screenshot(d, shot);
    ASSERT_EQ(rc, 0) << err;
  }
  EXPECT_EQ(read_text(shot).substr(1, 3), "PNG");
  for (const auto& e : fs::directory_iterator(d.dir()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

// A full disk (an 8 MiB tmpfs, in a mount namespace of this test process's
// own): every frame file fails, none is left behind (before: 283 of 283
// frames were 0-byte frame_NNNNNN.png files), status counts the failures
// with the reason, and the loop goes on.
TEST(LippmanndHostile, FrameWritesOnAFullDiskLeaveNoFilesAndStatusSaysSo) {
  DaemonProcess d("full_disk");
  const fs::path out = d.dir() / "out";
  fs::create_directories(out);
  if (::unshare(CLONE_NEWNS) != 0 || ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
      ::mount("lippmann-full", out.c_str(), "tmpfs", 0, "size=8m") != 0)
    GTEST_SKIP() << "SKIP: NEEDS a private mount namespace and tmpfs (root with CAP_SYS_ADMIN): " << errno_text(errno);
  // The frames directory exists and the disk is then full: what a disk
  // that filled while the daemon ran looks like.
  fs::create_directories(out / "frames");
  {
    std::ofstream fill(out / "fill");
    const std::string block(65536, 'x');
    for (int i = 0; i < 256 && fill; ++i) fill << block << std::flush;
  }
  d.write_config(d.config_text("[output]\nevery = 1\ndir = \"" + out.string() + "\"\n"));
  d.start({"--simulate"});
  const json s = d.wait_for(
      [](const json& j) {
        return j["frames"].get<int>() >= 20 && j["frame_files"].is_object() && j["frame_files"]["failed"] >= 5;
      },
      30);
  ASSERT_FALSE(s.is_null()) << d.status() << d.log();
  EXPECT_EQ(s["frame_files"]["written"], 0) << s["frame_files"];
  EXPECT_NE(s["frame_files"]["last_error"].get<std::string>().find("No space left on device"), std::string::npos)
      << s["frame_files"];
  int files = 0;
  for (const auto& e : fs::directory_iterator(out / "frames")) {
    ++files;
    ADD_FAILURE() << "left behind: " << e.path() << " (" << fs::file_size(e.path()) << " bytes)";
  }
  EXPECT_EQ(files, 0);
  // Logged once, not once a frame (the first, 10th, 100th ...).
  const std::string log = d.log();
  std::size_t warnings = 0;
  for (std::size_t at = log.find("frame file(s) failed"); at != std::string::npos;
       at = log.find("frame file(s) failed", at + 1))
    ++warnings;
  EXPECT_GE(warnings, 1U) << log;
  EXPECT_LE(warnings, 3U) << log;
  // Space again: the files are written again, and the log says so.
  fs::remove(out / "fill");
  const json again = d.wait_for([](const json& j) { return j["frame_files"]["written"].get<int>() >= 3; }, 30);
  ASSERT_FALSE(again.is_null()) << d.status()["frame_files"];
  EXPECT_NE(d.log().find("frame files written again"), std::string::npos) << d.log();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
  ::umount2(out.c_str(), MNT_DETACH);
}

TEST(LippmanndHostile, StaleTemporariesGoAtStartAndTheLimitsTableApplies) {
  DaemonProcess d("stale_limits");
  fs::create_directories(d.dir() / "state");
  // What 300 kill -9 during saves leave: temporaries of processes long gone.
  for (const int pid : {999990, 999991, 999992})
    std::ofstream(d.dir() / "state" / ("calibration.toml.tmp." + std::to_string(pid))) << "[half";
  // A scene over a lowered [limits] is skipped with the limit named.
  d.write_config(d.config_text("[limits]\nlayers = 1\n[output]\nevery = 0\n"));
  d.start({"--simulate"});
  const json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 2; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  for (const int pid : {999990, 999991, 999992})
    EXPECT_FALSE(fs::exists(d.dir() / "state" / ("calibration.toml.tmp." + std::to_string(pid))));
  EXPECT_NE(d.log().find("removed 3 stale temporary file(s)"), std::string::npos) << d.log();
  ASSERT_FALSE(s["scene_errors"].empty()) << s;
  EXPECT_NE(s["scene_errors"][0].get<std::string>().find("limit of 1 layers"), std::string::npos) << s["scene_errors"];
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

TEST(AtomicWrite, ALinkPlantedAtTheTemporaryNameIsNotWrittenThrough) {
  const fs::path dir = fs::temp_directory_path() / ("lippmann_atomic_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path victim = dir / "victim.txt";
  std::ofstream(victim) << "precious";
  const fs::path file = dir / "status.json";
  fs::create_symlink(victim, file.string() + ".tmp." + std::to_string(::getpid()));  // the predictable name
  formats::write_file_atomically(file, "{}\n");
  EXPECT_EQ(read_text(victim), "precious");
  EXPECT_EQ(read_text(file), "{}\n");
  EXPECT_FALSE(fs::exists(file.string() + ".tmp." + std::to_string(::getpid())));
  fs::remove_all(dir);
}

TEST(AtomicWrite, ATargetThatIsNotARegularFileIsRefusedAndAMissingDirectoryOnlyCreatedWhenAsked) {
  const fs::path dir = fs::temp_directory_path() / ("lippmann_atomic_kinds_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "a_directory");
  fs::create_symlink("/dev/null", dir / "link");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0644), 0);
  const std::pair<const char*, const char*> kinds[] = {
      {"link", "a symbolic link"}, {"fifo", "a FIFO"}, {"a_directory", "a directory"}};
  for (const auto& [name, kind] : kinds) {
    try {
      formats::write_file_atomically(dir / name, "x");
      ADD_FAILURE() << name << " was replaced";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()),
                (dir / name).string() + ": exists and is " + kind + ", not a regular file: not replaced");
    }
  }
  EXPECT_TRUE(fs::is_symlink(dir / "link"));
  EXPECT_TRUE(fs::is_fifo(dir / "fifo"));
  EXPECT_THROW(formats::write_file_atomically(dir / "new" / "f", "x", formats::MissingDirectory::refuse),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(dir / "new"));
  formats::write_file_atomically(dir / "new" / "f", "x");  // the daemon's state: created
  EXPECT_EQ(read_text(dir / "new" / "f"), "x");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lippmann::daemon::test

namespace lippmann::daemon::test {
namespace {

/// A line of /proc/PID/status ("VmRSS", "VmHWM") in bytes; -1 when missing.
long long proc_status_bytes(pid_t pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + ":", 0) == 0) return std::stoll(line.substr(key.size() + 1)) * 1024;
  return -1;
}

/// The scene: two layers of 8192 x 8192, exactly the default pixel
/// limits (files of a few hundred KB), as `dir`/a_big, with the default scene
/// after it as b_default.
fs::path pixel_limit_scenes(const DaemonProcess& d) {
  fs::path scenes = d.dir() / "scenes";
  fs::create_directories(scenes / "a_big");
  fs::copy(fs::path(LIPPMANN_SOURCE_DIR) / "scenes" / "default", scenes / "b_default");
  render::ImageRGBA8 big(8192, 8192);
  for (int r = 0; r < big.height; ++r)
    for (int c = 0; c < big.width; ++c) {
      std::uint8_t* p = big.at(c, r);
      p[0] = std::uint8_t(c >> 5);
      p[1] = std::uint8_t(r >> 5);
      p[2] = 90;
      p[3] = 255;
    }
  formats::save_image(scenes / "a_big" / "one.png", big);
  fs::copy_file(scenes / "a_big" / "one.png", scenes / "a_big" / "two.png");
  std::ofstream(scenes / "a_big" / "scene.toml")
      << "[[layer]]\nname = \"one\"\nimage = \"one.png\"\ndepth_mm = 10.0\nsize_mm = [120.0]\n"
      << "[[layer]]\nname = \"two\"\nimage = \"two.png\"\ndepth_mm = -10.0\nsize_mm = [120.0]\n";
  return scenes;
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

// Issue 26, defect 5: two layers at the pixel limit held 2.67 GB while shown
// (20 bytes a texel: the image and a float copy). Now what the scene holds is
// its figure (formats::scene_bytes), measured: the daemon's RSS holds the
// images and stays within the figure and the documented headroom.
TEST(LippmanndHostile, TwoLayersAtThePixelLimitHoldWhatTheirFigureSays) {
  if (kAddressSanitizer)
    GTEST_SKIP() << "SKIPPED: the sanitizer's shadow memory and quarantine are not the daemon's; the RSS bound "
                    "needs a build without AddressSanitizer";
  DaemonProcess d("scene_memory");
  const fs::path scenes = pixel_limit_scenes(d);
  d.write_config(d.config_text("[output]\nevery = 0\n[render]\nbackend = \"cpu\"\n", scenes.string()));
  d.start({"--simulate"});
  const json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 5; }, 90.0);
  ASSERT_FALSE(s.is_null()) << d.log();
  ASSERT_EQ(s["scene"], "a_big") << s;
  const formats::LoadedScene loaded = formats::load_scene(scenes / "a_big" / "scene.toml");
  const formats::SceneBytes figure = formats::scene_bytes(loaded.scene, loaded.effects, false);
  EXPECT_EQ(figure.images, 2ULL * 8192 * 8192 * 4);
  EXPECT_EQ(figure.copies, 0u) << "both layers are past the float copies' budget";
  const long long rss = proc_status_bytes(d.pid(), "VmRSS"), peak = proc_status_bytes(d.pid(), "VmHWM");
  std::cout << "[ figures  ] scene figure " << (figure.total() >> 20) << " MiB, RSS " << (rss >> 20) << " MiB, peak "
            << (peak >> 20) << " MiB\n";
  EXPECT_GE(rss, static_cast<long long>(figure.images)) << "the images are held";
  EXPECT_LE(rss, static_cast<long long>(figure.total() + formats::kMemoryHeadroom)) << "before: 2.67 GB";
  EXPECT_LE(peak, static_cast<long long>(2 * figure.total() + formats::kMemoryHeadroom)) << "while the scene loaded";
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

/// A memory cgroup of the test's own under this process's (v1's memory
/// controller or v2), with a limit; enter() puts this process in it (a child
/// spawned then starts there), leave() takes it back. ok() is false, with the
/// reason, where no such cgroup can be made.
class MemoryCgroup {
 public:
  explicit MemoryCgroup(std::uint64_t limit) {
    std::ifstream in("/proc/self/cgroup");
    std::string line;
    while (std::getline(in, line)) {
      const std::size_t a = line.find(':'), b = line.find(':', a + 1);
      const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
      if (controllers == "memory") {
        home_ = fs::path("/sys/fs/cgroup/memory") / fs::path(path).relative_path();
        limit_file_ = "memory.limit_in_bytes";
      } else if (controllers.empty() && home_.empty() && fs::exists("/sys/fs/cgroup/cgroup.controllers")) {
        home_ = fs::path("/sys/fs/cgroup") / fs::path(path).relative_path();
        limit_file_ = "memory.max";
      }
    }
    if (home_.empty()) {
      why_ = "no memory cgroup in /proc/self/cgroup";
      return;
    }
    dir_ = home_ / ("lippmann_test_" + std::to_string(::getpid()));
    std::error_code ec;
    fs::create_directory(dir_, ec);
    if (ec) {
      why_ = "cannot make " + dir_.string() + ": " + ec.message();
      dir_.clear();
      return;
    }
    if (!(std::ofstream(dir_ / limit_file_) << limit) || !fs::exists(dir_ / limit_file_)) {
      why_ = "cannot set " + (dir_ / limit_file_).string();
      return;
    }
    ok_ = true;
  }
  ~MemoryCgroup() {
    leave();
    if (!dir_.empty()) ::rmdir(dir_.c_str());
  }
  bool ok() const { return ok_; }
  const std::string& why() const { return why_; }
  bool enter() { return bool(std::ofstream(dir_ / "cgroup.procs") << ::getpid()); }
  void leave() {
    if (ok_) std::ofstream(home_ / "cgroup.procs") << ::getpid();
  }

 private:
  fs::path home_, dir_;
  std::string limit_file_, why_;
  bool ok_ = false;
};

// The unit's MemoryMax= is the daemon's memory limit: a scene that would not
// fit in what it leaves is refused with the figure and the bound, and the next
// scene is shown (before: the scene was loaded and the kernel decided).
TEST(LippmanndHostile, AScenePastTheMemoryLimitIsRefusedAndTheDaemonLives) {
  // 640 MiB: a scene may hold (640 - 256) / 2 = 192 MiB, less than the
  // first image alone, so nothing is decoded (and a sanitizer build, whose
  // daemon is larger, stays far from the limit too).
  MemoryCgroup cgroup(std::uint64_t(640) << 20);
  if (!cgroup.ok()) GTEST_SKIP() << "SKIPPED: needs a memory cgroup it may create (as root): " << cgroup.why();
  DaemonProcess d("scene_memory_limit");
  const fs::path scenes = pixel_limit_scenes(d);
  d.write_config(d.config_text("[output]\nevery = 0\n[render]\nbackend = \"cpu\"\n", scenes.string()));
  ASSERT_TRUE(cgroup.enter());
  d.start({"--simulate"});
  cgroup.leave();
  const json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 5; }, 90.0);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["scene"], "b_default") << s;
  ASSERT_FALSE(s["scene_errors"].empty()) << s;
  const std::string e = s["scene_errors"][0].get<std::string>();
  // Refused from the first image's header, before decoding it.
  EXPECT_NE(e.find("the scene's images hold 256 MiB up to this one, more than the 192 MiB"), std::string::npos) << e;
  EXPECT_NE(e.find("the daemon's memory limit of 640 MiB"), std::string::npos) << e;
  EXPECT_NE(d.log().find("memory: 640 MiB (cgroup"), std::string::npos) << d.log();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

}  // namespace
}  // namespace lippmann::daemon::test
