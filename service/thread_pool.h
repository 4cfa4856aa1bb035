#pragma once
// A fixed pool of worker threads that runs common::ParallelFor bodies. The
// calling thread works too, so a pool of N threads starts N - 1 workers.

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "common/parallel.h"

namespace lippmann::service {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return int(workers_.size()) + 1; }

  /// Runs body(i, i + 1) for every i in [0, count) across the pool and waits.
  void run(int count, const common::ParallelBody& body);

  /// This pool as the renderer's ParallelFor (the pool must outlive its use).
  common::ParallelFor parallel_for();

 private:
  void work_loop();
  void drain(std::unique_lock<std::mutex>& lock);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const common::ParallelBody* body_ = nullptr;
  int count_ = 0, next_ = 0, active_ = 0;
  unsigned long long generation_ = 0;
  bool stop_ = false;
};

}  // namespace lippmann::service
