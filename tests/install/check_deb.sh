#!/usr/bin/env bash
# The ctest install_deb: `cpack -G DEB` of this build, then the package's
# metadata, maintainer scripts and file list.
# Usage: check_deb.sh BUILD_DIR WORK_DIR VERSION
set -euo pipefail
build=$(realpath "$1")
work=$2
version=$3
rm -rf "$work"
mkdir -p "$work"
work=$(realpath "$work")

fail() {
  echo "check_deb: $*" >&2
  exit 1
}

(cd "$build" && cpack -G DEB -B "$work" > "$work/cpack.log") || {
  cat "$work/cpack.log"
  fail "cpack -G DEB failed"
}
debs=("$work"/*.deb)
[[ ${#debs[@]} -eq 1 && -f ${debs[0]} ]] || fail "expected one .deb in $work: ${debs[*]}"
deb=${debs[0]}
echo "check_deb: $(basename "$deb")"

field() { dpkg-deb -f "$deb" "$1"; }
[[ $(field Package) == softgrasp ]] || fail "Package: $(field Package)"
[[ $(field Version) == "$version" ]] || fail "Version: $(field Version), expected $version"
[[ $(field Architecture) == "$(dpkg --print-architecture)" ]] || fail "Architecture: $(field Architecture)"
for f in Maintainer Description Section Priority; do
  [[ -n $(field $f) ]] || fail "no $f"
done
depends=$(field Depends)
echo "Depends: $depends"
for lib in libc6 libstdc++6 libcholmod libyaml-cpp libddsc libsystemd0; do
  [[ $depends == *"$lib"* ]] || fail "Depends does not name $lib: $depends"
done
[[ $(field Suggests) == *calculix-ccx* ]] || fail "CalculiX is not suggested: $(field Suggests)"
[[ $depends != *calculix* ]] || fail "CalculiX must be a Suggests, not a Depends"

# Control area: conffiles name installed files under /etc/softgrasp; the
# maintainer scripts are executable shell scripts that parse.
dpkg-deb -e "$deb" "$work/control"
dpkg-deb -c "$deb" | awk '{print $NF}' | sed 's|^\./|/|' > "$work/files.txt"
grep -q . "$work/control/conffiles" || fail "no conffiles"
while read -r conffile; do
  [[ $conffile == /etc/softgrasp/* ]] || fail "conffile outside /etc/softgrasp: $conffile"
  grep -qx -- "$conffile" "$work/files.txt" || fail "conffile not in the package: $conffile"
done < "$work/control/conffiles"
for c in /etc/softgrasp/cells/mock_liver.yaml /etc/softgrasp/dds/loopback.xml; do
  grep -qx -- "$c" "$work/control/conffiles" || fail "$c is not a conffile"
done
for s in postinst prerm postrm; do
  [[ -x $work/control/$s ]] || fail "$s missing or not executable"
  sh -n "$work/control/$s" || fail "$s does not parse"
done
grep -q 'systemd-sysusers' "$work/control/postinst" || fail "postinst does not create the user"

unit_dir=$(pkg-config --variable=systemdsystemunitdir systemd 2>/dev/null || echo /usr/lib/systemd/system)
sysusers_dir=$(pkg-config --variable=sysusersdir systemd 2>/dev/null || echo /usr/lib/sysusers.d)
for f in /usr/bin/softgraspd /usr/bin/softgrasp \
  /etc/softgrasp/cells/mock_liver.yaml /etc/softgrasp/dds/loopback.xml /etc/softgrasp/dds/cell-production.xml \
  /usr/share/softgrasp/scenes/liver.yaml /usr/share/softgrasp/scenes/liver.msh \
  /usr/share/softgrasp/targets/liver_lift_keypoints.csv /usr/share/softgrasp/plot_planner_bench.py \
  /usr/share/doc/softgrasp/README.md /usr/share/doc/softgrasp/docs/daemon.md \
  "$unit_dir/softgraspd.service" "$unit_dir/softgrasp-cell.target" \
  "$unit_dir/softgrasp-camera@.service" "$unit_dir/softgrasp-arm@.service" \
  "$sysusers_dir/softgrasp.conf"; do
  grep -qx -- "$f" "$work/files.txt" || fail "not in the package: $f"
done
dpkg-deb -c "$deb" | grep -E ' \./usr/bin/softgraspd$' | grep -q '^-rwxr-xr-x root/root' ||
  fail "/usr/bin/softgraspd is not root-owned 0755"

# The installed files name the installed paths.
dpkg-deb -x "$deb" "$work/root"
grep -qE '^scene: /usr/share/softgrasp/scenes/liver.yaml( |$)' "$work/root/etc/softgrasp/cells/mock_liver.yaml" ||
  fail "the packaged cell config does not name the packaged scene"
grep -qx 'ExecStart=/usr/bin/softgraspd --config /etc/softgrasp/cell.yaml' "$work/root$unit_dir/softgraspd.service" ||
  fail "the packaged softgraspd.service does not start /usr/bin/softgraspd"
echo "check_deb: OK"
