// The normal build's driver for a fuzz target: runs LLVMFuzzerTestOneInput on
// every file named (directories: every file in them, in name order; one
// that does not exist is skipped, a target without regressions yet), as
// libFuzzer would on a crash input. A crash, a sanitizer report or an
// uncaught exception fails the test; ctest runs it on the committed
// regressions (tests/fuzz/regressions/TARGET/) and the shipped seed files.
//
// Usage: fuzz_TARGET FILE|DIR...

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "tests/common/test_files.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

int run_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (static_cast<void>(std::filesystem::file_size(file, ec)), ec) {
    static_cast<void>(std::fprintf(stderr, "replay: cannot read %s\n", file.c_str()));
    return 1;
  }
  const std::string bytes = lippmann::test::read_text(file);
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 0, failures = 0;
  for (int a = 1; a < argc; ++a) {
    const std::filesystem::path arg = argv[a];
    std::vector<std::filesystem::path> files;
    if (!std::filesystem::exists(arg)) {
      std::printf("replay: %s: none (no regression found yet)\n", arg.c_str());
      continue;
    }
    if (std::filesystem::is_directory(arg)) {
      for (const auto& e : std::filesystem::directory_iterator(arg))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());
    } else {
      files.push_back(arg);
    }
    for (const auto& f : files) {
      failures += run_file(f);
      ++runs;
    }
  }
  std::printf("replay: %d inputs, %d unreadable\n", runs, failures);
  return failures ? 1 : 0;
}
