#!/usr/bin/env bash
# Re-renders the pictures of docs/effects.md with stfx from the bundled clips:
# each effect at a quarter of the size, four of its frames side by side
# (ffmpeg only lays stfx's frames out as a strip). Run through scripts/run.sh docs.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
stfx="$root/build/bin/stfx"
[ -x "$stfx" ] || scripts/run.sh build
cars="$root/tests/data/media/car-detection.mp4"
arms="$root/tests/data/media/asl-walk.mkv"
fx="$root/config/effects"
pics="$root/docs/effects"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$pics"

# name | input | stfx arguments (planes relative to config/effects) | frames to show
while IFS='|' read -r name input args show; do
  [ -z "$name" ] && continue
  mkdir -p "$tmp/$name"
  # shellcheck disable=SC2086
  "$stfx" render "$input" --scale 4 --force $args -o "$tmp/$name/%04d.png" >/dev/null </dev/null
  count=$(ls "$tmp/$name" | wc -l)
  select=""
  for k in $show; do
    [ "$k" -lt "$count" ] || k=$((count - 1))
    select+="eq(n\\,$k)+"
  done
  ffmpeg -nostdin -hide_banner -loglevel error -y -start_number 0 -i "$tmp/$name/%04d.png" \
    -vf "select='${select%+}',tile=4x1:padding=4:color=white" -frames:v 1 "$pics/$name.png"
  echo "docs/effects/$name.png"
done <<LIST
original|$cars|--frames 40:200 --planes $fx/slow-x4.plane --slices 41|0 13 26 40
cross-section-yz|$cars|--frames 40:200 --planes $fx/cross-section-yz.plane --mode parallel --slices 61|0 20 40 60
cross-section-xz|$cars|--frames 40:200 --planes $fx/cross-section-xz.plane --mode parallel --slices 61|0 20 40 60
standstill|$cars|--frames 40:200 --planes $fx/standstill.plane --mode parallel --slices 120|0 40 80 119
swapping-direction|$cars|--frames 40:200 --planes $fx/swapping-direction.plane --slices 51|8 16 24 32
motion-blur|$cars|--frames 40:200 --planes $fx/motion-blur.plane --slices 36|0 8 16 24
leaning-forwards|$cars|--frames 40:200 --planes $fx/leaning-forwards.plane --slices 41|8 14 18 22
slow-x4|$cars|--frames 40:200 --planes $fx/slow-x4.plane --slices 161|48 52 56 60
fast-x4|$cars|--frames 40:200 --planes $fx/fast-x4.plane --slices 40|6 8 10 12
playback-reversal|$cars|--frames 40:200 --planes $fx/playback-reversal.plane --slices 41|0 13 26 40
perpendicular-front-back|$cars|--frames 40:200 --planes $fx/perpendicular-front-back.plane --slices 60|0 20 40 59
fluid-motion|$arms|--planes $fx/fluid-motion.plane --slices 61|0 20 40 60
LIST
