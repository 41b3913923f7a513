#!/usr/bin/env bash
# Installs what is missing, builds in Release and runs every test suite.
# Safe to re-run: the build folder (build/, ignored by git) is reused.
#   scripts/test.sh              every suite
#   scripts/test.sh --sanitize   the readers' and stages' suites under
#                                AddressSanitizer + UndefinedBehaviorSanitizer,
#                                in build-sanitize/ (docs/reliability.md)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sanitize=0
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    *) echo "usage: scripts/test.sh [--sanitize]" >&2; exit 2 ;;
  esac
done
bash "$root/scripts/install-deps.sh"
if [[ $sanitize == 1 ]]; then
  # The suites of the modules that read files and run the clip chain; the
  # networks' suites run LibTorch's kernels, which the sanitizers cannot see
  # into, for many minutes. Their sources are compiled one by one here
  # (unity off), which also proves each includes what it uses.
  suites="${FBD_SANITIZE_SUITES:-test_core test_io test_audio test_lidar test_vision test_clip}"
  build="${FBD_BUILD_DIR:-$root/build-sanitize}"
  FBD_BUILD_DIR="$build" FBD_BUILD_TARGETS="$suites" bash "$root/scripts/build.sh" \
    -DFBD_SANITIZE=ON -DFBD_BUILD_BENCHMARKS=OFF -DFBD_UNITY_BUILD=OFF
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:halt_on_error=1}"
  export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/tests/support/lsan.supp:print_suppressions=0}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  export OMP_WAIT_POLICY=PASSIVE
  failed=()
  for suite in $suites; do
    exe="$(find "$build/tests" -name "$suite" -type f -perm -u+x | head -n 1)"
    [[ -n "$exe" ]] || { echo "error: $suite was not built" >&2; exit 1; }
    echo "sanitize: $suite" >&2
    (cd "$(dirname "$exe")" && "$exe" --gtest_brief=1) || failed+=("$suite")
  done
  if ((${#failed[@]})); then
    echo "sanitize: failed: ${failed[*]}" >&2
    exit 1
  fi
  echo "sanitize: $suites passed under ASan + UBSan"
  exit 0
fi
build="${FBD_BUILD_DIR:-$root/build}"
mkdir -p "$build"
bash "$root/scripts/build.sh"
cd "$build"
ctest --output-on-failure -j "${FBD_JOBS:-$(nproc)}" --timeout 900
echo "test: results above; test logs in $build/Testing/Temporary"
