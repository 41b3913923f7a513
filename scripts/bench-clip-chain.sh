#!/usr/bin/env bash
# The clip chain (impacts → prior → masks → contact time) on clips from two
# sources: tests/independent/make_clips.py, which shares nothing with our
# simulator, and fbd-simulate. Each is measured as the measuring command runs
# (automatic masks, no rig, no distance) and, for reference, with the true
# camera and the known distance (what the builder has). Where the errors come
# from: the same independent clips behind the generator's own masks, and the
# same scenes encoded losslessly (make_clips.py --crf 0), beside them.
#   scripts/bench-clip-chain.sh [independent_clips=40] [simulated_clips_per_rate=12]
# Builds nothing: expects build/bin/fbd-simulate and build/tests/bench/clip_chain_accuracy.
# Writes results/clip-chain/<source>-<setting>/{contacts,windows}.csv and
# summary.md, and results/clip-chain/summary.md with all of them.
set -euo pipefail
cd "$(dirname "$0")/.."
# FBD_SUMMARY_ONLY=1 reassembles results/clip-chain/summary.md from a run's tables.
independent="${1:-40}"
per_rate="${2:-12}"
build="${FBD_BUILD_DIR:-build}"
out=results/clip-chain
tool="$build/tests/bench/clip_chain_accuracy"
for exe in "$build/bin/fbd-simulate" "$tool"; do
  [[ -x "$exe" ]] || { echo "error: $exe not built (run scripts/build.sh first)" >&2; exit 2; }
done
if [[ "${FBD_SUMMARY_ONLY:-0}" != 1 ]]; then
rm -rf "$out"
mkdir -p "$out"

echo "independent generator: $independent clips (15-240 fps)" >&2
/usr/bin/python3 tests/independent/make_clips.py --out "$out/independent" --clips "$independent" \
  --seed 7 --quiet
echo "independent generator, the same scenes lossless" >&2
/usr/bin/python3 tests/independent/make_clips.py --out "$out/lossless" --clips "$independent" \
  --seed 7 --crf 0 --quiet
# The simulator renders one rate a run: one dataset per rate.
for fps in 240 120 60 30; do
  echo "fbd-simulate: $per_rate clips at $fps fps" >&2
  "$build/bin/fbd-simulate" --profile quick --out "$out/simulated-$fps" --clips "$per_rate" \
    --seed 5 --fps "$fps" --lidar=false --quiet || echo "some clips failed to simulate" >&2
done
fi

settings=("prior=max camera=none" "prior=known camera=truth")
name_of() { local n="${1// /-}"; echo "${n//=/-}"; }
if [[ "${FBD_SUMMARY_ONLY:-0}" != 1 ]]; then  # 1: only assemble the tables of an earlier run
  for setting in "${settings[@]}"; do
    name="$(name_of "$setting")"
    "$tool" "$out/independent" "$out/independent-$name" $setting 2>/dev/null >/dev/null
    for fps in 240 120 60 30; do
      "$tool" "$out/simulated-$fps" "$out/simulated-$fps-$name" $setting 2>/dev/null >/dev/null
    done
  done
  # The timing behind perfect masks, and without the encoder's losses.
  known="prior=known camera=truth"
  "$tool" "$out/independent" "$out/independent-truth-masks" $known masks=truth >/dev/null 2>&1
  "$tool" "$out/lossless" "$out/lossless-truth-masks" $known masks=truth >/dev/null 2>&1
  "$tool" "$out/lossless" "$out/lossless-automatic-masks" $known >/dev/null 2>&1
  # The B-frames interpolated across a contact kept in the fine stage (reference_span.h).
  "$tool" "$out/independent" "$out/independent-truth-masks-b-kept" $known masks=truth \
    interpolated_span_ms=0 >/dev/null 2>&1
  "$tool" "$out/independent" "$out/independent-automatic-masks-b-kept" $known \
    interpolated_span_ms=0 >/dev/null 2>&1
fi
summary="$out/summary.md"
echo "# Clip chain accuracy (scripts/bench-clip-chain.sh)" >"$summary"
for setting in "${settings[@]}"; do
  name="$(name_of "$setting")"
  { echo; sed 's/^# /### /' "$out/independent-$name/summary.md"; } >>"$summary"
  {
    echo
    echo "### Clip chain on fbd-simulate --profile quick, one dataset per rate ($setting)"
    echo
    sed -n 3,4p "$out/simulated-240-$name/summary.md"
    for fps in 240 120 60 30; do grep "^| $fps |" "$out/simulated-$fps-$name/summary.md"; done
  } >>"$summary"
done
{
  echo
  echo "### Where the independent clips' errors come from (known distance, true camera)"
  echo
  echo "The same 30-240 fps scenes as encoded (H.264 CRF 18-28) and lossless (\`make_clips.py --crf 0\`),"
  echo "behind the generator's own masks and the automatic ones, and the encoded ones with the B-frames"
  echo "the encoder interpolated across a contact kept in the fine stage; found of heard, median error in ms:"
  echo
  echo "| clips | masks | 30 fps | 60 fps | 120 fps | 240 fps |"
  echo "|---|---|---|---|---|---|"
  for run in "encoded:independent-truth-masks:generator's" "encoded:independent-prior-known-camera-truth:automatic" \
             "encoded, B-frames kept:independent-truth-masks-b-kept:generator's" \
             "encoded, B-frames kept:independent-automatic-masks-b-kept:automatic" \
             "lossless:lossless-truth-masks:generator's" "lossless:lossless-automatic-masks:automatic"; do
    IFS=: read -r clips dir masks <<<"$run"
    printf '| %s | %s |' "$clips" "$masks"
    for fps in 30 60 120 240; do
      awk -F'|' -v f="$fps" '$2+0 == f && $2 ~ /[0-9]/ { gsub(/ /, "", $5); gsub(/ /, "", $6);
        sub(/\(.*/, "", $5); printf " %s of %d, %s |", $5, $4, $6; exit }' "$out/$dir/summary.md"
    done
    echo
  done
} >>"$summary"
rm -rf "$out/independent/clips" "$out/lossless/clips" "$out"/simulated-*/clips  # the tables are what is kept
cat "$summary"
