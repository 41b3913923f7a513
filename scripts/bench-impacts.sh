#!/usr/bin/env bash
# Impact-sound detection of the clip chain's first stage on a simulated
# dataset, as recorded and with wind or mains hum added by the ffmpeg
# command line (a generator other than ours): clips whose impact is not
# found and false onsets per clip, with the 200 Hz high-pass fixed and with
# the cutoff chosen from each recording's quiet part (the default), each with
# the onset detector's climb rule on and off; and the defaults without the
# onsets found in one octave band alone.
#   scripts/bench-impacts.sh [DATASET=data/quickstart] [CLIPS=all]
# Also runs on 40 clips of tests/independent/make_clips.py (seed 7).
# Writes results/impacts/: summary.md and, per variant, onsets.csv (per clip)
# and candidates.csv (per onset).
set -euo pipefail
cd "$(dirname "$0")/.."
data="${1:-data/quickstart}"
clips="${2:-0}"
build="${FBD_BUILD_DIR:-build}"
tool="$build/tests/bench/impact_onsets_accuracy"
out=results/impacts
[[ -x "$tool" ]] || { echo "error: $tool not built (run scripts/build.sh first)" >&2; exit 2; }
[[ -f "$data/manifest.csv" ]] || { echo "error: $data/manifest.csv: no dataset (run scripts/quickstart.sh or fbd-simulate)" >&2; exit 2; }
command -v ffmpeg >/dev/null || { echo "error: ffmpeg: not installed (scripts/install-deps.sh)" >&2; exit 2; }
mkdir -p "$out"
work="$(mktemp -d)"
[[ -n "${FBD_KEEP_WORK:-}" ]] && echo "work: $work" || trap 'rm -rf "$work"' EXIT

# The dataset as it is (first CLIPS clips when given).
mkdir -p "$work/clean"
if [[ "$clips" -gt 0 ]]; then head -n $((clips + 1)) "$data/manifest.csv"; else cat "$data/manifest.csv"; fi \
  > "$work/clean/manifest.csv"
ln -s "$(realpath "$data/truth")" "$work/clean/truth"
ln -s "$(realpath "$data/clips")" "$work/clean/clips"

# Wind: brown noise below 150 Hz with 2 s gusts (RMS about 0.02 of full
# scale, several times the clips' own background); hum: 50 Hz and its first
# two harmonics at 0.01.
declare -A noise=(
  [wind]="anoisesrc=color=brown:amplitude=0.2:r=48000:seed=1,lowpass=f=150,volume='0.6+0.4*sin(2*PI*0.5*t)':eval=frame"
  [hum]="aevalsrc=exprs='0.006*sin(2*PI*50*t)+0.003*sin(2*PI*100*t)+0.002*sin(2*PI*150*t)':s=48000"
)
for variant in wind hum; do
  mkdir -p "$work/$variant/clips"
  cp "$work/clean/manifest.csv" "$work/$variant/manifest.csv"
  ln -s "$(realpath "$data/truth")" "$work/$variant/truth"
  /usr/bin/python3 - "$work/clean/manifest.csv" > "$work/$variant/videos.txt" <<'PY'
import csv, sys
for row in csv.DictReader(open(sys.argv[1])):
    print(row["video"])
PY
  while read -r video; do
    ffmpeg -nostdin -v error -y -i "$data/$video" -f lavfi -i "${noise[$variant]}" \
      -filter_complex "[0:a][1:a]amix=inputs=2:duration=first:normalize=0[a]" \
      -map 0:v -map "[a]" -c:v copy -c:a aac -b:a 192k "$work/$variant/$video"
  done < "$work/$variant/videos.txt"
done

# Clips from the independent generator (its own sounds and room tone, no
# distractor sounds): the same measures on audio our simulator did not make.
/usr/bin/python3 tests/independent/make_clips.py --out "$work/independent" --clips 40 --seed 7 --quiet

{
  echo "# Impact sounds found by the clip chain (simulated clips: $data)"
  echo
  echo "Made by \`scripts/bench-impacts.sh\`. A clip's impact is found when an onset lies"
  echo "within 20 ms of an audible arrival of its main object; a false onset lies near no"
  echo "audible arrival and no distractor sound."
  echo
  echo "The high-pass is fixed at 200 Hz or chosen from the recording's quiet part (auto, the"
  echo "default); the climb rule (a sound climbing out of the background to 15 dB above it"
  echo "within 25 ms) is on (15) or off (0); the onsets found in one octave band alone"
  echo "(audio/band_onsets.h, the default) are added (on) or not (off)."
  echo
  echo "| audio | high-pass | climb | bands | result |"
  echo "|---|---|---|---|---|"
  for variant in clean wind hum independent; do
    for hp in 200 auto; do
      for climb in 0 15; do
        line=$("$tool" "$work/$variant" "$out/$variant-$hp-climb$climb" "highpass=$hp" "climb_db=$climb")
        echo "| $variant | $hp | $climb | on | $line |"
      done
    done
    # The defaults without the octave-band onsets: what the bands add.
    line=$("$tool" "$work/$variant" "$out/$variant-auto-climb15-nobands" highpass=auto climb_db=15 bands=0)
    echo "| $variant | auto | 15 | off | $line |"
  done
} > "$out/summary.md"
cat "$out/summary.md"
