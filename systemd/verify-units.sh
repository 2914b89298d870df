#!/bin/sh
# Runs `systemd-analyze verify` on the softgrasp units (the ctest
# systemd_units_verify). Usage: verify-units.sh SYSTEMD_DIR SOFTGRASPD WORK_DIR
#
# The units name installed paths (/usr/local/bin/...), which do not exist in
# a build tree, and verify checks that ExecStart= binaries exist. So the
# units are copied to WORK_DIR with /usr/local/bin/softgraspd replaced by the
# built binary and the driver binaries (later issues) replaced by a stand-in
# script, then verified, templates as instances (name@test.service).
#
# Flags: --man=no (no man pages in the container, Documentation= would be
# looked up), --generators=no (no generators outside a booted system),
# --recursive-errors=no (do not fail on other units that this machine's
# systemd configuration pulls in as dependencies, e.g. multi-user.target's).
# Works as root without systemd as PID 1 (containers, CI).
set -eu
src=$1
softgraspd=$2
work=$3

rm -rf "$work"
mkdir -p "$work/units" "$work/bin"
printf '#!/bin/sh\n# stand-in for a driver binary that is not built yet\nexit 0\n' > "$work/bin/driver-standin"
chmod +x "$work/bin/driver-standin"

for f in "$src"/*.service "$src"/*.target; do
  name=$(basename "$f")
  case "$name" in
    *@.service) name=$(echo "$name" | sed 's/@\.service$/@test.service/') ;;
  esac
  sed -e "s|/usr/local/bin/softgraspd|$softgraspd|g" \
      -e "s|/usr/local/bin/softgrasp-camera|$work/bin/driver-standin|g" \
      -e "s|/usr/local/bin/softgrasp-arm|$work/bin/driver-standin|g" \
      "$f" > "$work/units/$name"
done

# The units must not point at install paths any more (a sed miss would make
# verify fail on a missing binary anyway; this says which).
if grep -n 'ExecStart=/usr/local/bin' "$work"/units/*; then
  echo "verify-units.sh: an ExecStart= binary was not substituted" >&2
  exit 1
fi

cd "$work/units"
out=$(SYSTEMD_UNIT_PATH="$work/units:" systemd-analyze verify --man=no --generators=no --recursive-errors=no ./* 2>&1) || {
  echo "$out"
  echo "verify-units.sh: systemd-analyze verify failed" >&2
  exit 1
}
# verify exits 0 on some problems it only warns about; treat warnings about
# our own units as failures too.
if echo "$out" | grep -E "softgrasp" ; then
  echo "verify-units.sh: systemd-analyze verify reported problems" >&2
  exit 1
fi
echo "verify-units.sh: $(ls | wc -l) units verified"
