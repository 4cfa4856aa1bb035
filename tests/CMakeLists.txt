find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# lippmann_add_gtest(NAME SOURCES... [LIBS libs...] [LABELS labels...] [ENV VAR=value...])
# One test executable, its tests discovered by ctest. Data files are found
# through LIPPMANN_SOURCE_DIR (the repository root).
function(lippmann_add_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS;ENV" ${ARGN})
  add_executable(${name} ${T_SOURCES} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main lippmann_warnings)
  target_compile_definitions(${name} PRIVATE LIPPMANN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LIPPMANN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(labels unit)
  if(T_LABELS)
    set(labels ${T_LABELS})
  endif()
  if(T_ENV)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}" ENVIRONMENT "${T_ENV}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
  endif()
endfunction()

add_subdirectory(render)
add_subdirectory(calibration)
add_subdirectory(formats)
add_subdirectory(service)
add_subdirectory(vision)
add_subdirectory(drivers)
# The VM suite and the board image's test boot what the packages install, all
# of it: they need every optional library (docs/architecture.md, "Optional
# features"), as does the package test (tests/daemon). The GPU's tests need
# the GPU; tests/features checks what a build without a library does instead.
if(LIPPMANN_WITH_LIBCAMERA AND LIPPMANN_WITH_GPU AND LIPPMANN_WITH_GPIOD)
  add_subdirectory(vm)
endif()
if(LIPPMANN_WITH_GPU)
  add_subdirectory(gpu)
endif()
add_subdirectory(features)
add_subdirectory(daemon)
if(LIPPMANN_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)

# docs/architecture.md against the tree: the library graph as CMake links it,
# the folders' and the daemon parts' tables complete, the files that source
# headers name existing (scripts/check-architecture.py).
add_test(NAME docs_architecture COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-architecture.py
  ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/library_graph.txt)
set_tests_properties(docs_architecture PROPERTIES LABELS unit TIMEOUT 60)

# Style (label style): every tracked C++ file as clang-format 14 formats it
# (scripts/check-format.sh; clang-tidy is scripts/check-tidy.sh, see docs/ci.md).
add_test(NAME format_check COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
set_tests_properties(format_check PROPERTIES LABELS style TIMEOUT 120)
