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
# and the depth regressors' small networks gain little from a second thread,
# while Monodepth2 gains about 1.5x from it. The audio encoder, MAVNet (which
# starts from it) and the depth regressors run in the background on one
# thread, logging to RUNS/background.log; Monodepth2 runs here.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"  # no spinning while the other chain runs
log="$runs/background.log"
echo "train: the audio encoder, MAVNet and the depth regressors on one thread in the background (log: $log)"
(
  child=
  trap 'kill $child 2>/dev/null; exit 143' TERM  # take the running fbd-train along
  one() {
    echo "train: $1 into $runs/$2"
    "$train" "$1" "${common[@]}" --threads 1 --out "$runs/$2" "${@:3}" &
    child=$!
    wait "$child"
  }
  one audio audio
  one mavnet mavnet --audio-model "$runs/audio/model.pt"
  one depth depth
  # The study's audio-learning ablation: onset labels, and no highlight.
  one depth depth-indirect --target indirect
  one depth depth-no-highlight --highlight=false
) >"$log" 2>&1 &
background=$!
trap 'kill "$background" 2>/dev/null || true' EXIT
echo "train: the monocular baseline (Monodepth2 from scratch on the LiDAR depth maps) into $runs/monodepth"
"$train" monodepth "${common[@]}" --out "$runs/monodepth"
echo "train: waiting for the background chain"
if ! wait "$background"; then
  tail -n 20 "$log" >&2
  echo "error: $log: a run of the background chain failed (its last lines above)" >&2
  exit 1
fi
trap - EXIT

/usr/bin/python3 "$root/scripts/summarize-training.py" "$runs/audio" "$runs/mavnet" "$runs/depth" \
  "$runs/monodepth" \
  > "$results/training.md"
cat "$results/training.md"
