#include "service/daemon/scene_loader.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <stdexcept>

#include "render/cpu_renderer.h"

namespace lippmann::daemon {

PreparedScene prepare_scene(std::shared_ptr<const SceneLibrary> library, std::size_t start) {
  PreparedScene p;
  p.library = std::move(library);
  try {
    p.scene = p.library->load_from(start, p.index, &p.errors, &p.nominal);
    p.renderer = std::make_unique<render::CpuRenderer>(p.scene.scene, p.scene.effects);
    p.renderer->render();
  } catch (const std::exception& e) {  // std::bad_alloc, or the built-in default refused
    p.renderer.reset();
    p.errors.push_back(std::string("scene not loaded: ") + e.what());
  }
  return p;
}

SceneLoader::SceneLoader() : event_(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)) {
  if (!event_.valid()) throw std::runtime_error("cannot create the scene loader's eventfd");
  worker_ = std::thread([this] { work(); });
}

SceneLoader::~SceneLoader() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

std::uint64_t SceneLoader::request(std::shared_ptr<const SceneLibrary> library, std::size_t start) {
  std::uint64_t ticket = 0;
  {
    const std::lock_guard lock(mutex_);
    ticket = ++next_ticket_;
    last_start_ = start;
    waiting_ = Request{std::move(library), start, ticket};
  }
  wake_.notify_one();
  return ticket;
}

std::optional<PreparedScene> SceneLoader::take() {
  std::uint64_t count = 0;
  static_cast<void>(::read(event_.get(), &count, sizeof count));
  const std::lock_guard lock(mutex_);
  if (!done_ || done_->ticket != next_ticket_) {
    done_.reset();  // stale: a newer request is on its way
    return std::nullopt;
  }
  std::optional<PreparedScene> r = std::move(done_);
  done_.reset();
  return r;
}

bool SceneLoader::busy() const {
  const std::lock_guard lock(mutex_);
  return loading_ || waiting_.has_value();
}

std::size_t SceneLoader::last_start() const {
  const std::lock_guard lock(mutex_);
  return last_start_;
}

void SceneLoader::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || waiting_.has_value(); });
    if (stop_) return;
    Request r = std::move(*waiting_);
    waiting_.reset();
    loading_ = true;
    lock.unlock();
    PreparedScene p = prepare_scene(r.library, r.start);
    p.ticket = r.ticket;
    lock.lock();
    loading_ = false;
    done_ = std::move(p);
    const std::uint64_t one = 1;
    static_cast<void>(::write(event_.get(), &one, sizeof one));
  }
}

}  // namespace lippmann::daemon
