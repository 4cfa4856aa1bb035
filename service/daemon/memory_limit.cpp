#include "service/daemon/memory_limit.h"

#include <sys/sysinfo.h>

#include <charconv>
#include <fstream>
#include <optional>
#include <sstream>
#include <system_error>

namespace lippmann::daemon {

namespace fs = std::filesystem;

namespace {

// A limit file's value: a number of bytes, or none for "max" (v2), for v1's
// "no limit" (a value near 2^63, rounded down to a page) or for anything
// unreadable.
std::optional<std::uint64_t> read_limit_file(const fs::path& file) {
  std::ifstream in(file);
  std::string text;
  if (!in || !(in >> text)) return std::nullopt;
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  if (v >= (std::uint64_t(1) << 62)) return std::nullopt;
  return v;
}

// The smallest limit of `file` in `dir` (a cgroup's directory, absolute in
// its hierarchy) and every directory above it up to `root`.
std::optional<std::uint64_t> smallest_up(const fs::path& root, const std::string& dir, const char* file) {
  std::optional<std::uint64_t> best;
  fs::path rel = fs::path(dir).relative_path();
  for (;;) {
    if (const auto v = read_limit_file(root / rel / file)) best = best ? std::min(*best, *v) : *v;
    if (rel.empty()) break;
    rel = rel.parent_path();
  }
  return best;
}

}  // namespace

MemoryLimit read_memory_limit(const fs::path& proc_cgroup, const fs::path& cgroup_root, std::uint64_t ram) {
  MemoryLimit out;
  if (ram > 0) out = {ram, "RAM"};
  const auto offer = [&](std::optional<std::uint64_t> v, const std::string& source) {
    if (v && (out.bytes == 0 || *v < out.bytes)) out = {*v, source};
  };
  std::ifstream in(proc_cgroup);
  std::string line;
  while (std::getline(in, line)) {
    // hierarchy-ID:controllers:path
    const std::size_t a = line.find(':'), b = a == std::string::npos ? a : line.find(':', a + 1);
    if (b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    if (line.compare(0, a, "0") == 0 && controllers.empty()) {
      for (const fs::path& root : {cgroup_root, cgroup_root / "unified"})
        offer(smallest_up(root, path, "memory.max"), "cgroup " + path + " (memory.max)");
    } else {
      std::stringstream list(controllers);
      std::string c;
      while (std::getline(list, c, ','))
        if (c == "memory")
          offer(smallest_up(cgroup_root / "memory", path, "memory.limit_in_bytes"),
                "cgroup " + path + " (memory.limit_in_bytes)");
    }
  }
  return out;
}

MemoryLimit current_memory_limit() {
  struct sysinfo si {};
  std::uint64_t ram = 0;
  if (sysinfo(&si) == 0) ram = std::uint64_t(si.totalram) * std::uint64_t(si.mem_unit == 0 ? 1 : si.mem_unit);
  return read_memory_limit("/proc/self/cgroup", "/sys/fs/cgroup", ram);
}

}  // namespace lippmann::daemon
