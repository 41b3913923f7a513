#!/usr/bin/env bash
# A disk that fills up and an output folder that turns read-only (issue 16,
# Faults). The outputs go to a small tmpfs mounted here (the tests run as
# root, as CI does); it is resized to fill up mid-run and remounted
# read-only. Each case must end with "error: <file>: <why>" and a non-zero
# exit, leave every file under a final name equal to an uninterrupted run's,
# and, once there is space again, a rerun must finish with the uninterrupted
# run's outputs byte for byte.
#   tests/faults/disk-full.sh BUILD/bin
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"
mnt="$work/mnt"
mkdir -p "$mnt"
mount -t tmpfs -o size=64m tmpfs "$mnt" ||
  fail "cannot mount a tmpfs (needs root, as in CI): the disk-full cases need one"
cleanup_hooks+=("umount -l '$mnt'")
resize() { mount -o "remount,size=$1" "$mnt"; }

# expect_failure NAME "WHAT" REGEX CMD...: CMD must exit non-zero with an
# "error: <file>: ..." line matching REGEX; WHAT describes the case in the
# bad-input inventory.
expect_failure() {
  local name="$1" what="$2" regex="$3" rc=0 log="$work/$1.log"
  shift 3
  "$@" >"$log" 2>&1 || rc=$?
  ((rc != 0 && rc < 128)) || { cat "$log" >&2; fail "$name: exited $rc"; }
  grep -Eq "^error: [^:]+: .*$regex" "$log" || { cat "$log" >&2; fail "$name: no 'error: <file>: ...$regex' line"; }
  grep -E "^error: .*$regex" "$log" | head -n 1 >"$work/first.log"
  inventory_row "${1##*/}" "$what" "$rc" "$work/first.log"
  echo "  $name: exit $rc, $(grep -Ec '^error: ' "$log") error line(s), e.g.: $(sed "s|$work/||g" "$work/first.log")"
}
run() { "$@" >"$work/run.log" 2>&1 || { cat "$work/run.log" >&2; fail "$*"; }; }
full='No space left on device'
readonly_fs='Read-only file system'

# ---- fbd-simulate ----
# One thread: the clips fill the disk in one order, so the first is complete.
sim=(--profile tiny --clips 3 --seed 3 --threads 1 --quiet --out "$mnt/sim")
run "$bin/fbd-simulate" "${sim[@]}"
mv "$mnt/sim" "$work/ref_sim"
echo "fbd-simulate (uninterrupted: $(du -sk "$work/ref_sim" | cut -f1) KiB)"
resize 900k
expect_failure simulate-full "the disk fills up mid-run" "$full" "$bin/fbd-simulate" "${sim[@]}"
# The manifest of a batch with failed clips lists the clips that were made.
complete_subset "$work/ref_sim" "$mnt/sim" '^manifest\.csv$'
if [[ -f "$mnt/sim/manifest.csv" ]]; then
  grep -vxFf "$work/ref_sim/manifest.csv" "$mnt/sim/manifest.csv" &&
    fail "simulate-full: manifest.csv has rows the uninterrupted run's has not"
  echo "  manifest.csv lists the $(($(wc -l <"$mnt/sim/manifest.csv") - 1)) clip(s) that were completed"
fi
compgen -G "$mnt/sim/clips/clip*.mov" >/dev/null ||
  fail "simulate-full: no clip was complete before the disk filled (resize the tmpfs)"
resize 64m
run "$bin/fbd-simulate" "${sim[@]}"
same_tree "$work/ref_sim" "$mnt/sim" "fbd-simulate after a full disk"
echo "  with space again: the rerun completes, byte for byte"
rm -rf "$mnt/sim"

# ---- fbd-build-dataset ----
build=(--manifest "$work/ref_sim/manifest.csv" --rig "$work/ref_sim/rig.toml" --out "$mnt/out"
  --keep-parts --threads 2 --quiet)
run "$bin/fbd-build-dataset" "${build[@]}"
mv "$mnt/out" "$work/ref_build"
echo "fbd-build-dataset (uninterrupted: $(du -sk "$work/ref_build" | cut -f1) KiB)"
resize 5m
expect_failure build-full "the disk fills up mid-run" "$full" "$bin/fbd-build-dataset" "${build[@]}"
complete_subset "$work/ref_build" "$mnt/out"
kept=$(find "$mnt/out/parts" -name 'clip*.h5' | wc -l)
((kept > 0)) || fail "build-full: no part was complete before the disk filled (resize the tmpfs)"
echo "  $kept complete part(s) kept"
# Read-only now: refused with the reason, nothing that was complete changes.
final_files "$mnt/out" >"$work/before.md5"
resize 64m
mount -o remount,ro "$mnt"
expect_failure build-readonly "a read-only output folder (resuming)" "$readonly_fs" "$bin/fbd-build-dataset" "${build[@]}"
diff "$work/before.md5" <(final_files "$mnt/out") || fail "build-readonly changed complete files"
mount -o remount,rw "$mnt"
run "$bin/fbd-build-dataset" "${build[@]}"
same_tree "$work/ref_build" "$mnt/out" "fbd-build-dataset after a full disk"
echo "  writable with space again: the rerun completes, byte for byte"
rm -rf "$mnt/out"

# Read-only mid-run: once the first part is complete, the folder is remounted
# read-only (retried while a file is open for writing: the kernel refuses then).
"$bin/fbd-build-dataset" "${build[@]}" >"$work/build-turns-readonly.log" 2>&1 &
pid=$!
for _ in $(seq 600); do
  compgen -G "$mnt/out/parts/clip*.h5" >/dev/null && break
  sleep 0.05
done
turned=0
for _ in $(seq 1000); do
  mount -o remount,ro "$mnt" 2>/dev/null && { turned=1; break; }
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.01
done
rc=0
wait "$pid" || rc=$?
((turned)) || fail "build-turns-readonly: the run ended before its folder could be made read-only"
((rc != 0)) || fail "build-turns-readonly: exited 0 on a read-only folder"
grep -Eq "^error: [^:]+: .*$readonly_fs" "$work/build-turns-readonly.log" ||
  { cat "$work/build-turns-readonly.log" >&2; fail "build-turns-readonly: no 'error: <file>: ...$readonly_fs' line"; }
grep -E "^error: .*$readonly_fs" "$work/build-turns-readonly.log" | head -n 1 >"$work/first.log"
inventory_row fbd-build-dataset "the output folder turns read-only mid-run" "$rc" "$work/first.log"
echo "  build-turns-readonly: exit $rc, e.g.: $(sed "s|$work/||g" "$work/first.log")"
complete_subset "$work/ref_build" "$mnt/out"
mount -o remount,rw "$mnt"
run "$bin/fbd-build-dataset" "${build[@]}"
same_tree "$work/ref_build" "$mnt/out" "fbd-build-dataset after its folder turned read-only"
echo "  writable again: the rerun completes, byte for byte"
rm -rf "$mnt/out"

# ---- fbd-train ----
train=(depth --data "$work/ref_build/store.h5" --out "$mnt/run" --epochs 3 --batch-size 2
  --encoder-channels 8 --residual-channels 8 --residual-blocks 2 --read-block-rows 4
  --threads 1 --quiet)
run "$bin/fbd-train" "${train[@]}"
mv "$mnt/run" "$work/ref_run"
resize 100k
echo "fbd-train"
expect_failure train-full "the disk fills up mid-run" "$full" "$bin/fbd-train" "${train[@]}"
resize 64m
run "$bin/fbd-train" "${train[@]}"
cmp "$work/ref_run/model.pt" "$mnt/run/model.pt" || fail "fbd-train after a full disk: model.pt differs"
diff <(cut -d, -f1,2,5- "$work/ref_run/metrics.csv") <(cut -d, -f1,2,5- "$mnt/run/metrics.csv") ||
  fail "fbd-train after a full disk: metrics differ"
echo "  with space again: the rerun completes with the same model.pt bytes"
[[ -n "${FBD_INVENTORY:-}" ]] || cat "$work/inventory.md"
echo "disk-full: passed"
