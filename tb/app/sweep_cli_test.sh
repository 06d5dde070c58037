#!/usr/bin/env bash
# `transray sweep` end to end on a small machine: the table has a row per point with the
# machine's figures, every image equals the first (the machine's parameters do not change
# the image), slower links take longer, and bad input leaves nothing behind.
set -u
exe=$1
scene=$2
arch=$3
# shellcheck source=../common/cli_check.sh
source "$(dirname "$0")/../common/cli_check.sh"

"$exe" sweep "$scene" --arch "$arch" --vary grid=1x2,2x2 --vary link-rate=5e6,20e6 --jobs 2 --check-native \
  --dir "$tmp/s" -- --resolution 16x16 >"$tmp/out"
check "sweep exit 0" "[ $? -eq 0 ]"
csv=$tmp/s/sweep.csv
check "csv written" "[ -s '$csv' ]"
check "markdown written" "[ -s '$tmp/s/sweep.md' ]"
check "plot written" "grep -q '<polyline' '$tmp/s/sweep.svg'"
check "header" "head -1 '$csv' | grep -q '^point,grid,link-rate,simulated_seconds,'"
check "a row per point" "[ \$(wc -l < '$csv') -eq 5 ]"
check "every image the same, and the native one" "[ \$(grep -c ',same,same,ok,' '$csv') -eq 4 ]"
check "one native run for the four points" "[ -s '$tmp/s/native/001.png' ] && [ ! -e '$tmp/s/native/002.png' ]"
check "point files" "[ -s '$tmp/s/points/004.json' ] && [ -s '$tmp/s/points/004.png' ]"
check "no partial folder left" "! ls -d '$tmp'/s.partial-* 2>/dev/null | grep -q ."
# simulated_seconds (column 4) is larger at 5 Mbit/s than at 20 Mbit/s on each grid.
check "slower links take longer" "awk -F, 'NR > 1 { t[\$2 \" \" \$3] = \$4 } END {
  exit !(t[\"1x2 5e6\"] > t[\"1x2 20e6\"] && t[\"2x2 5e6\"] > t[\"2x2 20e6\"] && t[\"2x2 20e6\"] > 0) }' '$csv'"
check "summary names the table" "grep -q 'sweep.csv' '$tmp/out'"
# A sweep's folder against itself (transray compare): every file the same, each point
# named by its settings from the kept plan.
"$exe" compare "$tmp/s" "$tmp/s" >"$tmp/cmp.out"
check "sweep compared with itself: same, points named" "[ $? -eq 0 ] && grep -q '^points/004.json (grid=2x2 link-rate=20e6): same' '$tmp/cmp.out' \
  && grep -q '^native/001.png (native reference): same' '$tmp/cmp.out'"

"$exe" sweep "$scene" --arch "$arch" --vary no.such.field=1,2 --dir "$tmp/bad" -- --resolution 16x16 \
  >/dev/null 2>"$tmp/err"
check "bad field exits 2" "[ $? -eq 2 ]"
check "bad field named" "grep -q 'no.such.field' '$tmp/err'"
check "bad field writes nothing" "[ ! -e '$tmp/bad' ] && ! ls -d '$tmp'/bad.partial-* 2>/dev/null | grep -q ."

"$exe" sweep "$scene" --vary grid --dir "$tmp/bad2" >/dev/null 2>"$tmp/err"
check "malformed axis exits 2" "[ $? -eq 2 ]"
check "malformed axis explained" "grep -q 'expected NAME=VALUE1,VALUE2' '$tmp/err'"

# --keep-going tables a point the machine refuses (no routers on a 3x3 torus: a worker
# would need six links) and runs the rest.
"$exe" sweep "$scene" --arch "$arch" --vary grid=2x2,3x3 --vary routers=0 --keep-going --dir "$tmp/k" \
  -- --resolution 16x16 >"$tmp/kout" 2>&1
check "keep-going exit 0" "[ $? -eq 0 ]"
check "keep-going tables both" "[ \$(wc -l < '$tmp/k/sweep.csv') -eq 3 ]"
check "refused point's status" "grep -q '^2,3x3,0,.*,-,\"exit 2: .*links' '$tmp/k/sweep.csv'"
check "the other ran" "grep -q '^1,2x2,0,0\\.[0-9]*,.*,same,ok,' '$tmp/k/sweep.csv'"

# Repeated --metric (the user guide's form) with the last one just before `--`: each
# --metric takes one key, so the render options after `--` reach every point (8x8 at one
# sample a pixel: 64 eye rays).
"$exe" sweep "$scene" --arch "$arch" --dir "$tmp/m" --vary grid=1x1 --metric simulated_seconds \
  --metric rays.eye -- --resolution 8x8 >/dev/null 2>"$tmp/err"
check "metrics before -- exit 0" "[ $? -eq 0 ]"
check "metrics are the columns" "head -1 '$tmp/m/sweep.csv' | grep -q '^point,grid,simulated_seconds,rays.eye,image,'"
check "render options reached the point" "grep -q '^1,1x1,[0-9.]*,64,' '$tmp/m/sweep.csv'"

before=$(ls "$tmp/s" | wc -l)
"$exe" sweep "$scene" --arch "$arch" --vary grid=1x1 --dir "$tmp/s" >/dev/null 2>"$tmp/err"
check "existing folder refused" "[ $? -eq 2 ] && grep -q 'not an empty folder' '$tmp/err'"
check "existing folder untouched" "[ \$(ls '$tmp/s' | wc -l) -eq $before ] && [ -s '$csv' ]"

# A metric no point has (misspelt) is said on stderr, and an explicit --plot of it draws
# nothing; a fixed option after -- that an axis varies is refused before anything runs.
"$exe" sweep "$scene" --arch "$arch" --vary grid=1x1 --dir "$tmp/w" --metric rays.total --metric rays.nope \
  --plot rays.nope -- --resolution 8x8 >/dev/null 2>"$tmp/err"
check "missing metric exit 0" "[ $? -eq 0 ]"
check "missing metric warned" "grep -q \"no point's statistics have 'rays.nope'\" '$tmp/err'"
check "no plot of nothing" "[ ! -e '$tmp/w/sweep.svg' ] && [ -e '$tmp/w/sweep.csv' ]"
"$exe" sweep "$scene" --arch "$arch" --vary grid=1x1,2x2 --dir "$tmp/c" -- --resolution 8x8 --grid 4x4 \
  >/dev/null 2>"$tmp/err"
check "fixed option an axis varies exits 2" "[ $? -eq 2 ] && grep -q 'which --vary grid varies' '$tmp/err' && [ ! -e '$tmp/c' ]"

# --repeat: every point run round by round, one row each, the later runs beside the first.
"$exe" sweep "$scene" --arch "$arch" --vary link-rate=10e6,20e6 --repeat 2 --dir "$tmp/r" -- --resolution 8x8 \
  >"$tmp/r.out" 2>&1
check "repeat exit 0" "[ $? -eq 0 ]"
# (runs finish in any order: two run at once)
check "repeat runs each point twice" "[ -e '$tmp/r/points/002.r2.json' ] && [ \$(grep -c '^\[[1-4]/4\] link-rate=.*(run [12]/2)' '$tmp/r.out') -eq 4 ] && grep -q 'link-rate=10e6 (run 2/2)' '$tmp/r.out' && grep -q 'link-rate=20e6 (run 2/2)' '$tmp/r.out'"
check "repeat tables one row a point" "[ \$(grep -c ',ok,' '$tmp/r/sweep.csv') -eq 2 ]"

# Output files after --: a waveform and a timeline per point (the points run at once), a
# native reference that drops the machine's options (--time-limit, --timeline), and
# --out/--stats refused (the sweep writes those itself).
"$exe" sweep "$scene" --arch "$arch" --vary grid=1x2,2x2 --check-native --dir "$tmp/o" -- --resolution 8x8 \
  --vcd "$tmp/one.vcd" --trace '*.busy*' --timeline "$tmp/one.csv" --timeline-svg "$tmp/one.svg" \
  --timeline-links "$tmp/onel.csv" --time-limit 5 \
  >/dev/null 2>"$tmp/o.err"
check "per-point outputs exit 0" "[ $? -eq 0 ]"
check "a waveform per point" "grep -q 'busy' '$tmp/o/points/001.vcd' && grep -q 'busy' '$tmp/o/points/002.vcd'"
check "a timeline per point" "[ \$(( \$(wc -l < '$tmp/o/points/002.timeline.csv') - 1 )) -gt \$(( \$(wc -l < '$tmp/o/points/001.timeline.csv') - 1 )) ] && grep -q '<svg' '$tmp/o/points/001.timeline.svg' \
  && head -1 '$tmp/o/points/002.timeline-links.csv' | grep -q '^time_s,link,a,b,a_to_b,b_to_a,wire_a_to_b,wire_b_to_a$'"
check "no shared output file" "[ ! -e '$tmp/one.vcd' ] && [ ! -e '$tmp/one.csv' ] && [ ! -e '$tmp/one.svg' ] && [ ! -e '$tmp/onel.csv' ]"
check "native reference ran" "[ \$(grep -c ',same,same,ok,' '$tmp/o/sweep.csv') -eq 2 ]"
"$exe" sweep "$scene" --arch "$arch" --vary grid=1x2 --dir "$tmp/o2" -- --resolution 8x8 --out "$tmp/x.png" \
  >/dev/null 2>"$tmp/o2.err"
check "--out after -- exits 2" "[ $? -eq 2 ] && grep -q \"'--out' after --\" '$tmp/o2.err' && [ ! -e '$tmp/o2' ] && [ ! -e '$tmp/x.png' ]"

# --vary scene: one table over several scenes; images compared within a scene, one native
# reference per scene; SCENE and a scene axis together, or neither, refused.
glass=$scene
flake=$(dirname "$scene")/flake1.nff
"$exe" sweep --vary scene="$glass,$flake" --vary grid=1x2,2x2 --arch "$arch" --check-native --dir "$tmp/sc" \
  -- --resolution 8x8 >/dev/null 2>"$tmp/sc.err"
check "scene axis exit 0" "[ $? -eq 0 ]"
check "scene axis: a row per scene and grid" "[ \$(grep -c ',same,same,ok,' '$tmp/sc/sweep.csv') -eq 4 ] && grep -q 'flake1.nff,2x2' '$tmp/sc/sweep.csv'"
check "scene axis: one native run per scene" "[ -s '$tmp/sc/native/002.png' ] && [ ! -e '$tmp/sc/native/003.png' ]"
check "scene axis: each scene its own image" "! cmp -s '$tmp/sc/points/001.png' '$tmp/sc/points/003.png'"
# --vary shadow-cache: the cache changes the tests, not the image or the ray counts, so
# --check-native compares the tests only where no cache was used.
"$exe" sweep "$flake" --arch "$arch" --vary shadow-cache=off,on --check-native --dir "$tmp/shc" \
  --metric intersection_tests --metric shadow_cache.hits -- --resolution 16x16 >/dev/null 2>"$tmp/shc.err"
check "shadow cache axis: exit 0, both points the native image and rays" \
  "[ $? -eq 0 ] && [ \$(grep -c ',same,same,ok,' '$tmp/shc/sweep.csv') -eq 2 ]"
check "shadow cache axis: the cache blocked rays and changed the tests" \
  "awk -F, 'NR == 2 { t0 = \$3; h0 = \$4 } NR == 3 { t1 = \$3; h1 = \$4 } END { exit !(h0 == 0 && h1 > 0 && t0 != t1) }' '$tmp/shc/sweep.csv'"
"$exe" sweep "$glass" --vary scene="$glass" --dir "$tmp/sc2" >/dev/null 2>"$tmp/sc2.err"
check "SCENE with a scene axis exits 2" "[ $? -eq 2 ] && grep -q 'both name the scene' '$tmp/sc2.err' && [ ! -e '$tmp/sc2' ]"
"$exe" sweep --vary spp=1,2 --dir "$tmp/sc3" -- --resolution 8x8 >/dev/null 2>"$tmp/sc3.err"
check "no scene exits 2" "[ $? -eq 2 ] && grep -q 'a SCENE is required' '$tmp/sc3.err' && [ ! -e '$tmp/sc3' ]"

# --dry-run: every run's command line, nothing run or written; a range axis expands.
"$exe" sweep "$scene" --arch "$arch" --vary router.buffers_per_class=2:6:2 --vary spp=1:4:x2 --check-native \
  --dir "$tmp/n" --dry-run -- --resolution 8x8 >"$tmp/n.out" 2>&1
check "dry run exit 0" "[ $? -eq 0 ]"
check "dry run: nine points and three native runs" "head -1 '$tmp/n.out' | grep -q '^transray sweep: 12 runs (9 points, 3 native) into .*dry run' \
  && [ \$(grep -c ' render ' '$tmp/n.out') -eq 12 ]"
check "dry run: the ranges' values" "grep -q '^router.buffers_per_class=6 spp=4: .* render .* --set router.buffers_per_class=6 --spp 4 ' '$tmp/n.out' \
  && grep -q '^native reference: .* --native --spp 2 ' '$tmp/n.out'"
check "dry run: outputs named in DIR" "grep -q -- '--out $tmp/n/points/009.png --stats $tmp/n/points/009.json' '$tmp/n.out'"
check "dry run writes nothing" "[ ! -e '$tmp/n' ] && ! ls -d '$tmp'/n.partial-* 2>/dev/null | grep -q ."
# Settings named in one --vary change together: two points, not four.
"$exe" sweep "$scene" --arch "$arch" --vary 'link=os,ds link-rate=20e6,100e6' --dir "$tmp/z" --dry-run \
  -- --resolution 8x8 >"$tmp/z.out" 2>&1
check "linked axes: one point per pair" "[ $? -eq 0 ] && [ \$(grep -c ' render ' '$tmp/z.out') -eq 2 ] \
  && grep -q '^link=os link-rate=20e6: .* --link os --link-rate 20e6 ' '$tmp/z.out' \
  && grep -q '^link=ds link-rate=100e6: .* --link ds --link-rate 100e6 ' '$tmp/z.out'"
"$exe" sweep "$scene" --vary 'spp=1,2 depth=1' --dir "$tmp/z2" >/dev/null 2>"$tmp/z2.err"
check "linked axes of unequal length: exit 2, explained" "[ $? -eq 2 ] && grep -q 'change together, so give each as many' '$tmp/z2.err'"
"$exe" sweep "$scene" --vary spp=1:4:0 --dir "$tmp/n2" >/dev/null 2>"$tmp/n2.err"
check "a range that goes nowhere: exit 2, explained" "[ $? -eq 2 ] && grep -q 'the step must go from START towards STOP' '$tmp/n2.err'"

# An interrupted sweep keeps its working folder, and --resume runs only what had not
# finished there.  The second point takes a few seconds (16 samples a pixel), so the
# signal, sent once the first has finished, falls while it runs; if the host is so slow
# that it comes later, fewer runs are left, and the checks still hold.  SIGTERM: a
# background job of a script starts with SIGINT ignored, which the sweep leaves so.
interrupted() {
  "$exe" sweep "$scene" --arch "$arch" --vary spp=1,16 --jobs 1 --dir "$tmp/i" "$@" -- --resolution 24x24
}
"$exe" sweep "$scene" --arch "$arch" --vary spp=1,16 --jobs 1 --dir "$tmp/i" -- --resolution 24x24 \
  >"$tmp/i1.out" 2>"$tmp/i1.err" &
pid=$!
for _ in $(seq 600); do
  ls "$tmp"/i.partial-*/finished.txt >/dev/null 2>&1 && break
  sleep 0.1
done
kill -TERM $pid
wait $pid
check "interrupted sweep exits 143" "[ $? -eq 143 ]"
check "interrupted sweep says how to go on" "grep -q 'runs done; they are kept in .*--resume continues' '$tmp/i1.err'"
check "interrupted sweep keeps its folder" "[ -s \"\$(ls -d '$tmp'/i.partial-*)/sweep-plan.json\" ] && [ ! -e '$tmp/i' ]"
"$exe" sweep "$scene" --arch "$arch" --vary spp=1 --dir "$tmp/i" --resume -- --resolution 8x8 >"$tmp/i2.out" 2>"$tmp/i2.err"
check "another plan is not resumed, and says why" "[ $? -eq 0 ] && grep -q 'not resumed: .*i.partial-.*its runs differ' '$tmp/i2.err' && grep -q 'nothing to resume' '$tmp/i2.out'"
check "another plan leaves the folder" "ls -d '$tmp'/i.partial-* >/dev/null 2>&1"
rm -rf "$tmp/i"
interrupted --resume >"$tmp/i3.out" 2>"$tmp/i3.err"
check "resumed sweep exit 0" "[ $? -eq 0 ]"
check "resumed sweep took the earlier runs" "grep -q 'resuming .*i.partial-[0-9]*: [12] of 2 runs done there' '$tmp/i3.out'"
done_before=$(sed -n 's/.*: \([12]\) of 2 runs done there/\1/p' "$tmp/i3.out")
check "only the rest ran" "[ \$(grep -c '^\[[0-9]*/2\] spp=' '$tmp/i3.out') -eq \$((2 - ${done_before:-0})) ]"
check "resumed table complete" "[ \$(grep -c ',ok,' '$tmp/i/sweep.csv') -eq 2 ] && [ -s '$tmp/i/points/002.png' ] && [ -s '$tmp/i/sweep-plan.json' ]"
check "resumed sweep leaves no working folder" "! ls -d '$tmp'/i.partial-* 2>/dev/null | grep -q ."

# --one-at-a-time: a base point that sets nothing, then each factor alone.  The T800's
# clock is nearly all of a frame (elasticity about -1), and a dearer REAL32 multiply
# lengthens it less than in proportion; the plot is the tornado of the changes.
"$exe" sweep "$scene" --arch "$arch" --one-at-a-time --vary t800.clock_hz=10e6,40e6 \
  --vary t800.cycles.single.fp_mul=24 --dir "$tmp/oat" -- --resolution 8x8 >"$tmp/oout" 2>&1
check "one at a time exit 0" "[ $? -eq 0 ]"
check "one at a time: base and three points" "[ \$(wc -l < '$tmp/oat/sweep.csv') -eq 5 ]"
check "one at a time: the sensitivity columns" "head -1 '$tmp/oat/sweep.csv' | grep -q ',host_seconds,simulated_seconds/base,elasticity,image,'"
check "one at a time: the base sets nothing" "grep -q '^1,,,' '$tmp/oat/sweep.csv' && grep -q '^\[[0-9]/4\] base,' '$tmp/oout'"
col() { head -1 "$tmp/oat/sweep.csv" | tr ',' '\n' | grep -n "^$1\$" | cut -d: -f1; }
e=$(col elasticity)
check "one at a time: clock elasticity near -1" "awk -F, -v e=$e '\$2 == \"10e6\" && \$e < -0.8 && \$e > -1.1 { ok = 1 } END { exit !ok }' '$tmp/oat/sweep.csv'"
check "one at a time: fp_mul elasticity in (0, 1)" "awk -F, -v e=$e '\$3 == \"24\" && \$e > 0 && \$e < 1 { ok = 1 } END { exit !ok }' '$tmp/oat/sweep.csv'"
check "one at a time: every image the base's" "[ \$(grep -c ',same,ok,' '$tmp/oat/sweep.csv') -eq 4 ]"
check "one at a time: the ranking, printed and kept" "grep -q '^t800.clock_hz  *10e6: +[0-9.]* % (elasticity -0.[0-9]*)  40e6: -' '$tmp/oat/sensitivity.txt' \
  && grep -q '^base simulated_seconds [0-9.]*; the factors by the larger change of it:\$' '$tmp/oout'"
check "one at a time: a tornado plot" "grep -q 'one factor at a time' '$tmp/oat/sweep.svg' && [ \$(grep -c '<rect x=' '$tmp/oat/sweep.svg') -eq 3 ]"
# Relative values: x0.5 and x2 of the machine file's own (grid2x2: lbu.poll_seconds 2 ms,
# t800.cycles.single.fp_add 8), as a dry run shows them.
"$exe" sweep "$scene" --arch "$arch" --one-at-a-time --vary lbu.poll_seconds=x0.5,x2 \
  --vary t800.cycles.single.fp_add=x0.5 --dry-run --dir "$tmp/rel" -- --resolution 8x8 >"$tmp/rel.out" 2>&1
check "relative values: the machine file's scaled" "[ $? -eq 0 ] && grep -q '^lbu.poll_seconds=0.001:' '$tmp/rel.out' \
  && grep -q '^lbu.poll_seconds=0.004:' '$tmp/rel.out' && grep -q '^t800.cycles.single.fp_add=4:' '$tmp/rel.out'"
"$exe" sweep "$scene" --vary t800.cycles.single.fp_add=x2 --dir "$tmp/rel2" -- --resolution 8x8 >/dev/null 2>"$tmp/err"
check "relative values need --arch" "[ $? -eq 2 ] && grep -q 'needs --arch' '$tmp/err' && [ ! -e '$tmp/rel2' ]"
"$exe" sweep "$scene" --arch "$arch" --vary spp=x2 --dir "$tmp/rel3" -- --resolution 8x8 >/dev/null 2>"$tmp/err"
check "relative values need a machine field" "[ $? -eq 2 ] && grep -q 'needs a machine field' '$tmp/err'"
"$exe" sweep --one-at-a-time --arch "$arch" --vary "scene=$scene,$scene" --dir "$tmp/oat2" >/dev/null 2>"$tmp/err"
check "one at a time refuses a scene axis" "[ $? -eq 2 ] && grep -q 'vary the scene in a full sweep' '$tmp/err' && [ ! -e '$tmp/oat2' ]"

exit $fail
