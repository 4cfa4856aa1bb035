#pragma once
// The renderer never starts threads (render/ is pure computation): the caller
// hands it a ParallelFor that runs body(begin, end) over [0, count), split
// however it likes. service/thread_pool.h provides one; empty = serial.

#include <functional>

namespace lippmann::common {

using ParallelBody = std::function<void(int begin, int end)>;
using ParallelFor = std::function<void(int count, const ParallelBody& body)>;

inline void run_parallel(const ParallelFor& pf, int count, const ParallelBody& body) {
  if (count <= 0) return;
  if (pf)
    pf(count, body);
  else
    body(0, count);
}

}  // namespace lippmann::common
