#pragma once
// Scenes are loaded off the loop thread: reading the files, decoding the layer
// images and drawing the first frame can take a while (a large scene, a slow
// SD card), and the loop must go on presenting and kicking the watchdog
// meanwhile. request() hands the worker a library and where to start; when
// the scene is ready (or nothing could be loaded), poll_fd() becomes readable
// and take() gives the result to the loop, which swaps it in. The scene on
// the panel stays until then. A request made while another is waiting
// replaces it; one already being loaded finishes, and its result is dropped
// as stale.

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/unique_fd.h"
#include "formats/scene_file.h"
#include "render/renderer.h"
#include "service/daemon/scene_library.h"

namespace lippmann::daemon {

/// A scene read, checked and drawn once, ready to be shown.
struct PreparedScene {
  std::shared_ptr<const SceneLibrary> library;
  std::size_t index = 0;
  formats::LoadedScene scene;
  render::DisplayParams nominal;               ///< the scene's display before the registration
  std::unique_ptr<render::Renderer> renderer;  ///< the CPU's, drawn once; null when even the fallback failed
  std::vector<std::string> errors;             ///< the entries skipped on the way
  std::uint64_t ticket = 0;
};

/// Loads the first loadable scene of `library` from `start` on (wrapping
/// around, skipping broken ones; the built-in default when none loads) and
/// draws its first frame, serially. Safe on any thread; never throws (a
/// failure is a result without renderer, its reason in errors).
PreparedScene prepare_scene(std::shared_ptr<const SceneLibrary> library, std::size_t start);

class SceneLoader {
 public:
  /// Starts the worker (signals must already be blocked: it inherits the mask).
  SceneLoader();
  ~SceneLoader();
  SceneLoader(const SceneLoader&) = delete;
  SceneLoader& operator=(const SceneLoader&) = delete;

  /// Loads the first loadable scene of `library` from `start` on; returns the
  /// request's ticket (the result carries it).
  std::uint64_t request(std::shared_ptr<const SceneLibrary> library, std::size_t start);
  /// Readable when a result is waiting.
  int poll_fd() const { return event_.get(); }
  /// The result of the newest request, once it is ready (results of older
  /// requests are dropped). nullopt when there is none yet.
  std::optional<PreparedScene> take();
  /// A request is waiting or being loaded.
  bool busy() const;
  /// The start index of the newest request (for "next" while one is loading).
  std::size_t last_start() const;

 private:
  void work();

  struct Request {
    std::shared_ptr<const SceneLibrary> library;
    std::size_t start = 0;
    std::uint64_t ticket = 0;
  };
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<Request> waiting_;
  bool loading_ = false;
  std::optional<PreparedScene> done_;
  std::uint64_t next_ticket_ = 0;
  std::size_t last_start_ = 0;
  bool stop_ = false;
  common::UniqueFd event_;
  std::thread worker_;
};

}  // namespace lippmann::daemon
