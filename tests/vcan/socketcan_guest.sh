#!/bin/sh
# can_socketcan_check on the guest's vcan0, with candump -L recording the
# bus beside it (every data frame, and error frames by the ',#FFFFFFFF'
# error mask: candump's -e is a display option that -L refuses); then the
# check decodes that recording (--trace), and the error frames it injected
# must be in it as error frames. Then socketcan_link_probe (it removes vcan0).
set -eu
. /vcan/guest_lib.sh
log=$VCAN_OUT/socketcan_check.log

timeout 60 candump -L vcan0,0:0,#FFFFFFFF >"$log" &
dump=$!
wait_for "candump bound to vcan0" candump_bound

status=0
# Timers fire late in the guest (docs/vcan.md: 10 ms waits returned up to
# 6.4 ms late under TCG); returning early is still held to 2 ms.
can_socketcan_check --late-tolerance-us 20000 vcan0 || status=$?
kill -INT $dump
wait $dump || true
[ $status -eq 0 ] || exit $status

can_socketcan_check --trace "$log"
# candump -e shows what the other sockets received: the bus-off
# (CAN_ERR_BUSOFF 0x40) and restarted (CAN_ERR_RESTARTED 0x100) error
# frames the check wrote, as error frames (CAN_ERR_FLAG 0x20000000).
for class in 20000040 20000100; do
  grep -q " vcan0 $class#" "$log" || { echo "FAIL no error frame $class# in the candump log"; exit 1; }
done
echo "ok   candump saw the injected error frames as error frames"

# Last, as it deletes vcan0: libsocketcan on vcan0, the link down and gone.
socketcan_link_probe
