#!/usr/bin/env bash
# Every experiment of the study on the simulator's `paper` profile, end to end:
#   simulate → build the store → train (the study's networks and schedule,
#   and the audio-learning ablations) → evaluate every experiment → plots.
#   scripts/reproduce-paper.sh [OUT]        (default: data/paper)
# Resumable: a rerun skips complete clips, built clips (parts are kept),
# finished training runs, and resumes interrupted ones. The build is sharded
# over FBD_SHARDS processes on this machine (default 1); on a cluster run
# `fbd-build-dataset --shard i/N --keep-parts` per node on the same folder,
# then this script (it merges). Each stage's time is printed at the end.
#
# Environment (for trying the script on less than the study's size):
#   FBD_SIM_PROFILE   simulator profile (paper)
#   FBD_TRAIN_PROFILE fbd-train profile (study; quick for 2 cores)
#   FBD_SHARDS        build processes (1)
#   FBD_TRAIN_ARGS    more fbd-train flags for every run (e.g. "--batch-size 4" on a tiny store)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_BUILD_DIR:-$root/build}"
out="${1:-$root/data/paper}"
sim_profile="${FBD_SIM_PROFILE:-paper}"
train_profile="${FBD_TRAIN_PROFILE:-study}"
shards="${FBD_SHARDS:-1}"
data="$out/dataset" store="$out/store" runs="$out/runs" results="$out/results"
start=$(date +%s)
# shellcheck source=stage-times.sh
source "$root/scripts/stage-times.sh"

bash "$root/scripts/install-deps.sh"
FBD_BUILD_TARGETS="fbd-simulate fbd-build-dataset fbd-train fbd-eval fbd-measure" bash "$root/scripts/build.sh"
stage_done "install and build"

echo "reproduce: 1/4 simulating (profile $sim_profile) into $data"
"$build/bin/fbd-simulate" --config "$root/configs/fbd-simulate.toml" --profile "$sim_profile" \
  --out "$data"
stage_done "simulate"

echo "reproduce: 2/4 building the store into $store ($shards shard process(es))"
bd=("$build/bin/fbd-build-dataset" --config "$root/configs/fbd-build-dataset.toml"
  --manifest "$data/manifest.csv" --rig "$data/rig.toml" --out "$store" --keep-going --keep-parts)
if [ ! -f "$store/store.h5" ]; then
  if [ "$shards" -gt 1 ]; then
    pids=()
    for ((i = 0; i < shards; i++)); do
      "${bd[@]}" --shard "$i/$shards" --threads 1 &
      pids+=($!)
    done
    for p in "${pids[@]}"; do wait "$p"; done
    "$build/bin/fbd-build-dataset" merge --config "$root/configs/fbd-build-dataset.toml" \
      --manifest "$data/manifest.csv" --out "$store" --keep-going
  else
    "${bd[@]}"
  fi
fi
stage_done "build the store"

echo "reproduce: 3/4 training (profile $train_profile) into $runs"
train="$build/bin/fbd-train"
# shellcheck disable=SC2206 # FBD_TRAIN_ARGS is a list of flags, split on purpose
common=(--config "$root/configs/fbd-train.toml" --profile "$train_profile" --data "$store"
  ${FBD_TRAIN_ARGS:-})
"$train" audio "${common[@]}" --out "$runs/audio"
"$train" mavnet "${common[@]}" --out "$runs/mavnet" --audio-model "$runs/audio/model.pt"
"$train" depth "${common[@]}" --out "$runs/depth"
"$train" depth "${common[@]}" --out "$runs/depth-indirect" --target indirect
"$train" depth "${common[@]}" --out "$runs/depth-no-highlight" --highlight=false
mkdir -p "$results"
/usr/bin/python3 "$root/scripts/summarize-training.py" "$runs/audio" "$runs/mavnet" "$runs/depth" \
  >"$results/training.md"
stage_done "train"

echo "reproduce: 4/4 evaluating every experiment into $results/eval"
bash "$root/scripts/evaluate-experiments.sh" "$store" "$runs" "$results" >/dev/null
stage_done "evaluate"

cat "$results/evaluation.md"
echo "reproduce: done in $(($(date +%s) - start)) s"
print_stage_times
echo "  results: $results (training.md, evaluation.md, eval/<experiment>/)"
