# Renderer backends, one folder each, behind backends/renderer.h, and the
# ordered table `--renderer auto` walks.
add_library(stfx_backends STATIC
  renderer_table.cpp
  software/software_renderer.cpp
  null/null_renderer.cpp
  gles/gles_renderer.cpp
)
target_include_directories(stfx_backends PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_backends PUBLIC stfx_core)
stfx_warnings(stfx_backends)
