#!/usr/bin/env bash
# The builder's speed and size on the quickstart's clips (simulated): build
# time as a ratio to decoding the same clips in the same run, MB on disk and
# per sequence, mask IoU, clips failed; then the impact-sound detection of
# the same clips (scripts/bench-impacts.sh).
#   scripts/bench-build-dataset.sh [DATASET=data/quickstart]
# Simulates the dataset first when it is missing (as scripts/quickstart.sh
# does). Writes results/build-dataset/bench.txt and results/impacts/.
set -euo pipefail
cd "$(dirname "$0")/.."
data="${1:-data/quickstart}"
build="${FBD_BUILD_DIR:-build}"
bench="$build/tests/bench/bench_build_dataset"
out=results/build-dataset
[[ -x "$bench" ]] || { echo "error: $bench not built (run scripts/build.sh first)" >&2; exit 2; }
if [[ ! -f "$data/manifest.csv" ]]; then
  "$build/bin/fbd-simulate" --config configs/fbd-simulate.toml --profile quick --out "$data" --quiet
fi
mkdir -p "$out"
"$bench" --manifest="$data/manifest.csv" --rig="$data/rig.toml" | tee "$out/bench.txt"
bash scripts/bench-impacts.sh "$data"
