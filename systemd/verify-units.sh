#!/bin/sh
# Runs `systemd-analyze verify` on the softgrasp units.
# Usage: verify-units.sh UNIT_DIR WORK_DIR [BIN_DIR]
#   UNIT_DIR  installed units (*.service, *.target), or the templates in
#             systemd/ (*.in), whose paths are then filled in with BIN_DIR
#             (where softgraspd is: the build tree) -- the ctest
#             systemd_units_verify; the install test passes installed units.
#
# verify checks that every ExecStart= binary exists. The driver binaries
# (softgrasp-camera, softgrasp-arm) are not written yet: where one is
# missing, a stand-in script takes its place. Every other binary must exist.
# Templates are verified as instances (name@test.service).
#
# Flags: --man=no (no man pages in the container, Documentation= would be
# looked up), --generators=no (no generators outside a booted system),
# --recursive-errors=no (do not fail on other units that this machine's
# systemd configuration pulls in as dependencies, e.g. multi-user.target's).
# Works as root without systemd as PID 1 (containers, CI).
set -eu
src=$1
work=$2
bindir=${3:-}

rm -rf "$work"
mkdir -p "$work/units" "$work/bin"
standin="$work/bin/driver-standin"
printf '#!/bin/sh\n# stand-in for a driver binary that is not built yet\nexit 0\n' > "$standin"
chmod +x "$standin"

found=0
for f in "$src"/*.service "$src"/*.target "$src"/*.service.in "$src"/*.target.in; do
  [ -e "$f" ] || continue
  found=$((found + 1))
  name=$(basename "$f" .in)
  case "$name" in
    *@.service) name=$(echo "$name" | sed 's/@\.service$/@test.service/') ;;
  esac
  case "$f" in
    *.in)
      if [ -z "$bindir" ]; then
        echo "verify-units.sh: $f is a template; pass BIN_DIR" >&2
        exit 1
      fi
      sed -e "s|@SOFTGRASP_BIN_DIR@|$bindir|g" -e "s|@SOFTGRASP_CONFIG_DIR@|/etc/softgrasp|g" \
          -e "s|@SOFTGRASP_DOC_DIR@|/usr/share/doc/softgrasp|g" "$f" > "$work/units/$name" ;;
    *) cp "$f" "$work/units/$name" ;;
  esac
done
if [ "$found" -eq 0 ]; then
  echo "verify-units.sh: no units in $src" >&2
  exit 1
fi
if grep -n '@SOFTGRASP_[A-Z_]*@' "$work"/units/*; then
  echo "verify-units.sh: a template placeholder was not filled in" >&2
  exit 1
fi

# ExecStart=[-@:+!]PATH ...: a missing driver binary becomes the stand-in.
for u in "$work"/units/*; do
  for exe in $(sed -n 's/^ExecStart=[-@:+!]*\([^ ]*\).*/\1/p' "$u"); do
    if [ ! -x "$exe" ]; then
      case "$(basename "$exe")" in
        softgrasp-camera | softgrasp-arm)
          sed -i "s|^ExecStart=\([-@:+!]*\)$exe|ExecStart=\1$standin|" "$u" ;;
        *)
          echo "verify-units.sh: $(basename "$u"): ExecStart= binary $exe does not exist" >&2
          exit 1 ;;
      esac
    fi
  done
done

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
