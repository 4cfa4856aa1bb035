#pragma once
// The headless output: presenting copies the frame into the "panel" buffer in
// memory, exactly what a page flip would hand the display; every k-th frame is
// also written as DIR/frames/frame_NNNNNN.png by a writer thread, so PNG
// encoding (tens of ms) never stalls the frame loop. When the writer is still
// busy with the previous file the frame is not written (counted in skipped()).
// A write that fails (a full disk) leaves no file and is counted, with its
// reason, in frame_files(); the log says the first, the 10th, 100th, ... and
// when writes succeed again.

#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "service/daemon/frame_sink.h"

namespace lippmann::daemon {

class HeadlessSink final : public FrameSink {
 public:
  /// `dir` empty: memory only. `every` 0: no files.
  HeadlessSink(std::filesystem::path dir, int every);
  ~HeadlessSink() override;
  HeadlessSink(const HeadlessSink&) = delete;
  HeadlessSink& operator=(const HeadlessSink&) = delete;

  std::string describe() const override;
  void present(const render::ImageRGBA8& frame, const FrameTag& tag) override;
  const render::ImageRGBA8& shown() const override { return shown_; }

  /// Waits until the pending file (if any) is written.
  void flush() override;
  std::uint64_t written() const;
  std::uint64_t skipped() const;
  std::optional<FrameFiles> frame_files() const override;
  std::filesystem::path frames_dir() const { return dir_.empty() ? dir_ : dir_ / "frames"; }

 private:
  void writer_loop();

  std::filesystem::path dir_;
  int every_;
  render::ImageRGBA8 shown_;

  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::optional<std::pair<render::ImageRGBA8, std::uint64_t>> pending_;
  bool busy_ = false, stop_ = false;
  FrameFiles files_;
  std::thread writer_;
};

}  // namespace lippmann::daemon
