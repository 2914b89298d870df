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

# The shipped target (config/targets/README.md): eight key points of the
# liver as a forward Neo-Hookean solve left them under 2 N on the tip of the
# left lobe. The planner should find where to grasp to reproduce that shape.
target=config/targets/liver_lift_keypoints.csv

echo
echo "== plan: where to grasp (inverse FEM + exact selection) ==================="
"$softgrasp" plan --scene "$scene" --target-keypoints "$target" | tee out/plan.txt
grasp=$("$softgrasp" plan --scene "$scene" --target-keypoints "$target" --json |
  python3 -c 'import json,sys; print(",".join(map(str, json.load(sys.stdin)["grasp_nodes"])))')

echo
echo "== simulate: closed-loop control from grasp $grasp on a Neo-Hookean world =="
"$softgrasp" simulate --scene "$scene" --target-keypoints "$target" --grasp "$grasp" | tee out/simulate.txt

echo
echo "== plots: the closed loop from every candidate on this target (Figs. 9-11) ======"
# The benchmark's evaluation of one given target: planner vs distance
# baseline vs the oracle (every candidate simulated); PNGs in out/demo/.
"$softgrasp" bench planner --scene "$scene" --target-keypoints "$target" --arms 1 --out out/demo

echo
echo "== forward solve of the same load, written for ParaView ===================="
"$softgrasp" solve --scene "$scene" --load 284:0,0,2 --material neohookean \
  --out out/liver_neohookean.vtu --csv out/liver_neohookean.csv
