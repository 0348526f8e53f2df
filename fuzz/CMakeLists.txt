# libFuzzer harnesses (configured with -DSTFX_FUZZ=ON and clang; see the top
# CMakeLists.txt, which then builds only runtime/ and this folder, every
# library instrumented with -fsanitize=fuzzer-no-link,address,undefined).
# scripts/run.sh fuzz SECONDS builds `stfx_fuzzers` and runs each harness on a
# copy of its seed corpus, corpus/NAME/.
set(STFX_FUZZ_HARNESSES
  plane_file:stfx_core
  id:stfx_io
  y4m:stfx_io
  yuv:stfx_io
  config:stfx_control
  surface_file:stfx_surfaces
  seeds:stfx_core
)
add_custom_target(stfx_fuzzers)
foreach(entry IN LISTS STFX_FUZZ_HARNESSES)
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 library)
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE ${library})
  target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  stfx_warnings(${name}_fuzz)
  add_dependencies(stfx_fuzzers ${name}_fuzz)
endforeach()
