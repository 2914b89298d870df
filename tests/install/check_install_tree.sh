#!/usr/bin/env bash
# The ctest install_tree: `cmake --install` of this build, then the installed
# programs run from the installed tree alone.
# Usage: check_install_tree.sh BUILD_DIR SOURCE_DIR
#
# Two installs of the same build:
#  1. DESTDIR=TMP/destdir, prefix /usr: the layout of the .deb, checked file
#     by file (its paths name /usr and /etc, which do not exist here, so
#     nothing is run from it);
#  2. prefix TMP/prefix, no DESTDIR: the same rules resolved for another
#     prefix (config under <prefix>/etc, units under <prefix>/lib/systemd),
#     so every path an installed file names exists inside TMP/prefix, and the
#     programs are run from there, from another working directory, with an
#     empty environment (no SOFTGRASP_*, no CYCLONEDDS_URI).
# TMP is a fresh directory outside the source and build trees (the installed
# files name their prefix, which must not look like a build path); it is
# removed when the check passes and kept for a look when it fails.
# Both are stripped (--strip, as the .deb is), so what is searched for the
# source and build paths is what the programs use, not their debug info.
set -euo pipefail
build=$(realpath "$1")
src=$(realpath "$2")
work=$(mktemp -d "${TMPDIR:-/tmp}/softgrasp-install.XXXXXX")
mkdir -p "$work/run"

fail() {
  echo "check_install_tree: $*" >&2
  echo "check_install_tree: the installed trees are in $work" >&2
  exit 1
}
need() { # need FILE...: every file exists
  for f in "$@"; do [[ -e "$f" ]] || fail "not installed: $f"; done
}

unit_dir=$(pkg-config --variable=systemdsystemunitdir systemd 2>/dev/null || echo /usr/lib/systemd/system)
sysusers_dir=$(pkg-config --variable=sysusersdir systemd 2>/dev/null || echo /usr/lib/sysusers.d)

# 1. The /usr layout.
d=$work/destdir
DESTDIR=$d cmake --install "$build" --prefix /usr --strip > "$work/install-destdir.log"
need "$d/usr/bin/softgraspd" "$d/usr/bin/softgrasp" "$d/usr/bin/softgrasp-arm" \
  "$d/etc/softgrasp/cells/mock_liver.yaml" "$d/etc/softgrasp/dds/loopback.xml" \
  "$d/etc/softgrasp/dds/cell-production.xml" \
  "$d/usr/share/softgrasp/plot_planner_bench.py" \
  "$d/usr/share/doc/softgrasp/README.md" "$d/usr/share/doc/softgrasp/docs/daemon.md" \
  "$d$unit_dir/softgraspd.service" "$d$unit_dir/softgrasp-cell.target" \
  "$d$unit_dir/softgrasp-camera@.service" "$d$unit_dir/softgrasp-arm@.service" \
  "$d$sysusers_dir/softgrasp.conf"
grep -qx 'scene: /usr/share/softgrasp/scenes/liver.yaml *# .*' "$d/etc/softgrasp/cells/mock_liver.yaml" ||
  fail "the /usr cell config does not name /usr/share/softgrasp/scenes/liver.yaml"
grep -qE '^ +config_file: /etc/softgrasp/dds/loopback.xml( |$)' "$d/etc/softgrasp/cells/mock_liver.yaml" ||
  fail "the /usr cell config does not name /etc/softgrasp/dds/loopback.xml"
grep -qx 'ExecStart=/usr/bin/softgraspd --config /etc/softgrasp/cell.yaml' "$d$unit_dir/softgraspd.service" ||
  fail "softgraspd.service: ExecStart= is not /usr/bin/softgraspd"
stray=$(cd "$d" && find . -type f | sed 's|^\.||' |
  grep -vE "^(/etc/softgrasp|/usr/bin|/usr/share/softgrasp|/usr/share/doc/softgrasp|$unit_dir|$sysusers_dir)/" || true)
[[ -z $stray ]] || fail "installed outside softgrasp's FHS places: $stray"
# Every shipped file of config/ is installed.
for dir in scenes targets; do
  for f in "$src/config/$dir"/*; do need "$d/usr/share/softgrasp/$dir/$(basename "$f")"; done
done
for dir in cells dds arms; do
  for f in "$src/config/$dir"/*; do need "$d/etc/softgrasp/$dir/$(basename "$f")"; done
done

# 2. Another prefix, run from there.
p=$work/prefix
cmake --install "$build" --prefix "$p" --strip > "$work/install-prefix.log"
need "$p/bin/softgraspd" "$p/bin/softgrasp" "$p/etc/softgrasp/cells/mock_liver.yaml" \
  "$p/share/softgrasp/scenes/liver.yaml" "$p/share/softgrasp/targets/liver_lift_keypoints.csv" \
  "$p/lib/systemd/system/softgraspd.service" "$p/lib/sysusers.d/softgrasp.conf"

# Nothing installed names the source or the build tree (build is inside
# source here, but need not be).
for t in "$src" "$build"; do
  if hits=$(grep -rlF -- "$t" "$d" "$p"); then
    fail "installed files name $t: $hits"
  fi
done

run() { # run the installed program in an empty environment, from WORK/run
  (cd "$work/run" && env -i PATH=/usr/bin:/bin HOME="$work/run" LANG=C.UTF-8 "$@")
}

out=$(run "$p/bin/softgraspd" --config "$p/etc/softgrasp/cells/mock_liver.yaml" --check-config) ||
  fail "softgraspd --check-config on the installed cell failed: $out"
echo "$out"
[[ $out == *": OK"* ]] || fail "softgraspd --check-config did not say OK: $out"

out=$(run "$p/bin/softgrasp" plan --scene "$p/share/softgrasp/scenes/liver.yaml" \
  --target-keypoints "$p/share/softgrasp/targets/liver_lift_keypoints.csv" --json) ||
  fail "softgrasp plan on the installed scene failed: $out"
nodes=$(python3 -c 'import json, sys; print(json.load(sys.stdin)["grasp_nodes"])' <<<"$out") ||
  fail "softgrasp plan --json did not print a JSON document with grasp_nodes: $out"
[[ $nodes == "[284]" ]] || fail "softgrasp plan did not choose node 284 (grasp_nodes $nodes): $out"
echo "softgrasp plan: grasp node 284"

# The installed CLI looks for its data in the installed tree.
out=$(run "$p/bin/softgrasp" bench planner --help)
[[ $out == *"$p/share/softgrasp/plot_planner_bench.py"* ]] ||
  fail "bench planner does not look for its plot script in $p/share/softgrasp: $out"
out=$(run "$p/bin/softgrasp" bench planner --scene "$p/share/softgrasp/scenes/liver.yaml" --trials 1 --arms 1 \
  --source libfem --out "$work/run/bench" 2>&1) || fail "softgrasp bench planner failed: $out"
[[ $out == *"plots in $work/run/bench"* && -s $work/run/bench/comparison.png ]] ||
  fail "softgrasp bench planner made no plots with the installed script: $out"
echo "softgrasp bench planner: plots by $p/share/softgrasp/plot_planner_bench.py"

grep -qx "ExecStart=$p/bin/softgraspd --config $p/etc/softgrasp/cell.yaml" "$p/lib/systemd/system/softgraspd.service" ||
  fail "softgraspd.service: ExecStart= is not $p/bin/softgraspd"
"$src/systemd/verify-units.sh" "$p/lib/systemd/system" "$work/verify"
rm -rf "$work"
echo "check_install_tree: OK"
