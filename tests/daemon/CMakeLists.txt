# The daemon (issue 5): its parts in-process, then lippmannd itself as a
# process driven through its control socket, signals and sd_notify.
lippmann_add_gtest(daemon_unit_test SOURCES daemon_unit_test.cpp daemon_parts_test.cpp daemon_controllers_test.cpp
  control_socket_test.cpp log_test.cpp config_schema_test.cpp simulated_path_test.cpp simulated_cameras_test.cpp
  camera_control_policy_test.cpp simulated_controls_test.cpp gpu_crash_guard_test.cpp memory_limit_test.cpp
  slot_report_test.cpp
  LIBS lippmann_daemon rapidcheck rapidcheck_gtest)
lippmann_add_gtest(daemon_process_test SOURCES daemon_process_test.cpp LIBS lippmann_daemon LABELS integration)
target_compile_definitions(daemon_process_test PRIVATE LIPPMANND_BIN="$<TARGET_FILE:lippmannd>"
  LIPPMANN_BIN="$<TARGET_FILE:lippmann>")
add_dependencies(daemon_process_test lippmannd lippmann)
# A moving finger (issue 21): the truth at photon time, the prediction at speed, two rates, leaving the volume.
lippmann_add_gtest(daemon_motion_test SOURCES daemon_motion_test.cpp LIBS lippmann_daemon LABELS integration)
target_compile_definitions(daemon_motion_test PRIVATE LIPPMANND_BIN="$<TARGET_FILE:lippmannd>"
  LIPPMANN_BIN="$<TARGET_FILE:lippmann>")
add_dependencies(daemon_motion_test lippmannd lippmann)
lippmann_add_gtest(daemon_hostile_test SOURCES daemon_hostile_test.cpp LIBS lippmann_daemon LABELS integration)
target_compile_definitions(daemon_hostile_test PRIVATE LIPPMANND_BIN="$<TARGET_FILE:lippmannd>"
  LIPPMANN_BIN="$<TARGET_FILE:lippmann>")
add_dependencies(daemon_hostile_test lippmannd lippmann)

# docs/daemon.md's tables of the configuration's keys and of the control
# verbs are the schema's and the verb table's.
add_test(NAME daemon_docs_tables COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/docs-tables.sh --check
  $<TARGET_FILE:lippmannd> ${PROJECT_SOURCE_DIR}/docs/daemon.md)
# Label style: architecture-free, and it runs the built lippmannd from a
# script (no qemu-user under it in the arm64 step).
set_tests_properties(daemon_docs_tables PROPERTIES LABELS style)

# The unit file: systemd-analyze verify and the security exposure threshold.
add_test(NAME daemon_unit_file COMMAND bash ${PROJECT_SOURCE_DIR}/systemd/check-unit.sh
  ${PROJECT_SOURCE_DIR}/systemd $<TARGET_FILE:lippmannd>)
set_tests_properties(daemon_unit_file PROPERTIES LABELS "unit;systemd" SKIP_RETURN_CODE 77 TIMEOUT 120)

# The Debian packages, built the Debian way from this tree (dpkg-buildpackage,
# lintian clean), with the files, hardening and maintainer scripts the
# appliance needs. A whole package build on both cores: run alone. Leaves the
# .debs in package/ for the board image's test (fixture lippmann_debs). The
# packages have every optional library (debian/rules): a build tree without
# one has no package test.
if(LIPPMANN_WITH_LIBCAMERA AND LIPPMANN_WITH_GPU AND LIPPMANN_WITH_GPIOD)
  add_test(NAME daemon_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check-package.sh ${PROJECT_SOURCE_DIR}
    ${PROJECT_BINARY_DIR})
  set_tests_properties(daemon_package PROPERTIES LABELS "unit;package" SKIP_RETURN_CODE 77 TIMEOUT 1500
    RUN_SERIAL TRUE FIXTURES_SETUP lippmann_debs)
endif()

# Align mode (issue 13): the pattern, adjustments, the registration file, the long press.
lippmann_add_gtest(daemon_align_test SOURCES daemon_align_test.cpp LIBS lippmann_daemon LABELS integration)
target_compile_definitions(daemon_align_test PRIVATE LIPPMANND_BIN="$<TARGET_FILE:lippmannd>"
  LIPPMANN_BIN="$<TARGET_FILE:lippmann>")
add_dependencies(daemon_align_test lippmannd lippmann)

# The renderer backend (issue 11): the GPU headless against the CPU, the fallbacks, a reload.
# Its daemons draw with Mesa: under the sanitizer preset LeakSanitizer reports
# Mesa's own allocations at exit (from the driver module, unloaded by then, so
# no name to suppress by), as for tests/gpu; the address and UB checks stay on.
# Every test there is of a GPU that exists (the CPU runs are their controls):
# without the GPU, tests/features/without_gpu_test.cpp checks the fallback.
if(LIPPMANN_WITH_GPU)
  set(daemon_gpu_env "")
  if(LIPPMANN_SANITIZE)
    set(daemon_gpu_env "ASAN_OPTIONS=detect_leaks=0")
  endif()
  lippmann_add_gtest(daemon_backend_test SOURCES daemon_backend_test.cpp LIBS lippmann_daemon LABELS integration
    ENV ${daemon_gpu_env})
  target_compile_definitions(daemon_backend_test PRIVATE LIPPMANND_BIN="$<TARGET_FILE:lippmannd>")
  add_dependencies(daemon_backend_test lippmannd)
  lippmann_add_gtest(daemon_presenter_gpu_test SOURCES presenter_gpu_test.cpp LIBS lippmann_daemon LABELS gpu
    ENV ${daemon_gpu_env})
endif()
