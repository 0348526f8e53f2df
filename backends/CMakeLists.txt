# Renderer backends, one folder each, behind runtime/render/renderer.h, and the
# ordered table `--renderer auto` walks (renderer_table.h).
add_library(stfx_backends STATIC
  renderer_table.cpp
  software/software_renderer.cpp
  software/brick_map.cpp
  software/ray_caster.cpp
  software/ray_march.cpp
  software/ray_tables.cpp
  null/null_renderer.cpp
  gles/gles_renderer.cpp
  gles/egl_context.cpp
  gles/row_plan.cpp
  gles/point_grid_texture.cpp
  gles/gl_util.cpp
  gles/gles_view.cpp
  gles/import_pass.cpp
  gles/egl_dmabuf_importer.cpp
  volumepro/board.cpp
  volumepro/encode.cpp
  volumepro/shear_warp.cpp
  volumepro/composite.cpp
  volumepro/extremum.cpp
  volumepro/volumepro_renderer.cpp
)
# The board model's inner loops (volumepro/): -O3 lets GCC vectorise them for
# baseline x86-64 (extremum.cpp adds an AVX2 clone of its inner loop, picked
# at run time).
set_source_files_properties(volumepro/composite.cpp volumepro/extremum.cpp volumepro/shear_warp.cpp
                            volumepro/encode.cpp PROPERTIES COMPILE_OPTIONS "-O3")
target_include_directories(stfx_backends PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_backends PUBLIC stfx_live stfx_core)
stfx_warnings(stfx_backends)

# GLES backend: EGL + OpenGL ES 3 (Mesa's libEGL/libGLESv2 through glvnd).
pkg_check_modules(STFX_GLES REQUIRED IMPORTED_TARGET egl glesv2)
target_link_libraries(stfx_backends PRIVATE PkgConfig::STFX_GLES)

# The GLSL files in shaders/ become string constants in a generated header.
set(STFX_SHADERS
  ${PROJECT_SOURCE_DIR}/shaders/resample.vert
  ${PROJECT_SOURCE_DIR}/shaders/resample.frag
  ${PROJECT_SOURCE_DIR}/shaders/delay.frag
  ${PROJECT_SOURCE_DIR}/shaders/view.frag
  ${PROJECT_SOURCE_DIR}/shaders/import.frag
)
set(STFX_SHADER_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/gles/shaders.h)
add_custom_command(
  OUTPUT ${STFX_SHADER_HEADER}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${STFX_SHADER_HEADER} "-DSHADERS=${STFX_SHADERS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/gles/embed_shaders.cmake
  DEPENDS ${STFX_SHADERS} ${CMAKE_CURRENT_SOURCE_DIR}/gles/embed_shaders.cmake
  COMMENT "Embedding shaders/ into gles/shaders.h"
  VERBATIM)
target_sources(stfx_backends PRIVATE ${STFX_SHADER_HEADER})
target_include_directories(stfx_backends PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The ray caster's four-wide kernels must give the scalar ones' values bit for
# bit (empty-space skipping never changes an image), and the brick map's
# luminance ranges must bound the samples' own: no fused multiply-adds. The
# march is built with -O3 (2-5 % faster in bench/view_bench, same images).
# Every Highway target of the march must round as the others do (ray_march.cpp).
set_source_files_properties(software/ray_march.cpp PROPERTIES COMPILE_OPTIONS "-O3;-ffp-contract=off")
set_source_files_properties(software/brick_map.cpp software/ray_tables.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# The software volume view (software/ray_caster.cpp) spreads rows over OpenMP threads.
target_link_libraries(stfx_backends PRIVATE OpenMP::OpenMP_CXX PkgConfig::HWY)

# Presenters (presenters/presenter.h): offscreen, and an SDL2 window for the
# gallery's display. A library of their own so the renderers do not pull in SDL.
pkg_check_modules(STFX_SDL2 REQUIRED IMPORTED_TARGET sdl2)
add_library(stfx_presenters STATIC presenters/window_presenter.cpp)
target_include_directories(stfx_presenters PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_presenters PUBLIC stfx_core PRIVATE PkgConfig::STFX_SDL2)
stfx_warnings(stfx_presenters)
