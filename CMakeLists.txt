cmake_minimum_required(VERSION 3.25)
project(lippmann VERSION 0.1.0 LANGUAGES CXX)

# Release unless asked otherwise: the appliance and the benchmarks run optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(LIPPMANN_WERROR "Treat warnings as errors" ON)
option(LIPPMANN_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(LIPPMANN_TESTS "Build the tests and benchmarks" ON)
# The benchmarks (tests/bench) with the tests; the arm64 build under qemu-user
# leaves them out (scripts/test-arm64.sh: timings under emulation mean nothing).
option(LIPPMANN_BENCH "Build the benchmarks with the tests" ON)
# The daemon's test hooks ([test] in its configuration: control verbs that
# stall the loop or fake a lost camera, GPU fault injection). The Debian
# package is built without them (debian/rules): its daemon refuses [test].
option(LIPPMANN_TEST_HOOKS "Build lippmannd with its test hooks" ON)
# libFuzzer targets (tests/fuzz, docs/fuzz.md): clang only, in a build tree of
# their own (scripts/fuzz.sh: build-fuzz/). Every project target is compiled
# with coverage and ASan + UBSan, every UBSan finding aborting.
option(LIPPMANN_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(LIPPMANN_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "LIPPMANN_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++-14): libFuzzer is clang's")
endif()
# The optional libraries (docs/architecture.md, "Optional features"). Off, a
# library's code is left out and a stand-in (*_absent.cpp) implements its
# header, throwing an error that names the option: the daemon then runs as
# it does when that device is missing. Neither the library nor its -dev
# package is needed then.
option(LIPPMANN_WITH_LIBCAMERA "Cameras through libcamera" ON)
option(LIPPMANN_WITH_GPU "The GPU: the GLES renderer (render/gpu/, EGL) and the panel's GBM scanout" ON)
option(LIPPMANN_WITH_GPIOD "GPIO buttons through libgpiod" ON)
# The options as compile definitions (common/build_features.h), for the few
# sources and tests that report or check them; set per source, not per
# target, so that the rest of the tree compiles alike with and without the
# libraries and shares ccache's entries.
set(LIPPMANN_FEATURE_DEFINITIONS "")
set(without "")
foreach(feature LIBCAMERA GPU GPIOD)
  if(LIPPMANN_WITH_${feature})
    list(APPEND LIPPMANN_FEATURE_DEFINITIONS LIPPMANN_WITH_${feature}=1)
  else()
    list(APPEND LIPPMANN_FEATURE_DEFINITIONS LIPPMANN_WITH_${feature}=0)
    list(APPEND without LIPPMANN_WITH_${feature})
  endif()
endforeach()
if(without)
  list(JOIN without ", " without)
  message(STATUS "Built without: ${without} (docs/architecture.md, \"Optional features\")")
endif()

# Warnings for every target of the project (not for third-party headers,
# which come in as SYSTEM includes).
add_library(lippmann_warnings INTERFACE)
target_compile_options(lippmann_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wfloat-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(LIPPMANN_WERROR)
  target_compile_options(lippmann_warnings INTERFACE -Werror)
endif()
if(LIPPMANN_SANITIZE)
  # GCC 12 with the sanitizers at -O1 reports -Wmaybe-uninitialized inside
  # libstdc++'s own <regex> and <functional> (a known false positive of the
  # instrumented code, GCC PR 105562 and kin): a warning there, not an error.
  target_compile_options(lippmann_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                     -Wno-error=maybe-uninitialized)
  target_link_options(lippmann_warnings INTERFACE -fsanitize=address,undefined)
endif()

if(LIPPMANN_FUZZ)
  target_compile_options(lippmann_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                     -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(lippmann_warnings INTERFACE -fsanitize=address,undefined)
endif()

# Builds through ccache (scripts/build.sh) in more than one clone: debug
# information names the repository root as "." so that the clone's folder is
# no part of the object (ccache then maps the build folder the same way).
set(LIPPMANN_PREFIX_MAP "" CACHE PATH "Repository root to map to . in debug information")
if(LIPPMANN_PREFIX_MAP)
  target_compile_options(lippmann_warnings INTERFACE "-fdebug-prefix-map=${LIPPMANN_PREFIX_MAP}=.")
endif()

# Release: -O3 lets GCC vectorise the renderer's inner loops; no -march, the
# package must run on any CPU of its architecture.
string(APPEND CMAKE_CXX_FLAGS_RELEASE " -O3")
# No fused multiply-add where the source has a product and a sum: GCC fuses
# them by default in C++ wherever the target has FMA (aarch64 always, x86-64
# only with -march), and the fused result rounds once where the source rounds
# twice. Off, arm64 computes the frame as amd64 does (the golden images, the
# renderer's vector paths: render/store_row.h). On x86-64 without -march there
# is no FMA to use, so nothing changes there: set for aarch64 only, so that the
# x86-64 builds' compile lines (and their ccache and clang-tidy caches) stay as
# they were.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  target_compile_options(lippmann_warnings INTERFACE -ffp-contract=off)
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
# Debian's OpenCV CMake config is in libopencv-dev, which is not Multi-Arch
# and depends on every OpenCV module: without it (a cross build beside the
# native OpenCV, or a package build with only the per-module -dev packages)
# the modules are found through cmake/opencv-multiarch, where imgcodecs,
# videoio and calib3d can be missing (for arm64 they do not co-install;
# docs/arm64.md). What links them is then left out
# (cmake/exclude-unbuildable.cmake): the daemon needs none of them.
if(NOT OpenCV_DIR)
  find_package(OpenCV 4 QUIET CONFIG)
  if(NOT OpenCV_FOUND)
    set(OpenCV_DIR ${PROJECT_SOURCE_DIR}/cmake/opencv-multiarch CACHE PATH "OpenCV's CMake config" FORCE)
  endif()
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc video OPTIONAL_COMPONENTS imgcodecs videoio calib3d)
if(LIPPMANN_FUZZ)
  # Debian's toml++ is a shared library built without the sanitizers or
  # assertions: the fuzz build compiles the same 3.3.0 headers header-only,
  # instrumented, so that its undefined behaviour and its assertions show.
  add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
  set_target_properties(tomlplusplus::tomlplusplus PROPERTIES INTERFACE_COMPILE_DEFINITIONS "TOML_HEADER_ONLY=1")
else()
  find_package(tomlplusplus REQUIRED)
endif()
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(glm REQUIRED)

include(GNUInstallDirs)

# Pure computation first (common, render, vision, synth, calibration), then
# the files (formats), the operating system (drivers) and the wiring (service).
add_subdirectory(common)
add_subdirectory(render)
add_subdirectory(vision)
add_subdirectory(synth)
add_subdirectory(calibration)
add_subdirectory(formats)
add_subdirectory(drivers)
add_subdirectory(service)
add_subdirectory(packaging)

if(LIPPMANN_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(LIPPMANN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(cmake/exclude-unbuildable.cmake)
lippmann_exclude_unbuildable()
# docs/architecture.md's library graph is checked against this (ctest docs_architecture).
include(cmake/library-graph.cmake)
lippmann_write_library_graph(${PROJECT_BINARY_DIR}/library_graph.txt)
