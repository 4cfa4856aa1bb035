// The slots in status (service/daemon/slot_report.h): lippmann-slot's
// report, as RAUC 1.8's `rauc status --detailed --output-format=json` and
// GRUB's variables make it, interpreted; broken reports give an error.
#include "service/daemon/slot_report.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace lippmann::daemon {
namespace {

using nlohmann::json;

// What the image test saw on a board back on A after B's three failed tries
// (RAUC's JSON trimmed to the fields it gives there).
json report_after_rollback() {
  return json::parse(R"({
    "booted": "A", "reported": "2026-12-25T15:00:00Z",
    "grubenv": {"ORDER": "B A", "A_OK": "1", "A_TRY": "0", "B_OK": "0", "B_TRY": "0"},
    "failures": ["2026-12-25T14:58:01Z slot B (lippmannd 0.1.0+broken) try 1 of 3: lippmann.service failed",
                 "2026-12-25T14:59:30Z slot B (lippmannd 0.1.0+broken) try 3 of 3: lippmann.service failed"],
    "rauc": {"compatible": "lippmann-board-amd64", "booted": "A", "boot_primary": "rootfs.1",
             "slots": [{"rootfs.1": {"bootname": "B", "state": "inactive", "boot_status": "bad",
                                      "slot_status": {"bundle": {"version": "0.1.0+broken"}}}},
                       {"rootfs.0": {"bootname": "A", "state": "booted", "boot_status": "good",
                                      "slot_status": {"bundle": {"version": "0.1.0"}}}}]}})");
}

TEST(SlotReport, AfterARollbackNamesBothSlotsTheirVersionsAndTheLastFailedTry) {
  const json r = slot_report(report_after_rollback().dump(), "/run/x.json");
  EXPECT_EQ(r["booted"], "A");
  EXPECT_EQ(r["version"], "0.1.0");
  EXPECT_EQ(r["boot_status"], "good");
  EXPECT_EQ(r["other"]["slot"], "B");
  EXPECT_EQ(r["other"]["version"], "0.1.0+broken");
  EXPECT_EQ(r["other"]["boot_status"], "bad");
  EXPECT_EQ(r["other"]["bootable"], false);
  // ORDER prefers B, but B_OK=0: GRUB boots A next.
  EXPECT_EQ(r["next_boot"], "A");
  EXPECT_EQ(r["failures"], 2);
  EXPECT_NE(r["last_failure"].get<std::string>().find("try 3 of 3"), std::string::npos);
  EXPECT_FALSE(r.contains("rauc_error"));
}

TEST(SlotReport, ASlotWithTriesLeftIsBootableAndOneWithThreeIsNot) {
  json raw = report_after_rollback();
  raw["grubenv"] = {{"ORDER", "B A"}, {"A_OK", "1"}, {"A_TRY", "0"}, {"B_OK", "1"}, {"B_TRY", "2"}};
  EXPECT_EQ(slot_report(raw.dump(), "p")["next_boot"], "B");
  EXPECT_EQ(slot_report(raw.dump(), "p")["other"]["bootable"], true);
  raw["grubenv"]["B_TRY"] = "3";
  EXPECT_EQ(slot_report(raw.dump(), "p")["next_boot"], "A");
  EXPECT_EQ(slot_report(raw.dump(), "p")["other"]["bootable"], false);
  raw["grubenv"]["A_OK"] = "0";
  EXPECT_NE(slot_report(raw.dump(), "p")["next_boot"].get<std::string>().find("none"), std::string::npos);
}

TEST(SlotReport, WhatRaucDidNotSayIsUnknownNotMissing) {
  // The first boot of a fresh image: no failures, RAUC not answering.
  const json raw = {{"booted", "A"},
                    {"grubenv", {{"ORDER", "A B"}, {"A_OK", "1"}, {"A_TRY", "1"}}},
                    {"failures", json::array()},
                    {"rauc", nullptr}};
  const json r = slot_report(raw.dump(), "p");
  EXPECT_EQ(r["version"], "unknown");
  EXPECT_EQ(r["other"]["slot"], "B");
  EXPECT_EQ(r["other"]["version"], "unknown");
  EXPECT_EQ(r["other"]["bootable"], false);
  EXPECT_TRUE(r["last_failure"].is_null());
  EXPECT_EQ(r["failures"], 0);
  EXPECT_TRUE(r.contains("rauc_error"));
}

TEST(SlotReport, BrokenReportsGiveAnErrorNamingTheFile) {
  for (const char* text : {"", "{", "[]", "42", R"({"booted": ""})", R"({"grubenv": {}})", "\xff\xfe"}) {
    const json r = slot_report(text, "/run/lippmann-slots/status.json");
    ASSERT_TRUE(r.contains("error")) << text;
    EXPECT_NE(r["error"].get<std::string>().find("/run/lippmann-slots/status.json"), std::string::npos);
  }
  // Fields of the wrong type are ignored, not thrown on.
  const json odd = {{"booted", "B"}, {"grubenv", 7}, {"failures", "x"}, {"rauc", {{"slots", {1, "a", nullptr}}}}};
  const json r = slot_report(odd.dump(), "p");
  EXPECT_EQ(r["booted"], "B");
  EXPECT_EQ(r["version"], "unknown");
  EXPECT_TRUE(r["other"].is_null());
}

TEST(SlotReport, NoFileIsNullAnUnreadableOneAnError) {
  const auto dir = std::filesystem::temp_directory_path() / ("slot_report_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  EXPECT_TRUE(read_slot_report((dir / "none.json").string()).is_null());
  std::ofstream(dir / "r.json") << report_after_rollback().dump();
  EXPECT_EQ(read_slot_report((dir / "r.json").string())["other"]["boot_status"], "bad");
  std::filesystem::create_directories(dir / "adir.json");
  EXPECT_TRUE(read_slot_report((dir / "adir.json").string()).contains("error"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lippmann::daemon
