#!/usr/bin/env bash
# The README's main job: installs what is missing, builds in Release and runs
# the pipeline on the simulated default dataset, then prints the results.
# Safe to re-run: the build is reused and complete clips are not simulated again.
#
# Stages that exist today: simulate → build the store → summarize → train the
# three networks (quick profile). Evaluation joins this script when it lands
# (docs/roadmap.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_BUILD_DIR:-$root/build}"
data="${FBD_QUICKSTART_DATA:-$root/data/quickstart}"
results="$root/results/quickstart"
profile="${FBD_QUICKSTART_PROFILE:-quick}"
start=$(date +%s)

bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"

store="$data-store"
echo "quickstart: 1/4 simulating the default dataset (profile $profile) into $data"
"$build/bin/fbd-simulate" --config "$root/configs/fbd-simulate.toml" --profile "$profile" --out "$data"

echo "quickstart: 2/4 building the training store into $store"
"$build/bin/fbd-build-dataset" --config "$root/configs/fbd-build-dataset.toml" \
  --manifest "$data/manifest.csv" --rig "$data/rig.toml" --out "$store" --keep-going

echo "quickstart: 3/4 summarizing into $results"
mkdir -p "$results"
/usr/bin/python3 "$root/scripts/summarize-dataset.py" "$data" "$results"
cp "$store/report.md" "$results/build-report.md"
cp "$store/events.csv" "$results/video-events.csv"

echo "quickstart: 4/4 training the audio encoder, MAVNet and the depth regressor into $data-runs"
bash "$root/scripts/train-quickstart.sh" "$store" "$data-runs" "$results" >/dev/null

echo
cat "$results/dataset.md"
echo
cat "$results/build-report.md"
echo
cat "$results/training.md"
echo
echo "quickstart: done in $(( $(date +%s) - start )) s"
echo "  dataset: $data (manifest.csv, rig.toml, clips/, lidar/, truth/)"
echo "  store:   $store (store.h5, report.md, report.csv, events.csv)"
echo "  runs:    $data-runs/{audio,mavnet,depth} (model.pt, metrics.csv, checkpoint.pt, config.toml)"
echo "  results: $results (dataset.csv, dataset.md, distances.png, build-report.md, video-events.csv, training.md)"
