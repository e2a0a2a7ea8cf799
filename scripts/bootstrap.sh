#!/usr/bin/env bash
# Installs the Debian packages confgate needs (only those missing), then
# configures and builds into ${CONFGATE_BUILD_DIR:-build}. Safe to re-run.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config python3 iproute2 openssl clang libclang-rt-14-dev
  libyaml-cpp-dev libcli11-dev libtinyxml2-dev libopencv-dev libeigen3-dev nlohmann-json3-dev clang-format
  libzstd-dev liblz4-dev nodejs
  libfastrtps-dev fastddsgen fastdds-tools cyclonedds-dev cyclonedds-tools
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-numpy python3-onnx python3-matplotlib python3-pandas python3-yaml
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "confgate: installing missing packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

BUILD_DIR=${CONFGATE_BUILD_DIR:-build}
JOBS=${CONFGATE_JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=${CONFGATE_BUILD_TYPE:-Release} ${CONFGATE_CMAKE_ARGS:-} > "$BUILD_DIR.configure.log" 2>&1 \
  || { cat "$BUILD_DIR.configure.log"; exit 1; }
cmake --build "$BUILD_DIR" -j "$JOBS"
