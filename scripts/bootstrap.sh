#!/usr/bin/env bash
# Installs the Debian packages confgate needs (only those missing), then
# configures and builds into ${CONFGATE_BUILD_DIR:-build}. Safe to re-run.
# One line per stage on the terminal; everything else goes to
# ${CONFGATE_LOG:-/tmp/confgate-build.log} (the stage that fails prints its tail).
# Compiles go through ccache when it is installed (it is one of the packages).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/stages.sh
stage_log "$CONFGATE_LOG"

PACKAGES=(
  build-essential cmake pkg-config python3 iproute2 openssl clang libclang-rt-14-dev ccache
  libyaml-cpp-dev libcli11-dev libtinyxml2-dev libopencv-dev libeigen3-dev nlohmann-json3-dev clang-format
  libzstd-dev liblz4-dev nodejs
  libfastrtps-dev fastddsgen fastdds-tools cyclonedds-dev cyclonedds-tools
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-numpy python3-onnx python3-matplotlib python3-pandas python3-yaml mkdocs
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
install_packages() {
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "$@"
}
if [ ${#missing[@]} -gt 0 ]; then
  stage "installing ${#missing[@]} missing Debian packages (${missing[*]:0:6}...)" -- install_packages "${missing[@]}"
else
  echo "==> Debian packages: all ${#PACKAGES[@]} installed"
fi

# CONFGATE_PACKAGES_ONLY=1: the packages alone (scripts that build a tree of their own).
[ -z "${CONFGATE_PACKAGES_ONLY:-}" ] || exit 0

BUILD_DIR=${CONFGATE_BUILD_DIR:-build}
JOBS=${CONFGATE_JOBS:-$(nproc)}
LAUNCHER=()
if command -v ccache > /dev/null && [ -z "${CONFGATE_NO_CCACHE:-}" ]; then
  # Paths below the checkout hash relative to it, so another clone of the
  # same commit (CI's) hits the same cache entries.
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD} CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
  export CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-8G}
  LAUNCHER=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
# shellcheck disable=SC2086  # CONFGATE_CMAKE_ARGS is a list of arguments
stage "configuring $BUILD_DIR (${CONFGATE_BUILD_TYPE:-Release})" -- \
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE="${CONFGATE_BUILD_TYPE:-Release}" "${LAUNCHER[@]}" ${CONFGATE_CMAKE_ARGS:-}
# shellcheck disable=SC2086  # CONFGATE_BUILD_TARGETS is a list of targets
stage_build "building on $JOBS cores" "$BUILD_DIR" -j "$JOBS" ${CONFGATE_BUILD_TARGETS:+--target $CONFGATE_BUILD_TARGETS}
