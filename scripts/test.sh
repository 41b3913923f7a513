#!/usr/bin/env bash
# Installs what is missing, builds in Release and runs every test suite.
# Safe to re-run: the build folder (build/, ignored by git) is reused.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_BUILD_DIR:-$root/build}"
bash "$root/scripts/install-deps.sh"
mkdir -p "$build"
bash "$root/scripts/build.sh"
cd "$build"
ctest --output-on-failure -j "${FBD_JOBS:-$(nproc)}" --timeout 900
echo "test: results above; test logs in $build/Testing/Temporary"
