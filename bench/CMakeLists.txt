find_package(benchmark REQUIRED)

add_executable(resample_bench resample_bench.cpp)
target_link_libraries(resample_bench PRIVATE stfx_core benchmark::benchmark)
target_include_directories(resample_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
stfx_warnings(resample_bench)

add_executable(live_bench live_bench.cpp)
target_link_libraries(live_bench PRIVATE stfx_backends stfx_live stfx_presence stfx_capture stfx_core benchmark::benchmark)
stfx_warnings(live_bench)

add_executable(view_bench view_bench.cpp)
target_link_libraries(view_bench PRIVATE stfx_backends stfx_core benchmark::benchmark)
stfx_warnings(view_bench)

# Internal latency of the run loop (source -> sink), 1280x720, software renderer.
add_executable(latency_bench latency_bench.cpp)
target_link_libraries(latency_bench PRIVATE stfx_backends stfx_control stfx_capture stfx_presence stfx_live stfx_core)
stfx_warnings(latency_bench)

# The VolumePro-style board model (shear-warp) against the software ray caster,
# 256^3 -> 512x512, composite, MIP and the rolling case (bench/volumepro_compare.sh).
add_executable(volumepro_bench volumepro_bench.cpp)
target_link_libraries(volumepro_bench PRIVATE stfx_backends stfx_core benchmark::benchmark)
stfx_warnings(volumepro_bench)

# The camera capture path at 1280x720 per pixel format (V4L2 source over the fake device).
add_executable(capture_bench capture_bench.cpp)
target_link_libraries(capture_bench PRIVATE stfx_capture stfx_live stfx_core benchmark::benchmark)
stfx_warnings(capture_bench)

# The render loop's per-frame cost with its writers (RGB -> .y4m, grey -> .raw)
# beside the sampling alone.
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE stfx_backends stfx_io stfx_core benchmark::benchmark)
target_include_directories(render_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
stfx_warnings(render_bench)

add_executable(surface_bench surface_bench.cpp)
target_link_libraries(surface_bench PRIVATE stfx_core benchmark::benchmark)
target_include_directories(surface_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
stfx_warnings(surface_bench)

# Issue 18 on the bundled car clip: segmenting from one box, and object
# effects per frame beside a plain plane render of the same frames.
add_executable(object_bench object_bench.cpp)
target_link_libraries(object_bench PRIVATE stfx_segment stfx_backends stfx_io stfx_core benchmark::benchmark)
target_include_directories(object_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(object_bench PRIVATE STFX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stfx_warnings(object_bench)
