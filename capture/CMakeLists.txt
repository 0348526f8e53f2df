# Frame sources, one folder each (file replay, virtual scenes, V4L2 and
# libcamera cameras, the fault wrapper), the supervisor that survives a
# camera's faults, and the spec parser/factory that opens them.
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)

# libcamera: Debian 12 packages 0.0.3 (libcamera-dev). Built when its headers
# are found; without them libcamera: specs parse and are refused when opened.
option(STFX_WITH_LIBCAMERA "Build the libcamera: source when libcamera is found" ON)
if(STFX_WITH_LIBCAMERA)
  pkg_check_modules(LIBCAMERA IMPORTED_TARGET libcamera)
endif()

add_library(stfx_capture STATIC
  sources.cpp
  source_spec.cpp
  source_table.cpp
  spec_params.cpp
  camera_request.cpp
  scaler.cpp
  fallback_source.cpp
  live_source.cpp
  supervisor.cpp
  file/file_source.cpp
  virtual/virtual_source.cpp
  virtual/virtual_scenes.cpp
  v4l2/v4l2_device.cpp
  v4l2/pixel_converter.cpp
  v4l2/v4l2_source.cpp
  v4l2/v4l2_devices.cpp
  v4l2/fake_device.cpp
  faulty/faulty_source.cpp
  libcamera/libcamera_options.cpp
)
target_include_directories(stfx_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_capture PUBLIC stfx_io stfx_core spdlog::spdlog PRIVATE PkgConfig::LIBAV PkgConfig::TURBOJPEG)
if(LIBCAMERA_FOUND)
  message(STATUS "libcamera ${LIBCAMERA_VERSION}: building the libcamera: source")
  target_sources(stfx_capture PRIVATE libcamera/libcamera_source.cpp)
  target_link_libraries(stfx_capture PRIVATE PkgConfig::LIBCAMERA Threads::Threads)
  target_compile_definitions(stfx_capture PUBLIC STFX_HAVE_LIBCAMERA=1)
else()
  message(STATUS "libcamera not found (or STFX_WITH_LIBCAMERA=OFF): libcamera: sources are not built")
  target_sources(stfx_capture PRIVATE libcamera/libcamera_stub.cpp)
endif()
stfx_warnings(stfx_capture)

# OSC/TUIO presence input (liblo).
add_library(stfx_osc STATIC
  osc/osc_presence.cpp
)
target_include_directories(stfx_osc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_osc PUBLIC stfx_core PRIVATE PkgConfig::LIBLO)
stfx_warnings(stfx_osc)
