#!/usr/bin/env bash
# The video timing's design choices (experiments/design-choices.toml) on the
# physics delay, which needs no trained model: every test recording of a
# store through each choice, beside the oracle.
#   scripts/evaluate-design-choices.sh [STORE] [RESULTS=results/design-choices]
# Without STORE, builds the quickstart's store from data/quickstart (simulating
# it first when missing) into RESULTS/store. Writes RESULTS/eval/: table.md,
# summary.csv, per_event.csv and the plots.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_BUILD_DIR:-$root/build}"
results="${2:-$root/results/design-choices}"
store="${1:-}"
for tool in fbd-simulate fbd-build-dataset fbd-eval; do
  [[ -x "$build/bin/$tool" ]] || { echo "error: $build/bin/$tool not built (run scripts/build.sh first)" >&2; exit 2; }
done
mkdir -p "$results"
if [[ -z "$store" ]]; then
  data="$root/data/quickstart"
  if [[ ! -f "$data/manifest.csv" ]]; then
    "$build/bin/fbd-simulate" --config "$root/configs/fbd-simulate.toml" --profile quick --out "$data" --quiet
  fi
  store="$results/store"
  if [[ ! -f "$store/store.h5" ]]; then
    "$build/bin/fbd-build-dataset" --config "$root/configs/fbd-build-dataset.toml" \
      --manifest "$data/manifest.csv" --rig "$data/rig.toml" --out "$store" --keep-going --quiet
  fi
fi
[[ -f "$store/store.h5" ]] || { echo "error: $store: no store.h5 (fbd-build-dataset)" >&2; exit 2; }
# Physics and the oracle read no model: an empty models folder.
models="$(mktemp -d)"
trap 'rm -rf "$models"' EXIT
"$build/bin/fbd-eval" --config "$root/configs/fbd-eval.toml" --data "$store" --models "$models" \
  --experiment "$root/experiments/design-choices.toml" --out "$results/eval" --quiet
/usr/bin/python3 "$root/scripts/plot-eval.py" --simulated "$results/eval"
cat "$results/eval/table.md"
