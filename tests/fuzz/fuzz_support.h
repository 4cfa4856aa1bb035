#pragma once
// What the fuzz targets share: a scratch directory on tmpfs for the loaders
// that take a path, and the entry point every target defines.
//
// A target is one function, LLVMFuzzerTestOneInput, called by libFuzzer in the
// fuzz build (clang, -fsanitize=fuzzer,address,undefined: scripts/fuzz.sh) and
// by replay_main.cpp in the normal build, which runs it on each committed
// regression input (tests/fuzz/regressions/TARGET/) under ctest.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace lippmann::fuzz {

/// This process's scratch directory: /dev/shm (memory, no disk writes at
/// thousands of files a second) when there is one, else the temp directory.
/// Created on first use; removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("lippmann-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    static const struct Remover {
      std::filesystem::path d;
      ~Remover() {
        std::error_code e;
        std::filesystem::remove_all(d, e);
      }
    } remover{d};
    return d;
  }();
  return dir;
}

/// Writes the input to scratch_dir()/name and returns the path.
inline std::filesystem::path write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
  std::filesystem::path p = scratch_dir() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace lippmann::fuzz
