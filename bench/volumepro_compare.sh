#!/usr/bin/env bash
# The VolumePro-style board model against the software ray caster in one
# run of bench/volumepro_bench.cpp (256^3 -> 512x512, 2 threads): composite,
# MIP and the rolling case (one new frame, then a view), 5 repetitions; prints
# the image quality, the medians in ms and frames a second, and the speed-ups.
# Targets (issue 5): >= 3x the ray caster at matched quality, 30 frames a
# second (33.3 ms) for 256^3 on 2 cores.
# Usage: bench/volumepro_compare.sh [BUILD_DIR]
set -euo pipefail
build=${1:-build}
bench="$build/bin/volumepro_bench"
[ -x "$bench" ] || { echo "volumepro_compare: $bench not built (cmake --build $build --target volumepro_bench)" >&2; exit 2; }
out=$("$bench" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null)
echo "$out" | grep '^quality'
median() { echo "$out" | awk -F, -v n="\"$1/2/process_time/real_time_median\"" '$1 == n {print $3, $4}'; }
row() {
  local what=$1
  read -r s_real s_cpu <<<"$(median "$2")"
  read -r b_real b_cpu <<<"$(median "$3")"
  awk -v w="$what" -v sr="$s_real" -v sc="$s_cpu" -v br="$b_real" -v bc="$b_cpu" 'BEGIN {
    printf "%-18s software %8.1f ms wall %8.1f ms cpu | volumepro %7.1f ms wall %7.1f ms cpu (%5.1f ms = %5.1f fps on 2 idle cores) | speed-up %5.1fx wall %5.1fx cpu | 30 fps: %s\n",
      w, sr, sc, br, bc, bc / 2, 2000 / bc, sr / br, sc / bc, (br <= 1000 / 30 ? "met (wall)" : (bc / 2 <= 1000 / 30 ? "met on idle cores (cpu / 2), not in wall time here" : "not met")) }'
}
echo "medians of 5 (2 threads; cpu = process CPU time, all threads; load: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores)"
row "composite" BM_Software/composite BM_Board/composite
row "mip" BM_Software/mip BM_Board/mip
row "rolling composite" BM_Rolling/software_composite BM_Rolling/board_composite
row "rolling mip" BM_Rolling/software_mip BM_Rolling/board_mip
