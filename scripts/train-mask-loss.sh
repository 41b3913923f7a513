#!/usr/bin/env bash
# MAVNet's mask loss, the study's per-pixel BCE against BCE plus a soft Dice
# term, with the quick profile on a store (the audio encoder from AUDIO_RUN):
#   scripts/train-mask-loss.sh STORE AUDIO_RUN OUT
# OUT/summary.md gets both runs' tables (docs/training.md quotes it).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_BUILD_DIR:-$root/build}"
store="${1:?usage: train-mask-loss.sh STORE AUDIO_RUN OUT}"
audio="${2:?usage: train-mask-loss.sh STORE AUDIO_RUN OUT}"
out="${3:?usage: train-mask-loss.sh STORE AUDIO_RUN OUT}"
mkdir -p "$out"
for loss in bce bce_dice; do
  "$build/bin/fbd-train" mavnet --profile quick --data "$store" --out "$out/$loss" \
    --audio-model "$audio/model.pt" --mask-loss "$loss" --quiet
done
/usr/bin/python3 "$root/scripts/summarize-training.py" "$out/bce" "$out/bce_dice" >"$out/summary.md"
cat "$out/summary.md"
