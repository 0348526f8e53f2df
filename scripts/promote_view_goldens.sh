#!/usr/bin/env bash
# Regenerates the golden images of tests/view_test.cpp (ViewGolden: views of
# 60 frames of tests/data/media/car-detection.mp4 at quarter size) into
# tests/data/golden/views/, for review: look at them, then commit them.
# Usage: scripts/promote_view_goldens.sh [BUILD_DIR]   (default build-view)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-build-view}
cmake --build "$build" --target view_test >/dev/null
out="$here/tests/data/golden/views"
mkdir -p "$out"
STFX_PROMOTE_VIEW_GOLDENS="$out" "$build/bin/view_test" --gtest_filter='ViewGolden.*' >/dev/null
"$build/bin/view_test" --gtest_filter='ViewGolden.*' | tail -1
echo "promote_view_goldens: wrote $(ls "$out"/*.png | wc -l) goldens to $out; review them (git diff --stat $out)"
