#include "service/thread_pool.h"

namespace lippmann::service {

ThreadPool::ThreadPool(int threads) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { work_loop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::drain(std::unique_lock<std::mutex>& lock) {
  // Takes one index at a time until none is left; the lock is held between.
  while (next_ < count_) {
    const int i = next_++;
    const common::ParallelBody* body = body_;
    ++active_;
    lock.unlock();
    (*body)(i, i + 1);
    lock.lock();
    --active_;
  }
  if (active_ == 0) done_.notify_all();
}

void ThreadPool::work_loop() {
  std::unique_lock lock(mutex_);
  unsigned long long seen = generation_;
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    drain(lock);
  }
}

void ThreadPool::run(int count, const common::ParallelBody& body) {
  if (count <= 0) return;
  if (workers_.empty()) {
    body(0, count);
    return;
  }
  std::unique_lock lock(mutex_);
  body_ = &body;
  count_ = count;
  next_ = 0;
  ++generation_;
  wake_.notify_all();
  drain(lock);
  done_.wait(lock, [&] { return next_ >= count_ && active_ == 0; });
  body_ = nullptr;
}

common::ParallelFor ThreadPool::parallel_for() {
  return [this](int count, const common::ParallelBody& body) { run(count, body); };
}

}  // namespace lippmann::service
