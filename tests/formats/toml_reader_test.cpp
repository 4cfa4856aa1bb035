// The TOML reader in front of toml++ 3.3.0 (Debian's), which has undefined
// behaviour on some inputs: what reaches the parser is strict UTF-8 of a
// bounded size, with no non-ASCII character where toml++ asks its broken
// Unicode tables about it; values in messages are printed by the reader
// itself, on one line.

#include "formats/toml_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "formats/errors.h"

namespace lippmann::formats {
namespace {

namespace fs = std::filesystem;

class TomlReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("lippmann_toml_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& bytes) {
    fs::path f = dir_ / "in.toml";
    std::ofstream(f, std::ios::binary) << bytes;
    return f;
  }
  // The InputError message of parsing `bytes` from a file ("" when it parses).
  std::string error_of(const std::string& bytes) {
    const fs::path f = write(bytes);
    try {
      static_cast<void>(parse_toml_file(f));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  // The value of `key` as a message quotes it.
  static std::string text_of(const std::string& doc, const std::string& key) {
    const toml::table t = parse_toml(doc, "t.toml");
    return TomlReader(t, "t.toml").text(key);
  }

  fs::path dir_;
};

TEST_F(TomlReaderTest, TheFiveBytesThatReachedUnreachableAreAnInputErrorWithFileAndOffset) {
  // "[" and two Cyrillic letters, valid UTF-8: toml++ 3.3.0 asks whether
  // U+042C is whitespace and its table falls through to __builtin_unreachable.
  const std::string m = error_of("[\xd0\xac\xd3\xaa");
  EXPECT_NE(m.find((dir_ / "in.toml").string() + ": byte offset 1 (line 1)"), std::string::npos) << m;
  EXPECT_NE(m.find("non-ASCII character outside a string or a comment"), std::string::npos) << m;
}

TEST_F(TomlReaderTest, NonAsciiWhereTomlAllowsNoneIsRefusedBeforeTheParser) {
  for (const std::string doc : {"a = 1\xd0\xac", "a = \"x\"\xd0\xac", "\xd0\xac = 1", "a = \xe3\x80\x81"}) {
    const std::string m = error_of(doc);
    EXPECT_NE(m.find("non-ASCII character outside a string or a comment"), std::string::npos) << doc << ": " << m;
  }
}

TEST_F(TomlReaderTest, NonAsciiAfterABackslashInAMultiLineStringIsRefused) {
  // toml++ asks "is it whitespace?" of the character after a backslash and of
  // the first one after the blanks that follow a line-ending backslash.
  EXPECT_NE(error_of("a = \"\"\"\\\xd0\xac\"\"\"").find("byte offset 8 (line 1): a non-ASCII character right after"),
            std::string::npos);
  EXPECT_NE(error_of("a = \"\"\"x\\\n  \xd0\xac\"\"\"").find("byte offset 12 (line 2): a non-ASCII character after"),
            std::string::npos);
  EXPECT_NE(error_of("a = \"\"\"\\ \xd0\xac\"\"\"").find("byte offset 9"), std::string::npos);
}

TEST_F(TomlReaderTest, ATableHeaderThatDoesNotStartWithAKeyIsRefusedBeforeTheParser) {
  // toml++ 3.3.0's parse_key asserts that a header's first character starts
  // a key (and, built without assertions by clang, assumes it).
  for (const std::string doc : {"[^ameras]", "a = 1\n  [# x]", "[[.a]]", "[ =]", "# c\n[\t[a]]"}) {
    const std::string m = error_of(doc);
    EXPECT_NE(m.find("a table header must start with a key"), std::string::npos) << doc << ": " << m;
  }
  // Arrays that start a line are no headers; headers that start with a key still read.
  const toml::table t = parse_toml("a = [\n[1], [{x = [2]}],\n]\n[ 'q' . b ]\n[[c]]\n[\"d\"]\n", "t.toml");
  EXPECT_TRUE(t["a"].is_array());
  EXPECT_TRUE(t["q"]["b"].is_table());
  EXPECT_TRUE(t["c"].is_array_of_tables());
  EXPECT_TRUE(t["d"].is_table());
  EXPECT_NE(error_of("[]").find(":1:"), std::string::npos);  // toml++'s own error, not the check
}

TEST_F(TomlReaderTest, NonAsciiInWhatTomlppScansAsANumberOrADateIsRefused) {
  // A value that begins with a digit or a sign is scanned to the next
  // terminator (quotes included, and over one space after a date) before
  // toml++ knows what it is: found by the fuzzer in 0"2026-01-01T00:0\u043C00Z".
  for (const std::string doc : {"a = 0\"2026-01-01T00:0\xd0\xbc"
                                "00Z\"",
                                "a = [1, -2'\xd0\xac']", "a = 1979-05-27 \"\xd0\xac\"", "a = {b = +1\"\xd0\xac\"}"}) {
    const std::string m = error_of(doc);
    EXPECT_NE(m.find("non-ASCII character outside a string or a comment"), std::string::npos) << doc << ": " << m;
  }
  // Strings after numbers, and keys that hold digits and dashes, still read.
  const toml::table t = parse_toml(
      "a = [1, \"\xd0\xac\", -2, '\xd0\xac']\n1-2 = \"\xd0\xac\"\n[x.b1.\"\xd0\xac\"]\n"
      "d = 1979-05-27 07:32:00 # \xd0\xac\n",
      "t.toml");
  EXPECT_EQ(t["a"].as_array()->size(), 4u);
  EXPECT_EQ(t["1-2"].value_or(std::string()), "\xd0\xac");
  EXPECT_TRUE(t["x"]["b1"]["\xd0\xac"]["d"].is_date_time());
}

TEST_F(TomlReaderTest, WhatParseValueAssertsIsNoTerminatorIsRefusedBeforeTheParser) {
  // toml++ 3.3.0's parse_value asserts (assumes) that an array element does
  // not begin with a value terminator: found by the fuzzer in "a = [nan, inf, }".
  // Nor, after a date and a space, that the digit it takes next is followed
  // by more: found in "=2026-01-0[ 7, ". Nor, in parse_time, that a date
  // and a 'T' are followed by a digit: found in "0027-01-01T-'''0:00Z".
  for (const std::string& doc : std::initializer_list<std::string>{
           "a = [nan, inf, }", "a = [ # c\n }", "a = [1, \v2]", "a = \f1", "a = 1\v", "a = 2026-01-0[ 7, 1",
           "a = 2026-01-01 7\n", "a = 0027-01-01T-'''0:00Z\n", "a = 2026-01-01t:00:00\n", "a = [2026-01-01T]",
           // The same at the end of the text, with no terminator after the value.
           "a = 2026-01-01T", "a = [1, 0027-01-01T-'''0:00Z\"02", std::string("a = [0027-01-01T-x\0\0", 20)}) {
    const std::string m = error_of(doc);
    EXPECT_TRUE(m.find("an array element must be a value, not '}'") != std::string::npos ||
                m.find("a control character outside a string") != std::string::npos ||
                m.find("a date, a space and a lone digit") != std::string::npos ||
                m.find("a date and 'T' not followed by the digits of a time") != std::string::npos)
        << doc << ": " << m;
  }
  const toml::table t = parse_toml("a = [ # c\n 1, # d\n {b = [2]}, # e\n]\n", "t.toml");
  EXPECT_EQ(t["a"].as_array()->size(), 2u);
  const toml::table d =
      parse_toml("a = 2026-01-01T07:32:00Z\nb = 2026-01-01t07:32:00\nc = 2026-01-01 07:32:00\n", "t.toml");
  EXPECT_TRUE(d["a"].is_date_time() && d["b"].is_date_time() && d["c"].is_date_time());
}

TEST_F(TomlReaderTest, NonAsciiInStringsCommentsAndQuotedKeysStillReads) {
  const toml::table t = parse_toml(
      "# Ь comment\nname = \"caf\xc3\xa9\" # \xd0\xac\nlit = 'caf\xc3\xa9'\nml = \"\"\"\n\xd0\xac\\\n  x\"\"\"\n"
      "mll = '''\xd0\xac'''\n\"\xd0\xac\" = 1\nq = \"\\\\\xd0\xac\"\nend = \"\"\"a\"\"\"\"\n",
      "t.toml");
  EXPECT_EQ(t["name"].value_or(std::string()), "caf\xc3\xa9");
  EXPECT_EQ(t["lit"].value_or(std::string()), "caf\xc3\xa9");
  EXPECT_EQ(t["ml"].value_or(std::string()), "\xd0\xacx");
  EXPECT_EQ(t["mll"].value_or(std::string()), "\xd0\xac");
  EXPECT_EQ(t["\xd0\xac"].value_or(0), 1);
  EXPECT_EQ(t["q"].value_or(std::string()), "\\\xd0\xac");
  EXPECT_EQ(t["end"].value_or(std::string()), "a\"");
}

TEST_F(TomlReaderTest, InvalidUtf8IsRefusedAtTheOffsetOfTheFirstBadByte) {
  struct Case {
    std::string bytes, why;
    std::size_t offset;
  };
  for (const Case& c :
       {Case{"a = \"\xc0\xaf\"", "overlong", 5}, Case{"a = \"\xe0\x80\xaf\"", "overlong", 5},
        Case{"a = \"\xf0\x80\x80\xaf\"", "overlong", 5}, Case{"a = \"\xed\xa0\x80\"", "surrogate", 5},
        Case{"a = \"\xf4\x90\x80\x80\"", "above U+10FFFF", 5},
        Case{"a = \"\xf5\x80\x80\x80\"", "no UTF-8 text holds", 5}, Case{"a = 1 # \xe2\x82", "truncated", 8},
        Case{"a = \"\xe2\x82x\"", "truncated", 5}, Case{"\n\na = \"\x80\"", "continuation byte", 7},
        Case{"a = '\xff'", "no UTF-8 text holds", 5}}) {
    const std::string m = error_of(c.bytes);
    EXPECT_NE(m.find((dir_ / "in.toml").string() + ": byte offset " + std::to_string(c.offset)), std::string::npos)
        << m;
    EXPECT_NE(m.find("invalid UTF-8"), std::string::npos) << m;
    EXPECT_NE(m.find(c.why), std::string::npos) << m;
  }
}

TEST_F(TomlReaderTest, AFileOverTheSizeLimitIsRefusedUnread) {
  std::string big = "a = 1\n";
  big.resize(kMaxTomlBytes, '#');  // one long comment: exactly the limit reads
  EXPECT_EQ(error_of(big), "");
  big += "#";
  const std::string m = error_of(big);
  EXPECT_NE(m.find((dir_ / "in.toml").string() + ": more than the 1048576 bytes"), std::string::npos) << m;
  EXPECT_THROW(static_cast<void>(parse_toml(big, "t.toml")), InputError);
}

TEST_F(TomlReaderTest, SyntaxErrorsStillNameFileLineAndColumn) {
  const std::string m = error_of("a = 1\nb = \n");
  EXPECT_NE(m.find((dir_ / "in.toml").string() + ":2:"), std::string::npos) << m;
}

TEST_F(TomlReaderTest, ValuesInMessagesAreOneLineWithoutTomlsFormatter) {
  // toml++'s formatter casts log10 of these to size_t (undefined for nan,
  // inf and tiny numbers; -INT64_MIN overflows) and breaks long arrays over lines.
  EXPECT_EQ(text_of("a = [nan, inf, -inf, 1e-300, -9223372036854775808, 0.5, 2.0, 1e300]", "a"),
            "[ nan, inf, -inf, 1e-300, -9223372036854775808, 0.5, 2.0, 1e+300 ]");
  EXPECT_EQ(text_of("a = 'often'", "a"), "'often'");
  EXPECT_EQ(text_of("a = \"it's\\n\\u0001\\\"\"", "a"), R"("it's\n\u0001\"")");
  EXPECT_EQ(text_of("a = { x = 1, y = [true, 1979-05-27] }", "a"), "{ 'x' = 1, 'y' = [ true, 1979-05-27 ] }");
  EXPECT_EQ(text_of("a = 07:32:00", "a"), "07:32:00");
  EXPECT_EQ(text_of("a = 1979-05-27T07:32:00-08:00", "a"), "1979-05-27T07:32:00-08:00");
  std::string many = "a = [";
  for (int i = 0; i < 500; ++i) many.append(i ? ", 1" : "1");
  const std::string t = text_of(many + "]", "a");
  EXPECT_EQ(t.find('\n'), std::string::npos);
  EXPECT_LE(t.size(), 210u);
  EXPECT_EQ(t.substr(t.size() - 3), "...");
  // Cut at a whole character, never inside one.
  const std::string cyr = text_of("a = \"" + std::string(300, 'x').replace(198, 2, "\xd0\xac") + "\"", "a");
  EXPECT_EQ(cyr.substr(cyr.size() - 4), "x...") << cyr.substr(190);
}

TEST_F(TomlReaderTest, AMessageQuotesTheValueItRefused) {
  const toml::table t = parse_toml("n = [1, 'x']\n", "t.toml");
  TomlReader r(t, "t.toml");
  try {
    static_cast<void>(r.numbers("n", 2, 2));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "t.toml: n = [ 1, 'x' ]: must be an array of 2 numbers");
  }
}

}  // namespace
}  // namespace lippmann::formats
