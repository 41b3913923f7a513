#!/usr/bin/env bash
# Evaluates trained networks on the test split of a store
# with every experiment under experiments/ (less those named in
# FBD_SKIP_EXPERIMENTS), then draws each one's plots:
#   scripts/evaluate-experiments.sh STORE RUNS RESULTS
# RESULTS/eval/<experiment>/ gets per_event.csv, summary.csv, table.md,
# errors.png and cdf.png; RESULTS/evaluation.md all the tables in one file.
# quickstart.sh and reproduce-paper.sh call it; the tables in docs/results.md
# come from it.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_BUILD_DIR:-$root/build}"
store="${1:?usage: evaluate-experiments.sh STORE RUNS RESULTS}"
runs="${2:?usage: evaluate-experiments.sh STORE RUNS RESULTS}"
results="${3:?usage: evaluate-experiments.sh STORE RUNS RESULTS}"
# FBD_SKIP_EXPERIMENTS: names (space-separated) to leave out.
experiments=()
for e in "$root"/experiments/*.toml; do
  [[ " ${FBD_SKIP_EXPERIMENTS:-} " == *" $(basename "$e" .toml) "* ]] || experiments+=("$e")
done
args=()
for e in "${experiments[@]}"; do args+=(--experiment "$e"); done
mkdir -p "$results/eval"
"$build/bin/fbd-eval" --config "$root/configs/fbd-eval.toml" --data "$store" --models "$runs" \
  "${args[@]}" --out "$results/eval"
dirs=()
for e in "${experiments[@]}"; do dirs+=("$results/eval/$(basename "$e" .toml)"); done
/usr/bin/python3 "$root/scripts/plot-eval.py" --simulated "${dirs[@]}"
: >"$results/evaluation.md.tmp"
for e in "${experiments[@]}"; do
  name="$(basename "$e" .toml)"
  cat "$results/eval/$name/table.md" >>"$results/evaluation.md.tmp"
  echo >>"$results/evaluation.md.tmp"
done
mv "$results/evaluation.md.tmp" "$results/evaluation.md"
cat "$results/eval/frame-rate/table.md"
