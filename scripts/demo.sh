#!/usr/bin/env bash
# The main job: builds softgrasp (release preset) and runs it on the shipped
# liver scene. Usage (as root on Debian 12): ./scripts/demo.sh
# Writes its results under out/ (VTU files open in ParaView).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --parallel "$(nproc)" --target softgrasp

softgrasp=build/release/daemon/cli/softgrasp
scene=config/scenes/liver.yaml
mkdir -p out

echo "== mesh ==================================================================="
"$softgrasp" mesh-info config/scenes/liver.msh

# Node 284 is the tip of the left lobe, the free end farthest from the fixed
# patch; 2 N upward lifts it by ~27 mm (a large deformation for a 0.2 m organ).
echo
echo "== forward solve, corotational (the controller's model) ==================="
"$softgrasp" solve --scene "$scene" --load 284:0,0,2 --out out/liver_corotational.vtu \
  --csv out/liver_corotational.csv
echo
echo "== forward solve, Neo-Hookean (the simulator's ground truth) =============="
"$softgrasp" solve --scene "$scene" --load 284:0,0,2 --material neohookean \
  --out out/liver_neohookean.vtu --csv out/liver_neohookean.csv
