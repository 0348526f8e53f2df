#!/usr/bin/env bash
# Resampling speed of stfx against VTK's vtkImageReslice, both measured in
# this run, alternating, several rounds; prints the medians and the ratios.
# The issue's case: a 1280x720x256 volume, RGB and grey (one channel: .id
# volumes, grey cameras, every plane of a YUV input), a 1280x720 output, 2
# threads, on three planes: steep in t (the oblique plane), nearly
# perpendicular to t (slow motion) and an x-t cross-section. VTK always runs
# on both cores (its cpu time is twice its wall time even with
# SetNumberOfThreads(1)), so stfx is timed with 2 threads too.
# STFX_KERNELS=avx2 holds stfx to its AVX2 kernels (what an AVX2-only CPU
# runs) on a CPU with AVX-512; STFX_KERNELS=portable to its portable
# (Highway) kernels alone, what an arm CPU runs.
# Usage: bench/compare_vtk.sh [BUILD_DIR] [ROUNDS]
set -euo pipefail
build=${1:-build}
rounds=${2:-3}
here=$(cd "$(dirname "$0")/.." && pwd)
bench="$build/bin/resample_bench"
python=/usr/bin/python3
# = kComparedPlanes in bench/resample_bench.cpp, in order.
planes=("-100.5,-50.5,20;0.95,0.05,0.15;-0.04,0.98,0.1"
        "-20.5,-10.5,100;0.97,0.02,0.005;-0.02,0.99,0.004"
        "-0.5,359.5,-0.5;1,0,0;0,0,0.35555555555555557")
plane_names=(steep slow x-t)
[ -x "$bench" ] || { echo "compare_vtk: $bench not built (scripts/run.sh build)" >&2; exit 2; }
"$python" -c 'import vtk' 2>/dev/null || { echo "compare_vtk: python3-vtk9 missing (apt-get install python3-vtk9)" >&2; exit 2; }

"$bench" --benchmark_filter=BM_MemcpyFrame 2>&1 | grep -E '^(cpu_simd_flags|portable_kernels|avx512_kernels):' || true
[ "${STFX_KERNELS:-}" = avx2 ] && echo "kernels held to AVX2 (STFX_KERNELS=avx2)"
[ "${STFX_KERNELS:-}" = portable ] && echo "portable kernels only (STFX_KERNELS=portable)"

declare -A ours vtk
for round in $(seq "$rounds"); do
  # One process for every case, 5 repetitions each: the median skips the
  # first repetition's warm-up, as VTK's median of 7 does below.
  csv=$("$bench" --benchmark_filter='BM_Compared/' --benchmark_min_time=0.2 \
        --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null)
  for c in 3 1; do
    for p in 0 1 2; do
      for interp in nearest linear cubic; do
        key="$c/$p/$interp"
        ours[$key]+="$(echo "$csv" | awk -F, -v k="BM_Compared/$interp/$p/$c/real_time_median" '$1 ~ k {print $3}') "
        v=$("$python" "$here/scripts/reference/vtk_reslice.py" --synthetic --dims 1280 720 256 "$c" \
            --plane="${planes[$p]}" --size 1280x720 --interp "$interp" --threads 2 --time 7 | awk '{print $2}')
        vtk[$key]+="$v "
      done
    done
  done
done

median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
printf '%-6s %-6s %-8s %10s %10s %8s\n' volume plane interp "stfx ms" "vtk ms" "ratio"
for c in 3 1; do
  for p in 0 1 2; do
    for interp in nearest linear cubic; do
      key="$c/$p/$interp"
      o=$(echo "${ours[$key]}" | median)
      v=$(echo "${vtk[$key]}" | median)
      awk -v c="$([ "$c" = 3 ] && echo rgb || echo grey)" -v p="${plane_names[$p]}" -v i="$interp" -v o="$o" -v v="$v" \
        'BEGIN {printf "%-6s %-6s %-8s %10.2f %10.2f %7.1fx\n", c, p, i, o, v, v / o}'
    done
  done
done
echo "medians of $rounds rounds (stfx: of 5 repetitions each; vtk: of 7)"
