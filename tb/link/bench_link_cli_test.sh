#!/usr/bin/env bash
# `transray bench-link` end to end: one JSON object with the required fields, the three
# fidelities agree, bad options exit 2 without leaving a VCD behind.
set -u
exe=$1
# shellcheck source=../common/cli_check.sh
source "$(dirname "$0")/../common/cli_check.sh"

for f in message character bit; do
  "$exe" bench-link --protocol ds --rate 100000000 --bytes 1000 --bidirectional --hops 2 \
    --fidelity "$f" >"$tmp/$f.json" 2>"$tmp/$f.err"
  check "$f exit 0" "[ $? -eq 0 ]"
  check "$f one line" "[ \$(wc -l <'$tmp/$f.json') -eq 1 ]"
  for k in bytes simulated_seconds payload_MBps host_seconds protocol rate fidelity hops events; do
    check "$f has $k" "grep -q '\"$k\":' '$tmp/$f.json'"
  done
  check "$f verified" "grep -q '\"verified\":true' '$tmp/$f.json'"
  grep -o '"simulated_ps":[0-9]*' "$tmp/$f.json" >"$tmp/$f.t"
done
check "bit level reports wire bits/s" "grep -q '\"wire_bits_per_host_second\":' '$tmp/bit.json'"
check "message == character" "cmp -s '$tmp/message.t' '$tmp/character.t'"
check "message == bit" "cmp -s '$tmp/message.t' '$tmp/bit.t'"
check "DS both ways, 2 hops: 105065000 ps" "grep -q ':105065000' '$tmp/message.t'"

"$exe" bench-link --protocol os --rate 20000000 --bytes 20 --fidelity bit \
  --vcd "$tmp/w.vcd" --trace 'top.link0.os.*' >/dev/null
check "vcd written" "grep -q 'data0' '$tmp/w.vcd' && grep -q enddefinitions '$tmp/w.vcd'"
check "vcd only matching" "! grep -q busy '$tmp/w.vcd'"

bad() {
  "$exe" bench-link "$@" >"$tmp/bad.out" 2>"$tmp/bad.err"
  local rc=$?
  check "bad input ($*) exits 2" "[ $rc -eq 2 ]"
  check "bad input ($*) explains" "[ -s '$tmp/bad.err' ]"
  check "bad input ($*) no stdout" "[ ! -s '$tmp/bad.out' ]"
}
bad --protocol xx --rate 10000000 --bytes 1
bad --protocol os --rate 7000000 --bytes 1
bad --protocol ds --rate 100000000
bad --protocol ds --rate 100000000 --bytes 0
bad --protocol ds --rate 100000000 --bytes 5 --fidelity fast
bad --protocol ds --rate 100000000 --bytes 5 --trace 'top.*'
bad --protocol os --rate 20000000 --bytes 5 --fidelity bit --ack-delay-bits 1 --vcd "$tmp/x.vcd" --trace '*'
check "no half-made vcd" "[ ! -e '$tmp/x.vcd' ]"
# A delay past simulated time's 64-bit picosecond range wrapped (a transfer "finished"
# at 2^63 ps); refused like any other bad parameter.
bad --protocol os --rate 20000000 --bytes 10 --ack-delay-bits 1e300
bad --protocol os --rate 20000000 --bytes 10 --hop-delay-bits 1e14 --hops 1
exit $fail
