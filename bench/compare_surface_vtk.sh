#!/usr/bin/env bash
# Surfaces against planes and against VTK, measured in this run, alternating,
# several rounds; prints the medians and the ratios. Issue 17's case: a
# 1280x720x256 RGB volume, a 1280x720 output, linear, 2 threads: stfx on the
# oblique plane of compare_vtk.sh and on a bicubic NURBS surface over the
# same region (bench/surface_bench), VTK's vtkImageReslice with a
# vtkGridTransform sampling the NURBS surface's very points
# (scripts/reference/vtk_surface.py). Also checks that VTK's bytes are
# within 1 of stfx's.
# Usage: bench/compare_surface_vtk.sh [BUILD_DIR] [ROUNDS]
set -euo pipefail
build=${1:-build}
rounds=${2:-3}
here=$(cd "$(dirname "$0")/.." && pwd)
bench="$build/bin/surface_bench"
python=/usr/bin/python3
[ -x "$bench" ] || { echo "compare_surface_vtk: $bench not built (scripts/run.sh build)" >&2; exit 2; }
"$python" -c 'import vtk' 2>/dev/null || { echo "compare_surface_vtk: python3-vtk9 missing (apt-get install python3-vtk9)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bench" --write-points "$work/points.bin"
"$bench" --write-image "$work/ours.raw"
"$bench" --benchmark_filter=BM_SurfaceFill --benchmark_min_time=0.01 2>&1 |
  grep -E '^(cpu_simd_flags|portable_kernels|spline_rows|avx512_kernels):' || true

"$python" "$here/scripts/reference/vtk_surface.py" --dims 1280 720 256 3 --points "$work/points.bin" \
  --size 1280x720 --threads 2 --output "$work/vtk.raw"
"$python" - "$work/ours.raw" "$work/vtk.raw" <<'PY'
import sys
import numpy as np
a, b = (np.fromfile(p, np.uint8).astype(int) for p in sys.argv[1:3])
d = np.abs(a - b)
print(f"agreement with VTK: max difference {d.max()}, {np.count_nonzero(d)} of {d.size} channel values differ")
sys.exit(0 if d.max() <= 1 else 1)
PY

plane="" nurbs="" fill="" rational="" vtk=""
for round in $(seq "$rounds"); do
  csv=$("$bench" --benchmark_filter='BM_Surface(Plane|Nurbs)/3|BM_SurfaceFill/./2' --benchmark_min_time=0.2 \
        --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null)
  plane+="$(echo "$csv" | awk -F, '$1 ~ /BM_SurfacePlane\/3\/real_time_median/ {print $3}') "
  nurbs+="$(echo "$csv" | awk -F, '$1 ~ /BM_SurfaceNurbs\/3\/real_time_median/ {print $3}') "
  fill+="$(echo "$csv" | awk -F, '$1 ~ /BM_SurfaceFill\/0\/2\/real_time_median/ {print $3}') "
  rational+="$(echo "$csv" | awk -F, '$1 ~ /BM_SurfaceFill\/1\/2\/real_time_median/ {print $3}') "
  vtk+="$("$python" "$here/scripts/reference/vtk_surface.py" --dims 1280 720 256 3 --points "$work/points.bin" \
          --size 1280x720 --threads 2 --time 7 | awk '{print $2}') "
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
p=$(echo "$plane" | median); s=$(echo "$nurbs" | median); f=$(echo "$fill" | median); v=$(echo "$vtk" | median)
r=$(echo "$rational" | median)
awk -v p="$p" -v s="$s" -v f="$f" -v r="$r" -v v="$v" 'BEGIN {
  printf "oblique plane (stfx)      %8.2f ms\n", p
  printf "NURBS surface (stfx)      %8.2f ms   %.2fx the plane\n", s, s / p
  printf "NURBS surface (VTK)       %8.2f ms   stfx %.1fx faster\n", v, v / s
  printf "refilling the NURBS grid  %8.2f ms   (its control points moved; weights all 1)\n", f
  printf "  the same, rational        %8.2f ms   (weights 0.5 .. 1.5)\n", r
}'
echo "medians of $rounds rounds (stfx: of 5 repetitions each; vtk: of 7)"
