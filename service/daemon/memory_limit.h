#pragma once
// The memory the daemon may use: the smallest memory limit of its cgroup and
// the cgroups above it (cgroup v2 memory.max, v1 memory.limit_in_bytes), or
// the RAM when that is smaller or no cgroup limits it. The unit's MemoryMax=
// sets it; the scene library then refuses a scene that would not fit
// (formats::scene_byte_budget) instead of the kernel killing the daemon.

#include <cstdint>
#include <filesystem>
#include <string>

namespace lippmann::daemon {

struct MemoryLimit {
  std::uint64_t bytes = 0;  // 0: nothing known
  std::string source;       // "cgroup /system.slice/lippmann.service (memory.max)", "RAM"
};

/// Reads the limit from `proc_cgroup` (a /proc/PID/cgroup file) and the
/// cgroup file systems under `cgroup_root` (/sys/fs/cgroup: v2 at its root
/// or at unified/, v1's memory controller at memory/), with `ram` bytes of
/// RAM as the ceiling (0: unknown). Files that are missing or unreadable
/// count as no limit: under ProtectControlGroups= they stay readable.
MemoryLimit read_memory_limit(const std::filesystem::path& proc_cgroup, const std::filesystem::path& cgroup_root,
                              std::uint64_t ram);

/// This process's: /proc/self/cgroup, /sys/fs/cgroup, sysinfo()'s RAM.
MemoryLimit current_memory_limit();

}  // namespace lippmann::daemon
