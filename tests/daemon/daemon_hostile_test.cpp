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
#include <sys/socket.h>
#include <sys/un.h>

#include <atomic>
#include <cstring>

#include "common/utf8.h"
#include "formats/calibration_file.h"
#include "tests/daemon/daemon_process.h"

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

TEST(LippmanndHostile, AScreenshotIsNeverWrittenThroughAPlantedLink) {
  DaemonProcess d("screenshot_link");
  d.write_config(d.config_text("[output]\nevery = 0\n"));
  d.start({"--simulate"});
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["frames"].get<int>() >= 2; }, 30).is_null()) << d.log();
  // Someone who may write the directory plants a link to a file the user owns.
  const fs::path victim = d.dir() / "victim.txt";
  std::ofstream(victim) << "precious";
  const fs::path shot = d.dir() / "shot.png";
  fs::create_symlink(victim, shot);
  const std::string cmd = std::string(LIPPMANN_BIN) + " ctl --socket " + d.socket().string() + " screenshot " +
                          shot.string() + " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(read_text(victim), "precious");
  EXPECT_FALSE(fs::is_symlink(shot));
  EXPECT_EQ(read_text(shot).substr(1, 3), "PNG");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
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

}  // namespace
}  // namespace lippmann::daemon::test
