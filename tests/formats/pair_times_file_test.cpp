// The times file of `lippmann track --timestamps`: what it accepts, and each
// way it can be bad refused naming the file, the line and the value.

#include "formats/pair_times_file.h"

#include <gtest/gtest.h>

#include <string>

#include "formats/errors.h"

namespace lippmann::formats {
namespace {

// The message parse_pair_times throws for `text`, or "" when it accepts it.
std::string refusal(const std::string& text) {
  try {
    parse_pair_times(text, "times.txt");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PairTimesFile, ReadsOnePairALineWithCommentsAndBlankLines) {
  const auto t = parse_pair_times(
      "# left_ns right_ns\n"
      "\n"
      "1000000000 1015000000\n"
      "  1033333333\t1048333333   # the right camera 15 ms behind\r\n"
      "1066666666 1081666666",
      "times.txt");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].times.left_ns, 1'000'000'000);
  EXPECT_EQ(t[0].times.right_ns, 1'015'000'000);
  EXPECT_EQ(t[0].line, 3);
  EXPECT_EQ(t[1].times.left_ns, 1'033'333'333);
  EXPECT_EQ(t[1].line, 4);
  EXPECT_EQ(t[2].times.right_ns, 1'081'666'666);
  EXPECT_EQ(t[2].line, 5);
}

TEST(PairTimesFile, EveryBadLineIsNamedWithItsValue) {
  EXPECT_EQ(refusal("1 2\n3 4.5\n"), "times.txt: line 2 = 4.5: not a time: LEFT_NS RIGHT_NS are integers, in ns");
  EXPECT_EQ(refusal("1 2\nabc 4\n"), "times.txt: line 2 = abc: not a time: LEFT_NS RIGHT_NS are integers, in ns");
  EXPECT_EQ(refusal("99999999999999999999 4\n"),
            "times.txt: line 1 = 99999999999999999999: not a time: LEFT_NS RIGHT_NS are integers, in ns");
  EXPECT_EQ(refusal("1 2\n\n3\n"), "times.txt: line 3 = 3: 1 value: two were expected, LEFT_NS RIGHT_NS");
  EXPECT_EQ(refusal("1 2 3 # a comment\n"), "times.txt: line 1 = 1 2 3: 3 values: two were expected, LEFT_NS RIGHT_NS");
  EXPECT_EQ(refusal("10 20\n30 40\n25 50\n"),
            "times.txt: line 3 = 25: the left time does not increase (line 2 has 30): each camera's times must "
            "increase from one pair to the next");
  EXPECT_EQ(refusal("10 20\n30 20\n"),
            "times.txt: line 2 = 20: the right time does not increase (line 1 has 20): each camera's times must "
            "increase from one pair to the next");
  EXPECT_EQ(refusal("# nothing but comments\n\n"),
            "times.txt: no times: one line LEFT_NS RIGHT_NS per pair was expected");
}

TEST(PairTimesFile, AMissingFileIsNamed) {
  try {
    read_pair_times("/nonexistent/times.txt");
    FAIL() << "read a file that does not exist";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/times.txt"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lippmann::formats
