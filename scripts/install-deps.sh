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
  # the vcan tests (ctest -L vcan, tests/vcan, docs/vcan.md): a QEMU guest with
  # a real Linux CAN stack; busybox is its userland, can-utils (above) its CAN tools
  qemu-system-x86 busybox-static xz-utils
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

# The vcan guest's kernel: Debian 12's own (linux-image-amd64), unpacked from
# its .deb into a cache folder rather than installed. Installing it would run
# its postinst hooks in this container (depmod, an initramfs-tools image of
# ~60 MB in /boot) and pull in initramfs-tools, kmod and linux-base, none of
# which the tests need; they need the bzImage and the CAN modules (~10 MB).
# The versioned package (linux-image-6.1.0-N-amd64) is the metapackage's
# dependency; a new one (a security update) replaces the cached one.
# Beside the bzImage goes its uncompressed ELF (vmlinux-<version>): QEMU
# boots that directly through the kernel's PVH entry (CONFIG_PVH), which
# skips the BIOS boot path and the in-guest xz decompression, ~4 s of a
# 7 s TCG boot (docs/vcan.md).
vcan_cache=/var/cache/softgrasp/vcan-kernel
extract_vmlinux() { # extract_vmlinux BZIMAGE OUTPUT: the first xz stream that is an ELF
  local off
  for off in $(LC_ALL=C grep -obUaP '\xfd7zXZ\x00' "$1" | cut -d: -f1); do
    tail -c +$((off + 1)) "$1" | xz -dc --single-stream >"$2" 2>/dev/null || true
    if [[ $(head -c4 "$2" | od -An -c | tr -d ' ') == '177ELF' ]]; then
      return 0
    fi
  done
  rm -f "$2"
  return 1
}
kernel_package() {
  apt-cache depends linux-image-amd64 2>/dev/null | awk '!found && $1 == "Depends:" && $2 ~ /^linux-image-/ { print $2; found = 1 }'
}
kpkg=$(kernel_package)
if [[ -z "$kpkg" ]]; then
  apt-get update -qq
  kpkg=$(kernel_package)
fi
if [[ -z "$kpkg" ]]; then
  echo "install-deps: apt-cache names no linux-image-* dependency of linux-image-amd64" >&2
  exit 1
fi
kver=${kpkg#linux-image-}
if [[ -f "$vcan_cache/$kver/boot/vmlinuz-$kver" && -f "$vcan_cache/$kver/boot/vmlinux-$kver" &&
  -d "$vcan_cache/$kver/lib/modules/$kver/kernel/net/can" ]]; then
  echo "install-deps: vcan guest kernel $kver present in $vcan_cache"
else
  echo "install-deps: unpacking $kpkg into $vcan_cache/$kver"
  mkdir -p "$vcan_cache"
  tmp=$(mktemp -d "$vcan_cache/.download.XXXXXX")
  trap 'rm -rf "$tmp"' EXIT
  # apt's download sandbox user must be able to write the target folder.
  chown _apt "$tmp" 2>/dev/null || true
  (cd "$tmp" && apt-get download -qq "$kpkg")
  mkdir "$tmp/$kver"
  dpkg-deb --fsys-tarfile "$tmp"/"$kpkg"_*.deb |
    tar -x -C "$tmp/$kver" --wildcards "./boot/vmlinuz-$kver" "./boot/config-$kver" \
      "./lib/modules/$kver/kernel/net/can/*" "./lib/modules/$kver/kernel/drivers/net/can/*" \
      "./lib/modules/$kver/modules.*"
  extract_vmlinux "$tmp/$kver/boot/vmlinuz-$kver" "$tmp/$kver/boot/vmlinux-$kver" ||
    echo "install-deps: no xz-compressed ELF in vmlinuz-$kver; the vcan guest boots the bzImage (slower)" >&2
  chmod -R a+rX "$tmp/$kver"
  find "$vcan_cache" -mindepth 1 -maxdepth 1 -not -name '.download.*' -exec rm -rf {} +
  mv "$tmp/$kver" "$vcan_cache/$kver"
  rm -rf "$tmp"
  trap - EXIT
fi
echo "install-deps: done"
