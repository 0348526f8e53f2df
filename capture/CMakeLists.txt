# Frame sources, one folder each (file replay, virtual scenes; cameras come
# with the live-capture issue), and the spec parser/factory that opens them.
add_library(stfx_capture STATIC
  sources.cpp
  spec_params.cpp
  scaler.cpp
  fallback_source.cpp
  file/file_source.cpp
  virtual/virtual_source.cpp
  virtual/virtual_scenes.cpp
)
target_include_directories(stfx_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_capture PUBLIC stfx_io stfx_core PRIVATE PkgConfig::LIBAV spdlog::spdlog)
stfx_warnings(stfx_capture)

# OSC/TUIO presence input (liblo).
add_library(stfx_osc STATIC
  osc/osc_presence.cpp
)
target_include_directories(stfx_osc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_osc PUBLIC stfx_core PRIVATE PkgConfig::LIBLO)
stfx_warnings(stfx_osc)
