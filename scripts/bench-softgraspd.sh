#!/usr/bin/env bash
# Loop timing of softgraspd with the real control cycle on the liver scene:
# for each rate, a mock cell (config/cells/mock_liver.yaml with that rate)
# driven by the test program tests/e2e/cell_sim_peer (camera + arm on shm,
# a Neo-Hookean world), a goal, a plan and a start sent with the softgrasp
# CLI over DDS (loopback), then DURATION seconds of loop; softgraspd's exit
# log prints execution time and wake-up lateness p50/p99/p99.9/max and the
# overruns. The task converges within ~15 s and then holds; the loop keeps
# its rate throughout, so the figures mix manipulating and converged ticks.
#
#   [SPIN_US=N] [LOOP_CPU=C] scripts/bench-softgraspd.sh [BUILD_DIR] [DURATION_S] [RATES...]
#   scripts/bench-softgraspd.sh build/release 60 100 500 1000
#   SPIN_US=200 scripts/bench-softgraspd.sh build/release 60 1000
#
# SPIN_US sets the cell's realtime.spin_before_release_us (busy-wait the
# last N us before each release instead of sleeping; docs/daemon.md);
# LOOP_CPU its realtime.cpu (pin the loop thread; default -1, not pinned).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
duration=${2:-60}
shift $(( $# > 2 ? 2 : $# ))
rates=("$@")
spin=${SPIN_US:-0}
[[ $spin =~ ^[0-9]+$ ]] || { echo "bench-softgraspd: SPIN_US=$spin: expected microseconds >= 0" >&2; exit 2; }
loop_cpu=${LOOP_CPU:--1}
[[ $loop_cpu =~ ^-?[0-9]+$ ]] || { echo "bench-softgraspd: LOOP_CPU=$loop_cpu: expected a CPU number or -1" >&2; exit 2; }
[[ ${#rates[@]} -gt 0 ]] || rates=(100 500 1000)
daemon="$build/daemon/softgraspd/softgraspd"
peer="$build/tests/e2e/cell_sim_peer"
cli="$build/daemon/cli/softgrasp"
for f in "$daemon" "$peer" "$cli"; do
  [[ -x $f ]] || { echo "bench-softgraspd: $f not built (cmake --build --preset release)" >&2; exit 1; }
done
export CYCLONEDDS_URI="file://$PWD/config/dds/loopback.xml"
work=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
keypoints=config/targets/liver_lift_keypoints.csv

for rate in "${rates[@]}"; do
  name="bench_${rate}hz_$$"
  sed -e "s|^name: .*|name: $name|" \
      -e "s|^scene: .*|scene: $PWD/config/scenes/liver.yaml|" \
      -e "s|^loop_rate_hz: .*|loop_rate_hz: $rate|" \
      -e "s|^  config_file: .*|  config_file: $PWD/config/dds/loopback.xml|" \
      -e "s|^  topic_prefix: .*|  topic_prefix: $name|" \
      -e "s|^  spin_before_release_us: [0-9]*|  spin_before_release_us: $spin|" \
      -e "s|^  cpu: -1 |  cpu: $loop_cpu |" \
      config/cells/mock_liver.yaml > "$work/cell.yaml"
  echo "== softgraspd at $rate Hz for $duration s (cell $name, spin before release $spin us, loop CPU $loop_cpu)"
  "$daemon" --config "$work/cell.yaml" --duration "$duration" 2> "$work/daemon.log" &
  dpid=$!
  "$peer" --cell "$name" --scene config/scenes/liver.yaml --keypoints "$keypoints" \
    --duration $((duration + 5)) > "$work/peer.log" 2>&1 &
  sleep 1
  "$cli" goal --prefix "$name" --target-keypoints "$keypoints" > /dev/null
  # The goal is acknowledged by the DDS reader before the daemon's planning
  # thread has taken it; a plan command that overtakes it is refused: retry.
  for try in 1 2 3; do
    sleep 1
    if "$cli" cmd plan --prefix "$name" > "$work/plan.txt"; then break; fi
    [[ $try -lt 3 ]] || { cat "$work/plan.txt" >&2; exit 1; }
  done
  sleep 1
  "$cli" cmd start --prefix "$name"
  wait "$dpid" || { echo "softgraspd exited with $?" >&2; cat "$work/daemon.log" >&2; exit 1; }
  grep -E 'final state|loop statistics|wake-up lateness|execution time' "$work/daemon.log" | sed 's/^\[[^]]*\] \[softgraspd\] \[info\] //'
done
