#!/usr/bin/env bash
# The one entry point: installs what is missing (Debian 12, as root), builds
# into build/, and runs the main jobs.
#
#   scripts/run.sh demo       replay config/liquid-time.toml on bundled footage, render the thesis effects: demo-out/
#   scripts/run.sh test       build and run every test (ctest); CI runs exactly this
#   scripts/run.sh build      configure and build only
#   scripts/run.sh bench      resampling and volume views against VTK, the board model against the ray caster,
#                             the live runtime's per-frame costs, its latency and the capture path's cost
#   scripts/run.sh sanitize   build with ASan+UBSan into build-asan/ and run the tests there
#   scripts/run.sh docs       re-render the pictures of docs/effects.md
#   scripts/run.sh fuzz [S]   build the libFuzzer harnesses (clang) into build-fuzz/, run each S seconds (60); CI: 20
#   scripts/run.sh deps       install the Debian packages only
#   scripts/run.sh install [PREFIX]   build and install (default /usr/local; DESTDIR honoured): the binary,
#                             the man page, bash completion, example pieces, docs and the systemd unit
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

# Debian 12 packages the build, the tests and the reference checks need.
# libopencv-core-dev: OpenImageIO's CMake config names /usr/include/opencv4.
# libopencv-video-dev/imgproc: the presence tracker; libopencv-features2d-dev,
# libopencv-calib3d-dev: a panning camera's motion (ORB matches, homographies); liblo-dev: OSC presence.
# libturbojpeg0-dev: MJPEG from V4L2 cameras; libcamera-dev: libcamera sources;
# libhwy-dev: Google Highway, the portable SIMD kernels; libmuparser-dev,
# libassimp-dev: surface files' expressions and meshes;
# libsystemd-dev: sd_notify and journald; libmicrohttpd-dev: the status page's
# HTTP server; clang + libclang-rt-14-dev: libFuzzer
# (scripts/run.sh fuzz), libomp-14-dev: OpenMP for the runtime built with clang there.
# openimageio-tools, python3-imath: Debian 12's OpenImageIO and Imath CMake configs
# name /usr/bin/iconvert and libPyImath as imported targets and fail without them
# (not pulled in with --no-install-recommends).
packages=(
  build-essential cmake ninja-build pkg-config git
  libopenimageio-dev openimageio-tools python3-imath libopencv-core-dev libopencv-imgproc-dev libopencv-video-dev libopencv-features2d-dev libopencv-calib3d-dev liblo-dev
  libavformat-dev libavcodec-dev libavutil-dev libswscale-dev
  libglm-dev libhwy-dev libmuparser-dev libassimp-dev libtomlplusplus-dev libcli11-dev libspdlog-dev libfmt-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  ffmpeg python3 python3-numpy python3-vtk9 glslang-tools xvfb xauth
  libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri
  libsdl2-dev xdotool
  libturbojpeg0-dev libcamera-dev libsystemd-dev libmicrohttpd-dev libv4l-dev clang libclang-rt-14-dev libomp-14-dev
)

deps() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "run.sh: installing ${missing[*]}" >&2
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
}

jobs() { nproc 2>/dev/null || echo 2; }

# The prefix goes into the systemd unit's ExecStart, so it is set at configure
# time; DESTDIR (packaging, a chroot) is honoured by cmake --install.
install() {
  local prefix=$1
  case "$prefix" in /*) ;; *) echo "run.sh: install PREFIX: '$prefix' is not an absolute path" >&2; exit 2 ;; esac
  deps
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_INSTALL_PREFIX="$prefix" >/dev/null
  cmake --build build -j "$(jobs)" --target stfx stfx_manual
  cmake --install build
  echo "run.sh: installed stfx into ${DESTDIR:-}$prefix (man stfx; the unit is $prefix/lib/systemd/system/stfx.service)"
}

build() {
  deps
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
  cmake --build build -j "$(jobs)"
}

run_tests() {
  local dir=$1
  (cd "$dir" && ctest --output-on-failure -j "$(jobs)" --timeout 900)
}

demo() {
  build
  local stfx="$root/build/bin/stfx"
  local clip="$root/tests/data/media/car-detection.mp4"
  local arms="$root/tests/data/media/asl-walk.mkv"
  local people="$root/tests/data/media/one-by-one-person-detection.mp4"
  local fx="$root/config/effects"
  local out="$root/demo-out"
  mkdir -p "$out"
  # demo-out/ is the demo's own folder: re-running regenerates its files.
  # The installation piece, replayed: Liquid Time on real footage of people
  # walking through a room, with the config's scripted visitor, under the
  # virtual clock (bit-identical every run), then a contact sheet of it.
  "$stfx" run "$root/config/liquid-time.toml" --source "file:$people" --presence script --virtual-clock \
    --duration 16s -o "$out/liquid-time.mp4" --force
  ffmpeg -loglevel error -y -i "$out/liquid-time.mp4" \
    -vf "select=between(n\\,50\\,160)*not(mod(n\\,10)),scale=256:-1,tile=4x3:padding=4:color=white" -frames:v 1 \
    "$out/liquid-time-contact-sheet.png"
  # The thesis effects, offline, from the car park clip.
  local common=(--frames 40:200 --force)
  "$stfx" info "$clip"
  "$stfx" render "$clip" "${common[@]}" --planes "$fx/cross-section-yz.plane" -o "$out/cross-section-yz.png"
  "$stfx" render "$clip" "${common[@]}" --planes "$fx/cross-section-xz.plane" -o "$out/cross-section-xz.png"
  "$stfx" render "$clip" "${common[@]}" --planes "$fx/standstill.plane" -o "$out/standstill.mp4"
  "$stfx" render "$clip" "${common[@]}" --planes "$fx/swapping-direction.plane" -o "$out/swapping-direction.mp4"
  "$stfx" render "$clip" "${common[@]}" --planes "$fx/motion-blur.plane" -o "$out/motion-blur.mp4"
  "$stfx" render "$clip" "${common[@]}" --planes "$fx/leaning-forwards.plane" -o "$out/leaning-forwards.mp4"
  "$stfx" render "$clip" "${common[@]}" --planes "$fx/slow-x4.plane" -o "$out/slow-x4.mp4"
  "$stfx" render "$clip" "${common[@]}" --planes "$fx/fast-x4.plane" -o "$out/fast-x4.mp4"
  "$stfx" render "$clip" "${common[@]}" --planes "$fx/playback-reversal.plane" -o "$out/playback-reversal.mp4"
  "$stfx" render "$clip" "${common[@]}" --planes "$fx/perpendicular-front-back.plane" -o "$out/perpendicular-front-back.mp4"
  "$stfx" render "$arms" --force --planes "$fx/fluid-motion.plane" -o "$out/fluid-motion.mp4"
  echo
  echo "run.sh: the Liquid Time replay and the thesis effects are in $out:"
  ls -1 "$out" | sed 's/^/  /'
}

# The parsers of the user's files (plane, .id, y4m, QCIF/YUV, config) under
# libFuzzer with ASan+UBSan: each harness (fuzz/NAME_fuzz.cpp) runs for
# $1 seconds on a scratch copy of fuzz/corpus/NAME/ (the repository's seeds
# stay as they are). Any crash, sanitizer report, leak, hang or broken
# property fails the run and prints the reproducer.
fuzz() {
  local seconds=$1
  if ! [[ "$seconds" =~ ^[1-9][0-9]*$ ]]; then
    echo "run.sh: fuzz SECONDS: '$seconds' is not a whole number of seconds" >&2
    exit 2
  fi
  deps
  cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DSTFX_FUZZ=ON \
    -DSTFX_BUILD_TESTS=OFF -DSTFX_BUILD_BENCH=OFF >/dev/null
  cmake --build build-fuzz --target stfx_fuzzers -j "$(jobs)"
  local work="$root/build-fuzz/runs" failed=() name dir dict
  rm -rf "$work"
  for seeds in fuzz/corpus/*/; do
    name=$(basename "$seeds")
    dir="$work/$name"
    mkdir -p "$dir/corpus" "$dir/crashes"
    cp "$seeds"* "$dir/corpus/"
    dict=()
    [ -f "fuzz/$name.dict" ] && dict=(-dict="fuzz/$name.dict")
    echo "run.sh: fuzzing $name for ${seconds}s" >&2
    if "build-fuzz/bin/${name}_fuzz" "${dict[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$dir/crashes/" "$dir/corpus" >"$dir/log" 2>&1; then
      grep -E '^stat::(number_of_executed_units|new_units_added)' "$dir/log" | sed "s/^/  $name /" >&2 || true
    else
      tail -n 40 "$dir/log" >&2
      for found in "$dir/crashes/"*; do
        [ -f "$found" ] || continue
        echo "run.sh: fuzz: $name: reproducer $found; replay: build-fuzz/bin/${name}_fuzz $found" >&2
        echo "run.sh: fuzz: its bytes (base64): $(head -c 4096 "$found" | base64 -w0)" >&2
      done
      failed+=("$name")
    fi
  done
  if [ ${#failed[@]} -gt 0 ]; then
    echo "run.sh: fuzz: findings in ${failed[*]} (logs in $work/NAME/log)" >&2
    exit 1
  fi
  echo "run.sh: fuzz: no findings in ${seconds}s per harness" >&2
}

case "${1:-}" in
  deps) deps ;;
  build) build ;;
  test) build && run_tests build ;;
  demo) demo ;;
  bench)
    build
    bench/compare_vtk.sh build "${2:-3}"
    STFX_KERNELS=avx2 bench/compare_vtk.sh build "${2:-3}"
    STFX_KERNELS=portable bench/compare_vtk.sh build "${2:-3}"
    build/bin/render_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
    build/bin/live_bench --benchmark_min_time=0.3 --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
    bench/compare_view_vtk.sh build "${2:-3}"
    bench/volumepro_compare.sh build
    build/bin/latency_bench
    build/bin/capture_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true ;;
  sanitize)
    deps
    cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSTFX_SANITIZE=ON -DSTFX_BUILD_BENCH=OFF >/dev/null
    cmake --build build-asan -j "$(jobs)"
    # The runtime's defaults (intercept_tls_get_addr=0, the fix for
    # LeakSanitizer's tracer faulting at exit) are compiled into every binary:
    # tests/sanitizer/asan_defaults.c. Leak checking stays on for everything.
    ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 LSAN_OPTIONS="suppressions=$root/tests/sanitizer/lsan.supp" \
      run_tests build-asan ;;
  docs) scripts/make_docs_images.sh ;;
  fuzz) fuzz "${2:-60}" ;;
  install) install "${2:-/usr/local}" ;;
  *) sed -n '2,/^[^#]/{/^#/p}' "$0" | sed 's/^# \{0,1\}//'; [ -n "${1:-}" ] && exit 2; exit 0 ;;
esac
