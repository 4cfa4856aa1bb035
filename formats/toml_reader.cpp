#include "formats/toml_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/utf8.h"
#include "formats/errors.h"

namespace lippmann::formats {

namespace {

/// "ORIGIN: byte offset N (line L): MESSAGE"
[[noreturn]] void fail_at(std::string_view text, std::size_t offset, const std::filesystem::path& origin,
                          const std::string& message) {
  std::size_t line = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) line += text[i] == '\n' ? 1 : 0;
  throw InputError(origin.string() + ": byte offset " + std::to_string(offset) + " (line " + std::to_string(line) +
                   "): " + message);
}

bool starts(std::string_view text, std::size_t i, std::string_view what) {
  return text.substr(i, what.size()) == what;
}

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

/// What ends a value for toml++ (its is_value_terminator, ASCII).
bool is_value_end(char c) {
  return is_blank(c) || c == '\v' || c == '\f' || c == ']' || c == '}' || c == ',' || c == '#';
}

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

bool is_ascii(char c) {
  return static_cast<unsigned char>(c) < 0x80;
}

bool starts_key(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
         c == '"' || c == '\'';
}

// --- values as text for messages: one line, bounded, no toml++ formatter ---

constexpr std::size_t kMaxTextChars = 200;

void append_quoted(std::string& out, const std::string& v) {
  const bool literal = std::none_of(v.begin(), v.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return c == '\'' || u < 0x20 || u == 0x7f;
  });
  if (literal) {
    out.append("'").append(v).append("'");
    return;
  }
  out += '"';
  for (const char c : v) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out.append("\\n");
    } else if (c == '\t') {
      out.append("\\t");
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      static_cast<void>(std::snprintf(buf, sizeof buf, "\\u%04X", unsigned(u)));  // fits: 6 characters
      out.append(buf);
    } else {
      out += c;
    }
  }
  out += '"';
}

void append_float(std::string& out, double v) {
  if (std::isnan(v)) {
    out.append("nan");
  } else if (std::isinf(v)) {
    out.append(v < 0 ? "-inf" : "inf");
  } else {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest form that reads back
    const std::string t(buf, r.ptr);
    out.append(t);
    if (t.find_first_of(".e") == std::string::npos) out.append(".0");
  }
}

void append_value(std::string& out, const toml::node& n) {
  if (out.size() > kMaxTextChars) return;
  char buf[64];
  if (const auto* s = n.as_string()) {
    append_quoted(out, s->get());
  } else if (const auto* i = n.as_integer()) {
    out.append(std::to_string(i->get()));
  } else if (const auto* f = n.as_floating_point()) {
    append_float(out, f->get());
  } else if (const auto* b = n.as_boolean()) {
    out.append(b->get() ? "true" : "false");
  } else if (const auto* d = n.as_date()) {
    const toml::date& v = d->get();
    static_cast<void>(std::snprintf(buf, sizeof buf, "%04u-%02u-%02u", unsigned(v.year), unsigned(v.month),
                                    unsigned(v.day)));  // fits: small fields
    out.append(buf);
  } else if (const auto* t = n.as_time()) {
    const toml::time& v = t->get();
    static_cast<void>(std::snprintf(buf, sizeof buf, "%02u:%02u:%02u", unsigned(v.hour), unsigned(v.minute),
                                    unsigned(v.second)));  // fits: 8 bit fields
    out.append(buf);
  } else if (const auto* dt = n.as_date_time()) {
    const toml::date_time& v = dt->get();
    static_cast<void>(std::snprintf(buf, sizeof buf, "%04u-%02u-%02uT%02u:%02u:%02u", unsigned(v.date.year),
                                    unsigned(v.date.month), unsigned(v.date.day), unsigned(v.time.hour),
                                    unsigned(v.time.minute), unsigned(v.time.second)));  // fits: small fields
    out.append(buf);
    if (v.offset) {
      const int m = v.offset->minutes;
      static_cast<void>(std::snprintf(buf, sizeof buf, "%c%02d:%02d", m < 0 ? '-' : '+', std::abs(m) / 60,
                                      std::abs(m) % 60));  // fits: 16 bit minutes
      out.append(buf);
    }
  } else if (const auto* a = n.as_array()) {
    out.append("[");
    for (std::size_t k = 0; k < a->size() && out.size() <= kMaxTextChars; ++k) {
      out.append(k ? ", " : " ");
      append_value(out, (*a)[k]);
    }
    out.append(" ]");
  } else if (const auto* tbl = n.as_table()) {
    out.append("{");
    bool first = true;
    for (const auto& [k, v] : *tbl) {
      if (out.size() > kMaxTextChars) break;
      out.append(first ? " " : ", ");
      first = false;
      append_quoted(out, std::string(k.str()));
      out.append(" = ");
      append_value(out, v);
    }
    out.append(" }");
  }
}

// YYYY-MM-DD and a 'T' or 't' (the start of a date-time, as toml++ reads it).
bool date_then_t(std::string_view run) {
  if (run.size() < 11 || run[4] != '-' || run[7] != '-' || (run[10] != 'T' && run[10] != 't')) return false;
  for (const std::size_t k : {0, 1, 2, 3, 5, 6, 8, 9})
    if (!is_digit(run[k])) return false;
  return true;
}

// A scanned value's run [start, end): a date and a 'T' must be followed by
// the digits of a time (toml++ asserts, or assumes, that they are).
void check_scanned_run(std::string_view text, std::size_t start, std::size_t end, const std::filesystem::path& origin) {
  const std::string_view run = text.substr(start, end - start);
  if (date_then_t(run) && (run.size() == 11 || !is_digit(run[11])))
    fail_at(text, start + 11, origin, "a date and 'T' not followed by the digits of a time");
}

}  // namespace

void check_toml_text(std::string_view text, const std::filesystem::path& origin) {
  if (text.size() > kMaxTomlBytes)
    throw InputError(origin.string() + ": " + std::to_string(text.size()) + " bytes, more than the " +
                     std::to_string(kMaxTomlBytes) + " a TOML file may have");
  enum class In { code, comment, basic, ml_basic, literal, ml_literal, scanned } in = In::code;
  std::vector<char> open;     // in code: the [ (array), { (inline table) and h (header) still open
  bool line_start = true;     // nothing but blanks in code since the last line break
  bool expect_value = false;  // after "=", or where an array expects an element
  std::size_t run_start = 0;  // In::scanned: where the value began
  bool run_went_on = false;   // In::scanned: it went on over one space (a date-time)
  for (std::size_t i = 0; i < text.size();) {
    const char* why = "";
    const std::size_t n = common::utf8_sequence_length(text, i, &why);
    if (n == 0) fail_at(text, i, origin, std::string("invalid UTF-8: ") + why);
    const char c = text[i];
    const bool non_ascii = !is_ascii(c);  // the first byte of a sequence of two or more
    if (in == In::scanned) {
      // A value that begins with a digit or a sign (a number, a date, a
      // time): toml++ reads on to the next value terminator before it knows
      // which, quotes and all, asking of each character whether it is
      // whitespace; after a date and a space it reads on once more.
      if (non_ascii) fail_at(text, i, origin, "a non-ASCII character outside a string or a comment");
      if (c == '\v' || c == '\f') fail_at(text, i, origin, "a control character outside a string");
      const bool terminator = is_value_end(c);
      if (!terminator) {
        ++i;
        continue;
      }
      check_scanned_run(text, run_start, i, origin);
      const bool dated = text.substr(run_start, i - run_start).find('-') != std::string_view::npos;
      in = In::code;
      if (c == ' ' && dated && !run_went_on) {
        // toml++ takes the digit after the space and asserts (assumes) that
        // the character after it does not end the value.
        if (i + 2 < text.size() && is_digit(text[i + 1]) && is_value_end(text[i + 2]))
          fail_at(text, i + 1, origin, "a date, a space and a lone digit");
        in = In::scanned, run_went_on = true;
        ++i;
        continue;
      }
    }
    switch (in) {
      case In::code:
        if (non_ascii) fail_at(text, i, origin, "a non-ASCII character outside a string or a comment");
        if (is_blank(c)) {
          if (c == '\n') line_start = true;
          break;
        }
        if (c == '\v' || c == '\f')  // TOML allows neither; toml++ takes them for line breaks
          fail_at(text, i, origin, "a control character outside a string");
        if (c == '#') {  // a comment: an array may still expect its value after it
          in = In::comment;
          break;
        }
        if (expect_value && (is_digit(c) || c == '+' || c == '-')) {
          in = In::scanned, run_start = i, run_went_on = false;
          expect_value = line_start = false;
          break;
        }
        if (expect_value && c == '}' && !open.empty() && open.back() == '[')  // toml++ asserts it is a value
          fail_at(text, i, origin, "an array element must be a value, not '}'");
        expect_value = false;
        if (c == '[' && line_start && open.empty()) {
          // A table header: toml++ 3.3.0 asserts (assumes, without
          // assertions) that its key starts like a key, and reads on.
          std::size_t j = i + 1;
          const bool of_array = j < text.size() && text[j] == '[';
          j += of_array ? 1 : 0;
          while (j < text.size() && (text[j] == ' ' || text[j] == '\t')) ++j;
          if (j < text.size() && is_ascii(text[j]) && text[j] != ']' && !starts_key(text[j]))  // non-ASCII: below
            fail_at(text, j, origin, "a table header must start with a key (a bare key or a quoted one)");
          open.push_back('h');
          if (of_array) open.push_back('h');
          line_start = false;
          i += of_array ? 2 : 1;
          continue;
        }
        line_start = false;
        if (c == '=') {
          expect_value = true;
        } else if (c == '[') {
          open.push_back('['), expect_value = true;
        } else if (c == '{') {
          open.push_back('{');
        } else if (c == ']' || c == '}') {
          if (!open.empty()) open.pop_back();
        } else if (c == ',') {
          expect_value = !open.empty() && open.back() == '[';
        } else if (starts(text, i, R"(""")")) {
          in = In::ml_basic;
          i += 3;
          continue;
        } else if (starts(text, i, "'''")) {
          in = In::ml_literal;
          i += 3;
          continue;
        } else if (c == '"') {
          in = In::basic;
        } else if (c == '\'') {
          in = In::literal;
        }
        break;
      case In::scanned:
        break;  // handled above
      case In::comment:
        if (c == '\n') in = In::code, line_start = true;
        break;
      case In::basic:
        if (c == '\\') {
          if (i + 1 < text.size() && is_ascii(text[i + 1])) ++i;  // the escaped character
        } else if (c == '"' || c == '\n') {
          in = In::code;
        }
        break;
      case In::literal:
        if (c == '\'' || c == '\n') in = In::code;
        break;
      case In::ml_basic:
        if (c == '\\') {
          std::size_t j = i + 1;
          if (j < text.size() && !is_blank(text[j])) {
            if (!is_ascii(text[j]))
              fail_at(text, j, origin, "a non-ASCII character right after a backslash in a multi-line string");
            i += 2;  // an escape and its (ASCII) character
            continue;
          }
          // A line-ending backslash: toml++ asks whether each character after
          // it is whitespace, and the first one that is not ends the question.
          while (j < text.size() && is_blank(text[j])) ++j;
          if (j < text.size() && !is_ascii(text[j]))
            fail_at(text, j, origin, "a non-ASCII character after a line-ending backslash in a multi-line string");
          i = j;
          continue;
        }
        if (starts(text, i, R"(""")")) {
          i += 3;
          for (int k = 0; k < 2 && i < text.size() && text[i] == '"'; ++k) ++i;  // """" and """"" end with quotes
          in = In::code;
          continue;
        }
        break;
      case In::ml_literal:
        if (starts(text, i, "'''")) {
          i += 3;
          for (int k = 0; k < 2 && i < text.size() && text[i] == '\''; ++k) ++i;
          in = In::code;
          continue;
        }
        break;
    }
    i += n;
  }
  // A value that runs to the end of the text (no terminator after it: NUL
  // bytes, letters) is checked as one that ends there: found by the fuzzer
  // in an array's last element, a date, 'T' and '-' followed by no terminator.
  if (in == In::scanned) check_scanned_run(text, run_start, text.size(), origin);
}

toml::table parse_toml(std::string_view text, const std::filesystem::path& origin) {
  check_toml_text(text, origin);
  try {
    return toml::parse(text, std::string_view(origin.string()));
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << origin.string() << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw InputError(s.str());
  }
}

toml::table parse_toml_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(file.string() + ": file not found");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot be read");
  // At most one byte more than the limit: a larger file is refused without
  // being read whole (it may still be growing).
  std::string text(kMaxTomlBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw InputError(file.string() + ": cannot be read");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxTomlBytes)
    throw InputError(file.string() + ": more than the " + std::to_string(kMaxTomlBytes) +
                     " bytes a TOML file may have");
  return parse_toml(text, file);
}

TomlReader::TomlReader(const toml::table& table, std::filesystem::path file, std::string prefix)
    : table_(&table), file_(std::move(file)), prefix_(std::move(prefix)) {}

const toml::node* TomlReader::get(const std::string& key) {
  asked_.insert(key);
  return table_->get(key);
}

std::string TomlReader::text(const std::string& key) const {
  const toml::node* n = table_->get(key);
  if (!n) return "";
  std::string out;
  append_value(out, *n);
  if (out.size() > kMaxTextChars) {
    std::size_t end = kMaxTextChars;
    while (end > 0 && (static_cast<unsigned char>(out[end]) & 0xC0u) == 0x80u) --end;  // whole characters
    out.resize(end);
    out.append("...");
  }
  return out;
}

void TomlReader::fail(const std::string& key, const std::string& message) const {
  throw_input(file_, full_key(key), text(key), message);
}

std::optional<double> TomlReader::number(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto v = n->value_exact<double>()) return *v;
  if (auto v = n->value_exact<int64_t>()) return double(*v);
  fail(key, "must be a number");
}

std::optional<long long> TomlReader::integer(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto v = n->value_exact<int64_t>()) return *v;
  fail(key, "must be an integer");
}

std::optional<bool> TomlReader::boolean(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto v = n->value_exact<bool>()) return *v;
  fail(key, "must be true or false");
}

std::optional<std::string> TomlReader::string(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto v = n->value_exact<std::string>()) return *v;
  fail(key, "must be a string");
}

std::optional<std::vector<double>> TomlReader::numbers(const std::string& key, std::size_t min_len,
                                                       std::size_t max_len) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::array* a = n->as_array();
  const std::string want =
      min_len == max_len ? "an array of " + std::to_string(min_len) + " numbers"
                         : "an array of " + std::to_string(min_len) + " to " + std::to_string(max_len) + " numbers";
  if (!a || a->size() < min_len || a->size() > max_len) fail(key, "must be " + want);
  std::vector<double> out;
  for (const toml::node& e : *a) {
    if (auto v = e.value_exact<double>())
      out.push_back(*v);
    else if (auto i = e.value_exact<int64_t>())
      out.push_back(double(*i));
    else
      fail(key, "must be " + want);
  }
  return out;
}

std::optional<std::array<long long, 2>> TomlReader::integer_pair(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::array* a = n->as_array();
  if (!a || a->size() != 2 || !(*a)[0].is_integer() || !(*a)[1].is_integer())
    fail(key, "must be an array of 2 integers");
  return std::array<long long, 2>{*(*a)[0].value<int64_t>(), *(*a)[1].value<int64_t>()};
}

std::optional<TomlReader> TomlReader::table(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_table()) fail(key, "must be a table");
  return TomlReader(*n->as_table(), file_, full_key(key) + ".");
}

std::vector<TomlReader> TomlReader::table_array(const std::string& key) {
  std::vector<TomlReader> out;
  const toml::node* n = get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables()) fail(key, "must be an array of tables ([[" + key + "]])");
  for (std::size_t i = 0; i < a->size(); ++i)
    out.emplace_back(*(*a)[i].as_table(), file_, full_key(key) + "[" + std::to_string(i) + "].");
  return out;
}

void TomlReader::reject_unknown() const {
  for (const auto& [k, v] : *table_) {
    const std::string key(k.str());
    if (!asked_.contains(key)) throw_input(file_, full_key(key), text(key), "unknown key");
  }
}

}  // namespace lippmann::formats
