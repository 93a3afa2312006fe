#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Sets up a Debian 12 machine for ctrfe and builds it: installs the Debian packages the build needs
# (only those missing; `apt-get update` runs once, and only when something must be installed), then
# configures and builds into ./build (Release). Safe to run again: it does only what is left to do.
#
#   bash apps/setup.sh            # packages + configure + build
#   CTRFE_BUILD_DIR=b bash apps/setup.sh
#   CTRFE_BUILD_DIR=build-asan CTRFE_SANITIZE=address,undefined bash apps/setup.sh
#   CTRFE_BUILD_TARGETS="test_io test_exec" bash apps/setup.sh   # only these targets
#   CTRFE_BUILD_DIR=build-kokkos CTRFE_BACKEND=kokkos CTRFE_NATIVE_BUILD_DIR=$PWD/build \
#     bash apps/setup.sh          # the device target on Kokkos (docs/execution.md)
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${CTRFE_BUILD_DIR:-$repo/build}

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libhdf5-dev hdf5-tools libfcl-dev libcli11-dev libtomlplusplus-dev
  libgtest-dev libgmock-dev libbenchmark-dev libsuitesparse-dev
  python3-matplotlib python3-h5py python3-numpy python3-meshio
)
# The Kokkos backend: Debian's Kokkos 3.4 (Serial).
if [[ "${CTRFE_BACKEND:-native}" == kokkos ]]; then packages+=(libtrilinos-kokkos-dev); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "ctrfe setup: installing ${missing[*]}"
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake_args=(-S "$repo" -B "$build_dir" -DCMAKE_BUILD_TYPE=${CTRFE_BUILD_TYPE:-Release})
if [[ -n "${CI:-}" ]]; then cmake_args+=(-DCTRFE_WERROR=ON); fi
# CTRFE_SANITIZE=address,undefined: a sanitizer build (use its own CTRFE_BUILD_DIR).
# The benchmarks are left out of it: timings under a sanitizer mean nothing.
if [[ -n "${CTRFE_SANITIZE:-}" ]]; then
  cmake_args+=(-DCTRFE_SANITIZE="$CTRFE_SANITIZE" -DCTRFE_BUILD_PERF=OFF)
fi
# CTRFE_BACKEND=kokkos: the device target and its tests on Kokkos (use its own CTRFE_BUILD_DIR);
# CTRFE_NATIVE_BUILD_DIR names a native build to compare results with (BackendAgreement).
if [[ -n "${CTRFE_BACKEND:-}" ]]; then cmake_args+=(-DCTRFE_BACKEND="$CTRFE_BACKEND"); fi
if [[ -n "${CTRFE_NATIVE_BUILD_DIR:-}" ]]; then
  cmake_args+=(-DCTRFE_NATIVE_BUILD_DIR="$CTRFE_NATIVE_BUILD_DIR")
fi
cmake "${cmake_args[@]}" >/dev/null
# CTRFE_BUILD_TARGETS="test_io test_exec": only these targets (and what they need).
build_args=(--build "$build_dir" -j "$(nproc)")
if [[ -n "${CTRFE_BUILD_TARGETS:-}" ]]; then
  read -r -a targets <<< "$CTRFE_BUILD_TARGETS"
  build_args+=(--target "${targets[@]}")
fi
cmake "${build_args[@]}"
echo "ctrfe setup: built in $build_dir"
