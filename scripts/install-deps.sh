#!/usr/bin/env bash
# Installs the Debian 12 packages softgrasp builds, tests and runs with.
# Idempotent: packages already present are not fetched again, and apt's
# package lists are refreshed only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev libsuitesparse-dev libopenblas0-serial libopenblas-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libnanoflann-dev
  cyclonedds-dev cyclonedds-tools libsystemd-dev systemd
  # the arm's CAN bus: libsocketcan (netlink link control: state, error counters, restart after bus-off); can-utils (candump, cansend: traces and checks on can0 / vcan0)
  libsocketcan-dev can-utils
  gmsh calculix-ccx
  # the fuzz pass (ctest -L fuzz, tests/fuzz): clang 16 (not 14: libstdc++ 12's std::expected and std::source_location need 16), libFuzzer and sanitizer runtimes
  clang-16 libclang-rt-16-dev
  python3 python3-matplotlib python3-numpy
  # cpack -G DEB: dpkg-shlibdeps (dpkg-dev) derives Depends, on the ELF files `file` finds
  dpkg-dev file
)

if [[ $(id -u) -ne 0 ]]; then
  echo "install-deps: must run as root (it calls apt-get)" >&2
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# CHOLMOD's supernodal factorisation runs ~4x faster on OpenBLAS than on the
# reference BLAS; select the serial OpenBLAS so one control loop uses one core.
for alt in libblas.so.3-x86_64-linux-gnu liblapack.so.3-x86_64-linux-gnu; do
  cand=$(update-alternatives --list "$alt" 2>/dev/null | grep openblas-serial | head -n1 || true)
  if [[ -n "$cand" ]]; then update-alternatives --set "$alt" "$cand" >/dev/null; fi
done
echo "install-deps: done"
