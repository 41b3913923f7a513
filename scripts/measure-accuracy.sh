#!/usr/bin/env bash
# fbd-measure's accuracy on recordings it never saw, stated the way a user
# meets it: the device's offset is first calibrated with `fbd-measure
# calibrate` on clips at a known distance, then the physics method (and the
# learned one, when trained models are given) measures test clips at 240 and
# 30 fps. Sources:
#   - fbd-simulate --profile tiny with seeds no other run uses (320x180, up to
#     30 m; the quickstart's models trained on the quick profile, 640x360);
#   - tests/independent/make_clips.py, which shares nothing with the simulator
#     (its device has no offset, so it is measured without calibration).
# Usage: scripts/measure-accuracy.sh [clips_per_set=16]
#   FBD_MODELS=RUNS/ adds the learned method (default data/quickstart-runs when
#   it holds a mavnet and a depth run).
# Builds nothing: expects build/bin/fbd-simulate and build/bin/fbd-measure.
# Writes results/measure-accuracy/{*.csv,summary.md}.
set -euo pipefail
cd "$(dirname "$0")/.."
clips="${1:-16}"
build="${FBD_BUILD_DIR:-build}"
out=results/measure-accuracy
for exe in fbd-simulate fbd-measure; do
  [[ -x "$build/bin/$exe" ]] || { echo "error: $build/bin/$exe not built (run scripts/build.sh first)" >&2; exit 2; }
done
models="${FBD_MODELS:-}"
if [[ -z "$models" && -d data/quickstart-runs/mavnet && -d data/quickstart-runs/depth ]]; then
  models=data/quickstart-runs
fi
rm -rf "$out"
mkdir -p "$out"
sim() {  # name seed fps clips [more options]
  local name=$1 seed=$2 fps=$3 n=$4
  shift 4
  "$build/bin/fbd-simulate" --profile tiny --quiet --lidar=false --seed "$seed" --fps "$fps" \
    --clips "$n" --out "$out/$name" "$@"
}

echo "calibration day: $((clips / 2)) clips at 10 m" >&2
sim calibration 9101 240 $((clips / 2)) --distance-min-m 10 --distance-max-m 10 \
  --multi-collision-share 0 --human-motion-share 0
cp "$out/calibration/rig.toml" "$out/calibration-rig.toml"
"$build/bin/fbd-measure" calibrate --known-distance-m 10 --rig "$out/calibration-rig.toml" \
  --quiet "$out"/calibration/clips/*.mov >"$out/calibration.txt" 2>&1 ||
  { cat "$out/calibration.txt" >&2; exit 1; }

for fps in 240 30; do
  echo "simulated test day: $clips clips at $fps fps" >&2
  sim "simulated-$fps" $((9200 + fps)) "$fps" "$clips"
done
echo "independent generator: $clips clips at 240 and 30 fps" >&2
/usr/bin/python3 tests/independent/make_clips.py --out "$out/independent" --clips "$clips" \
  --seed 9301 --fps 240,30 --quiet

# The calibrated offset goes into each simulated day's own rig (its cameras'
# readouts are the day's); the independent clips' device has none.
offset_keys="$(grep -E '^av_offset(_spread)?_s' "$out/calibration-rig.toml")"
for fps in 240 30; do
  /usr/bin/python3 - "$out/simulated-$fps/rig.toml" "$offset_keys" <<'EOF'
import sys
path, keys = sys.argv[1], sys.argv[2]
lines = open(path).read().splitlines()
at = next(i for i, l in enumerate(lines) if l.startswith("["))  # top-level keys precede tables
lines[at:at] = keys.splitlines() + [""]
open(path.replace("rig.toml", "rig-calibrated.toml"), "w").write("\n".join(lines) + "\n")
EOF
done

measure_set() {  # set rig
  local set=$1 rig=$2 clip
  mkdir -p "$out/$set-json"
  for clip in "$out/$set"/clips/*; do
    local args=(--rig "$rig" --event impact --quiet --json "$out/$set-json/$(basename "${clip%.*}").json")
    [[ -n "$models" ]] && args+=(--models "$models")
    "$build/bin/fbd-measure" "${args[@]}" "$clip" >/dev/null 2>>"$out/$set-stderr.txt" ||
      echo "$clip: fbd-measure failed (see $out/$set-stderr.txt)" >&2
  done
}
for fps in 240 30; do measure_set "simulated-$fps" "$out/simulated-$fps/rig-calibrated.toml"; done
measure_set independent "$out/independent/rig.toml"

/usr/bin/python3 scripts/summarize-measure.py "$out" "${models:-}" >"$out/summary.md"
echo "measure-accuracy: $out/summary.md" >&2
