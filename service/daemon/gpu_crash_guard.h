#pragma once
// A crash in the GPU driver while the GPU renderer is made or draws its first
// frames, remembered across the restart it causes (docs/gpu.md, "A driver
// that crashes"). A fault inside the driver (the board image's llvmpipe,
// docs/image.md) is a SIGSEGV, not an error the renderer can catch, and
// `render.backend = auto` would meet it again at every start: systemd's
// Restart= turns it into a crash loop and a dark panel. So before the build
// the daemon writes a marker file in its state directory (pid, the driver's
// identity, the time) and removes it once the GPU has presented its first
// frames; a start that finds a marker another process left, for the same
// driver and daemon version, knows that process died on the GPU and draws on
// the CPU, saying so. A new daemon version, a reload with another [render],
// or the file removed tries the GPU again.

#include <filesystem>
#include <string>

namespace lippmann::daemon {

class GpuCrashGuard {
 public:
  /// No file: the guard does nothing (no state directory).
  GpuCrashGuard() = default;
  explicit GpuCrashGuard(std::filesystem::path file) : file_(std::move(file)) {}

  /// The GPU frames after which the driver is trusted (the marker removed).
  static constexpr int kTrustedFrames = 30;

  /// What a marker left by another process for `identity` says ("pid 412,
  /// 2026-12-24T18:07:35Z, llvmpipe ...; the marker F"), or "" (no marker,
  /// this process's own, or another identity: then the stale file is removed).
  std::string previous_crash(const std::string& identity);
  /// Before the GPU renderer's build: the marker written (atomically), with
  /// `driver` (GL_RENDERER, GL_VERSION) for the message. A state directory
  /// that cannot be written leaves the guard off, said once.
  void begin(const std::string& identity, const std::string& driver);
  /// The GPU drew a frame on show: after kTrustedFrames the marker goes.
  void frame_drawn();
  /// The GPU path ended without a crash (a caught failure, the CPU chosen):
  /// the marker goes.
  void end();
  /// The marker removed whoever wrote it (a reload with another [render]).
  void forget();
  bool armed() const { return armed_; }
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  bool armed_ = false;
  int frames_ = 0;
  bool warned_ = false;
};

/// What the guard keys on: this daemon's version ("lippmannd 0.1.0"). A
/// package upgrade tries the GPU again; a driver upgrade alone does not (the
/// driver is known only from a context, and making one is what is avoided).
std::string gpu_guard_identity();

}  // namespace lippmann::daemon
