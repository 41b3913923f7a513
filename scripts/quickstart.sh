#!/usr/bin/env bash
# The README's main job: installs what is missing, builds in Release and runs
# the pipeline on the simulated default dataset, then prints the results.
# Safe to re-run: the build is reused and complete clips are not simulated again.
#
# Stages: simulate → build the store → summarize → train the three networks
# (quick profile) → evaluate them on the store's test split with every
# experiment under experiments/. Each stage's time is printed at the end.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_BUILD_DIR:-$root/build}"
data="${FBD_QUICKSTART_DATA:-$root/data/quickstart}"
results="$root/results/quickstart"
profile="${FBD_QUICKSTART_PROFILE:-quick}"
start=$(date +%s)
# shellcheck source=stage-times.sh
source "$root/scripts/stage-times.sh"

bash "$root/scripts/install-deps.sh"
# The commands only: the test programs are scripts/test.sh's.
FBD_BUILD_TARGETS="fbd-simulate fbd-build-dataset fbd-train fbd-eval fbd-measure" bash "$root/scripts/build.sh"
stage_done "install and build"

store="$data-store"
echo "quickstart: 1/5 simulating the default dataset (profile $profile) into $data"
"$build/bin/fbd-simulate" --config "$root/configs/fbd-simulate.toml" --profile "$profile" --out "$data"
stage_done "simulate"

echo "quickstart: 2/5 building the training store into $store"
"$build/bin/fbd-build-dataset" --config "$root/configs/fbd-build-dataset.toml" \
  --manifest "$data/manifest.csv" --rig "$data/rig.toml" --out "$store" --keep-going
stage_done "build the store"

echo "quickstart: 3/5 summarizing into $results"
mkdir -p "$results"
/usr/bin/python3 "$root/scripts/summarize-dataset.py" "$data" "$results"
cp "$store/report.md" "$results/build-report.md"
cp "$store/events.csv" "$results/video-events.csv"
stage_done "summarize"

echo "quickstart: 4/5 training the audio encoder, MAVNet, the depth regressor and Monodepth2 into $data-runs"
bash "$root/scripts/train-quickstart.sh" "$store" "$data-runs" "$results" >/dev/null
stage_done "train"

echo "quickstart: 5/5 evaluating on the test split (every experiment but the design choices) into $results/eval"
# The video timing's design choices are six more pipeline runs over every
# test recording: scripts/reproduce-paper.sh runs them, the quickstart's
# time budget does not.
FBD_SKIP_EXPERIMENTS="design-choices" \
  bash "$root/scripts/evaluate-experiments.sh" "$store" "$data-runs" "$results" >/dev/null
stage_done "evaluate"

echo
cat "$results/dataset.md"
echo
cat "$results/build-report.md"
echo
cat "$results/training.md"
echo
cat "$results/eval/frame-rate/table.md"
echo
echo "quickstart: done in $(( $(date +%s) - start )) s"
print_stage_times
echo "  dataset: $data (manifest.csv, rig.toml, clips/, lidar/, truth/)"
echo "  store:   $store (store.h5, report.md, report.csv, events.csv)"
echo "  runs:    $data-runs/{audio,mavnet,depth,monodepth} (model.pt, metrics.csv, checkpoint.pt, config.toml)"
echo "  results: $results (dataset.csv, dataset.md, distances.png, build-report.md, video-events.csv, training.md,"
echo "           evaluation.md, eval/<experiment>/{per_event.csv,summary.csv,table.md,errors.png,cdf.png})"
