#!/bin/sh
# The vcan smoke test, guest side: candump logs what cansend and cangen put
# on vcan0; smoke_check.sh checks the log on the host.
set -eu
frames=16
log=$VCAN_OUT/candump.log

# candump exits by itself after the 1 + $frames frames (-n); timeout bounds
# it if some never arrive.
timeout 20 candump -L -n $((frames + 1)) vcan0 >"$log" &
dump=$!

# Send only once candump's socket is bound: its receiver (no filter, so in
# the rx_all list) shows in procfs.
tries=0
until grep -q '^ *vcan0 .* raw$' /proc/net/can/rcvlist_all; do
  tries=$((tries + 1))
  [ $tries -le 200 ] || { echo "candump never bound to vcan0"; exit 1; }
  sleep 0.05
done

cansend vcan0 123#DEADBEEF
# Fixed ID and length, incrementing payload: frame i carries i as a
# little-endian 64-bit value.
cangen vcan0 -n $frames -g 1 -p 100 -I 42A -L 8 -D i
wait $dump
echo "candump logged $(wc -l <"$log") frames"
