// The daemon's memory limit from its cgroup (v1 and v2, the smallest of its
// cgroup and those above it) and the RAM, on cgroup trees made for the test.

#include "service/daemon/memory_limit.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

namespace lippmann::daemon {
namespace {

namespace fs = std::filesystem;

class MemoryLimitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("memory_limit_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  void put(const fs::path& rel, const std::string& text) {
    fs::create_directories((root_ / rel).parent_path());
    std::ofstream(root_ / rel) << text;
  }
  MemoryLimit read(std::uint64_t ram) { return read_memory_limit(root_ / "cgroup", root_ / "sys", ram); }
  fs::path root_;
};

constexpr std::uint64_t kGiB = std::uint64_t(1) << 30;

TEST_F(MemoryLimitTest, V2TheSmallestUpTheTreeAndMaxIsNoLimit) {
  put("cgroup", "0::/system.slice/lippmann.service\n");
  put("sys/system.slice/lippmann.service/memory.max", "max\n");
  put("sys/system.slice/memory.max", std::to_string(3 * kGiB) + "\n");
  const MemoryLimit m = read(8 * kGiB);
  EXPECT_EQ(m.bytes, 3 * kGiB);
  EXPECT_EQ(m.source, "cgroup /system.slice/lippmann.service (memory.max)");
  put("sys/system.slice/lippmann.service/memory.max", std::to_string(kGiB) + "\n");
  EXPECT_EQ(read(8 * kGiB).bytes, kGiB);
}

TEST_F(MemoryLimitTest, V1MemoryControllerAndItsNoLimitValue) {
  put("cgroup", "9:name=systemd:/\n4:cpu,memory:/box/one\n0::/\n");
  put("sys/memory/box/one/memory.limit_in_bytes", "9223372036854771712\n");  // v1's "no limit"
  EXPECT_EQ(read(8 * kGiB).bytes, 8 * kGiB);
  EXPECT_EQ(read(8 * kGiB).source, "RAM");
  put("sys/memory/box/one/memory.limit_in_bytes", "805306368\n");
  EXPECT_EQ(read(8 * kGiB).bytes, 805306368u);
  EXPECT_EQ(read(8 * kGiB).source, "cgroup /box/one (memory.limit_in_bytes)");
}

TEST_F(MemoryLimitTest, TheRamWhenSmallerAndNothingWhenNothingIsKnown) {
  put("cgroup", "0::/a\n");
  put("sys/a/memory.max", std::to_string(16 * kGiB));
  EXPECT_EQ(read(2 * kGiB).bytes, 2 * kGiB);
  EXPECT_EQ(read(2 * kGiB).source, "RAM");
  EXPECT_EQ(read(0).bytes, 16 * kGiB);
  put("sys/a/memory.max", "garbage");
  EXPECT_EQ(read(0).bytes, 0u) << "an unreadable value is no limit";
  fs::remove(root_ / "cgroup");
  EXPECT_EQ(read(0).bytes, 0u);
}

TEST(MemoryLimit, ThisProcessHasOne) {
  const MemoryLimit m = current_memory_limit();
  EXPECT_GT(m.bytes, 0u) << "sysinfo() gives the RAM at least";
  EXPECT_FALSE(m.source.empty());
}

}  // namespace
}  // namespace lippmann::daemon
