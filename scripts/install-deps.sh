#!/usr/bin/env bash
# Installs every Debian package the workbench needs to build, test and run.
# Idempotent and non-interactive: when everything is present it prints one line.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config ccache git
  ninja-build  # scripts/build.sh: keeps both cores busy to the end of a build
  clang libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer and the sanitizer runtimes (tests/fuzz)
  libtorch-dev
  libgloo-dev  # headers c10d's ProcessGroupGloo.hpp includes (lib/fbd/train/distributed.cc)
  libopencv-dev libopencv-contrib-dev
  libavformat-dev libavcodec-dev libavutil-dev libswscale-dev libswresample-dev
  ffmpeg
  libeigen3-dev libpcl-dev
  libsndfile1-dev
  libhdf5-dev
  libcli11-dev nlohmann-json3-dev libtoml11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-numpy python3-matplotlib python3-h5py
  python3-torch  # the Monodepth2 weight converter and the TorchScript fixtures of the tests
  hydrogen-data  # real drum recordings the audio tests place in noise
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || { echo "error: install-deps: missing packages (${missing[*]}) and not root, no sudo" >&2; exit 1; }
  SUDO="sudo"
fi

echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
