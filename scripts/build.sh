#!/usr/bin/env bash
# Configures and builds the workbench in Release into build/ (ignored by git).
# Extra arguments go to CMake's configure step, e.g. -DCMAKE_PREFIX_PATH=/opt/libtorch.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_BUILD_DIR:-$root/build}"
jobs="${FBD_JOBS:-$(nproc)}"
mkdir -p "$build"
# ccache keys on paths relative to the checkout, so clean clones (CI) hit the cache.
export CCACHE_BASEDIR="$root"
# A precompiled LibTorch header (-DFBD_UNITY_BUILD=OFF) is about 570 MB, and
# ccache hashes it for every source that uses it (3 s each) unless it may
# remember the hash.
export CCACHE_INODECACHE="${CCACHE_INODECACHE:-true}"
# Ninja where it is installed (install-deps.sh installs it): it schedules the
# whole build at once, where Make waits on each folder's targets. A build
# folder keeps the generator it was first configured with.
generator=()
if [ ! -f "$build/CMakeCache.txt" ] && command -v ninja >/dev/null 2>&1; then
  generator=(-G Ninja)
fi
log="$build/configure.log"
if ! cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@" >"$log" 2>&1; then
  cat "$log" >&2
  echo "error: CMake configure failed (log: $log)" >&2
  exit 1
fi
# FBD_BUILD_TARGETS (space-separated) builds only those, e.g. the commands
# without the test programs (quickstart.sh).
targets=()
for t in ${FBD_BUILD_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$build" -j "$jobs" "${targets[@]}"
echo "build: commands in $build/bin, test programs in $build/tests"
