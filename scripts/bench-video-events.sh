#!/usr/bin/env bash
# Accuracy and speed of the video event stage on simulated clips.
# Builds nothing: expects build/bin/fbd-simulate and build/tests/bench/*.
#   scripts/bench-video-events.sh [clips=48] [flow=dis] [profile=quick] [fit=… track=… k=… soft=0|1]
# The key=value options after the third go to the accuracy tool (defaults:
# the library's with the truth masks marked exact, i.e. track=auto (the mask
# centroid here), fit=auto (shared on centroids), k=3, soft=1, exact=1).
# quick (640×360) is the realistic case; tiny (320×180, ~24 px objects) is
# the fast one the tests use.
# Writes results/video-events/: errors.csv, detections.csv, protocol.csv,
# summary.md, error_per_fps.png, bench.txt, store/ (the builder's report and
# events.csv on the same clips).
set -euo pipefail
cd "$(dirname "$0")/.."
clips="${1:-48}"
flow="${2:-dis}"
profile="${3:-quick}"
shift $(( $# < 3 ? $# : 3 ))
build="${FBD_BUILD_DIR:-build}"
out=results/video-events
# Runs with options of their own write beside the default one, e.g.
# results/video-events-track=flow-fit=linear.
[[ $# -gt 0 ]] && out="$out-$(IFS=-; echo "$*")"
data="$out/dataset"
for exe in "$build/bin/fbd-simulate" "$build/bin/fbd-build-dataset" "$build/tests/bench/video_events_accuracy" \
           "$build/tests/bench/bench_video_events"; do
  [[ -x "$exe" ]] || { echo "error: $exe not built (run scripts/build.sh first)" >&2; exit 2; }
done
mkdir -p "$out"
rm -rf "$data"  # a fresh dataset each run (the simulator does not mix runs)
# 240 fps capture; lower rates are every 2nd/4th/8th frame of it.
"$build/bin/fbd-simulate" --profile "$profile" --out "$data" --clips "$clips" --seed 5 \
  --fps 240 --lidar=false --quiet || echo "some clips failed to simulate; measuring the rest" >&2
"$build/tests/bench/video_events_accuracy" "$data" "$out" "$flow" medium "$@"
# The same clips through fbd-build-dataset: its automatic masks instead of the
# truth ones (default options; the distances come from the manifest).
rm -rf "$out/store"
"$build/bin/fbd-build-dataset" --manifest "$data/manifest.csv" --rig "$data/rig.toml" \
  --out "$out/store" --flow "$flow" --keep-going --quiet || true
rm -rf "$out/store/parts" "$out/store/store.h5"  # only events.csv and the report are read
"$build/tests/bench/bench_video_events" --benchmark_counters_tabular=true | tee "$out/bench.txt"
/usr/bin/python3 scripts/plot-video-events.py "$out"
sed -i "1a\\\n(simulated with fbd-simulate --profile $profile, seed 5)" "$out/summary.md"
echo "wrote $out/summary.md"
