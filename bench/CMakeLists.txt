find_package(benchmark REQUIRED)

add_executable(resample_bench resample_bench.cpp)
target_link_libraries(resample_bench PRIVATE stfx_core benchmark::benchmark)
target_include_directories(resample_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
stfx_warnings(resample_bench)

add_executable(live_bench live_bench.cpp)
target_link_libraries(live_bench PRIVATE stfx_live stfx_presence stfx_capture stfx_core benchmark::benchmark)
stfx_warnings(live_bench)

add_executable(view_bench view_bench.cpp)
target_link_libraries(view_bench PRIVATE stfx_backends stfx_core benchmark::benchmark)
stfx_warnings(view_bench)
