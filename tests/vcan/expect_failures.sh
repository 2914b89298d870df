#!/usr/bin/env bash
# The vcan harness reports what goes wrong instead of passing or hanging:
# a missing kernel is named, a failing guest script's status and output
# come back (with the console), a hung guest is stopped at --timeout, and
# smoke_check.sh rejects a log that is not exactly the frames sent.
# Usage: expect_failures.sh WORK_DIR   (the harness's --work; scratch in WORK_DIR/failures)
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
guest=$here/../../scripts/vcan-guest.sh
cache=$1
work=$1/failures
rm -rf "$work"
mkdir -p "$work"
fails=0

expect() { # expect DESCRIPTION STATUS WANTED_STATUS FILE PATTERN
  if [[ "$2" -ne "$3" ]] || ! grep -qE -- "$5" "$4"; then
    echo "FAIL: $1: exit $2 (wanted $3), output:" >&2
    cat "$4" >&2
    fails=$((fails + 1))
  else
    echo "ok: $1"
  fi
}

SOFTGRASP_VCAN_KERNEL_DIR=$work/no-such-dir "$guest" --work "$work" --script "$here/smoke_guest.sh" \
  >"$work/nokernel.txt" 2>&1
expect "missing kernel named" $? 1 "$work/nokernel.txt" "no guest kernel in $work/no-such-dir"

cat >"$work/exit7.sh" <<'GUEST'
echo "guest says hello"
echo kept >"$VCAN_OUT/kept.txt"
exit 7
GUEST
"$guest" --work "$cache" --name failures-exit7 --script "$work/exit7.sh" --out "$work/exit7-out" >"$work/exit7.txt" 2>&1
status=$?
expect "guest status 7 is the harness's status" $status 7 "$work/exit7.txt" "^guest says hello"
expect "a failed guest's console is printed" 7 7 "$work/exit7.txt" "^---- vcan-guest: console"
if [[ "$(cat "$work/exit7-out/kept.txt" 2>/dev/null)" == kept ]]; then
  echo "ok: a failed guest's \$VCAN_OUT files come back"
else
  echo "FAIL: \$VCAN_OUT/kept.txt did not come back to $work/exit7-out" >&2
  fails=$((fails + 1))
fi

echo "sleep 600" >"$work/hang.sh"
start=$(date +%s)
"$guest" --work "$cache" --name failures-hang --script "$work/hang.sh" --timeout 15 >"$work/hang.txt" 2>&1
status=$?
expect "a hung guest is stopped at --timeout" $status 1 "$work/hang.txt" "did not power off within 15 s"
if (($(date +%s) - start > 40)); then
  echo "FAIL: the hung guest took $(($(date +%s) - start)) s to stop (--timeout 15)" >&2
  fails=$((fails + 1))
fi

mkdir -p "$work/badlog"
{
  echo "(1797548537.657572) vcan0 123#DEADBEEF"
  for i in $(seq 0 14); do printf '(1797548537.7%05d) vcan0 42A#%02X00000000000000\n' "$i" "$i"; done
} >"$work/badlog/candump.log"
"$here/smoke_check.sh" "$work/badlog" >"$work/badlog.txt" 2>&1
expect "smoke_check rejects a missing frame" $? 1 "$work/badlog.txt" "16 frames in .*, expected 17"
sed -i 's/DEADBEEF/deadbeef/' "$work/badlog/candump.log"
"$here/smoke_check.sh" "$work/badlog" >"$work/badlog.txt" 2>&1
expect "smoke_check rejects lowercase hex" $? 1 "$work/badlog.txt" "not in candump's log format"

((fails == 0)) || exit 1
echo "expect_failures: all failures reported as they should be"
