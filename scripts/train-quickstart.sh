#!/usr/bin/env bash
# Trains the three networks on a store with fbd-train's quick profile (sized
# for 2 CPU cores) and summarizes what they reached:
#   scripts/train-quickstart.sh STORE RUNS RESULTS
# RUNS/{audio,mavnet,depth,depth-indirect,depth-no-highlight}/ get each run
# (model.pt, metrics.csv, checkpoint.pt); the last two are the study's
# audio-learning ablation (experiments/audio-learning.toml);
# RESULTS/training.md the table. Rerunning resumes or skips finished runs.
# quickstart.sh calls it; the table in docs/results.md comes from it.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_BUILD_DIR:-$root/build}"
store="${1:?usage: train-quickstart.sh STORE RUNS RESULTS}"
runs="${2:?usage: train-quickstart.sh STORE RUNS RESULTS}"
results="${3:?usage: train-quickstart.sh STORE RUNS RESULTS}"
train="$build/bin/fbd-train"
mkdir -p "$runs" "$results"
common=(--config "$root/configs/fbd-train.toml" --profile quick --data "$store")

echo "train: audio encoder (material classifier) into $runs/audio"
"$train" audio "${common[@]}" --out "$runs/audio"
echo "train: MAVNet, its audio encoder starting from the audio run, into $runs/mavnet"
"$train" mavnet "${common[@]}" --out "$runs/mavnet" --audio-model "$runs/audio/model.pt"
echo "train: depth regressor into $runs/depth"
"$train" depth "${common[@]}" --out "$runs/depth"
echo "train: the ablations: depth regressor on onset labels, and without the highlight"
"$train" depth "${common[@]}" --out "$runs/depth-indirect" --target indirect
"$train" depth "${common[@]}" --out "$runs/depth-no-highlight" --highlight=false
echo "train: the monocular baseline (Monodepth2 from scratch on the LiDAR depth maps) into $runs/monodepth"
"$train" monodepth "${common[@]}" --out "$runs/monodepth"

/usr/bin/python3 "$root/scripts/summarize-training.py" "$runs/audio" "$runs/mavnet" "$runs/depth" \
  "$runs/monodepth" \
  > "$results/training.md"
cat "$results/training.md"
