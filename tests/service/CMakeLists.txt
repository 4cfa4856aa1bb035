lippmann_add_gtest(service_cli_test SOURCES cli_test.cpp LIBS lippmann_formats lippmann_synth lippmann_thread_pool nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(service_cli_test PRIVATE LIPPMANN_BIN="$<TARGET_FILE:lippmann>"
  LIPPMANN_HW_BIN="$<TARGET_FILE:lippmann-hw>" LIPPMANN_LIBEXEC_DIR="${CMAKE_INSTALL_FULL_LIBEXECDIR}/lippmann"
  ${LIPPMANN_FEATURE_DEFINITIONS})
add_dependencies(service_cli_test lippmann lippmann-hw)
