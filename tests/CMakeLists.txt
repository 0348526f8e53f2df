find_package(GTest REQUIRED)
include(GoogleTest)

find_program(STFX_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(STFX_FFMPEG NAMES ffmpeg)

# Every tests/*_test.cpp is its own test binary; each TEST becomes a ctest test.
file(GLOB STFX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source IN LISTS STFX_TEST_SOURCES)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source} test_support.cpp)
  target_link_libraries(${name} PRIVATE stfx_segment stfx_surfaces stfx_service stfx_presenters stfx_backends stfx_live stfx_control stfx_capture stfx_presence stfx_osc stfx_io stfx_core
                                        GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  stfx_warnings(${name})
  target_compile_definitions(${name} PRIVATE
    STFX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STFX_CLI="$<TARGET_FILE:stfx>"
    STFX_PYTHON="${STFX_SYSTEM_PYTHON}"
    STFX_FFMPEG="${STFX_FFMPEG}"
    STFX_BUILD_DIR="${PROJECT_BINARY_DIR}"
    STFX_CMAKE="${CMAKE_COMMAND}")
  add_dependencies(${name} stfx)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# sanitizer_tls_test's subject: a program whose threads use a dlopen'd
# library's thread-locals (tests/sanitizer/asan_defaults.c says why).
add_library(stfx_tls_module MODULE sanitizer/tls_module.c)
add_executable(tls_leak_probe sanitizer/tls_leak_probe.c)
target_link_libraries(tls_leak_probe PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_definitions(sanitizer_tls_test PRIVATE STFX_TLS_PROBE="$<TARGET_FILE:tls_leak_probe>"
                                                      STFX_TLS_MODULE="$<TARGET_FILE:stfx_tls_module>")
add_dependencies(sanitizer_tls_test tls_leak_probe stfx_tls_module)

# ray_four_test runs the ray caster's per-target kernels, which must round
# as the march does (backends/software/ray_march.cpp).
target_link_libraries(ray_four_test PRIVATE PkgConfig::HWY)
set_source_files_properties(ray_four_test.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
