#!/usr/bin/env bash
# Makes the figures of docs/simulator.md from fbd-simulate's own output:
# frames around a collision for a few scenes, and the recorded waveform of one
# impact per material around its true arrival time. Anyone can rerun it.
# Usage: scripts/simulator-figures.sh [build dir]   (default: build/)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
sim="$build/bin/fbd-simulate"
[ -x "$sim" ] || { echo "error: $sim not found: run scripts/build.sh first" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
out="$root/docs/images"
mkdir -p "$out"

# One clip per material at a moderate distance, 720p like a phone, PCM audio so
# the plot shows the simulated signal rather than the AAC codec's.
for m in wood metal foam rubber plastic paper; do
  "$sim" --quiet --profile quick --out "$work/$m" --clips 1 --seed 7 --width 1280 --height 720 \
    --materials "$m" --motions free_fall --multi-collision-share 0 --distance-min-m 6 \
    --distance-max-m 12 --audio-codec pcm --lidar=false --distractor-sound-share 0
done
"$sim" --quiet --profile quick --out "$work/human" --clips 4 --seed 3 --width 1280 --height 720 \
  --motions walking,hammer --lidar=false
/usr/bin/python3 "$root/scripts/plot-simulator-figures.py" "$work" "$out"
echo "simulator-figures: wrote $out"
