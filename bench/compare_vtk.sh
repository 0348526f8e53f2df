#!/usr/bin/env bash
# Resampling speed of stfx against VTK's vtkImageReslice on the issue's case
# (1280x720x256 RGB volume, oblique plane, 1280x720 output, 2 threads),
# both measured in this run, alternating, several rounds; prints the medians
# and the ratios. VTK always runs on both cores (its cpu time is twice its wall
# time even with SetNumberOfThreads(1)), so stfx is timed with 2 threads too.
# Usage: bench/compare_vtk.sh [BUILD_DIR] [ROUNDS]
set -euo pipefail
build=${1:-build}
rounds=${2:-3}
here=$(cd "$(dirname "$0")/.." && pwd)
bench="$build/bin/resample_bench"
python=/usr/bin/python3
plane="-100.5,-50.5,20;0.95,0.05,0.15;-0.04,0.98,0.1"  # = kOblique in bench/resample_bench.cpp
[ -x "$bench" ] || { echo "compare_vtk: $bench not built (scripts/run.sh build)" >&2; exit 2; }
"$python" -c 'import vtk' 2>/dev/null || { echo "compare_vtk: python3-vtk9 missing (apt-get install python3-vtk9)" >&2; exit 2; }

declare -A ours vtk
for interp in nearest linear cubic; do ours[$interp]=""; vtk[$interp]=""; done
memcpy=""
for round in $(seq "$rounds"); do
  # One process for all three, 5 repetitions each: the median skips the first
  # repetition's warm-up, as VTK's median of 7 does below.
  csv=$("$bench" --benchmark_filter='BM_Resample/(nearest|linear|cubic)/2/' --benchmark_min_time=0.3 \
        --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null)
  for interp in nearest linear cubic; do
    ours[$interp]+="$(echo "$csv" | awk -F, -v i="$interp" '$1 ~ "BM_Resample/" i "/2/real_time_median" {print $3}') "
    v=$("$python" "$here/scripts/reference/vtk_reslice.py" --synthetic --dims 1280 720 256 3 --plane="$plane" \
        --size 1280x720 --interp "$interp" --threads 2 --time 7 | awk '{print $2}')
    vtk[$interp]+="$v "
  done
  memcpy+="$("$bench" --benchmark_filter=BM_MemcpyFrame --benchmark_format=csv 2>/dev/null | awk -F, '/Memcpy/ {print $3}') "
done

median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
frame_bytes=$((1280 * 720 * 3))
m=$(echo "$memcpy" | median)
printf '%-8s %12s %12s %8s %14s\n' interp "stfx ms" "vtk ms" "ratio" "stfx GB/s"
for interp in nearest linear cubic; do
  o=$(echo "${ours[$interp]}" | median)
  v=$(echo "${vtk[$interp]}" | median)
  awk -v i="$interp" -v o="$o" -v v="$v" -v b="$frame_bytes" \
    'BEGIN {printf "%-8s %12.2f %12.2f %7.1fx %14.2f\n", i, o, v, v / o, b / (o / 1000) / 1e9}'
done
awk -v m="$m" -v b="$frame_bytes" 'BEGIN {printf "memcpy of one output frame: %.3f ms (%.1f GB/s, the bandwidth bound)\n", m, b / (m / 1000) / 1e9}'
echo "medians of $rounds rounds; single samples: stfx ${ours[linear]}| vtk ${vtk[linear]}(linear)"
