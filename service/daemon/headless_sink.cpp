#include "service/daemon/headless_sink.h"

#include <cstdio>

#include "formats/image_io.h"
#include "service/daemon/log.h"

namespace lippmann::daemon {

HeadlessSink::HeadlessSink(std::filesystem::path dir, int every) : dir_(std::move(dir)), every_(every) {
  if (!dir_.empty() && every_ > 0) {
    std::error_code ec;
    std::filesystem::create_directories(frames_dir(), ec);
    if (ec) {  // frames stay in memory; the rest of the output goes on
      log_warning("headless output: " + frames_dir().string() + ": " + ec.message() + ": no frames written");
      dir_.clear();
      return;
    }
    writer_ = std::thread([this] { writer_loop(); });
  }
}

HeadlessSink::~HeadlessSink() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (writer_.joinable()) writer_.join();
}

std::string HeadlessSink::describe() const {
  if (dir_.empty() || every_ <= 0) return "headless (memory)";
  return "headless (every " + std::to_string(every_) + ". frame to " + frames_dir().string() + ")";
}

void HeadlessSink::present(const render::ImageRGBA8& frame, const FrameTag& tag) {
  const std::uint64_t frame_index = tag.index;
  shown_.width = frame.width;
  shown_.height = frame.height;
  shown_.pixels.assign(frame.pixels.begin(), frame.pixels.end());
  if (!writer_.joinable() || frame_index % std::uint64_t(every_) != 0) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (busy_ || pending_) {
    ++files_.skipped;
    return;
  }
  pending_.emplace(shown_, frame_index);
  wake_.notify_one();
}

void HeadlessSink::flush() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [&] { return !pending_ && !busy_; });
}

std::uint64_t HeadlessSink::written() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return files_.written;
}

std::uint64_t HeadlessSink::skipped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return files_.skipped;
}

std::optional<FrameFiles> HeadlessSink::frame_files() const {
  if (!writer_.joinable()) return std::nullopt;
  std::lock_guard<std::mutex> lock(mutex_);
  return files_;
}

namespace {

bool is_power_of_ten(std::uint64_t n) {
  while (n >= 10 && n % 10 == 0) n /= 10;
  return n == 1;
}

}  // namespace

void HeadlessSink::writer_loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || pending_; });
    if (!pending_) return;  // stopping with nothing left
    auto job = std::move(*pending_);
    pending_.reset();
    busy_ = true;
    lock.unlock();
    char name[32];
    // Fits: 20 digits at most.
    static_cast<void>(
        std::snprintf(name, sizeof name, "frame_%06llu.png", static_cast<unsigned long long>(job.second)));
    std::string error;
    try {
      formats::save_image(frames_dir() / name, job.first);
    } catch (const std::exception& e) {
      error = e.what();
    }
    lock.lock();
    busy_ = false;
    if (error.empty()) {
      if (files_.failed > 0 && !files_.last_error.empty())
        log_info("headless output: frame files written again (" + std::to_string(files_.failed) + " failed so far)");
      files_.last_error.clear();
      ++files_.written;
    } else {
      ++files_.failed;
      if (is_power_of_ten(files_.failed))
        log_warning("headless output: " + error + " (" + std::to_string(files_.failed) +
                    " frame file(s) failed; none is left behind)");
      files_.last_error = error;
    }
    idle_.notify_all();
  }
}

}  // namespace lippmann::daemon
