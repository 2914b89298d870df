# Shell functions for the guest scripts, carried in as /vcan/guest_lib.sh
# (softgrasp_add_vcan_test FILES) and sourced by them.

# wait_for WHAT COMMAND...: runs COMMAND every 50 ms until it succeeds;
# after 10 s prints "WHAT: not within 10 s" and exits the script with 1.
wait_for() {
  what=$1
  shift
  tries=0
  until "$@"; do
    tries=$((tries + 1))
    [ $tries -le 200 ] || { echo "$what: not within 10 s"; exit 1; }
    sleep 0.05
  done
}

# candump's socket is bound: its receiver (no id filter, so in the rx_all
# list) shows in procfs. Send only after this, or candump misses frames.
candump_bound() {
  grep -q '^ *vcan0 .* raw$' /proc/net/can/rcvlist_all
}
