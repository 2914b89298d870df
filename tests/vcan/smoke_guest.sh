#!/bin/sh
# The vcan smoke test, guest side: candump logs what cansend and cangen put
# on vcan0; smoke_check.sh checks the log on the host.
set -eu
. /vcan/guest_lib.sh
frames=16
log=$VCAN_OUT/candump.log

# candump exits by itself after the 1 + $frames frames (-n); timeout bounds
# it if some never arrive.
timeout 20 candump -L -n $((frames + 1)) vcan0 >"$log" &
dump=$!

# Send only once candump's socket is bound (guest_lib.sh).
wait_for "candump bound to vcan0" candump_bound

cansend vcan0 123#DEADBEEF
# Fixed ID and length, incrementing payload: frame i carries i as a
# little-endian 64-bit value.
cangen vcan0 -n $frames -g 1 -p 100 -I 42A -L 8 -D i
wait $dump
echo "candump logged $(wc -l <"$log") frames"
