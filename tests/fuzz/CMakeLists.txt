# Fuzz targets (docs/fuzz.md). Each is one LLVMFuzzerTestOneInput over the
# project's real code. Two builds:
# - LIPPMANN_FUZZ=ON (clang, build-fuzz/, scripts/fuzz.sh): libFuzzer
#   executables fuzz_TARGET, with the seed generator fuzz_seeds;
# - the normal build (gcc): the same sources linked with replay_main.cpp,
#   run by ctest on the committed crash inputs (regressions/TARGET/) and
#   the shipped seed files, so that a crash once found stays fixed.
set(LIPPMANN_FUZZ_TARGETS toml_reader scene_file rig_file config calibration_file mjpeg yuyv_frame image
  control_protocol registration_file)
set(fuzz_libs_toml_reader lippmann_formats)
set(fuzz_libs_scene_file lippmann_formats)
set(fuzz_libs_rig_file lippmann_formats)
set(fuzz_libs_config lippmann_daemon)
set(fuzz_libs_calibration_file lippmann_formats)
set(fuzz_libs_mjpeg lippmann_drivers)
set(fuzz_libs_yuyv_frame lippmann_drivers lippmann_vision)
set(fuzz_libs_image lippmann_formats)
set(fuzz_libs_control_protocol lippmann_control)
set(fuzz_libs_registration_file lippmann_formats)

# What ctest replays besides the regressions: the shipped files of a target's kind.
file(GLOB fuzz_shipped_scenes ${PROJECT_SOURCE_DIR}/scenes/*/scene.toml)
file(GLOB fuzz_shipped_rigs ${PROJECT_SOURCE_DIR}/rigs/*.toml)
set(fuzz_replay_toml_reader ${fuzz_shipped_scenes} ${fuzz_shipped_rigs} ${PROJECT_SOURCE_DIR}/packaging/lippmann.toml)
set(fuzz_replay_scene_file ${fuzz_shipped_scenes})
set(fuzz_replay_rig_file ${fuzz_shipped_rigs})
set(fuzz_replay_config ${PROJECT_SOURCE_DIR}/packaging/lippmann.toml)
set(fuzz_replay_image ${PROJECT_SOURCE_DIR}/scenes/fields/ring.png)

set(fuzz_all)
foreach(t IN LISTS LIPPMANN_FUZZ_TARGETS)
  if(LIPPMANN_FUZZ)
    add_executable(fuzz_${t} ${t}_fuzz.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${t} ${t}_fuzz.cpp replay_main.cpp)
  endif()
  target_link_libraries(fuzz_${t} PRIVATE ${fuzz_libs_${t}} lippmann_warnings)
  target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(fuzz_${t} PRIVATE LIPPMANN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  list(APPEND fuzz_all fuzz_${t})
  if(NOT LIPPMANN_FUZZ)
    add_test(NAME fuzz_replay_${t}
             COMMAND fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t} ${CMAKE_CURRENT_BINARY_DIR}/seeds/${t}
                     ${fuzz_replay_${t}})
    set_tests_properties(fuzz_replay_${t} PROPERTIES LABELS unit TIMEOUT 120 FIXTURES_REQUIRED fuzz_seeds)
  endif()
endforeach()

add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE lippmann_formats lippmann_drivers lippmann_warnings)
target_include_directories(fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
if(NOT LIPPMANN_FUZZ)
  add_test(NAME fuzz_seeds COMMAND fuzz_seeds ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/seeds)
  set_tests_properties(fuzz_seeds PROPERTIES LABELS unit TIMEOUT 60 FIXTURES_SETUP fuzz_seeds)
endif()
add_custom_target(lippmann_fuzz_all DEPENDS ${fuzz_all} fuzz_seeds)
