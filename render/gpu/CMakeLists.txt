# The GPU renderer (GLES 3 through EGL): a separate library so that the pure
# CPU library lippmann_render keeps no GPU dependency (docs/gpu.md).
# Without the GPU (LIPPMANN_WITH_GPU=OFF) it is egl_context.h's stand-in
# alone, whose contexts cannot be made: gpu_renderer.h and image_blit.h need
# GLES's headers, so what uses them is left out of that build.
if(LIPPMANN_WITH_GPU)
  pkg_check_modules(LIPPMANN_GL REQUIRED IMPORTED_TARGET egl glesv2 gbm)
  add_library(lippmann_render_gpu STATIC
    egl_context.cpp
    gpu_renderer.cpp
    image_blit.cpp
    shader_source.cpp
  )
  target_link_libraries(lippmann_render_gpu
    PUBLIC lippmann_render PkgConfig::LIPPMANN_GL
    PRIVATE lippmann_warnings)
else()
  add_library(lippmann_render_gpu STATIC egl_absent.cpp)
  set_property(SOURCE egl_absent.cpp APPEND PROPERTY COMPILE_DEFINITIONS ${LIPPMANN_FEATURE_DEFINITIONS})
  target_link_libraries(lippmann_render_gpu PUBLIC lippmann_render PRIVATE lippmann_warnings)
endif()
target_include_directories(lippmann_render_gpu PUBLIC ${PROJECT_SOURCE_DIR})
