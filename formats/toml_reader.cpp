#include "formats/toml_reader.h"

#include <sstream>

#include "formats/errors.h"

namespace lippmann::formats {

toml::table parse_toml_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(file.string() + ": file not found");
  try {
    return toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << file.string() << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw InputError(s.str());
  }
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
  std::ostringstream s;
  n->visit([&](const auto& v) { s << v; });
  return s.str();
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
