#!/usr/bin/env bash
# Runs a shell script inside a small QEMU guest that has a real Linux CAN
# stack (Debian 12's kernel with can, can-raw, can-dev and vcan loaded, and
# vcan0 up), for the tests of code that needs AF_CAN on hosts whose kernel
# lacks it (docs/vcan.md).
#
# Usage: scripts/vcan-guest.sh --work DIR --script FILE [options]
#   --work DIR        cache and output folder (the build tree's tests/vcan)
#   --name NAME       this run's folder under DIR/runs (default: the script's name)
#   --script FILE     run in the guest by /bin/sh, cwd /tmp; its stdout and
#                     stderr are this script's stdout, its exit status this
#                     script's exit status
#   --program PATH    an ELF program to carry into the guest, with the shared
#                     libraries ldd names; it keeps its path and is on PATH
#                     by its basename (repeatable)
#   --file SRC=DEST   any file, copied to DEST in the guest (repeatable)
#   --out DIR         where the files the guest script leaves in $VCAN_OUT
#                     (/out) land on the host (default: the run folder's out/)
#   --check CMD       run on the host after the guest script succeeded, with
#                     the --out folder as its argument; its status is then
#                     this script's
#   --timeout S       hard limit on the whole boot-run-poweroff (default 120)
#   --memory MIB      guest memory (default 256)
# Environment:
#   SOFTGRASP_VCAN_KERNEL_DIR  the unpacked kernels (default
#                              /var/cache/softgrasp/vcan-kernel, filled by
#                              scripts/install-deps.sh); the newest is used
#   SOFTGRASP_VCAN_ACCEL       QEMU accelerator (default tcg)
# Exit status: the guest script's; 1 with a message naming what is missing
# or what went wrong (then the guest's console is printed) otherwise.
set -euo pipefail

die() {
  echo "vcan-guest: $*" >&2
  exit 1
}

work="" name="" script="" out="" check="" timeout_s=120 memory=256
programs=() files=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --work) work=$2 ;;
    --name) name=$2 ;;
    --script) script=$2 ;;
    --program) programs+=("$2") ;;
    --file) files+=("$2") ;;
    --out) out=$2 ;;
    --check) check=$2 ;;
    --timeout) timeout_s=$2 ;;
    --memory) memory=$2 ;;
    *) die "unknown argument '$1' (see the usage at the top of $0)" ;;
  esac
  shift 2 || die "option '$1' needs a value"
done
[[ -n "$work" ]] || die "--work DIR is required"
[[ -n "$script" ]] || die "--script FILE is required"
[[ -f "$script" ]] || die "guest script '$script' does not exist"
[[ -n "$name" ]] || name=$(basename "$script" .sh)

# --- What the guest is made of: fail naming the missing part ----------------
install_hint="run scripts/install-deps.sh as root"
qemu=$(command -v qemu-system-x86_64) || die "qemu-system-x86_64 not found (Debian package qemu-system-x86; $install_hint)"
busybox=/bin/busybox
# (No `| grep -q` under pipefail: grep's early exit would fail the pipe.)
[[ -x "$busybox" && $'\n'$("$busybox" --list)$'\n' == *$'\n'ip$'\n'* ]] ||
  die "$busybox not found or without the ip applet (Debian package busybox-static; $install_hint)"
[[ $(file -b "$busybox" 2>/dev/null || true) != *dynamically* ]] ||
  die "$busybox is dynamically linked; the guest needs busybox-static"
can_tools=(candump cansend cangen canplayer)
for t in "${can_tools[@]}"; do
  command -v "$t" >/dev/null || die "$t not found (Debian package can-utils; $install_hint)"
done
kernel_root=${SOFTGRASP_VCAN_KERNEL_DIR:-/var/cache/softgrasp/vcan-kernel}
kver=""
if [[ -d "$kernel_root" ]]; then
  kver=$(find "$kernel_root" -mindepth 1 -maxdepth 1 -type d -not -name '.*' -printf '%f\n' | sort -V | tail -n1)
fi
[[ -n "$kver" ]] || die "no guest kernel in $kernel_root ($install_hint: it unpacks linux-image-amd64's kernel there)"
kdir=$kernel_root/$kver
vmlinuz=$kdir/boot/vmlinuz-$kver
moddir=$kdir/lib/modules/$kver
[[ -r "$vmlinuz" ]] || die "kernel image $vmlinuz missing or unreadable ($install_hint)"
# The uncompressed ELF boots through the PVH entry, ~2x faster under TCG
# than the bzImage; install-deps.sh extracts it when it can.
kernel=$vmlinuz
[[ -r "$kdir/boot/vmlinux-$kver" ]] && kernel=$kdir/boot/vmlinux-$kver

# --- Copying files into a staging tree --------------------------------------
# Debian 12 has merged /usr: /lib, /lib64, /bin and /sbin are links into
# /usr, in the guest as on the host. A file goes to its canonical host path,
# so a library found through /lib lands where the link points.
guest_path() {
  local dir
  dir=$(realpath -m "$(dirname "$1")")
  echo "${dir%/}/$(basename "$1")"
}

stage_file() { # stage_file ROOT SRC [DEST]
  local dest
  dest=$(guest_path "${3:-$2}")
  mkdir -p "$1$(dirname "$dest")"
  cp -L "$2" "$1$dest"
  echo "$dest"
}

# An ELF file and every shared library (and the loader) ldd resolves for it.
stage_elf() { # stage_elf ROOT PROGRAM
  local root=$1 prog=$2 listing line lib dest
  [[ $(head -c4 "$prog" | od -An -c | tr -d ' ') == '177ELF' ]] || die "'$prog' is not an ELF program (use --file for scripts and data)"
  stage_file "$root" "$prog" >/dev/null
  if ! listing=$(ldd "$prog" 2>&1); then
    [[ "$listing" == *"not a dynamic executable"* ]] && return 0
    die "ldd '$prog' failed: $listing"
  fi
  while IFS= read -r line; do
    case "$line" in
      *"=> not found"*) die "'$prog' needs ${line%% *}, which ldd does not find on this host" ;;
      *"=> /"*) lib=${line#*=> } lib=${lib%% (*} ;;
      *linux-vdso* | *linux-gate*) continue ;;
      [[:space:]]/*) lib=${line#"${line%%[![:space:]]*}"} lib=${lib%% (*} ;;
      *) continue ;;
    esac
    dest=$(guest_path "$lib")
    # A library the base archive has already is not copied again.
    [[ -e "$root$dest" ]] || grep -qxF "$dest" "$base_list" 2>/dev/null || stage_file "$root" "$lib" >/dev/null
  done <<<"$listing"
}

make_cpio() { # make_cpio ROOT OUTPUT.cpio.gz
  (cd "$1" && find . -mindepth 1 | LC_ALL=C sort | "$busybox" cpio -o -H newc 2>/dev/null) | gzip -1 -n >"$2.tmp"
  mv "$2.tmp" "$2"
}

# The modules to load, dependencies first: each module's `depends=` field
# (.modinfo) names what it needs. Debian 12 ships them uncompressed
# (CONFIG_MODULE_COMPRESS_NONE); a .ko.xz is decompressed on the host,
# since busybox's insmod hands the file to init_module() as it is.
modules_wanted=(can can-raw can-dev vcan)
module_file() {
  local f
  f=$(find "$moddir/kernel" \( -name "$1.ko" -o -name "$1.ko.xz" -o -name "${1//-/_}.ko" \) -print -quit)
  [[ -n "$f" ]] || die "kernel module $1 not found under $moddir ($install_hint)"
  echo "$f"
}
module_depends() {
  local f
  f=$(module_file "$1")
  case "$f" in
    *.xz) xz -dc "$f" ;;
    *) cat "$f" ;;
  esac | tr '\0' '\n' | sed -n 's/^depends=//p' | tr ',' ' '
}
module_order=()
add_module() {
  local m d
  for m in "${module_order[@]}"; do [[ "$m" == "$1" ]] && return 0; done
  for d in $(module_depends "$1"); do add_module "$d"; done
  module_order+=("$1")
}

# --- The base initramfs: the same for every test, cached --------------------
mkdir -p "$work"
self_hash=$(sha256sum "$0" | cut -c1-16)
versions=$(dpkg-query -W -f='${Version} ' busybox-static can-utils 2>/dev/null || true)
stamp=$(echo "$self_hash $kver $versions $(sha256sum "$vmlinuz" | cut -c1-16)" | sha256sum | cut -c1-16)
base=$work/base-$stamp.cpio.gz base_list=$work/base-$stamp.list
if [[ ! -f "$base" ]]; then
  find "$work" -maxdepth 1 -name 'base-*' -delete
  root=$(mktemp -d "$work/.base.XXXXXX")
  trap 'rm -rf "$root"' EXIT
  mkdir -p "$root"/{usr/bin,usr/sbin,usr/lib,usr/lib64,usr/local/bin,proc,sys,dev,tmp,out,etc,vcan}
  for d in bin sbin lib lib64; do ln -s "usr/$d" "$root/$d"; done
  cp "$busybox" "$root/usr/bin/busybox"
  for applet in $("$busybox" --list); do
    [[ "$applet" == busybox ]] || ln -s busybox "$root/usr/bin/$applet"
  done
  for t in "${can_tools[@]}"; do
    stage_elf "$root" "$(command -v "$t")"
  done
  for m in "${modules_wanted[@]}"; do add_module "$m"; done
  : >"$root/etc/vcan-modules"
  for m in "${module_order[@]}"; do
    f=$(module_file "$m")
    dest=/usr/lib/modules/$kver/$(basename "${f%.xz}")
    mkdir -p "$root$(dirname "$dest")"
    case "$f" in
      *.xz) xz -dc "$f" >"$root$dest" ;;
      *) cp "$f" "$root$dest" ;;
    esac
    echo "$dest" >>"$root/etc/vcan-modules"
  done
  cat >"$root/init" <<'INIT'
#!/bin/sh
# The guest's init: mounts, the CAN stack, vcan0, then the test's script.
# Channel: the script's output goes to the second serial port (ttyS1), the
# console (kernel messages) stays on ttyS0. After the script, each file in
# /out follows as base64 between marker lines, then its exit status:
#   VCAN-GUEST-FILE <path>  ...base64...  VCAN-GUEST-FILE-END
#   VCAN-GUEST-EXIT <status>
export PATH=/usr/local/bin:/usr/sbin:/usr/bin HOME=/tmp TMPDIR=/tmp VCAN_OUT=/out
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
mkdir -p /dev/shm /dev/pts
mount -t tmpfs -o mode=1777 tmpfs /tmp
mount -t tmpfs -o mode=1777 tmpfs /dev/shm
chan=/dev/ttyS1
# raw: no \n -> \r\n, no echo, no line discipline on what the host reads.
stty -F "$chan" raw -echo 115200

finish() {
  # Whatever the script left running would hold the channel open.
  kill -9 -1 2>/dev/null
  {
    (cd /out && find . -type f) | while read -r f; do
      echo "VCAN-GUEST-FILE ${f#./}"
      base64 "/out/$f"
      echo "VCAN-GUEST-FILE-END"
    done
    echo "VCAN-GUEST-EXIT $1"
  } >"$chan"
  # stty sets the mode with tcsetattr(TCSADRAIN): it returns once the UART
  # has sent everything, so nothing is lost to the power-off.
  stty -F "$chan" raw
  poweroff -f
}

setup_failed() {
  echo "vcan-guest: setup failed: $*" | tee /dev/console >"$chan"
  finish 125
}

while read -r m; do
  insmod "$m" || setup_failed "insmod $m"
done </etc/vcan-modules
ip link set lo up || setup_failed "ip link set lo up"
ip link add dev vcan0 type vcan || setup_failed "ip link add dev vcan0 type vcan"
ip link set up vcan0 || setup_failed "ip link set up vcan0"

read -r up _ </proc/uptime
echo "vcan-guest: vcan0 up at ${up} s uptime; running /vcan/guest.sh" >/dev/console
cd /tmp || setup_failed "cd /tmp"
sh /vcan/guest.sh </dev/null >"$chan" 2>&1
status=$?
read -r up _ </proc/uptime
echo "vcan-guest: guest.sh exited $status at ${up} s uptime" >/dev/console
finish "$status"
INIT
  chmod 755 "$root/init"
  (cd "$root" && find . -mindepth 1 -not -type d | sed 's|^\.||') >"${base%.cpio.gz}.list"
  make_cpio "$root" "$base"
  rm -rf "$root"
  trap - EXIT
fi

# --- This run's part: the script, the programs, the files -------------------
run=$work/runs/$name
rm -rf "$run"
mkdir -p "$run/extra/vcan" "$run/extra/usr/local/bin"
[[ -n "$out" ]] || out=$run/out
rm -rf "$out"
mkdir -p "$out"
cp "$script" "$run/extra/vcan/guest.sh"
for p in "${programs[@]}"; do
  [[ -x "$p" ]] || die "program '$p' does not exist or is not executable (built?)"
  abs=$(realpath "$p")
  stage_elf "$run/extra" "$abs"
  ln -sf "$abs" "$run/extra/usr/local/bin/$(basename "$abs")"
done
for spec in "${files[@]}"; do
  src=${spec%%=*} dest=${spec#*=}
  [[ "$spec" == *=/* && -f "$src" ]] || die "--file '$spec': expected SRC=/absolute/dest with SRC an existing file"
  stage_file "$run/extra" "$src" "$dest" >/dev/null
done
# The kernel unpacks concatenated archives in order; dropping the folders the
# base archive has links for keeps them links.
make_cpio "$run/extra" "$run/extra.cpio.gz"
cat "$base" "$run/extra.cpio.gz" >"$run/initrd.img"

# --- Boot, run, power off ----------------------------------------------------
# No terminal involved (ctest has none): no display, no monitor, both serial
# ports into files, stdin from /dev/null. -no-reboot turns the guest's
# power-off, and a panic (panic=-1 reboots at once), into QEMU's exit.
accel=${SOFTGRASP_VCAN_ACCEL:-tcg}
console=$run/console.log chan=$run/channel.log
start_ns=$(date +%s%N)
set +e
timeout -k 5 "$timeout_s" "$qemu" -accel "$accel" -machine pc -m "$memory" -smp 1 \
  -nodefaults -no-user-config -display none -nic none -no-reboot \
  -kernel "$kernel" -initrd "$run/initrd.img" \
  -append "console=ttyS0 panic=-1 quiet loglevel=4 rdinit=/init" \
  -serial "file:$console" -serial "file:$chan" </dev/null >"$run/qemu.log" 2>&1
qemu_rc=$?
set -e
elapsed_ms=$((($(date +%s%N) - start_ns) / 1000000))
elapsed=$((elapsed_ms / 1000)).$(printf '%03d' $((elapsed_ms % 1000)))

show_console() {
  echo "---- vcan-guest: console ($console) ----" >&2
  cat "$console" >&2 2>/dev/null || true
  echo "---- vcan-guest: channel ($chan) ----" >&2
  cat "$chan" >&2 2>/dev/null || true
  echo "---- vcan-guest: qemu ($run/qemu.log) ----" >&2
  cat "$run/qemu.log" >&2 || true
}

# Split the channel into the script's output, the returned files and the
# exit status.
status=$(awk -v out="$out" '
  /^VCAN-GUEST-FILE-END$/ { close(cmd); cmd = ""; next }
  /^VCAN-GUEST-FILE / {
    f = substr($0, 17)
    if (f ~ /(^|\/)\.\.(\/|$)/) { print "bad" ; exit }
    cmd = "mkdir -p \"" out "/$(dirname \"" f "\")\" && base64 -d > \"" out "/" f "\""
    next
  }
  /^VCAN-GUEST-EXIT [0-9]+$/ { status = $2; next }
  cmd != "" { print | cmd; next }
  { print > "/dev/stderr" }
  END { print status }
' "$chan" 2>"$run/output.txt")
cat "$run/output.txt"

if [[ $qemu_rc -eq 124 || $qemu_rc -eq 137 ]]; then
  show_console
  die "the guest did not power off within ${timeout_s} s (--timeout)"
fi
if [[ -z "$status" || "$status" == bad ]]; then
  show_console
  die "no VCAN-GUEST-EXIT line from the guest (qemu exit $qemu_rc): it crashed or did not boot"
fi
echo "vcan-guest: $name: guest script exited $status; boot-run-poweroff ${elapsed} s (qemu $accel, $(basename "$kernel"))" >&2
if [[ "$status" -ne 0 ]]; then
  show_console
  exit "$status"
fi
if [[ -n "$check" ]]; then
  "$check" "$out" || die "$name: host check '$check $out' failed (exit $?)"
fi
