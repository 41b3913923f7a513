#!/usr/bin/env bash
# Out-of-range settings and bad files, command by command (issue 16): each
# case must exit with the expected code and an "error: <what>: <why>" line
# naming the option or file, without a crash, and must not have started the
# work (its output folder or file does not appear). Prints the cases as the
# rows of docs/reliability.md's bad-input inventory (tests/faults/inventory.sh).
#   tests/faults/bad-input.sh BUILD/bin
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"
cases=0

# refused COMMAND "BAD INPUT" EXIT REGEX OUTPUT -- CMD...: OUTPUT (a path) must
# not exist afterwards ("-" when the case writes nowhere).
refused() {
  local label="$1" what="$2" want="$3" regex="$4" out="$5" rc=0 log="$work/case.log"
  shift 6
  rm -rf "$work/out"
  # A case that is wrongly accepted would run a whole job: cut it short.
  timeout -s KILL 120 "$@" >"$log" 2>&1 || rc=$?
  ((rc == want)) || { cat "$log" >&2; fail "$label $what: exit $rc, expected $want"; }
  grep -Eq "^error: .*$regex" "$log" || { cat "$log" >&2; fail "$label $what: no 'error: ...$regex' line"; }
  grep -q '^error: internal' "$log" && { cat "$log" >&2; fail "$label $what: an internal error"; }
  [[ "$out" == - || ! -e "$out" ]] || fail "$label $what: wrote $out before refusing"
  inventory_row "$label" "$what" "$rc" "$log"
  cases=$((cases + 1))
}

# Fixtures: a three-clip day, its store, a clip, and files that are not what they claim.
"$bin/fbd-simulate" --profile tiny --clips 3 --seed 7 --threads 2 --quiet --out "$work/day" >"$work/fixture.log" 2>&1 ||
  { cat "$work/fixture.log" >&2; fail "fixture: fbd-simulate"; }
"$bin/fbd-build-dataset" --manifest "$work/day/manifest.csv" --rig "$work/day/rig.toml" \
  --out "$work/built" --threads 2 --quiet >"$work/fixture.log" 2>&1 ||
  { cat "$work/fixture.log" >&2; fail "fixture: fbd-build-dataset"; }
clip="$work/day/clips/clip00000.mov"
store="$work/built/store.h5"
echo "not a store" >"$work/text.h5"
echo "clip_id,video" >"$work/empty.csv"
echo "not = [valid" >"$work/broken.toml"
printf 'seed = 5\nclipz = 3\n' >"$work/typo.toml"
head -c 2000 "$clip" >"$work/truncated.mov"
mkdir -p "$work/no_models"
# HDF5 1.8's format (h5py's default), and a TorchScript file with one weight damaged.
/usr/bin/python3 - "$work/old.h5" "$work/damaged.pt" <<'PY'
import struct, sys, zipfile
import h5py, torch
with h5py.File(sys.argv[1], "w", libver="earliest") as f:
    f.attrs["format"] = "fbd-store"
torch.jit.save(torch.jit.script(torch.nn.Linear(4, 3)), sys.argv[2])
entry = [i for i in zipfile.ZipFile(sys.argv[2]).infolist() if i.filename.endswith("data/0")][0]
b = bytearray(open(sys.argv[2], "rb").read())
n, e = struct.unpack("<HH", b[entry.header_offset + 26:entry.header_offset + 30])
b[entry.header_offset + 30 + n + e + 1] ^= 0x40
open(sys.argv[2], "wb").write(b)
PY
o="$work/out"
S="$bin/fbd-simulate" B="$bin/fbd-build-dataset" T="$bin/fbd-train" M="$bin/fbd-measure" E="$bin/fbd-eval"

# ---- fbd-simulate ----
refused fbd-simulate "--clips 0" 2 'clips: must be at least 1' "$o" -- $S --out "$o" --clips 0
refused fbd-simulate "--clips -3" 2 'clips: must be at least 1' "$o" -- $S --out "$o" --clips -3
refused fbd-simulate "--clips abc" 2 'Could not convert' "$o" -- $S --out "$o" --clips abc
refused fbd-simulate "--fps 0" 2 'fps: must be positive' "$o" -- $S --out "$o" --fps 0
refused fbd-simulate "--fps-mix 30,-60" 2 'fps-mix' "$o" -- $S --out "$o" --fps-mix 30,-60
refused fbd-simulate "--duration-s -1" 2 'duration-s: must be positive' "$o" -- $S --out "$o" --duration-s -1
refused fbd-simulate "--width 63" 2 'even and at least 64x64' "$o" -- $S --out "$o" --width 63
refused fbd-simulate "--seed -1" 2 'seed: must not be negative' "$o" -- $S --out "$o" --seed -1
refused fbd-simulate "--profile huge" 2 'unknown profile' "$o" -- $S --out "$o" --profile huge
refused fbd-simulate "--snr-db-min 30 --snr-db-max 10" 2 'exceeds snr-db-max' "$o" -- $S --out "$o" --snr-db-min 30 --snr-db-max 10
refused fbd-simulate "--distance-max-m 80" 2 '65 m' "$o" -- $S --out "$o" --distance-max-m 80
refused fbd-simulate "--container avi" 2 'must be mov or mp4' "$o" -- $S --out "$o" --container avi
refused fbd-simulate "--threads -1" 2 'threads: must not be negative' "$o" -- $S --out "$o" --threads -1
refused fbd-simulate "an unknown option" 2 'not expected: --frobnicate' "$o" -- $S --out "$o" --frobnicate
refused fbd-simulate "no --out" 2 '--out is required' - -- $S
refused fbd-simulate "--config missing.toml" 2 'not readable' "$o" -- $S --out "$o" --config "$work/missing.toml"
refused fbd-simulate "--config with an unknown key" 2 'clipz' "$o" -- $S --out "$o" --config "$work/typo.toml"
refused fbd-simulate "--out is a file" 2 'not a folder' - -- $S --out "$work/text.h5"
refused fbd-simulate "--out into a dataset of other settings" 2 'other settings' - -- $S --out "$work/day" --profile tiny --clips 3 --seed 6

# ---- fbd-build-dataset ----
b=(--manifest "$work/day/manifest.csv" --rig "$work/day/rig.toml" --out "$o")
refused fbd-build-dataset "--train-share 1.5" 2 'train-share: must lie in' "$o" -- $B "${b[@]}" --train-share 1.5
refused fbd-build-dataset "--fps-variants 0" 2 'fps-variants' "$o" -- $B "${b[@]}" --fps-variants 0
refused fbd-build-dataset "--fps-variants above the clips' rate" 2 'fps-variants: 960 fps is above the frame rate of 3 clips' "$o" -- $B "${b[@]}" --fps-variants 960,30
refused fbd-build-dataset "--shard 2/2" 2 'shard must be i/N' "$o" -- $B "${b[@]}" --shard 2/2
refused fbd-build-dataset "--shard 0/0" 2 'shard must be i/N' "$o" -- $B "${b[@]}" --shard 0/0
refused fbd-build-dataset "--crop-size 30" 2 'crop-size' "$o" -- $B "${b[@]}" --crop-size 30
refused fbd-build-dataset "--audio-rate-hz 100" 2 'audio-rate-hz' "$o" -- $B "${b[@]}" --audio-rate-hz 100
refused fbd-build-dataset "--pairs-per-sequence 0" 2 'pairs-per-sequence' "$o" -- $B "${b[@]}" --pairs-per-sequence 0
refused fbd-build-dataset "--window-before-s -1" 2 'windows must be positive' "$o" -- $B "${b[@]}" --window-before-s -1
refused fbd-build-dataset "--seed -1" 2 'seed: must not be negative' "$o" -- $B "${b[@]}" --seed -1
refused fbd-build-dataset "a missing manifest" 2 'no such file' "$o" -- $B --manifest "$work/missing.csv" --out "$o"
refused fbd-build-dataset "a manifest without clips" 2 'lists no clips' "$o" -- $B --manifest "$work/empty.csv" --out "$o"
refused fbd-build-dataset "a missing --rig" 2 'no such file' "$o" -- $B "${b[@]/$work\/day\/rig.toml/$work/missing.toml}"
refused fbd-build-dataset "a broken --rig" 2 'broken.toml' "$o" -- $B --manifest "$work/day/manifest.csv" --rig "$work/broken.toml" --out "$o"
refused fbd-build-dataset "a missing --labels" 2 'no such file' "$o" -- $B "${b[@]}" --labels "$work/missing.csv"
refused fbd-build-dataset "merge with no part built" 2 'no complete part file' "$o" -- $B merge "${b[@]}"

# ---- fbd-train ----
t=(depth --data "$store" --out "$o" --quiet)
refused fbd-train "--batch-size 0" 2 'batch-size: must be at least 1' "$o" -- $T "${t[@]}" --batch-size 0
refused fbd-train "--learning-rate -0.1" 2 'learning-rate: must be positive' "$o" -- $T "${t[@]}" --learning-rate -0.1
refused fbd-train "--epochs 0" 2 'epochs: must be at least 1' "$o" -- $T "${t[@]}" --epochs 0
refused fbd-train "--val-share 1" 2 'val-share' "$o" -- $T "${t[@]}" --val-share 1
refused fbd-train "--device tpu" 2 'device' "$o" -- $T "${t[@]}" --device tpu
refused fbd-train "--rank 2 of --world-size 2" 2 'rank' "$o" -- $T "${t[@]}" --world-size 2 --rank 2
refused fbd-train "--lr-factor 0" 2 'lr-factor' "$o" -- $T "${t[@]}" --lr-factor 0
refused fbd-train "--samples-per-epoch -5" 2 'samples-per-epoch' "$o" -- $T "${t[@]}" --samples-per-epoch -5
refused fbd-train "--seed -1" 2 'seed: must not be negative' "$o" -- $T "${t[@]}" --seed -1
refused fbd-train "an unknown task" 2 'sonar not in' "$o" -- $T sonar --data "$store" --out "$o"
refused fbd-train "a batch larger than the store" 2 'fewer than one batch' "$o/checkpoint.pt" -- $T "${t[@]}" --batch-size 1000
refused fbd-train "a missing --data" 2 'no such store' "$o" -- $T depth --data "$work/missing.h5" --out "$o"
refused fbd-train "--data in HDF5 1.8's format" 2 'without metadata checksums' "$o" -- $T depth --data "$work/old.h5" --out "$o"
refused fbd-train "--init with a damaged weight" 2 "entry '.*data/0' does not match its checksum" "$o" -- $T monodepth --data "$store" --out "$o" --init "$work/damaged.pt"
refused fbd-train "--data not HDF5" 2 'not a readable HDF5 store' "$o" -- $T depth --data "$work/text.h5" --out "$o"

# ---- fbd-measure ----
j="$work/out/m.json"
refused fbd-measure "--window 100:101 (after the clip)" 2 'outside the clip' "$j" -- $M "$clip" --window 100:101 --json "$j"
refused fbd-measure "--window -3:-1 (before the clip)" 2 'outside the clip' "$j" -- $M "$clip" --window -3:-1 --json "$j"
refused fbd-measure "--window 5:1" 2 'ends before it starts' "$j" -- $M "$clip" --window 5:1 --json "$j"
refused fbd-measure "--window abc" 2 'is not START:END' "$j" -- $M "$clip" --window abc --json "$j"
refused fbd-measure "--fps 480 (a 240 fps clip)" 2 'no faster rate' "$j" -- $M "$clip" --fps 480 --json "$j"
refused fbd-measure "--scene-model with a damaged weight" 2 'does not match its checksum' "$j" -- $M "$clip" --scene-depth "$work/scene.png" --scene-model "$work/damaged.pt" --json "$j"
refused fbd-measure "--fps 0" 2 'rates must be positive' "$j" -- $M "$clip" --fps 0 --json "$j"
refused fbd-measure "--max-distance-m -1" 2 'max-distance-m' "$j" -- $M "$clip" --max-distance-m -1 --json "$j"
refused fbd-measure "--max-impacts 0" 2 'max-impacts' "$j" -- $M "$clip" --max-impacts 0 --json "$j"
refused fbd-measure "--temperature-c 500" 2 'temperature-c' "$j" -- $M "$clip" --temperature-c 500 --json "$j"
refused fbd-measure "--pair-threshold 2" 2 'pair-threshold' "$j" -- $M "$clip" --pair-threshold 2 --json "$j"
refused fbd-measure "--method sonar" 2 'is not auto, physics or learned' "$j" -- $M "$clip" --method sonar --json "$j"
refused fbd-measure "--event bolt" 2 'is not auto, impact or flash' "$j" -- $M "$clip" --event bolt --json "$j"
refused fbd-measure "--method learned without --models" 2 'needs --models' "$j" -- $M "$clip" --method learned --json "$j"
refused fbd-measure "--models without models" 2 'models' "$j" -- $M "$clip" --models "$work/no_models" --json "$j"
refused fbd-measure "no clip" 2 'give the recording' - -- $M
refused fbd-measure "a missing clip" 2 'no such file' "$j" -- $M "$work/missing.mov" --json "$j"
refused fbd-measure "a folder as the clip" 2 'is a folder' "$j" -- $M "$work/day" --json "$j"
refused fbd-measure "a text file as the clip" 2 'not a readable media file' "$j" -- $M "$work/text.h5" --json "$j"
refused fbd-measure "a truncated clip" 2 'truncated.mov' "$j" -- $M "$work/truncated.mov" --json "$j"
refused fbd-measure "a missing --rig" 2 'no such file' "$j" -- $M "$clip" --rig "$work/missing.toml" --json "$j"
refused fbd-measure "calibrate --known-distance-m -5" 2 'known-distance-m' - -- $M calibrate --known-distance-m -5 --rig "$work/r.toml" "$clip"

# ---- fbd-eval ----
x="$(dirname "${BASH_SOURCE[0]}")/../../experiments/distance.toml"
e=(--data "$store" --models "$work/no_models" --experiment "$x" --out "$o")
refused fbd-eval "--max-clips -1" 2 'max-clips' "$o" -- $E "${e[@]}" --max-clips -1
refused fbd-eval "--max-distance-m -5" 2 'max-distance-m' "$o" -- $E "${e[@]}" --max-distance-m -5
refused fbd-eval "--pair-threshold 3" 2 'pair-threshold' "$o" -- $E "${e[@]}" --pair-threshold 3
refused fbd-eval "a missing experiment file" 2 'no such file' "$o" -- $E "${e[@]/$x/$work/missing.toml}"
refused fbd-eval "a missing --data" 2 'no such store' "$o" -- $E "${e[@]/$store/$work/missing.h5}"

if [[ -z "${FBD_INVENTORY:-}" ]]; then
  echo "| command | bad input | what the user sees | exit |"
  echo "|---|---|---|---|"
  cat "$work/inventory.md"
fi
echo "bad-input: $cases cases passed" >&2
