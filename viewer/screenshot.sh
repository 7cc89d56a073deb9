#!/usr/bin/env bash
# viewer/screenshot.sh: renders docs/viewer.png, the README's picture of a session in the rerun
# viewer. Records a synthetic session in a temp store, runs the flaw detectors over it,
# exports it with `touchline export-rrd`, and has the pinned viewer (rerun-sdk 0.36.3) draw it
# headless on the CPU (Debian's mesa-vulkan-drivers: lavapipe).
#
# Usage: viewer/screenshot.sh [OUT.png] [CYCLES]   (defaults: docs/viewer.png, 150)
# Needs: `rerun` on PATH (pip install rerun-sdk==0.36.3), mesa-vulkan-drivers (apt-get).
set -euo pipefail

cd "$(dirname "$0")/.."
out=${1:-docs/viewer.png}
cycles=${2:-150}
target_dir=${CARGO_TARGET_DIR:-target}

command -v rerun >/dev/null || {
  echo "screenshot.sh: no \`rerun\` on PATH; pip install rerun-sdk==0.36.3" >&2
  exit 1
}
dpkg -s mesa-vulkan-drivers >/dev/null 2>&1 || {
  echo "screenshot.sh: mesa-vulkan-drivers missing; apt-get install -y mesa-vulkan-drivers" >&2
  exit 1
}
# The viewer never phones home from here (there is no network besides the registries).
rerun analytics disable >/dev/null 2>&1 || true

cargo build -q -p touchline
touchline="$target_dir/debug/touchline"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
data="$work/data"

"$touchline" sessions --data-dir "$data" record-synthetic --seed 7 --cycles "$cycles" >"$work/rec.txt"
id=$(grep -o 'session [0-9]*' "$work/rec.txt" | head -1 | cut -d' ' -f2)
"$touchline" flaws rescan --data-dir "$data" --session "$id" >/dev/null
"$touchline" export-rrd "$id" --data-dir "$data" -o "$work/session.rrd"

# Software Vulkan (lavapipe); X-less and GPU-less.
export WGPU_BACKEND=vulkan
rerun "$work/session.rrd" --headless --screenshot-to "$work/shot.png" --window-size 1280x800

mkdir -p "$(dirname "$out")"
if command -v pngquant >/dev/null; then
  pngquant --force --quality 60-90 --output "$out" "$work/shot.png"
else
  cp "$work/shot.png" "$out"
fi
size=$(stat -c %s "$out")
echo "wrote $out ($size bytes)"
[ "$size" -lt 1048576 ] || { echo "screenshot.sh: $out is over 1 MB" >&2; exit 1; }
