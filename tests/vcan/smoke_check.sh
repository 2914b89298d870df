#!/usr/bin/env bash
# The vcan smoke test, host side: OUTDIR/candump.log (smoke_guest.sh) must
# hold exactly the frames sent, in order, in candump's -L log format:
#   (<seconds>.<6-digit microseconds>) vcan0 <id>#<data>
# with <id> 3 hex digits (standard) or 8 (extended), <data> 0-8 bytes as
# uppercase hex pairs, and timestamps that never go back.
set -euo pipefail
log=$1/candump.log
[[ -f "$log" ]] || { echo "smoke_check: $log missing" >&2; exit 1; }

expected=("123#DEADBEEF")
for i in $(seq 0 15); do
  expected+=("$(printf '42A#%02X00000000000000' "$i")")
done

line_re='^\(([0-9]+)\.([0-9]{6})\) vcan0 (([0-9A-F]{3}|[0-9A-F]{8})#([0-9A-F]{2}){0,8})$'
n=0 prev=0 fail=0
while IFS= read -r line; do
  if [[ ! "$line" =~ $line_re ]]; then
    echo "smoke_check: line $((n + 1)) is not in candump's log format: '$line'" >&2
    fail=1
    break
  fi
  ts=$((10#${BASH_REMATCH[1]} * 1000000 + 10#${BASH_REMATCH[2]}))
  if ((ts < prev)); then
    echo "smoke_check: line $((n + 1)): timestamp goes back: '$line'" >&2
    fail=1
  fi
  prev=$ts
  if [[ "${BASH_REMATCH[3]}" != "${expected[n]:-<none>}" ]]; then
    echo "smoke_check: frame $((n + 1)) is ${BASH_REMATCH[3]}, expected ${expected[n]:-no more frames}" >&2
    fail=1
  fi
  n=$((n + 1))
done <"$log"
if ((n != ${#expected[@]})); then
  echo "smoke_check: $n frames in $log, expected ${#expected[@]}" >&2
  fail=1
fi
((fail == 0)) || { cat "$log" >&2; exit 1; }
echo "smoke_check: $log holds the ${#expected[@]} frames sent, in candump -L format"
