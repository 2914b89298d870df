#!/usr/bin/env bash
# DDS tissue_state latency (daemon -> subscriber, two processes, loopback)
# side by side with Cyclone's own ddsperf ping/pong: same config file
# (config/dds/loopback.xml), same machine, same run, same payload size,
# best effort on both sides, one sample in flight.
#
#   scripts/bench-dds.sh [BUILD_DIR] [ROUNDTRIPS] [FEATURES]
#   defaults:            build/release 20000       20
#
# Runs: softgrasp bridge path (loop queue -> publisher thread -> dds_write,
# what the daemon does), softgrasp direct (dds_write on the calling thread),
# ddsperf with listeners (its default) and with waitsets (as our pong and
# ping). Prints one-way latency (round trip / 2, as ddsperf) p50/p99 in
# microseconds and the bridge/ddsperf ratios. Figures: docs/bench/dds.md.
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-build/release}"
roundtrips="${2:-20000}"
features="${3:-20}"
bench="$build/daemon/dds/dds_latency_bench"
config="$here/config/dds/loopback.xml"
[[ -x "$bench" ]] || { echo "bench-dds: $bench not built (cmake --build $build --target dds_latency_bench)" >&2; exit 2; }
command -v ddsperf >/dev/null || { echo "bench-dds: ddsperf not found (apt install cyclonedds-tools)" >&2; exit 2; }
export CYCLONEDDS_URI="file://$config"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# XCDR1 size of a TissueState with $features features and 2 arms (the bench prints the same).
size=$(( 8 + 8 + 4 + 4 + 24 * features + 4 ))
size=$(( (size + 7) / 8 * 8 + 24 * features + 24 + 4 + 8 + 4 ))
size=$(( (size + 7) / 8 * 8 + 48 + 8 ))

echo "== $(date -u +%FT%TZ)  $(nproc) CPU(s), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
echo "== load average $(cut -d' ' -f1-3 /proc/loadavg)  config $config"

declare -A p50 p99

ours() {  # ours NAME MODE
  local name=$1 mode=$2 prefix="bench$$_$2"
  echo; echo "-- softgrasp $mode: $roundtrips round trips, $features features ($size B)"
  timeout 300 "$bench" pong "$config" "$prefix" 280 > "$tmp/pong" &
  local pong=$!
  sleep 1
  timeout 280 "$bench" ping "$config" "$prefix" "$roundtrips" "$features" "$mode" | tee "$tmp/ping"
  kill "$pong" 2>/dev/null || true; wait "$pong" 2>/dev/null || true
  p50[$name]=$(sed -n 's/.*p50 \([0-9.]*\).*/\1/p' "$tmp/ping")
  p99[$name]=$(sed -n 's/.*p99 \([0-9.]*\).*/\1/p' "$tmp/ping")
}

ddsperf_run() {  # ddsperf_run NAME TRIGGER(listener|waitset)
  local name=$1 trigger=$2 duration=$(( roundtrips / 4000 + 8 ))
  echo; echo "-- ddsperf -u ping size $size $trigger / pong $trigger, $duration s"
  timeout $(( duration + 20 )) ddsperf -u -D $(( duration + 5 )) pong "$trigger" > "$tmp/dpong" 2>&1 &
  local dpong=$!
  sleep 1
  timeout $(( duration + 15 )) ddsperf -u -D "$duration" ping size "$size" "$trigger" > "$tmp/dping" 2>&1 || true
  kill "$dpong" 2>/dev/null || true; wait "$dpong" 2>/dev/null || true
  grep " 50% " "$tmp/dping" | tail -3 || true
  # ddsperf prints one line per second: "... size S mean Xus min Xus 50% Xus 90% Xus 99% Xus max Xus cnt N"
  # (already round trip / 2). Take the median second, skipping the first.
  read -r a b < <(awk '/ 50% / { for (i = 1; i <= NF; i++) { if ($i == "50%") x[n] = $(i+1); if ($i == "99%") y[n] = $(i+1) } n++ }
    END { if (n == 0) { print "0 0"; exit } m = (n > 2) ? int((n - 1) / 2) + 1 : n - 1;
          gsub("us", "", x[m]); gsub("us", "", y[m]); print x[m], y[m] }' "$tmp/dping")
  p50[$name]=$a; p99[$name]=$b
}

ours bridge bridge
ours direct direct
ddsperf_run dl listener
ddsperf_run dw waitset

echo
echo "== one-way latency (round trip / 2), microseconds"
printf '%-46s p50 %8s   p99 %8s\n' "softgrasp tissue_state, bridge (daemon path)" "${p50[bridge]}" "${p99[bridge]}"
printf '%-46s p50 %8s   p99 %8s\n' "softgrasp tissue_state, direct dds_write" "${p50[direct]}" "${p99[direct]}"
printf '%-46s p50 %8s   p99 %8s\n' "ddsperf -u ping/pong size $size, listener" "${p50[dl]}" "${p99[dl]}"
printf '%-46s p50 %8s   p99 %8s\n' "ddsperf -u ping/pong size $size, waitset" "${p50[dw]}" "${p99[dw]}"
awk -v a="${p50[bridge]}" -v b="${p50[dw]}" -v c="${p99[bridge]}" -v d="${p99[dw]}" -v e="${p50[dl]}" -v f="${p99[dl]}" 'BEGIN {
  if (b > 0 && d > 0) printf "ratio bridge / ddsperf waitset:  p50 %.2f  p99 %.2f  (target <= 1.5)\n", a / b, c / d
  if (e > 0 && f > 0) printf "ratio bridge / ddsperf listener: p50 %.2f  p99 %.2f\n", a / e, c / f }'
