#!/usr/bin/env bash
# `transray machine`: the description of a configuration, its effective JSON (the same
# as a render's stats call `machine`), the traceable signals, and a refusal.
set -u
exe=$1
configs=$2
scene=$3
# shellcheck source=../common/cli_check.sh
source "$(dirname "$0")/../common/cli_check.sh"

"$exe" machine --arch "$configs/supernode64.json" >"$tmp/d.out"
check "describe exit 0" "[ $? -eq 0 ]"
check "194 transputers" "grep -q 'transputers  194: 64 workers, 128 routers (2 per worker)' '$tmp/d.out'"
check "a node's links" "grep -q 'worker \[row router column router LBU crossbar display switch\]' '$tmp/d.out'"
check "grid links counted" "grep -q 'links        320 on the grid' '$tmp/d.out'"
"$exe" machine --arch "$configs/grid2x2.json" >"$tmp/e.out"
check "the base file named" "grep -q '^  extends     .*configs/supernode64.json\$' '$tmp/e.out' && ! grep -q 'extends' '$tmp/d.out'"
"$exe" machine --arch "$configs/grid2x2.json" --link ds --link-rate 100e6 --set link.cable_delay_seconds=50ns \
  --set link.ds_rx_buffer_fcts=2 >"$tmp/l.out"
check "links' buffers and cable described" "grep -q 'links        16 on the grid, ds at 100 Mbit/s, message fidelity, 16-character receive buffers, 0.05 us of cable each way\$' '$tmp/l.out' \
  && grep -q 'links        320 on the grid, os at 20 Mbit/s, message fidelity\$' '$tmp/d.out'"
check "T800 cycle table described" "grep -q 'T800 cycles  FP add/mul/div/sqrt/cmp 8/12/18/75/6 (REAL64 8/20/33/140/6), integer alu/mul/branch 2/38/3, 50 % of integer cycles under the FPU; switch 10, channel 20, link 20' '$tmp/d.out'"
check "control bus described" "grep -q 'control bus  the master and 64 worker registers, 1.5 us a register access' '$tmp/d.out'"
check "display replies described" "grep -q 'workers reply with resolved pixels (6 bytes)' '$tmp/d.out'"
"$exe" machine --arch "$configs/supernode64.json" --set display.reply=sums | grep -q 'workers reply with slot sums (32 bytes)'
check "sum replies described" "[ $? -eq 0 ]"
"$exe" machine --arch "$configs/grid2x2.json" --routers 0 --set display.enabled=false --set lbu.enabled=false \
  --grid 4x4 >"$tmp/d2.out"
check "overrides named" "grep -q 'overridden   --routers 0 --set display.enabled=false --set lbu.enabled=false --grid 4x4' '$tmp/d2.out'"
check "overrides applied" "grep -q '16 workers, 0 routers' '$tmp/d2.out' && grep -q 'worker \[east west south north\]' '$tmp/d2.out' && grep -q 'LBU          none' '$tmp/d2.out'"
# A mesh: the 8 + 8 links that would wrap round the rows and columns are not cabled.
"$exe" machine --arch "$configs/supernode64.json" --set topology=mesh --set regions.allocation=folded >"$tmp/d5.out"
check "mesh described" "grep -q '64 (8x8 mesh), distributed strategy, uniform regions (folded allocation)' '$tmp/d5.out' && grep -q 'links        304 on the grid' '$tmp/d5.out'"
check "torus described" "grep -q '64 (8x8 torus), distributed strategy, uniform regions (wrapped allocation)' '$tmp/d.out'"
check "LBU partners described" "grep -q 'pairs at disparity 4 with the least loaded free worker' '$tmp/d.out' && \
  \"\$exe\" machine --arch '$configs/supernode64.json' --set lbu.pairing=nearest | grep -q 'with the nearest free worker'"
# network=switched: no routers and no grid links; the crossbar carries the rays.
"$exe" machine --arch "$configs/supernode64.json" --set network=switched --routers 0 --set lbu.enabled=false >"$tmp/d3.out"
check "switched network described" "grep -q 'worker \[LBU crossbar display switch\]' '$tmp/d3.out' && grep -q 'links        0 on the grid' '$tmp/d3.out' && grep -q 'rays         switched: the master joins two workers through the 72-port crossbar for each communication' '$tmp/d3.out'"
"$exe" machine --arch "$configs/supernode64-switched.json" --set switched.request=fullest --set switched.both_ways=true >"$tmp/d4.out"
check "switched policies described" "grep -q 'workers ask for their fullest queue, frames go both ways; no LBU' '$tmp/d4.out'"

"$exe" machine --arch "$configs/grid2x2.json" --grid 1x2 --json >"$tmp/m.json"
check "json exit 0" "[ $? -eq 0 ]"
"$exe" render "$scene" --arch "$configs/grid2x2.json" --grid 1x2 --resolution 4x4 --out "$tmp/r.png" \
  --stats "$tmp/r.json" --progress off >/dev/null
# The same object: the stats' copy is indented one level and ends in a comma.
check "json is the stats' machine" "cmp -s <(sed 's/^ *//' '$tmp/m.json') <(block '$tmp/r.json' machine | sed '1s/.*/{/; \$s/.*/}/; s/^ *//')"

"$exe" machine --arch "$configs/grid2x2.json" --signals 'n0_0*' >"$tmp/s.out" 2>"$tmp/s.err"
check "signals exit 0" "[ $? -eq 0 ]"
check "node 0's CPUs" "[ \"\$(cat '$tmp/s.out')\" = \"\$(printf 'n0_0_w.cpu.busy\nn0_0_rx.cpu.busy\nn0_0_ry.cpu.busy')\" ]"
"$exe" machine --arch "$configs/grid2x2.json" --signals 'ctrlbus.*' >"$tmp/c.out"
check "the control bus's waveforms are traceable" "[ \"\$(cat '$tmp/c.out')\" = \"\$(printf 'ctrlbus.master\nctrlbus.worker')\" ]"
check "wires explained" "grep -q 'exist at bit fidelity' '$tmp/s.err'"
"$exe" machine --arch "$configs/grid2x2.json" --signals >"$tmp/all.out" 2>/dev/null
check "every signal by default" "grep -q '^link_0_0_0_0_1_0.busy0\$' '$tmp/all.out' && grep -q '^display_switch.xbar.out0\$' '$tmp/all.out'"
check "no wires at message fidelity" "! grep -q '\.os\.data' '$tmp/all.out'"
"$exe" machine --arch "$configs/grid2x2.json" --fidelity bit --signals '*.os.data0' >"$tmp/b.out" 2>/dev/null
check "wires at bit fidelity" "grep -q '^link_0_0_0_0_1_0.os.data0\$' '$tmp/b.out'"

"$exe" machine --arch "$configs/grid2x2.json" --grid 0x2 >/dev/null 2>"$tmp/bad.err"
check "bad grid exits 2" "[ $? -eq 2 ] && grep -q 'grid.rows (from --grid)' '$tmp/bad.err'"
exit $fail
