#!/usr/bin/env bash
# Volume view speed of stfx's software ray caster against VTK's
# vtkFixedPointVolumeRayCastMapper: a 512x512 view of the 256^3 grey volume of
# bench/view_bench.cpp (the same formula in scripts/reference/vtk_raycast.py),
# composite and MIP, 2 threads, 1-voxel samples, alternating, several rounds;
# prints the medians and the frame-rate ratio (target >= 2x VTK's).
# Usage: bench/compare_view_vtk.sh [BUILD_DIR] [ROUNDS]
set -euo pipefail
build=${1:-build}
rounds=${2:-3}
here=$(cd "$(dirname "$0")/.." && pwd)
bench="$build/bin/view_bench"
python=/usr/bin/python3
# VTK 9.1 as Debian builds it renders through an X window even offscreen:
# without a display, run it on a virtual one (xvfb-run, package xvfb).
vtk_runner=()
if [ -z "${DISPLAY:-}" ] && command -v xvfb-run >/dev/null; then vtk_runner=(xvfb-run -a); fi
[ -x "$bench" ] || { echo "compare_view_vtk: $bench not built (cmake --build $build --target view_bench)" >&2; exit 2; }
"$python" -c 'import vtk' 2>/dev/null || { echo "compare_view_vtk: python3-vtk9 missing (apt-get install python3-vtk9)" >&2; exit 2; }

declare -A ours vtk
for mode in composite mip; do ours[$mode]=""; vtk[$mode]=""; done
for round in $(seq "$rounds"); do
  csv=$("$bench" --benchmark_filter='BM_View/(composite|mip)/2/' --benchmark_min_time=0.3 \
        --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null)
  for mode in composite mip; do
    ours[$mode]+="$(echo "$csv" | awk -F, -v m="$mode" '$1 ~ "BM_View/" m "/2/real_time_median" {print $3}') "
    if ! v=$("${vtk_runner[@]}" "$python" "$here/scripts/reference/vtk_raycast.py" --mode "$mode" --size 512x512 --threads 2 --time 7 2>/tmp/vtk_raycast.err | awk '{print $2}') || [ -z "$v" ]; then
      echo "compare_view_vtk: VTK could not render offscreen here:" >&2
      grep -m1 -E "ERR|Error|error" /tmp/vtk_raycast.err >&2 || tail -1 /tmp/vtk_raycast.err >&2
      echo "stfx only (ms, 2 threads): composite ${ours[composite]:-?} mip ${ours[mip]:-?}"
      exit 1
    fi
    vtk[$mode]+="$v "
  done
done

median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
printf '%-10s %12s %12s %8s\n' mode "stfx ms" "vtk ms" "ratio"
for mode in composite mip; do
  o=$(echo "${ours[$mode]}" | median)
  v=$(echo "${vtk[$mode]}" | median)
  awk -v m="$mode" -v o="$o" -v v="$v" 'BEGIN {printf "%-10s %12.2f %12.2f %7.1fx\n", m, o, v, v / o}'
done
echo "medians of $rounds rounds (ratio: stfx frame rate / VTK's; target >= 2x)"
