#!/usr/bin/env bash
# fbd-measure's speed: the physics method on a simulated 2 s 1280x720 240 fps
# clip against the decode of the same clip in the same run (bench_measure),
# and the command's start-up (loading its libraries), which every clip pays
# once whatever its length.
#   scripts/bench-measure.sh [bench_measure flags, e.g. --reps=5 --clip=FILE]
# Builds nothing: expects build/bin/fbd-measure and build/tests/bench/bench_measure.
# Writes results/bench-measure/summary.md.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${FBD_BUILD_DIR:-build}"
out=results/bench-measure
for exe in "$build/bin/fbd-measure" "$build/tests/bench/bench_measure"; do
  [[ -x "$exe" ]] || { echo "error: $exe not built (run scripts/build.sh first)" >&2; exit 2; }
done
mkdir -p "$out"
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
"$build/tests/bench/bench_measure" --reps=5 "$@" --markdown="$out/bench.md" >/dev/null
startup=()
for _ in 1 2 3 4 5; do
  t0=$(date +%s%N)
  "$build/bin/fbd-measure" --version >/dev/null
  startup+=("$((($(date +%s%N) - t0) / 1000000))")
done
median_ms=$(printf '%s\n' "${startup[@]}" | sort -n | sed -n 3p)
{
  echo "# fbd-measure speed (scripts/bench-measure.sh, $(nproc) cores)"
  echo
  cat "$out/bench.md"
  echo
  echo "Start-up of the command (\`fbd-measure --version\`, median of 5): ${median_ms} ms, paid once per run."
} >"$out/summary.md"
rm -f "$out/bench.md"
cat "$out/summary.md"
