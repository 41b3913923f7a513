#!/usr/bin/env bash
# SIGKILL at random points, then rerun (issue 16, Faults): fbd-simulate,
# fbd-build-dataset (a whole build, a --shard run and the merge) and
# fbd-train are each killed several times; after each kill every file under a
# final name must equal the uninterrupted run's, and the rerun that finishes
# must give the uninterrupted run's outputs byte for byte (training: the same
# model.pt bytes and metrics, the seconds columns aside).
#   tests/faults/kill-resume.sh BUILD/bin
# FBD_FAULT_SEED picks the kill points (printed); FBD_FAULT_KILLS how many per command.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"
seed="${FBD_FAULT_SEED:-16}"
kills="${FBD_FAULT_KILLS:-3}"
RANDOM=$seed
echo "kill-resume: seed $seed, $kills kills per command (FBD_FAULT_SEED=$seed reproduces the delays)"

# timed VAR CMD...: runs CMD to success, its wall time (ms) in VAR.
timed() {
  local var="$1" t0
  shift
  t0=$(now_ms)
  "$@" >"$work/timed.log" 2>&1 || { cat "$work/timed.log" >&2; fail "$*"; }
  printf -v "$var" '%d' $(($(now_ms) - t0))
}

# killed NAME SPAN_MS CMD...: starts CMD and SIGKILLs it after a random delay
# in [50, SPAN_MS) ms; a run that finishes first must have succeeded.
killed() {
  local name="$1" span="$2" delay pid rc
  shift 2
  delay=$((50 + (RANDOM * 32768 + RANDOM) % (span > 100 ? span - 50 : 50)))
  "$@" >"$work/$name.log" 2>&1 &
  pid=$!
  sleep "$((delay / 1000)).$(printf '%03d' $((delay % 1000)))"
  kill -KILL "$pid" 2>/dev/null || true
  rc=0
  { wait "$pid"; } 2>/dev/null || rc=$?  # quiet: bash would report the kill
  case $rc in
    137) echo "  $name: SIGKILL after $delay ms" ;;
    0) echo "  $name: finished before its kill at $delay ms" ;;
    *) cat "$work/$name.log" >&2; fail "$name exited $rc" ;;
  esac
}

sim=(--profile tiny --clips 3 --seed 7 --threads 2 --quiet)

# ---- fbd-simulate ----
timed t_sim "$bin/fbd-simulate" "${sim[@]}" --out "$work/sim"
mv "$work/sim" "$work/ref_sim"
echo "fbd-simulate: uninterrupted run $t_sim ms"
for i in $(seq "$kills"); do
  killed "simulate-$i" "$t_sim" "$bin/fbd-simulate" "${sim[@]}" --out "$work/sim"
  [[ -d "$work/sim" ]] && complete_subset "$work/ref_sim" "$work/sim"
done
echo "  $(temporaries "$work/sim") temporaries left by the killed runs"
"$bin/fbd-simulate" "${sim[@]}" --out "$work/sim" >"$work/sim.log" 2>&1 || fail "simulate rerun"
same_tree "$work/ref_sim" "$work/sim" "fbd-simulate after kills"
echo "  rerun: the same files, byte for byte"

# ---- fbd-build-dataset: whole, then shards and merge ----
# Every build writes to the same --out and reads the same manifest path: the
# store records both in its settings.
build=(--manifest "$work/ref_sim/manifest.csv" --rig "$work/ref_sim/rig.toml" --out "$work/out"
  --keep-parts --threads 2 --quiet)
timed t_build "$bin/fbd-build-dataset" "${build[@]}"
mv "$work/out" "$work/ref_build"
echo "fbd-build-dataset: uninterrupted run $t_build ms"
for i in $(seq "$kills"); do
  killed "build-$i" "$t_build" "$bin/fbd-build-dataset" "${build[@]}"
  [[ -d "$work/out" ]] && complete_subset "$work/ref_build" "$work/out"
done
echo "  $(temporaries "$work/out") temporaries left by the killed runs"
"$bin/fbd-build-dataset" "${build[@]}" >"$work/build.log" 2>&1 || fail "build rerun"
same_tree "$work/ref_build" "$work/out" "fbd-build-dataset after kills"
echo "  rerun: the same store, parts and reports, byte for byte"

rm -rf "$work/out"
shard_kills=$(((kills + 1) / 2))
for shard in 0/2 1/2; do
  for i in $(seq "$shard_kills"); do
    killed "shard-${shard%/*}-$i" $((t_build / 2)) "$bin/fbd-build-dataset" "${build[@]}" --shard "$shard"
    complete_subset "$work/ref_build" "$work/out"
  done
  "$bin/fbd-build-dataset" "${build[@]}" --shard "$shard" >"$work/shard.log" 2>&1 || fail "shard $shard rerun"
done
[[ -e "$work/out/store.h5" ]] && fail "a --shard run wrote store.h5"
for i in $(seq "$shard_kills"); do
  killed "merge-$i" $((t_build / 3)) "$bin/fbd-build-dataset" merge "${build[@]}"
  complete_subset "$work/ref_build" "$work/out"
done
"$bin/fbd-build-dataset" merge "${build[@]}" >"$work/merge.log" 2>&1 || fail "merge rerun"
same_tree "$work/ref_build" "$work/out" "shards and merge after kills"
echo "  shards and merge: the whole build's store, byte for byte"

# ---- fbd-train ----
# Batches of one: three tiny clips give a handful of depth rows, and how many
# land in training moves with the video stage; what is tested is the resume.
train=(depth --data "$work/ref_build/store.h5" --out "$work/run" --epochs 12 --batch-size 1
  --encoder-channels 8 --residual-channels 8 --residual-blocks 2 --read-block-rows 4
  --patience 0 --threads 1 --quiet)
# metrics.csv without its two timing columns (seconds, val_seconds).
metrics() { cut -d, -f1,2,5- "$1"; }
timed t_train "$bin/fbd-train" "${train[@]}"
mv "$work/run" "$work/ref_run"
echo "fbd-train: uninterrupted run $t_train ms"
for i in $(seq "$kills"); do
  killed "train-$i" "$t_train" "$bin/fbd-train" "${train[@]}"
  [[ -d "$work/run" ]] || continue
  complete_subset "$work/ref_run" "$work/run" '^(checkpoint|model)\.pt$|^metrics\.csv$'
  if [[ -f "$work/run/metrics.csv" ]]; then
    n=$(wc -l <"$work/run/metrics.csv")
    diff <(metrics "$work/run/metrics.csv") <(metrics "$work/ref_run/metrics.csv" | head -n "$n") >/dev/null ||
      fail "metrics.csv after kill $i is not the start of the uninterrupted run's"
  fi
done
"$bin/fbd-train" "${train[@]}" >"$work/train.log" 2>&1 || { cat "$work/train.log" >&2; fail "train rerun"; }
cmp "$work/ref_run/model.pt" "$work/run/model.pt" || fail "model.pt after kills differs from the uninterrupted run's"
cmp "$work/ref_run/config.toml" "$work/run/config.toml" || fail "config.toml differs"
diff <(metrics "$work/ref_run/metrics.csv") <(metrics "$work/run/metrics.csv") ||
  fail "metrics.csv after kills differs from the uninterrupted run's"
echo "  rerun: the same model.pt bytes and metrics"
echo "kill-resume: passed"
