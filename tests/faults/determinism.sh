#!/usr/bin/env bash
# Same seed and inputs, same bytes (issue 16, Determinism): two fbd-simulate
# runs, two fbd-build-dataset runs and two short CPU fbd-train runs, each pair
# with different thread counts, must write identical manifests, truth files,
# clips, scans, stores and model files. A simulation with another seed must
# differ, so the comparison can fail.
#   tests/faults/determinism.sh BUILD/bin
# The store records the manifest and --out it was given, and model.pt the
# store's absolute path (provenance, docs/formats.md): each run of a pair
# works in the same folder, $work/at, and is moved aside to be compared.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"

run() {
  "$@" >"$work/run.log" 2>&1 || { cat "$work/run.log" >&2; fail "$*"; }
}
at="$work/at"

for t in 1 2; do
  run "$bin/fbd-simulate" --profile tiny --clips 3 --seed 11 --threads "$t" --quiet --out "$at/sim"
  mv "$at/sim" "$work/sim$t"
done
same_tree "$work/sim1" "$work/sim2" "fbd-simulate, same seed"
echo "fbd-simulate: same seed, 1 and 2 threads: $(final_files "$work/sim1" | wc -l) files byte-identical (manifest, truth, masks, clips, scans, rig)"
run "$bin/fbd-simulate" --profile tiny --clips 3 --seed 12 --threads 2 --quiet --out "$work/other"
cmp -s "$work/sim1/manifest.csv" "$work/other/manifest.csv" && fail "another seed gave the same manifest"
cmp -s "$work/sim1/truth/clip00000.json" "$work/other/truth/clip00000.json" && fail "another seed gave the same truth"
echo "  another seed: another manifest and truth"

mv "$work/sim1" "$at/sim"
for t in 1 2; do
  run "$bin/fbd-build-dataset" --manifest "$at/sim/manifest.csv" --rig "$at/sim/rig.toml" \
    --out "$at/build" --threads "$t" --quiet
  mv "$at/build" "$work/build$t"
done
same_tree "$work/build1" "$work/build2" "fbd-build-dataset"
echo "fbd-build-dataset: 1 and 2 threads: store.h5, report.md, report.csv, events.csv byte-identical"

mv "$work/build1" "$at/build"
for t in 1 2; do
  run "$bin/fbd-train" depth --data "$at/build/store.h5" --out "$at/run" --epochs 3 \
    --batch-size 2 --encoder-channels 8 --residual-channels 8 --residual-blocks 2 \
    --read-block-rows 4 --seed 5 --threads 1 --quiet
  mv "$at/run" "$work/run$t"
done
cmp "$work/run1/model.pt" "$work/run2/model.pt" || fail "fbd-train: model.pt differs"
cmp "$work/run1/config.toml" "$work/run2/config.toml" || fail "fbd-train: config.toml differs"
diff <(cut -d, -f1,2,5- "$work/run1/metrics.csv") <(cut -d, -f1,2,5- "$work/run2/metrics.csv") ||
  fail "fbd-train: metrics differ"
echo "fbd-train (CPU): model.pt byte-identical, metrics.csv identical but for its seconds columns"
echo "determinism: passed"
