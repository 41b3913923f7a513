#!/usr/bin/env bash
# Trains the study's three networks and Monodepth2 on a store with fbd-train's
# quick profile (sized for 2 CPU cores) and summarizes what they reached:
#   scripts/train-quickstart.sh STORE RUNS RESULTS
# RUNS/{audio,mavnet,depth,depth-indirect,depth-no-highlight,monodepth}/ get each run
# (model.pt, metrics.csv, checkpoint.pt); depth-indirect and depth-no-highlight
# are the study's audio-learning ablation (experiments/audio-learning.toml);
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

# Two chains side by side, because neither fills both cores alone: MAVNet's
# small convolutions run no faster on two threads than on one, while
# Monodepth2 gains about 1.5x from the second. The audio encoder and MAVNet
# (which starts from it) run in the background on one thread, logging to
# RUNS/audio-mavnet.log; the depth regressors and Monodepth2 run here.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"  # no spinning while the other chain runs
log="$runs/audio-mavnet.log"
echo "train: audio encoder, then MAVNet from it, on one thread in the background (log: $log)"
(
  child=
  trap 'kill $child 2>/dev/null; exit 143' TERM  # take the running fbd-train along
  "$train" audio "${common[@]}" --threads 1 --out "$runs/audio" &
  child=$!
  wait "$child"
  "$train" mavnet "${common[@]}" --threads 1 --out "$runs/mavnet" \
    --audio-model "$runs/audio/model.pt" &
  child=$!
  wait "$child"
) >"$log" 2>&1 &
background=$!
trap 'kill "$background" 2>/dev/null || true' EXIT
echo "train: the monocular baseline (Monodepth2 from scratch on the LiDAR depth maps) into $runs/monodepth"
"$train" monodepth "${common[@]}" --out "$runs/monodepth"
echo "train: depth regressor into $runs/depth"
"$train" depth "${common[@]}" --out "$runs/depth"
echo "train: the ablations: depth regressor on onset labels, and without the highlight"
"$train" depth "${common[@]}" --out "$runs/depth-indirect" --target indirect
"$train" depth "${common[@]}" --out "$runs/depth-no-highlight" --highlight=false
echo "train: waiting for the audio encoder and MAVNet"
if ! wait "$background"; then
  tail -n 20 "$log" >&2
  echo "error: $log: the audio encoder or MAVNet failed (its last lines above)" >&2
  exit 1
fi
trap - EXIT

/usr/bin/python3 "$root/scripts/summarize-training.py" "$runs/audio" "$runs/mavnet" "$runs/depth" \
  "$runs/monodepth" \
  > "$results/training.md"
cat "$results/training.md"
