// Parsing the kernel's uevents (drivers/device_monitor.h): the fields the
// daemon acts on, and nothing from a datagram that is not the kernel's.

#include "drivers/device_monitor.h"

#include <gtest/gtest.h>

#include <string>

using namespace lippmann::drivers;

namespace {
std::vector<DeviceEvent> parse(const std::string& s) {
  return parse_uevent(s.data(), s.size());
}
}  // namespace

TEST(Uevent, KernelFormatGivesActionSubsystemAndDevname) {
  using namespace std::string_literals;
  const auto e = parse(
      "add@/devices/platform/vivid.0/video4linux/video3\0ACTION=add\0"
      "DEVPATH=/devices/platform/vivid.0/video4linux/video3\0SUBSYSTEM=video4linux\0"
      "MAJOR=81\0MINOR=3\0DEVNAME=video3\0SEQNUM=2151\0"s);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].action, "add");
  EXPECT_EQ(e[0].subsystem, "video4linux");
  EXPECT_EQ(e[0].devname, "video3");
  const auto d = parse("change@/devices/platform/vkms/drm/card0\0ACTION=change\0SUBSYSTEM=drm\0HOTPLUG=1\0"s);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].subsystem, "drm");
  EXPECT_EQ(d[0].devname, "");
}

TEST(Uevent, UdevdDatagramsGarbageAndTruncationGiveNothing) {
  using namespace std::string_literals;
  // udevd's own format starts with "libudev\0" and a binary header.
  EXPECT_TRUE(parse("libudev\0\xfe\xed\xca\xfe\x28\0\0\0ACTION=add\0SUBSYSTEM=video4linux\0"s).empty());
  EXPECT_TRUE(parse("").empty());
  EXPECT_TRUE(parse("add@/devices/x\0ACTION=add\0"s).empty());   // no subsystem
  EXPECT_TRUE(parse("add@/devices/x\0SUBSYSTEM=drm"s).empty());  // no action
  // Unterminated last field, and a field with no '=': still parsed safely.
  const auto e = parse("add@/d\0junk\0ACTION=add\0SUBSYSTEM=gpio"s);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].subsystem, "gpio");
}
