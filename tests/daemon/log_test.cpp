// What the daemon prints is one printable line of valid UTF-8, and a message
// that repeats every frame is rate-limited with a count (issue 15).

#include "service/daemon/log.h"

#include <gtest/gtest.h>

#include <string>

#include "common/utf8.h"

namespace lippmann::daemon {
namespace {

TEST(Utf8, ValidPrefixStopsAtTheFirstBadByte) {
  EXPECT_EQ(common::utf8_valid_prefix("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"), 14U);  // é, €, an emoji
  EXPECT_EQ(common::utf8_valid_prefix("caf\xe9"), 3U);                                     // Latin-1 é
  EXPECT_EQ(common::utf8_valid_prefix("\xc0\xaf"), 0U);                                    // overlong '/'
  EXPECT_EQ(common::utf8_valid_prefix("\xe0\x80\xaf"), 0U);                                // overlong, 3 bytes
  EXPECT_EQ(common::utf8_valid_prefix("a\xed\xa0\x80"), 1U);                               // a surrogate
  EXPECT_EQ(common::utf8_valid_prefix("\xf4\x90\x80\x80"), 0U);                            // above U+10FFFF
  EXPECT_EQ(common::utf8_valid_prefix("ab\xe2\x82"), 2U);                                  // truncated
  EXPECT_EQ(common::utf8_valid_prefix("[\xd0\xac\xd3\xaa"), 5U);  // toml++'s unreachable: valid UTF-8
}

TEST(Utf8, PrintableLineEscapesControlsAndBadBytesOnly) {
  EXPECT_EQ(common::printable_line("scene caf\xc3\xa9 ok"), "scene caf\xc3\xa9 ok");
  EXPECT_EQ(common::printable_line("caf\xe9"), "caf\\xE9");
  EXPECT_EQ(common::printable_line("[nan,\ninf]\r"), "[nan,\\x0Ainf]\\x0D");
  EXPECT_EQ(common::printable_line(std::string("a\0b", 3)), "a\\x00b");
  const std::string out = common::printable_line("\xff\xfe\n\x1b[31m");
  EXPECT_EQ(common::utf8_valid_prefix(out), out.size());
  EXPECT_EQ(out.find('\n'), std::string::npos);
}

TEST(LogRateLimiter, ARepeatingMessageIsLimitedAndTheNextOneSaysHowManyWereSuppressed) {
  LogRateLimiter limiter(3, 10.0);
  const std::int64_t s = 1'000'000'000;
  int printed = 0;
  for (int frame = 0; frame < 100; ++frame)  // a full disk, every frame at 30 fps
    if (limiter.admit("status file: /out/status.json.tmp." + std::to_string(frame) + ": No space left", frame * s / 30))
      ++printed;
  EXPECT_EQ(printed, 3);  // the burst; a third of a line refilled in the 3.3 s
  // Later, the next one of its kind is printed with the count.
  const auto next = limiter.admit("status file: /out/status.json.tmp.7: No space left", 20 * s);
  ASSERT_TRUE(next);
  EXPECT_EQ(*next, 97U);
  // Another kind has its own budget.
  EXPECT_TRUE(limiter.admit("camera left: lost", 20 * s));
}

TEST(LogRateLimiter, KindIgnoresDigitsOnly) {
  EXPECT_EQ(LogRateLimiter::kind("frame 123 took 4.5 ms"), "frame # took #.# ms");
  EXPECT_NE(LogRateLimiter::kind("scene a skipped"), LogRateLimiter::kind("scene b skipped"));
}

}  // namespace
}  // namespace lippmann::daemon
