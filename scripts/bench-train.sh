#!/usr/bin/env bash
# The training loop's cost over the bare math (forward, backward, Adam on
# batches held in memory), per task, on a synthetic store written by the
# benchmark; the aim is at most 10 % overhead.
#   scripts/bench-train.sh [bench_train_loop flags, e.g. --task=depth --epochs=2]
# Builds bench_train_loop when missing (scripts/build.sh, benchmarks on).
# Writes results/bench-train/summary.md.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${FBD_BUILD_DIR:-build}"
bench="$build/tests/bench/bench_train_loop"
out=results/bench-train
if [[ ! -x "$bench" ]]; then
  FBD_BUILD_DIR="$build" bash scripts/build.sh -DFBD_BUILD_BENCHMARKS=ON
fi
mkdir -p "$out"
# LibTorch's OpenMP threads spin while waiting unless told (fbd-train sets it
# for itself; the benchmark calls the library directly).
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
"$bench" --threads="${FBD_THREADS:-2}" --out="$out/work" --markdown="$out/summary.md" "$@"
# The stores and run folders are scratch; the summary is the result.
rm -rf "$out/work"
echo "bench-train: $out/summary.md"
