#include "formats/pair_times_file.h"

#include <charconv>
#include <fstream>
#include <sstream>
#include <string>

#include "formats/errors.h"

namespace lippmann::formats {
namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// The line's whitespace-separated words, the comment cut off.
std::vector<std::string_view> words(std::string_view line) {
  line = line.substr(0, line.find('#'));
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::int64_t parse_ns(std::string_view word, const std::filesystem::path& file, const std::string& where) {
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc() || end != word.data() + word.size())
    throw_input(file, where, std::string(word), "not a time: LEFT_NS RIGHT_NS are integers, in ns");
  return v;
}

}  // namespace

std::vector<PairTimesLine> parse_pair_times(std::string_view text, const std::filesystem::path& file) {
  std::vector<PairTimesLine> out;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    const std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    const auto w = words(line);
    if (w.empty()) continue;
    const std::string where = "line " + std::to_string(line_no);
    if (w.size() != 2) {
      std::string value;
      for (std::string_view x : w) {
        if (!value.empty()) value += ' ';
        value += x;
      }
      throw_input(
          file, where, value,
          std::to_string(w.size()) + (w.size() == 1 ? " value" : " values") + ": two were expected, LEFT_NS RIGHT_NS");
    }
    PairTimesLine p;
    p.line = line_no;
    p.times.left_ns = parse_ns(w[0], file, where);
    p.times.right_ns = parse_ns(w[1], file, where);
    if (!out.empty()) {
      const PairTimesLine& prev = out.back();
      const bool left_back = p.times.left_ns <= prev.times.left_ns;
      if (left_back || p.times.right_ns <= prev.times.right_ns)
        throw_input(file, where, std::string(left_back ? w[0] : w[1]),
                    std::string("the ") + (left_back ? "left" : "right") + " time does not increase (line " +
                        std::to_string(prev.line) + " has " +
                        std::to_string(left_back ? prev.times.left_ns : prev.times.right_ns) +
                        "): each camera's times must increase from one pair to the next");
    }
    out.push_back(p);
  }
  if (out.empty()) throw_input(file, "", "", "no times: one line LEFT_NS RIGHT_NS per pair was expected");
  return out;
}

std::vector<PairTimesLine> read_pair_times(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw_input(file, "", "", "cannot be read (no such file, or no permission)");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_pair_times(text.str(), file);
}

}  // namespace lippmann::formats
