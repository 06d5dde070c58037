#!/usr/bin/env bash
# `transray render --arch` end to end: the machine's PNG and stats document against the
# native run's (the same image; the native keys with the same values where they describe
# the frame rather than the driver), the machine's own keys, and a refused configuration
# that leaves nothing behind.
set -u
exe=$1
scene=$2
arch=$3
# shellcheck source=../common/cli_check.sh
source "$(dirname "$0")/../common/cli_check.sh"


"$exe" render "$scene" --native --resolution 16x16 --out "$tmp/n.png" --stats "$tmp/n.json" >/dev/null
check "native exit 0" "[ $? -eq 0 ]"
"$exe" render "$scene" --arch "$arch" --resolution 16x16 --out "$tmp/m.png" --stats "$tmp/m.json" \
  --progress off >"$tmp/m.out"
check "machine exit 0" "[ $? -eq 0 ]"
check "same image" "cmp -s '$tmp/n.png' '$tmp/m.png'"
check "summary names the image" "grep -q 'm.png' '$tmp/m.out'"
check "summary breaks the workers' time down" "grep -q \"^  workers' time: before first step [0-9.]* %, computing [0-9.]* %, other processes [0-9.]* %, idle between steps [0-9.]* %, after last step [0-9.]* %\$\" '$tmp/m.out'"
# --progress on draws the bar on stderr even when it is not a terminal, and ends full.
"$exe" render "$scene" --arch "$arch" --resolution 8x8 --out "$tmp/p.png" --progress on >/dev/null 2>"$tmp/p.err"
check "progress bar drawn, ends full" "tr '\\r' '\\n' <'$tmp/p.err' | grep -q '^\[#*\] .* ms simulated, 64/64 pixels, host 0:0'"
"$exe" render "$scene" --arch "$arch" --resolution 8x8 --out "$tmp/q.png" --progress off >/dev/null 2>"$tmp/q.err"
check "no progress bar when off" "! grep -q 'pixels' '$tmp/q.err'"

for k in rays intersection_tests intersection_tests_by_kind cells_visited subregion_entries \
         contributions effects grid primitives depth spp precision sampling; do
  block "$tmp/n.json" "$k" >"$tmp/n.$k"
  block "$tmp/m.json" "$k" >"$tmp/m.$k"
  check "native has $k" "[ -s '$tmp/n.$k' ]"
  check "machine $k equals native" "cmp -s '$tmp/n.$k' '$tmp/m.$k'"
done
check "primitives counted" "! grep -q '\"total\": 0' '$tmp/m.primitives'"
check "grid described" "! grep -q '\"cells\": 0' '$tmp/m.grid'"
block "$tmp/m.json" ops >"$tmp/m.ops"
check "machine op counts" "grep -q '\"fp_mul\": [1-9]' '$tmp/m.ops'"
for k in simulated_seconds last_pixel_seconds host_seconds setup_seconds host_memory workers routers links \
         messages conservation parallel_efficiency charged_work_seconds frame_finished machine; do
  check "machine has $k" "grep -q '^  \"$k\":' '$tmp/m.json'"
done
# efficiency_breakdown: five shares of workers x simulated time, none negative, that add
# up to 1; the computing share is parallel_efficiency but for the stepping process's
# cycles outside its span of steps.
json_number() { block "$1" "$2" | sed 's/.*: //; s/,$//'; }  # FILE.json KEY: a top-level number
breakdown_ok() {  # FILE.json: prints "sum computing efficiency" if every share is in [0, 1]
  block "$1" efficiency_breakdown | awk -v eff="$(json_number "$1" parallel_efficiency)" '
    /": [-0-9]/ { v = $2; sub(/,$/, "", v); if (v < 0 || v > 1) bad = 1; s += v; if ($1 ~ /computing/) c = v; ++n }
    END { if (!bad && n == 5) printf "%.9f %s %s\n", s, c, eff }'
}
read -r bsum bcomp beff <<<"$(breakdown_ok "$tmp/m.json")"
check "breakdown has five shares in [0, 1]" "[ -n '$bsum' ]"
check "breakdown adds up to 1" "awk 'BEGIN { exit !($bsum > 0.999999 && $bsum < 1.000001) }'"
check "breakdown computing is the efficiency (distributed)" "awk 'BEGIN { d = $bcomp - $beff; exit !(d <= 0 && d > -0.001) }'"
"$exe" render "$scene" --arch "$arch" --strategy farm --resolution 8x8 --out "$tmp/f.png" --stats "$tmp/f.json" \
  --progress off >/dev/null
read -r fsum fcomp feff <<<"$(breakdown_ok "$tmp/f.json")"
check "farm breakdown adds up to 1" "[ -n '$fsum' ] && awk 'BEGIN { exit !($fsum > 0.999999 && $fsum < 1.000001) }'"
check "farm breakdown computing is the efficiency" "awk 'BEGIN { d = $fcomp - $feff; exit !(d <= 0 && d > -0.001) }'"
# CPU time by firmware process role: the compute processes' is the charged work; the
# workers' other roles and the routers' are there too.
role_seconds() { block "$1" "$2" | awk -v k="\"$3\":" '$1 == k { v = $2; sub(/,$/, "", v); print v }'; }
check "process roles: compute is the charged work" "awk -v a=\"\$(role_seconds '$tmp/m.json' worker_process_seconds compute)\" \
  -v b=\"\$(json_number '$tmp/m.json' charged_work_seconds)\" 'BEGIN { exit !(a > 0 && (a - b) * (a - b) < 1e-18 * b * b) }'"
# The farm process polls its control registers itself: that time is its workers'
# control_seconds, not charged work (the distributed workers poll in their control process).
control_sum() { awk -F': ' '/"control_seconds":/ { v = $2; sub(/,$/, "", v); s += v } END { printf "%.12g\n", s }' "$1"; }
check "farm: charged work and control polls are the farm process's time" "awk -v f=\"\$(role_seconds '$tmp/f.json' worker_process_seconds farm)\" \
  -v c=\"\$(control_sum '$tmp/f.json')\" -v b=\"\$(json_number '$tmp/f.json' charged_work_seconds)\" \
  'BEGIN { d = f - b - c; exit !(c > 0 && b > 0 && d * d < 1e-18 * f * f) }'"
check "distributed: no control polls in the compute process" "[ \"\$(control_sum '$tmp/m.json')\" = 0 ]"
check "process roles: the mux and the routers' switch" "[ -n \"\$(role_seconds '$tmp/m.json' worker_process_seconds mux)\" ] && \
  [ -n \"\$(role_seconds '$tmp/m.json' router_process_seconds switch)\" ]"
# One chunk for four workers: three never step, so at least three quarters of the
# workers' time is before a first step.
"$exe" render "$scene" --arch "$arch" --strategy farm --set farm.chunk_pixels=64 --resolution 8x8 --out "$tmp/f1.png" \
  --stats "$tmp/f1.json" --progress off >/dev/null
check "farm, one chunk: three workers wait all frame" \
  "block '$tmp/f1.json' efficiency_breakdown | awk '/before_first_step/ { v = \$2; sub(/,\$/, \"\", v); ok = v >= 0.75 } END { exit !ok }'"
check "every worker's span of steps" "[ \$(grep -c '\"first_step_seconds\":' '$tmp/m.json') -eq 4 ] && [ \$(grep -c '\"last_step_seconds\":' '$tmp/m.json') -eq 4 ]"
# Every network link and router is listed: grid2x2 has 16 links and 8 routers, and each
# routed some frames.
check "every link listed" "[ \$(grep -c '\"bytes_a_to_b\":' '$tmp/m.json') -eq 16 ]"
check "every router listed" "[ \$(grep -c '\"max_queued\":' '$tmp/m.json') -eq 8 ]"
check "every router routed" "! grep -q '\"frames_routed\": 0,' '$tmp/m.json'"
# Each router's queueing: a mean no larger than its maximum, some frames waiting, and the
# machine-wide figures among the messages.
# (Keys in alphabetical order: each router's max comes just before its mean.)
check "router queue waits: mean <= max, some wait" "block '$tmp/m.json' routers | awk -F': ' '
  /\"queue_wait_max_seconds\"/ { gsub(/,/, \"\", \$2); mx = \$2 + 0; if (mx > 0) any = 1 }
  /\"queue_wait_mean_seconds\"/ { gsub(/,/, \"\", \$2); if (\$2 + 0 > mx) bad = 1; n++ }
  END { exit bad || !any || n != 8 }'"
check "machine-wide queue wait reported" "block '$tmp/m.json' messages | grep -q '\"router_queue_wait_mean_seconds\": [0-9]' \
  && block '$tmp/m.json' messages | grep -q '\"router_queue_wait_max_seconds\": [0-9]'"
# The display's replies: resolved pixels (6 bytes each, plus 8 bytes of request and count
# a poll) for 16x16 pixels, and what --set display.reply=sums sends (32 bytes a slot).
check "display replies are pixels" "block '$tmp/m.json' messages | grep -q '\"display_reply\": \"pixels\"'"
display_bytes() { block "$1" messages | awk -F': ' '/"display_bytes"/ { gsub(/,/, "", $2); b = $2 }
  /"display_polls"/ { gsub(/,/, "", $2); p = $2 } END { print b - 8 * p }'; }
check "6 bytes a pixel" "[ \"\$(display_bytes '$tmp/m.json')\" = $((16 * 16 * 6)) ]"
"$exe" render "$scene" --arch "$arch" --resolution 16x16 --out "$tmp/s.png" --stats "$tmp/s.json" \
  --progress off --set display.reply=sums >/dev/null
check "sums: same image" "cmp -s '$tmp/n.png' '$tmp/s.png'"
check "sums reported" "block '$tmp/s.json' messages | grep -q '\"display_reply\": \"sums\"'"
# A mesh with blocked regions: the same image; the summary line and the network picture
# name the mesh.
"$exe" render "$scene" --arch "$arch" --resolution 16x16 --out "$tmp/mesh.png" --stats "$tmp/mesh.json" \
  --progress off --set topology=mesh --set regions.allocation=blocked --network-svg "$tmp/mesh.svg" >"$tmp/mesh.out"
check "mesh: same image" "cmp -s '$tmp/n.png' '$tmp/mesh.png'"
check "mesh: named" "grep -q '(2x2 mesh distributed, os links' '$tmp/mesh.out' && grep -q '(2x2 mesh): load and link traffic' '$tmp/mesh.svg'"
check "mesh: in the stats" "block '$tmp/mesh.json' machine | grep -q '\"topology\": \"mesh\"' && block '$tmp/mesh.json' machine | grep -q '\"allocation\": \"blocked\"'"
# network=switched: the same image; the crossbar connections counted, no router frames,
# each worker's share listed, and the summary line says what the crossbar carried.
"$exe" render "$scene" --arch "$arch" --resolution 16x16 --out "$tmp/sw.png" --stats "$tmp/sw.json" \
  --progress off --set network=switched --routers 0 --set lbu.enabled=false >"$tmp/sw.out"
check "switched: same image" "cmp -s '$tmp/n.png' '$tmp/sw.png'"
check "switched: connections counted" "block '$tmp/sw.json' messages | grep -q '\"switched_connections\": [1-9]' \
  && block '$tmp/sw.json' messages | grep -q '\"router_frames_routed\": 0,' \
  && block '$tmp/sw.json' messages | grep -q '\"switched_wait_mean_seconds\": [0-9]'"
check "switched: per worker" "[ \$(grep -c '\"frames_out\":' '$tmp/sw.json') -eq 4 ]"
check "switched: summary line" "grep -q 'frames in [0-9]* crossbar connections' '$tmp/sw.out'"
# Its timeline: each connection at both of its ends, so the switched_connected column
# adds up to twice the connections' held time; the SVG maps them.
"$exe" render "$scene" --arch "$arch" --resolution 16x16 --out "$tmp/swt.png" --stats "$tmp/swt.json" \
  --progress off --set network=switched --routers 0 --set lbu.enabled=false --timeline "$tmp/swt.csv" \
  --timeline-svg "$tmp/swt.svg" >/dev/null
held=$(block "$tmp/swt.json" messages | awk -F': ' '/"switched_held_seconds":/ { gsub(/,/, "", $2); print $2 }')
check "switched timeline: both ends of every connection" "awk -F, -v h='$held' 'NR > 1 { if (\$14 < 0 || \$14 > 1.000001) bad = 1; s += \$14 * 1e-3 }
  END { d = s - 2 * h; if (d < 0) d = -d; exit bad || !(h > 0 && d <= 1e-9 + 1e-6 * h) }' '$tmp/swt.csv'"
check "switched timeline: mapped" "grep -q 'crossbar connections (network=switched)' '$tmp/swt.svg'"
check "32 bytes a slot" "[ \"\$(display_bytes '$tmp/s.json')\" = $((16 * 16 * 32)) ]"
# The load summary is the workers' own figures: the busiest one's busy_seconds, and the mean.
busy_max=$(block "$tmp/m.json" workers | awk -F': ' '/"busy_seconds":/ { gsub(/,/, "", $2); if ($2 + 0 > m) m = $2 + 0 }
  END { printf "%.9g", m }')
busy_mean=$(block "$tmp/m.json" workers | awk -F': ' '/"busy_seconds":/ { gsub(/,/, "", $2); s += $2; n++ }
  END { printf "%.9g", s / n }')
check "worker load summarised" "block '$tmp/m.json' worker_load | awk -F': ' -v m='$busy_max' -v a='$busy_mean' '
  /\"busy_max_seconds\"/ { gsub(/,/, \"\", \$2); x = \$2 } /\"busy_mean_seconds\"/ { gsub(/,/, \"\", \$2); y = \$2 }
  /\"busy_max_over_mean\"/ { gsub(/,/, \"\", \$2); r = \$2 }
  END { d = x - m; e = y - a; f = r - m / a; exit !(m > 0 && d * d < 1e-18 && e * e < 1e-18 && f * f < 1e-12 && r >= 1) }'"
busiest=$(block "$tmp/m.json" worker_load | awk -F': ' '/"busiest_worker":/ { gsub(/,/, "", $2); print $2 }')
check "summary names the busiest worker" "grep -q \"^  busiest worker: w$busiest, [0-9.]*x the mean ray work ([0-9.]* s against [0-9.]* s)\$\" '$tmp/m.out'"
# Scheduler activity for each of the 4 workers and 8 router T800s, and the build's provenance.
check "worker memory summarised" "grep -q '\"db_bytes_max\": [1-9]' '$tmp/m.json' && grep -q '\"peak_bytes_max\": [1-9]' '$tmp/m.json'"
check "every T800's scheduler listed" "[ \$(grep -c '\"context_switches\": [1-9]' '$tmp/m.json') -eq 12 ]"
# exact pre-emption (rewind, the default): no high process is seen late
check "no late pre-emption with rewind" "[ \$(grep -c '\"late_preemptions\": 0,' '$tmp/m.json') -eq 12 ]"
check "workers pre-empted" "grep -q '\"preemptions\": [1-9]' '$tmp/m.json'"
check "build provenance" "grep -q '\"systemc\": \"2\.3' '$tmp/m.json' && grep -q '\"commit\": \"' '$tmp/m.json'"
# On Linux both host-memory figures are read: a process of this size has megabytes of each.
block "$tmp/m.json" host_memory >"$tmp/m.host_memory"
check "host memory measured" "grep -q '\"pss_after_setup_bytes\": [1-9][0-9]\{6,\}' '$tmp/m.host_memory' && grep -q '\"peak_rss_bytes\": [1-9][0-9]\{6,\}' '$tmp/m.host_memory'"
check "native has no machine keys" "! grep -q '\"simulated_seconds\"' '$tmp/n.json'"

# Overrides before the scene, the usual order of a hand-typed command: each takes one
# value, so SCENE stays the positional (the overrides reach the run: a 1x1 grid).
"$exe" render --arch "$arch" --grid 1x1 --set router.buffers_per_class=2 "$scene" --resolution 8x8 \
  --out "$tmp/o.png" --stats "$tmp/o.json" --progress off >/dev/null 2>"$tmp/o.err"
check "overrides before the scene exit 0" "[ $? -eq 0 ]"
check "overrides applied" "grep -q '\"buffers_per_class\": 2' '$tmp/o.json' && grep -q '\"rows\": 1' '$tmp/o.json'"

# A --trace pattern that names no signal is said before the run, which still runs.
"$exe" render "$scene" --arch "$arch" --resolution 8x8 --vcd "$tmp/t.vcd" --trace '*.busy*,no.such.signal*' \
  --out "$tmp/t.png" --progress off >/dev/null 2>"$tmp/t.err"
check "unmatched trace exit 0" "[ $? -eq 0 ] && [ -s '$tmp/t.png' ] && [ -s '$tmp/t.vcd' ]"
check "unmatched trace named" "grep -q \"pattern 'no.such.signal\\*' matches none\" '$tmp/t.err'"
check "matched trace not named" "! grep -q \"'\\*.busy\\*'\" '$tmp/t.err'"

# --trace given twice: the patterns add up, the same waveform as one comma-separated list
# (and the scene after it stays the positional).
"$exe" render --arch "$arch" --vcd "$tmp/t2.vcd" --trace '*.busy*' --trace 'no.such.signal*' "$scene" \
  --resolution 8x8 --out "$tmp/t2.png" --progress off >/dev/null 2>"$tmp/t2.err"
check "repeated trace exit 0" "[ $? -eq 0 ]"
check "repeated trace = one list" "cmp -s <(undated '$tmp/t.vcd') <(undated '$tmp/t2.vcd')"
check "repeated trace names the unmatched" "grep -q \"pattern 'no.such.signal\\*' matches none\" '$tmp/t2.err'"

# A --trace pattern that names one link's wires builds that link at bit fidelity (the
# only one with wires) and leaves the rest at message fidelity: the waveform has the
# wires toggling, and the frame is the all-message machine's to the picosecond (OS, and
# DS-links at the same rate).
same_but_fidelity() {  # A.json B.json LINK: the same frame, and LINK the one link at bit fidelity
  local k
  for k in simulated_seconds last_pixel_seconds rays intersection_tests contributions workers routers messages \
           conservation parallel_efficiency; do
    cmp -s <(block "$1" $k) <(block "$2" $k) || return 1
  done
  cmp -s <(block "$1" links | grep -v '"fidelity"') <(block "$2" links | grep -v '"fidelity"') || return 1
  # links.each[]: "fidelity" comes just before "name" (keys in order)
  [ "$(block "$2" links | awk '/"fidelity": "bit"/ { getline; sub(/.*"name": "/, ""); sub(/".*/, ""); print }')" = "$3" ]
}
same_but_fidelity_none() {  # A.json B.json: the same frame, network links included
  local k
  for k in simulated_seconds last_pixel_seconds rays intersection_tests contributions workers routers messages \
           conservation parallel_efficiency links; do
    cmp -s <(block "$1" $k) <(block "$2" $k) || return 1
  done
}
for proto in os ds; do
  wire=data0; [ $proto = ds ] && wire=d0
  "$exe" render "$scene" --arch "$arch" --link $proto --resolution 8x8 --out "$tmp/wm.png" --stats "$tmp/wm.json" \
    --progress off >/dev/null
  "$exe" render "$scene" --arch "$arch" --link $proto --resolution 8x8 --out "$tmp/wb.png" --stats "$tmp/wb.json" \
    --vcd "$tmp/wb.vcd" --trace "link_0_0_0_0_1_0.$proto.*" --progress off >/dev/null 2>"$tmp/wb.err"
  check "$proto wire trace exit 0" "[ $? -eq 0 ] && [ ! -s '$tmp/wb.err' ]"
  check "$proto wire traced" "grep -q '\$var wire *1 .* $wire ' '$tmp/wb.vcd'"
  check "$proto wire toggles" "[ \$(grep -c '^#' '$tmp/wb.vcd') -gt 1000 ]"
  check "$proto traced link bit, the frame unchanged" "same_but_fidelity '$tmp/wm.json' '$tmp/wb.json' link_0_0_0_0_1_0"
  check "$proto same image" "cmp -s '$tmp/wm.png' '$tmp/wb.png'"
done
# The switches' pool links too: a pattern naming the display fabric's first link's wires
# builds that pool link at bit fidelity (every pixel to the display crosses it); the
# frame, network links included, is the untraced one's.
"$exe" render "$scene" --arch "$arch" --resolution 8x8 --out "$tmp/wp0.png" --stats "$tmp/wp0.json" --progress off >/dev/null
"$exe" render "$scene" --arch "$arch" --resolution 8x8 --out "$tmp/wp.png" --stats "$tmp/wp.json" \
  --vcd "$tmp/wp.vcd" --trace 'display_switch.fabric.hop1_link0.os.*' --progress off >/dev/null 2>"$tmp/wp.err"
check "pool link wire trace exit 0" "[ $? -eq 0 ] && [ ! -s '$tmp/wp.err' ]"
check "pool link wires traced and toggling" "grep -q '\$var wire *1 .* data0 ' '$tmp/wp.vcd' && [ \$(grep -c '^#' '$tmp/wp.vcd') -gt 1000 ]"
check "pool link traced: no network link at bit, the frame unchanged" \
  "! grep -q '\"fidelity\": \"bit\"' '$tmp/wp.json' && same_but_fidelity_none '$tmp/wp0.json' '$tmp/wp.json'"
check "pool link traced: same image" "cmp -s '$tmp/wp0.png' '$tmp/wp.png'"
# The control bus's waveforms on the machine: the master's transactions (ctrlbus.master
# held by master 0, ctrlbus.worker the worker addressed), and the same frame as untraced.
"$exe" render "$scene" --arch "$arch" --resolution 8x8 --out "$tmp/wc.png" --stats "$tmp/wc.json" \
  --vcd "$tmp/wc.vcd" --trace 'ctrlbus.*' --progress off >/dev/null 2>"$tmp/wc.err"
check "control bus trace exit 0" "[ $? -eq 0 ] && [ ! -s '$tmp/wc.err' ]"
check "control bus waveforms traced" "grep -q '\$var .* master ' '$tmp/wc.vcd' && grep -q '\$var .* worker ' '$tmp/wc.vcd'"
check "control bus waveforms change" "[ \$(grep -c '^#' '$tmp/wc.vcd') -gt 100 ]"
check "control bus traced: the frame unchanged" "same_but_fidelity_none '$tmp/wp0.json' '$tmp/wc.json'"
check "control bus traced: same image" "cmp -s '$tmp/wp0.png' '$tmp/wc.png'"
check "control bus transactions counted" "block '$tmp/wc.json' messages | grep -q '\"control_bus_transactions\": [1-9]'"
# '*' (the default pattern) names every signal, wires no more than busy ones: nothing
# is built at bit fidelity.
"$exe" render "$scene" --arch "$arch" --resolution 8x8 --out "$tmp/wa.png" --stats "$tmp/wa.json" \
  --vcd "$tmp/wa.vcd" --progress off >/dev/null
check "a VCD of everything keeps message fidelity" "! grep -q '\"fidelity\": \"bit\"' '$tmp/wa.json'"

# A configuration that cannot be built: exit 2, a message naming the field, no output.
"$exe" render "$scene" --arch "$arch" --grid 0x2 --out "$tmp/bad.png" --stats "$tmp/bad.json" \
  >"$tmp/bad.out" 2>"$tmp/bad.err"
rc=$?
check "bad grid exits 2" "[ $rc -eq 2 ]"
check "bad grid names the field" "grep -q grid '$tmp/bad.err'"
check "bad grid writes no image" "[ ! -e '$tmp/bad.png' ]"
check "bad grid writes no stats" "[ ! -e '$tmp/bad.json' ]"

# The image and the stats land together or not at all.
"$exe" render "$scene" --arch "$arch" --resolution 4x4 --out "$tmp/u.png" --stats "$tmp/no/such/u.json" \
  --progress off >/dev/null 2>"$tmp/u.err"
rc=$?
check "unwritable stats exits 1" "[ $rc -eq 1 ] && grep -q 'u.json' '$tmp/u.err'"
check "unwritable stats leaves no image" "[ ! -e '$tmp/u.png' ] && ! ls '$tmp'/u.png.* >/dev/null 2>&1"

# A frame that cannot finish in time (50 s a byte on every link): exit 1, the limit and the
# waiting processes named, no output.
"$exe" render "$scene" --arch "$arch" --resolution 4x4 --set link.os_gap_bits=1e9 --time-limit 2 \
  --out "$tmp/slow.png" --stats "$tmp/slow.json" --progress off >/dev/null 2>"$tmp/slow.err"
rc=$?
check "unfinished frame exits 1" "[ $rc -eq 1 ]"
check "unfinished frame names the limit" "grep -q 'did not finish the frame by the 2 s simulated-time limit' '$tmp/slow.err'"
check "unfinished frame names a waiting process" "grep -q \"^  n0_0_w.w0.*: \" '$tmp/slow.err'"
check "unfinished frame writes no image" "[ ! -e '$tmp/slow.png' ]"
check "unfinished frame writes no stats" "[ ! -e '$tmp/slow.json' ]"

# A frame whose work stops moving for longer than --stall-limit (here: 50 s a byte on
# every link, so once the workers' local work is done nothing moves for 50 s; a deadlock
# looks the same, forever): exit 1 long before the time limit, named as such, the
# waiting processes, no output.
"$exe" render "$scene" --arch "$arch" --resolution 4x4 --set link.os_gap_bits=1e9 --stall-limit 1 --time-limit 100 \
  --out "$tmp/stall.png" --stats "$tmp/stall.json" --progress off >/dev/null 2>"$tmp/stall.err"
rc=$?
check "stalled frame exits 1" "[ $rc -eq 1 ]"
check "stalled frame says so" "grep -q 'stopped moving: .* since [0-9.e-]* s, for 1 s of simulated time (--stall-limit)' '$tmp/stall.err'"
# The tail after the last pixel, waiting for the master's (2 ms) and display's (5 ms)
# polls, is not a stall: a limit shorter than both still lets the frame finish.
"$exe" render "$scene" --arch "$arch" --resolution 4x4 --stall-limit 0.0015 \
  --out "$tmp/tail.png" --stats "$tmp/tail.json" --progress off >/dev/null 2>"$tmp/tail.err"
check "the poll tail is no stall" "[ -s '$tmp/tail.png' ] && [ -s '$tmp/tail.json' ]"
check "stalled frame names a waiting process" "grep -q \"^  n0_0_w.w0.*: \" '$tmp/stall.err'"
check "stalled frame writes no image" "[ ! -e '$tmp/stall.png' ]"
check "stalled frame writes no stats" "[ ! -e '$tmp/stall.json' ]"
check "a stall with nothing running is no livelock" "grep -q 'a deadlock, or work slower than the limit' '$tmp/stall.err'"
# A livelock: each worker's control process (high priority) polls every 1 us, less than
# one round of its own loop, so the compute process beside it never runs.  The stall
# names the busy high-priority processes, busiest first, before the waiting list.
"$exe" render "$scene" --arch "$arch" --resolution 4x4 --set worker.poll_seconds=1us --stall-limit 0.05 \
  --out "$tmp/live.png" --stats "$tmp/live.json" --progress off >/dev/null 2>"$tmp/live.err"
rc=$?
check "livelocked frame exits 1" "[ $rc -eq 1 ]"
check "livelock named as such" "grep -q 'a livelock: 4 high-priority processes took at least half of their CPU' '$tmp/live.err'"
check "livelock names the pollers" "grep -q '^  n0_0_w.w0.control (100 %)\$' '$tmp/live.err' && grep -q '^  n1_1_w.w3.control (100 %)\$' '$tmp/live.err'"
check "livelock still lists the waiting" "grep -q '^  n0_0_w.w0.compute: ready\$' '$tmp/live.err'"
check "livelocked frame writes nothing" "[ ! -e '$tmp/live.png' ] && [ ! -e '$tmp/live.json' ]"

# --timeline / --timeline-svg: a row per worker and 1 ms bin, shares within [0, 1], the
# compute column adding up to busy_seconds; recording it changes nothing of the frame.
"$exe" render "$scene" --arch "$arch" --resolution 16x16 --out "$tmp/tl.png" --stats "$tmp/tl.json" \
  --timeline "$tmp/tl.csv" --timeline-svg "$tmp/tl.svg" --timeline-links "$tmp/tll.csv" --progress off >/dev/null
check "timeline exit 0" "[ $? -eq 0 ]"
check "timeline CSV header" "[ \"\$(head -1 '$tmp/tl.csv')\" = 'time_s,worker,row,col,compute,worker_other,routers,lbu_gives,lbu_takes,master,display,slots_done,slots_displayed,switched_connected,lbu_sending,display_sending' ]"
check "no crossbar connections on the router network" "awk -F, 'NR > 1 && \$14 != 0 { bad = 1 } END { exit bad }' '$tmp/tl.csv'"
bins=$(awk -F, 'NR > 1 { b[$1] = 1 } END { print length(b) }' "$tmp/tl.csv")
sim=$(awk -F': ' '/^  "simulated_seconds":/ { gsub(/,/, "", $2); print $2 }' "$tmp/tl.json")
check "a bin per ms of the frame" "awk -v b=$bins -v s=$sim 'BEGIN { exit !(b == int(s * 1000) + 1) }'"
check "4 workers a bin" "[ \$(( \$(wc -l < '$tmp/tl.csv') - 1 )) -eq \$(( bins * 4 )) ]"
check "shares within 0..1" "awk -F, 'NR > 1 && (\$5 < 0 || \$5 + \$6 > 1.00001 || \$7 > 1) { bad = 1 } END { exit bad }' '$tmp/tl.csv'"
busy0=$(block "$tmp/tl.json" workers | awk -F': ' '/"busy_seconds":/ { gsub(/,/, "", $2); print $2; exit }')
check "compute adds up to worker 0's busy_seconds" "awk -F, -v b='$busy0' 'NR > 1 && \$2 == 0 { s += \$5 * 1e-3 }
  END { d = s - b; if (d < 0) d = -d; exit !(b > 0 && d <= 1e-8 + 1e-6 * b) }' '$tmp/tl.csv'"
# --timeline-links: a row per network link and bin, the ends named, shares within 0..1.
links=$(block "$tmp/tl.json" links | awk -F': ' '/^    "count":/ { gsub(/,/, "", $2); print $2; exit }')
check "link timeline CSV header" "[ \"\$(head -1 '$tmp/tll.csv')\" = 'time_s,link,a,b,a_to_b,b_to_a,wire_a_to_b,wire_b_to_a' ]"
check "a row per link and bin" "[ '$links' -gt 0 ] && [ \$(( \$(wc -l < '$tmp/tll.csv') - 1 )) -eq \$(( bins * links )) ]"
check "link shares within 0..1, some traffic" "awk -F, 'NR > 1 { for (c = 5; c <= 8; ++c) if (\$c < 0 || \$c > 1) bad = 1; if (\$5 > 0 && \$7 > 0) n++ }
  END { exit bad || n == 0 }' '$tmp/tll.csv'"
# The wires' bins add up to each link's utilisation over the frame (links.each[], in the
# same order as the CSV's links), to the CSV's six decimals a bin.
awk -F': ' '/"utilisation_a_to_b":/ { gsub(/,/, "", $2); a = $2 } /"utilisation_b_to_a":/ { gsub(/,/, "", $2); print a, $2 }' \
  "$tmp/tl.json" >"$tmp/util.txt"
check "wire shares add up to the links' utilisation" "[ \$(wc -l < '$tmp/util.txt') -eq '$links' ] && awk -F, -v s='$sim' -v n='$bins' '
  FNR == NR { ua[FNR] = \$0; next }
  FNR > 1 { k = (FNR - 2) % L + 1; wa[k] += \$7; wb[k] += \$8 }
  END { for (k = 1; k <= L; ++k) { split(ua[k], u, \" \"); da = wa[k] * 1e-3 - u[1] * s; db = wb[k] * 1e-3 - u[2] * s
          if (da < 0) da = -da; if (db < 0) db = -db; if (da > n * 1e-9 + 1e-12 || db > n * 1e-9 + 1e-12) exit 1 } }' \
  L='$links' '$tmp/util.txt' '$tmp/tll.csv'"
check "link ends named" "awk -F, 'NR == 2 { exit !(\$2 ~ /^link_/ && \$3 ~ /^n[0-9]+_[0-9]+_/ && \$4 ~ /^n[0-9]+_[0-9]+_/) }' '$tmp/tll.csv'"
check "timeline SVG has the links' maps" "grep -q 'network links: a message in transit' '$tmp/tl.svg' \
  && grep -q 'network links: the wire carrying bits' '$tmp/tl.svg'"
for who in master display; do
  col=10; [ $who = display ] && col=11
  busy=$(awk -F': ' -v k="\"${who}_busy_seconds\"" '$1 ~ k { gsub(/,/, "", $2); print $2; exit }' "$tmp/tl.json")
  check "timeline $who column adds up to ${who}_busy_seconds" "awk -F, -v b='$busy' -v c=$col 'NR > 1 && \$2 == 0 { s += \$c * 1e-3 }
    END { d = s - b; if (d < 0) d = -d; exit !(b > 0 && d <= 1e-8 + 1e-5 * b) }' '$tmp/tl.csv'"
done
# The image's progress: every one of the 16x16 slots completed once at its owner and
# received once by the display.
check "timeline: every slot done once, displayed once" "awk -F, 'NR > 1 { d += \$12 } NR > 1 && \$2 == 0 { s += \$13 }
  END { exit !(d == 256 && s == 256) }' '$tmp/tl.csv'"
check "timeline SVG draws the image's progress" "grep -q 'the image: slots complete at their owners' '$tmp/tl.svg'"
check "timeline SVG has the master's and display's map" "grep -q 'master and display transputers' '$tmp/tl.svg'"
check "timeline SVG written" "grep -q '<svg' '$tmp/tl.svg' && grep -q 'utilisation in 1 ms bins' '$tmp/tl.svg'"
check "timeline SVG says where the workers' time went" "grep -q \"workers. time: before first step [0-9.]* %, computing\" '$tmp/tl.svg'"
pairings=$(awk -F': ' '/"lbu_pairings":/ { gsub(/,/, "", $2); print $2; exit }' "$tmp/tl.json")
check "timeline SVG marks the LBU's pairings" "[ '$pairings' -gt 0 ] && grep -q '($pairings pairings)' '$tmp/tl.svg'"
check "timeline CSV counts them, once as giver, once as taker" "awk -F, -v n='$pairings' 'NR > 1 { g += \$8; t += \$9 } END { exit !(g == n && t == n) }' '$tmp/tl.csv'"
check "timeline: same image" "cmp -s '$tmp/m.png' '$tmp/tl.png'"
for k in simulated_seconds last_pixel_seconds workers messages links conservation; do
  block "$tmp/m.json" "$k" | grep -v '_seconds_host\|host_' >"$tmp/m.k"
  block "$tmp/tl.json" "$k" | grep -v '_seconds_host\|host_' >"$tmp/tl.k"
  check "timeline: same $k" "cmp -s '$tmp/m.k' '$tmp/tl.k'"
done
# --network-svg: the grid drawn for the whole frame, a square per worker, a circle per
# router (grid2x2: two a worker), two direction lines per link; its figures are the stats'.
"$exe" render "$scene" --arch "$arch" --resolution 16x16 --out "$tmp/nw.png" --stats "$tmp/nw.json" \
  --network-svg "$tmp/nw.svg" --progress off >/dev/null
check "network SVG exit 0, same image" "[ $? -eq 0 ] && cmp -s '$tmp/m.png' '$tmp/nw.png'"
check "network SVG: a square per worker" "[ \$(grep -c '(worker [0-9]*): CPU busy' '$tmp/nw.svg') -eq 4 ]"
check "network SVG: a circle per router" "[ \$(grep -c '<circle.*(\(row\|column\) router): CPU busy' '$tmp/nw.svg') -eq 8 ]"
check "network SVG: two directions per link" "[ \$(grep -c ': wire [0-9.]* % of the frame' '$tmp/nw.svg') -eq \$(( 2 * links )) ]"
busiest=$(block "$tmp/nw.json" links | awk -F'"' '/^    "busiest":/ { print $4; exit }')
check "network SVG names the stats' busiest wire" "[ -n '$busiest' ] && grep -q 'busiest wire: .*($busiest), ' '$tmp/nw.svg'"
nw_sim=$(awk -F': ' '/^  "simulated_seconds":/ { gsub(/,/, "", $2); print $2 }' "$tmp/nw.json")
nw_busy0=$(block "$tmp/nw.json" workers | awk -F': ' '/"busy_seconds":/ { gsub(/,/, "", $2); print $2; exit }')
work0=$(sed -n 's/.*n0_0_w (worker 0): CPU busy [0-9.]* % of the frame, ray work \([0-9.]*\) %.*/\1/p' "$tmp/nw.svg")
check "network SVG: worker 0's ray work is its busy_seconds" "awk -v w='$work0' -v b='$nw_busy0' -v s='$nw_sim' 'BEGIN {
  d = w - 100 * b / s; if (d < 0) d = -d; exit !(w != \"\" && d <= 0.051) }'"
# What the LBU moved: bars to one scale, full height the most any worker gave or took.
most=$(block "$tmp/nw.json" workers | awk -F': ' '{ v = $2; sub(/,$/, "", v) }
  /"eye_rays_given":/ { eg = v } /"eye_rays_taken":/ { et = v }
  /"rays_given":/ && !/eye/ { if (v + eg > m) m = v + eg } /"rays_taken":/ && !/eye/ { if (v + et > m) m = v + et }
  END { print m + 0 }')
check "network SVG: the LBU's bars, to the most moved" "[ '$most' -gt 0 ] && grep -q \"over the LBU, full height $most rays\" '$tmp/nw.svg' \
  && [ \$(grep -c 'fill=\"#e07000\"' '$tmp/nw.svg') -ge 1 ] && [ \$(grep -c 'fill=\"#2a9d3a\"' '$tmp/nw.svg') -ge 1 ]"
"$exe" render "$scene" --arch "$arch" --resolution 8x8 --set lbu.enabled=false --out "$tmp/nw3.png" \
  --network-svg "$tmp/nw3.svg" --progress off >/dev/null
check "network SVG without the LBU: no bars" "[ $? -eq 0 ] && ! grep -q 'over the LBU\|#e07000\|#2a9d3a' '$tmp/nw3.svg'"
"$exe" render "$scene" --native --resolution 8x8 --out "$tmp/nw2.png" --network-svg "$tmp/nw2.svg" >/dev/null 2>"$tmp/nw2.err"
check "--network-svg on a native render exits 2, writes nothing" "[ $? -eq 2 ] && grep -q -- '--network-svg' '$tmp/nw2.err' \
  && [ ! -e '$tmp/nw2.png' ] && [ ! -e '$tmp/nw2.svg' ]"
"$exe" render "$scene" --arch "$arch" --resolution 8x8 --out "$tmp/tl2.png" --timeline "$tmp/tl2.png" --progress off \
  >/dev/null 2>"$tmp/tl2.err"
check "--timeline onto --out exits 2" "[ $? -eq 2 ] && grep -q -- '--out and --timeline name the same file' '$tmp/tl2.err'"
"$exe" render "$scene" --arch "$arch" --resolution 8x8 --out "$tmp/tl3.png" --timeline-step 1e-3 --progress off \
  >/dev/null 2>"$tmp/tl3.err"
check "--timeline-step alone exits 2" "[ $? -eq 2 ] && grep -q -- '--timeline-step needs --timeline' '$tmp/tl3.err'"
"$exe" render "$scene" --native --resolution 8x8 --out "$tmp/tl4.png" --timeline "$tmp/tl4.csv" >/dev/null 2>"$tmp/tl4.err"
check "--timeline on a native render exits 2" "[ $? -eq 2 ]"
"$exe" render "$scene" --native --resolution 8x8 --out "$tmp/tl5.png" --timeline-links "$tmp/tl5.csv" >/dev/null 2>"$tmp/tl5.err"
check "--timeline-links on a native render exits 2" "[ $? -eq 2 ] && grep -q -- '--timeline-links' '$tmp/tl5.err'"
check "refused timelines write nothing" "[ ! -e '$tmp/tl2.png' ] && [ ! -e '$tmp/tl3.png' ] && [ ! -e '$tmp/tl4.png' ] && [ ! -e '$tmp/tl4.csv' ] \
  && [ ! -e '$tmp/tl5.png' ] && [ ! -e '$tmp/tl5.csv' ]"

# The T800's cycle prices are fields (docs/machine.md "Configuration"): a float render is
# priced by the REAL32 table only, so dearer REAL64 prices move nothing, and a dearer
# REAL32 fp_mul lengthens the frame and keeps the image.
cyc() { "$exe" render "$scene" --arch "$arch" --resolution 8x8 --out "$tmp/$1.png" --stats "$tmp/$1.json" --progress off "${@:2}" >/dev/null; }
cyc c0
cyc c1 --set t800.cycles.double.fp_mul=40 --set t800.cycles.double.fp_add=16 --set t800.cycles.double.int_alu=4
cyc c2 --set t800.cycles.single.fp_mul=24
check "REAL64 prices leave a float frame" "[ -n \"\$(json_number '$tmp/c0.json' simulated_seconds)\" ] && \
  [ \"\$(json_number '$tmp/c0.json' simulated_seconds)\" = \"\$(json_number '$tmp/c1.json' simulated_seconds)\" ]"
check "a dearer REAL32 fp_mul lengthens it" "awk -v a=\"\$(json_number '$tmp/c0.json' simulated_seconds)\" \
  -v b=\"\$(json_number '$tmp/c2.json' simulated_seconds)\" 'BEGIN { exit !(b > a) }'"
check "and keeps the image" "cmp -s '$tmp/c0.png' '$tmp/c2.png'"
check "the stats say the price used" "block '$tmp/c2.json' machine | grep -q '\"fp_mul\": 24'"

exit $fail
