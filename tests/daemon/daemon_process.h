#pragma once
// lippmannd as a child process for the tests: its own temporary directory
// (config, control socket, state, output), its stderr in a file, requests over
// its control socket.

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "service/control/control_client.h"
#include "tests/common/test_files.h"

namespace lippmann::daemon::test {

using lippmann::test::read_text;

namespace fs = std::filesystem;

class DaemonProcess {
 public:
  /// A fresh directory; config_extra is appended to a config that points the
  /// control socket, state and scenes at it.
  explicit DaemonProcess(const std::string& name) {
    dir_ = fs::temp_directory_path() / ("lippmannd_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~DaemonProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  const fs::path& dir() const { return dir_; }
  fs::path config_file() const { return dir_ / "lippmann.toml"; }
  fs::path socket() const { return dir_ / "run" / "control.sock"; }

  /// The base config (paths in dir) plus `extra`.
  /// `test_extra`: more keys of the [test] table (hooks = true is always set).
  std::string config_text(const std::string& extra, const std::string& scenes_dir = "",
                          const std::string& test_extra = "") const {
    return "[control]\ndir = \"" + (dir_ / "run").string() + "\"\n[test]\nhooks = true\n" + test_extra +
           "[state]\ndir = \"" + (dir_ / "state").string() + "\"\n" + "[scenes]\ndir = \"" +
           (scenes_dir.empty() ? std::string(LIPPMANN_SOURCE_DIR) + "/scenes" : scenes_dir) + "\"\n" + extra;
  }
  void write_config(const std::string& text) const { std::ofstream(config_file()) << text; }

  void start(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
    start_with(args, env, nullptr);
  }
  /// As start(), with `in_child` run in the child between fork and exec (it
  /// may call only what is async-signal-safe: prctl, a seccomp filter).
  void start_with(const std::vector<std::string>& args, const std::vector<std::string>& env, void (*in_child)()) {
    std::vector<std::string> argv_s{LIPPMANND_BIN, "--config", config_file().string()};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    argv.reserve(argv_s.size() + 1);
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_s;
    for (char** e = environ; *e; ++e) {
      const std::string kv = *e;
      if (kv.rfind("NOTIFY_SOCKET=", 0) == 0 || kv.rfind("WATCHDOG_", 0) == 0) continue;
      env_s.push_back(kv);
    }
    env_s.insert(env_s.end(), env.begin(), env.end());
    std::vector<char*> envp;
    envp.reserve(env_s.size() + 1);
    for (auto& e : env_s) envp.push_back(e.data());
    envp.push_back(nullptr);
    if (in_child) {
      const std::string err = (dir_ / "stderr.log").string();
      pid_ = ::fork();
      if (pid_ == 0) {
        const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644), n = ::open("/dev/null", O_WRONLY);
        ::dup2(e, 2);
        ::dup2(n, 1);
        in_child();
        ::execve(argv[0], argv.data(), envp.data());
        ::_exit(127);
      }
      return;
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, (dir_ / "stderr.log").c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&fa);
  }

  /// Waits for exit; returns the exit status (-signal when killed, -1000 on timeout).
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1000;
  }
  void signal(int sig) const { ::kill(pid_, sig); }
  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }

  /// One control request; the reply's JSON (null when the daemon does not
  /// answer). A rate-limited verb's retry reply is retried as `lippmann ctl`
  /// does (after retry_after_ms, with its "retry" line, for up to 10 s);
  /// request_once does not.
  nlohmann::json request(const std::string& r, std::string* payload = nullptr) const {
    std::string asked = r;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    for (;;) {
      nlohmann::json j = request_once(asked, payload);
      if (j.is_null() || !j.contains("retry_after_ms") || std::chrono::steady_clock::now() > give_up) return j;
      std::this_thread::sleep_for(std::chrono::milliseconds(j["retry_after_ms"].get<int>()));
      asked = j.value("retry", asked);
    }
  }
  nlohmann::json request_once(const std::string& r, std::string* payload = nullptr) const {
    try {
      const ControlReply reply = control_request(socket(), r, 10.0);
      if (payload) *payload = reply.payload;
      return nlohmann::json::parse(reply.json);
    } catch (const std::exception&) {
      return nullptr;
    }
  }
  nlohmann::json status() const { return request("status"); }

  /// Polls status until pred holds (returns that status) or the timeout (returns null).
  nlohmann::json wait_for(const std::function<bool(const nlohmann::json&)>& pred, double timeout_s) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      nlohmann::json s = status();
      if (!s.is_null() && pred(s)) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return nullptr;
  }

  /// Waits until the tracker has learned the room (its first frames report
  /// "learning"): a user presses recalibrate in a room the cameras know.
  nlohmann::json wait_for_room(double timeout_s) const {
    return wait_for(
        [](const nlohmann::json& j) {
          return j["frames"].get<int>() >= 1 && !j["fingertip"]["track"].is_null() &&
                 j["fingertip"]["track"] != "learning";
        },
        timeout_s);
  }

  std::string log() const { return read_text(dir_ / "stderr.log"); }

 private:
  fs::path dir_;
  pid_t pid_ = -1;
};

/// A scenes directory with one scene that nothing moves: the `fields` scene
/// with its interactive star made static, so a frame is a function of the
/// display alone.
inline fs::path still_scenes(const DaemonProcess& d) {
  fs::path scenes = d.dir() / "scenes";
  fs::create_directories(scenes);
  fs::copy(fs::path(LIPPMANN_SOURCE_DIR) / "scenes" / "fields", scenes / "still");
  const fs::path toml = scenes / "still" / "scene.toml";
  std::string text = read_text(toml);
  const std::string key = "interactive = true\n";
  for (std::size_t k = text.find(key); k != std::string::npos; k = text.find(key)) text.erase(k, key.size());
  std::ofstream(toml, std::ios::trunc) << text;
  return scenes;
}

/// What the panel shows now, as PNG bytes (a screenshot is served again for
/// a second: this waits it out).
inline std::string shown_png(const DaemonProcess& d) {
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  std::string png;
  const nlohmann::json r = d.request("screenshot", &png);
  if (r["ok"] != true) return {};
  return png;
}

}  // namespace lippmann::daemon::test
