#!/usr/bin/env bash
# scripts/sensitivity end to end on a small frame: every unconfirmed figure is varied and
# ranked, the tornado has a bar a point, and a dearer REAL32 multiply lengthens the frame
# while a dearer REAL64 one (not in the list for a float frame) is not tried.
set -u
exe=$1
root=$2
# shellcheck source=../common/cli_check.sh
source "$(dirname "$0")/../common/cli_check.sh"

bash "$root/scripts/sensitivity" --bin "$exe" --arch "$root/hw/configs/grid2x2.json" --res 8 --jobs 2 \
  --dir "$tmp/s" -- --set lbu.enabled=false >"$tmp/out" 2>"$tmp/err"
check "exit 0" "[ $? -eq 0 ]"
check "says what it varies" "grep -q 'flake3.nff at 8x8 (float) on grid2x2.json with --set lbu.enabled=false: 25 figures' '$tmp/out'"
check "25 figures ranked" "[ \$(grep -c '^\(t800\|link\|crossbar\|ctrlbus\)\.' '$tmp/out') -eq 25 ]"
check "only the REAL32 table" "grep -q '^t800.cycles.single.fp_mul ' '$tmp/out' && ! grep -q 'cycles.double' '$tmp/out'"
check "a doubled REAL32 multiply lengthens the frame" "grep -q '^t800.cycles.single.fp_mul .* 24: +[0-9.]* %' '$tmp/out'"
check "copy_word varied from its derived 8" "grep -q '^t800.cycles.copy_word  *4: .* 16: ' '$tmp/out'"
check "a base and 50 points" "[ \$(wc -l < '$tmp/s/sweep.csv') -eq 52 ]"
check "a bar a point" "[ \$(grep -c '<rect x=' '$tmp/s/sweep.svg') -eq 50 ]"
check "no log left" "[ ! -e '$tmp/s.log' ]"
bash "$root/scripts/sensitivity" --bin "$exe" --arch "$root/hw/configs/grid2x2.json" --res 8 --jobs 2 \
  --metric charged_work_seconds --dir "$tmp/c" >"$tmp/cout" 2>&1
check "--metric ranks by another key" "[ $? -eq 0 ] && grep -q '^base charged_work_seconds [0-9.]*; ' '$tmp/cout' \
  && head -1 '$tmp/c/sweep.csv' | grep -q ',charged_work_seconds,charged_work_seconds/base,elasticity,'"
bash "$root/scripts/sensitivity" --bin "$exe" --precision quad --dir "$tmp/q" >/dev/null 2>"$tmp/qerr"
check "a bad precision exits 2" "[ $? -eq 2 ] && grep -q 'must be float or double' '$tmp/qerr' && [ ! -e '$tmp/q' ]"
exit $fail
