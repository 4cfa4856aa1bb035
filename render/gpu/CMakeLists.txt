# The GPU renderer (GLES 3 through EGL): a separate library so that the pure
# CPU library lippmann_render keeps no GPU dependency (docs/gpu.md).
pkg_check_modules(LIPPMANN_GL REQUIRED IMPORTED_TARGET egl glesv2 gbm)

add_library(lippmann_render_gpu STATIC
  egl_context.cpp
  gpu_renderer.cpp
  image_blit.cpp
  shader_source.cpp
)
target_include_directories(lippmann_render_gpu PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_render_gpu
  PUBLIC lippmann_render PkgConfig::LIPPMANN_GL
  PRIVATE lippmann_warnings)
