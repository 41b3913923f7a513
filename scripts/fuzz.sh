#!/usr/bin/env bash
# Builds the readers' libFuzzer harnesses (tests/fuzz, clang, ASan + UBSan) in
# build-fuzz/ and runs each one after the other for SECONDS, seeded by corpora
# our own writers make; prints and writes a summary table
# (build-fuzz/fuzz-summary.md) and exits 1 on any finding (crash, sanitizer
# report, leak, timeout, out-of-memory). docs/reliability.md, "Fuzzing".
#   scripts/fuzz.sh [SECONDS] [HARNESS...]   SECONDS per harness (default 600)
#   scripts/fuzz.sh --ci                     CI's short pass: a fixed number of
#                                            runs per harness (about 15 s each)
#                                            from a fixed seed, so CI's result
#                                            does not hang on the machine's speed
# The corpus each harness grows is kept in build-fuzz/fuzz-corpus/<harness> and
# reused by the next run; findings land in build-fuzz/fuzz-findings/<harness>.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_FUZZ_BUILD_DIR:-$root/build-fuzz}"
seconds=600
ci=0
harnesses=()
for arg in "$@"; do
  case "$arg" in
    --ci) seconds=180 ci=1 ;;
    '' | *[!0-9]*) harnesses+=("$arg") ;;
    *) seconds="$arg" ;;
  esac
done
all=(media audio_file lvx point_cloud manifest overrides rig config truth h5_store model_file)
((${#harnesses[@]})) || harnesses=("${all[@]}")
for h in "${harnesses[@]}"; do
  [[ " ${all[*]} " == *" $h "* ]] || { echo "usage: scripts/fuzz.sh [--ci] [SECONDS] [HARNESS...] (harnesses: ${all[*]})" >&2; exit 2; }
done

bash "$root/scripts/install-deps.sh"
mkdir -p "$build"
export CCACHE_BASEDIR="$root"
log="$build/configure.log"
if ! CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DFBD_FUZZ=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFBD_UNITY_BUILD=OFF >"$log" 2>&1; then
  cat "$log" >&2
  echo "error: CMake configure of the fuzzing build failed (log: $log)" >&2
  exit 1
fi
targets=(--target fuzz_seeds)
for h in "${harnesses[@]}"; do targets+=(--target "fuzz_$h"); done
cmake --build "$build" -j "${FBD_JOBS:-$(nproc)}" "${targets[@]}"

# A request past ASan's 1 TB limit returns null, as malloc does outside ASan
# (libhdf5 asks for garbage sizes from a damaged cache entry and checks for
# null); anything over 1 GB is still a finding through -malloc_limit_mb.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
seeds="$build/fuzz-seeds"
ASAN_OPTIONS=detect_leaks=0 "$build/fuzz/fuzz_seeds" "$seeds" "$root"
# LibTorch's archives come from LibTorch's own writer (Debian's python3-torch).
if [[ " ${harnesses[*]} " == *" model_file "* ]]; then
  /usr/bin/python3 "$root/tests/fuzz/model_seeds.py" "$seeds/model_file"
fi

# Inputs a little larger than the seeds; a reader should need well under a
# second and a few hundred MB for any of them. The timeout is wall time, and
# at nice 19 on a busy machine an ordinary input can wait seconds for a core.
max_len() {
  case "$1" in
    media | h5_store | model_file) echo 65536 ;;
    lvx | point_cloud) echo 32768 ;;
    *) echo 8192 ;;
  esac
}
# CI's runs per harness: about 15 s at each one's rate on a 2-core machine.
ci_runs() {
  case "$1" in
    media | h5_store) echo 4000 ;;
    model_file) echo 2000 ;;
    rig | config) echo 10000 ;;
    *) echo 40000 ;;
  esac
}
dict() {
  case "$1" in
    media) echo media ;;
    lvx) echo lvx ;;
    point_cloud) echo point_cloud ;;
    manifest | overrides) echo csv ;;
    rig | config) echo toml ;;
    truth) echo truth ;;
  esac
}

summary="$build/fuzz-summary.md"
{
  echo "scripts/fuzz.sh $( ((ci)) && echo "--ci" || echo "$seconds"), $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores; seconds: as run (a finding ends a harness early)"
  echo
  echo "| harness | seconds | executions | exec/s | cov | ft | corpus (files/bytes) | result |"
  echo "|---|---|---|---|---|---|---|---|"
} >"$summary"
failed=()
for h in "${harnesses[@]}"; do
  corpus="$build/fuzz-corpus/$h"
  findings="$build/fuzz-findings/$h"
  mkdir -p "$corpus" "$findings"
  args=(-max_total_time="$seconds" -max_len="$(max_len "$h")" -timeout=30 -rss_limit_mb=2048
        -malloc_limit_mb=1024 -print_final_stats=1 -artifact_prefix="$findings/")
  d="$(dict "$h")"
  [[ -n "$d" ]] && args+=(-dict="$root/tests/fuzz/$d.dict")
  # CI's pass mutates from a fixed random seed for a fixed number of runs, so
  # a red run is replayed exactly; the time limit above is then only a guard.
  ((ci)) && args+=(-seed=1 -runs="$(ci_runs "$h")")
  if ((ci)); then echo "fuzz: $h for $(ci_runs "$h") runs" >&2; else echo "fuzz: $h for ${seconds}s" >&2; fi
  out="$build/fuzz-$h.log"
  rc=0
  start=$(date +%s)
  # The readers write their input to a temporary file; keep it per harness.
  (cd "$build" && nice -n 19 "$build/fuzz/fuzz_$h" "${args[@]}" "$corpus" "$seeds/$h") >"$out" 2>&1 || rc=$?
  elapsed=$(($(date +%s) - start))
  last="$(grep -E '^#[0-9]+' "$out" | tail -n 1 || true)"
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$out" | tail -n 1)"
  [[ -n "$execs" ]] || execs="$(sed -E 's/^#([0-9]+).*/\1/' <<<"$last")"
  rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$out" | tail -n 1)"
  cov="$(sed -nE 's/.* cov: ([0-9]+).*/\1/p' <<<"$last")"
  ft="$(sed -nE 's/.* ft: ([0-9]+).*/\1/p' <<<"$last")"
  files="$(find "$corpus" -type f | wc -l)"
  bytes="$(find "$corpus" -type f -printf '%s\n' | awk '{s += $1} END {print s + 0}')"
  if ((rc == 0)); then
    result="ok"
  else
    artifact="$(grep -o "Test unit written to .*" "$out" | tail -n 1 | sed 's/Test unit written to //')"
    kind="$(grep -m 1 -oE 'ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer): [a-zA-Z-]+|runtime error: .{0,60}|fuzz: finding: .{0,60}' "$out" || echo "exit $rc")"
    result="FINDING ($kind) ${artifact#"$build/"}; log ${out#"$build/"}"
    failed+=("$h")
  fi
  echo "| $h | $elapsed | ${execs:-?} | ${rate:-?} | ${cov:-?} | ${ft:-?} | $files/$bytes | $result |" >>"$summary"
done
cat "$summary"
echo "fuzz: summary in $summary, logs in $build/fuzz-<harness>.log" >&2
if ((${#failed[@]})); then
  echo "fuzz: findings in: ${failed[*]} (inputs under $build/fuzz-findings)" >&2
  exit 1
fi
