#!/usr/bin/env bash
# fbd-measure's speed: the physics method on a simulated 2 s 1280x720 240 fps
# clip against the decode of the same clip in the same run (bench_measure):
# in process, where every run after the first reuses the heap of the one
# before, and as a command, a fresh process as a user runs it (its start-up
# and first touches of memory included). The start-up alone (loading the
# shared libraries) is timed apart.
#   scripts/bench-measure.sh [bench_measure flags, e.g. --reps=5 --clip=FILE]
# Builds nothing: expects build/bin/fbd-measure, build/bin/fbd-simulate and
# build/tests/bench/bench_measure. Writes results/bench-measure/summary.md.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${FBD_BUILD_DIR:-build}"
out=results/bench-measure
for exe in "$build/bin/fbd-measure" "$build/bin/fbd-simulate" "$build/tests/bench/bench_measure"; do
  [[ -x "$exe" ]] || { echo "error: $exe not built (run scripts/build.sh first)" >&2; exit 2; }
done
mkdir -p "$out"
# OMP_WAIT_POLICY is left as a user has it: a command that runs networks
# restarts itself to set it, and that restart is part of what a user waits for.
clip_args=()
if [[ " $* " != *" --clip="* ]]; then
  # One free-fall impact, no second body, no person, no scan.
  rm -rf "$out/clip"
  "$build/bin/fbd-simulate" --profile tiny --out "$out/clip" --clips 1 --width 1280 --height 720 \
    --fps 240 --duration-s 2 --multi-collision-share 0 --human-motion-share 0 --lidar=false \
    --quiet >/dev/null
  clip_args=(--clip="$out/clip/$(awk -F, 'NR == 2 { print $2 }' "$out/clip/manifest.csv")")
fi
"$build/tests/bench/bench_measure" --reps=5 "${clip_args[@]}" "$@" \
  --command="$build/bin/fbd-measure" --markdown="$out/bench.md" >/dev/null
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
