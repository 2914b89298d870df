#!/usr/bin/env bash
# Regenerates the shipped meshes in config/scenes/ from their .geo sources.
# gmsh is used here only, never at run time. Output: Gmsh MSH 4.1 ASCII.
# Tet counts are those of gmsh 4.8.4 (Debian 12); another gmsh version may
# mesh differently, so the scene tests check counts within a tolerance.
#
#   scripts/make-meshes.sh            # all meshes
#   scripts/make-meshes.sh liver      # only the meshes whose name starts with "liver"
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here/config/scenes"

if ! command -v gmsh >/dev/null; then
  echo "make-meshes: gmsh not found (apt-get install gmsh)" >&2
  exit 1
fi

# name | geo | gmsh parameters
meshes=(
  "liver|liver.geo|-setnumber lc 0.017"
  "liver_coarse|liver.geo|-setnumber lc 0.022"
  "liver_fine|liver.geo|-setnumber lc 0.0063"
  "tissue|tissue.geo|-setnumber lc 0.00653"
  "beam_coarse|beam.geo|-setnumber nx 20 -setnumber ny 2"
  "beam|beam.geo|-setnumber nx 40 -setnumber ny 4"
  "beam_fine|beam.geo|-setnumber nx 60 -setnumber ny 6"
)

# Prints "nodes N tets T" for a MSH 4.1 ASCII file.
count() {
  awk '
    /^\$Nodes$/    { getline; split($0, h, " "); nodes = h[2] }
    /^\$Elements$/ { getline; split($0, h, " "); blocks = h[1]
                     for (b = 0; b < blocks; b++) { getline; split($0, e, " ")
                       for (k = 0; k < e[4]; k++) getline
                       if (e[3] == 4) tets += e[4] } }
    END { printf "nodes %d tets %d\n", nodes, tets }' "$1"
}

filter=${1:-}
for m in "${meshes[@]}"; do
  IFS='|' read -r name geo params <<<"$m"
  [[ -n "$filter" && "$name" != "$filter"* ]] && continue
  cmd="gmsh $geo -3 -format msh41 -nt 1 $params -o $name.msh"
  echo "make-meshes: $cmd"
  # shellcheck disable=SC2086  # $cmd is a word list on purpose
  log=$(mktemp)
  $cmd >"$log" 2>&1 || { cat "$log" >&2; rm -f "$log"; exit 1; }
  rm -f "$log"
  echo "make-meshes:   $name.msh: $(count "$name.msh")"
done
