#!/usr/bin/env bash
# The README's main job: installs what is missing, builds in Release and runs
# the pipeline on the simulated default dataset, then prints the results.
# Safe to re-run: the build is reused and complete clips are not simulated again.
#
# Stages that exist today: simulate → summarize. The dataset builder, training
# and evaluation join this script as they land (docs/roadmap.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_BUILD_DIR:-$root/build}"
data="${FBD_QUICKSTART_DATA:-$root/data/quickstart}"
results="$root/results/quickstart"
profile="${FBD_QUICKSTART_PROFILE:-quick}"
start=$(date +%s)

bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"

echo "quickstart: 1/2 simulating the default dataset (profile $profile) into $data"
"$build/bin/fbd-simulate" --config "$root/configs/fbd-simulate.toml" --profile "$profile" --out "$data"

echo "quickstart: 2/2 summarizing the dataset into $results"
mkdir -p "$results"
/usr/bin/python3 "$root/scripts/summarize-dataset.py" "$data" "$results"

echo
cat "$results/dataset.md"
echo
echo "quickstart: done in $(( $(date +%s) - start )) s"
echo "  dataset: $data (manifest.csv, rig.toml, clips/, lidar/, truth/)"
echo "  results: $results (dataset.csv, dataset.md, distances.png)"
