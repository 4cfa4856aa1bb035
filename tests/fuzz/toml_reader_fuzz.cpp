// The TOML reader: parse_toml (the checks before toml++, then toml++ itself)
// and every TomlReader accessor on every key, at every depth, as the loaders
// use them, including text() (the value in messages) and reject_unknown().

#include <string>

#include "formats/errors.h"
#include "formats/toml_reader.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

using lippmann::formats::InputError;
using lippmann::formats::TomlReader;

template <typename F>
void expect_input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    static_cast<void>(e.what());
  }
}

void visit(TomlReader& r, const toml::table& t, int depth) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    const toml::node& node = v;  // clang 14 captures no structured binding
    static_cast<void>(r.text(key));
    expect_input_error([&] { static_cast<void>(r.number(key)); });
    expect_input_error([&] { static_cast<void>(r.integer(key)); });
    expect_input_error([&] { static_cast<void>(r.boolean(key)); });
    expect_input_error([&] { static_cast<void>(r.string(key)); });
    expect_input_error([&] { static_cast<void>(r.numbers(key, 0, 16)); });
    expect_input_error([&] { static_cast<void>(r.integer_pair(key)); });
    if (depth < 8) {
      expect_input_error([&] {
        if (auto sub = r.table(key)) visit(*sub, *node.as_table(), depth + 1);
      });
      expect_input_error([&] {
        auto tables = r.table_array(key);
        const toml::array* a = node.as_array();
        for (std::size_t i = 0; i < tables.size(); ++i) visit(tables[i], *(*a)[i].as_table(), depth + 1);
      });
    }
  }
  expect_input_error([&] { r.reject_unknown(); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const toml::table t = lippmann::formats::parse_toml(lippmann::fuzz::as_text(data, size), "fuzz.toml");
    TomlReader r(t, "fuzz.toml");
    visit(r, t, 0);
    // A fresh reader, nothing asked: every key is unknown.
    expect_input_error([&] { TomlReader(t, "fuzz.toml").reject_unknown(); });
  } catch (const InputError&) {
  }
  return 0;
}
