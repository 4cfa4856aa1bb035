# The optional libraries (docs/architecture.md, "Optional features"): what the
# build reports it has, in every build, and for each library it lacks, what
# the stand-in says and how the daemon and the tools run on without it.
set(without_sources "")
if(NOT LIPPMANN_WITH_LIBCAMERA)
  list(APPEND without_sources without_libcamera_test.cpp)
endif()
if(NOT LIPPMANN_WITH_GPU)
  list(APPEND without_sources without_gpu_test.cpp)
endif()
if(NOT LIPPMANN_WITH_GPIOD)
  list(APPEND without_sources without_gpiod_test.cpp)
endif()
lippmann_add_gtest(features_test SOURCES build_features_test.cpp ${without_sources}
  LIBS lippmann_daemon LABELS "integration;features")
target_compile_definitions(features_test PRIVATE ${LIPPMANN_FEATURE_DEFINITIONS}
  LIPPMANND_BIN="$<TARGET_FILE:lippmannd>" LIPPMANN_BIN="$<TARGET_FILE:lippmann>"
  LIPPMANN_HW_BIN="$<TARGET_FILE:lippmann-hw>")
add_dependencies(features_test lippmannd lippmann)

# Without a library, no object of the build may have read one of its headers:
# then neither its -dev package nor its headers are needed (Ninja records
# every header each object read: `ninja -t deps`).
set(features_off "")
foreach(feature LIBCAMERA GPU GPIOD)
  if(NOT LIPPMANN_WITH_${feature})
    string(TOLOWER ${feature} f)
    list(APPEND features_off ${f})
  endif()
endforeach()
if(features_off AND CMAKE_GENERATOR MATCHES "Ninja")
  add_test(NAME features_no_library_headers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check-no-headers.sh
    ${CMAKE_MAKE_PROGRAM} ${PROJECT_BINARY_DIR} ${features_off})
  set_tests_properties(features_no_library_headers PROPERTIES LABELS "unit;features" TIMEOUT 60)
endif()
