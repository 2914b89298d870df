#!/bin/sh
# The CANopen master against the simulated drives over the kernel's vcan0:
# candump records the bus, canopen_sim_responder runs the six joints and the
# gripper, canopen_vcan_master boots and cycles them and checks the
# feedback. The host then checks the recording (canopen_vcan_check.sh).
set -eu
. /vcan/guest_lib.sh
log=$VCAN_OUT/canopen_vcan.log
# The SYNC period here. One TCG vCPU cannot hold the arm's 1 ms: a cycle of
# seven drives costs the master ~0.57 ms and the responder ~0.7 ms of guest
# CPU (docs/vcan.md, "canopen_vcan"). The host's check reads it from the file.
period_us=${CANOPEN_VCAN_PERIOD_US:-4000}
echo "$period_us" >"$VCAN_OUT/period_us"
# Room for a few hundred ms of frames in each socket (SO_RCVBUF is capped here).
echo 4194304 >/proc/sys/net/core/rmem_max

# -r: candump's socket holds ~4 MB of frames, not the default ~200 (a guest
# stall of some 20 ms lost frames from the recording at a 2 ms period).
timeout 60 candump -L -r 4194304 vcan0 >"$log" &
dump=$!
wait_for "candump bound to vcan0" candump_bound

canopen_sim_responder --interface vcan0 --ready /tmp/responder.ready --duration 50 >/tmp/responder.out 2>&1 &
responder=$!
wait_for "canopen_sim_responder ready" test -e /tmp/responder.ready

status=0
canopen_vcan_master --interface vcan0 --period-us "$period_us" || status=$?
kill -TERM $responder
wait $responder || { echo "canopen_sim_responder failed"; status=1; }
cat /tmp/responder.out
kill -INT $dump
wait $dump || true
echo "candump recorded $(wc -l <"$log") frames"
exit $status
