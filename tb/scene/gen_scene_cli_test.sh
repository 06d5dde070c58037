#!/usr/bin/env bash
# `transray gen-scene` end to end: a random scene is a function of its options, goes to
# stdout or atomically to a file, renders, and options that do not apply or are out of
# range exit 2 with a message and write nothing.
set -u
exe=$1
# shellcheck source=../common/cli_check.sh
source "$(dirname "$0")/../common/cli_check.sh"

"$exe" gen-scene random --seed 3 --primitives 30 --scale 1e-4 > "$tmp/a.nff"
check "random to stdout exit 0" "[ $? -eq 0 ]"
"$exe" gen-scene random --seed 3 --primitives 30 --scale 1e-4 -o "$tmp/b.nff"
check "random to a file exit 0" "[ $? -eq 0 ]"
check "same options, same file" "cmp -s '$tmp/a.nff' '$tmp/b.nff'"
check "header names the command" "grep -q 'gen-scene random --seed 3 --primitives 30 --scale 0.0001' '$tmp/a.nff'"
"$exe" gen-scene random --seed 4 --primitives 30 --scale 1e-4 > "$tmp/c.nff"
check "another seed, another scene" "! cmp -s '$tmp/a.nff' '$tmp/c.nff'"
check "30 primitives" "[ \$(grep -cE '^(s|c|p|pp) ' '$tmp/a.nff') -eq \$((30 - \$(grep -c '^c\$' '$tmp/a.nff') )) ]"
"$exe" render "$tmp/a.nff" --native --out "$tmp/a.png" --stats "$tmp/a.json" > /dev/null
check "the scene renders" "[ $? -eq 0 ] && [ -s '$tmp/a.png' ]"

refused() {  # NAME EXPECTED-TEXT ARGS...
  local name=$1 text=$2
  shift 2
  "$exe" gen-scene "$@" -o "$tmp/x.nff" 2> "$tmp/err"
  check "$name exits 2" "[ $? -eq 2 ]"
  check "$name says why" "grep -q -- '$text' '$tmp/err'"
  check "$name writes nothing" "[ ! -e '$tmp/x.nff' ]"
}
refused "--seed on flake" "apply to random only" flake --seed 2
refused "--primitives 0" "primitives must be 1..100000" random --primitives 0
refused "--scale 0" "scale must be 1e-6..1e6" random --scale 0
refused "--scale 1e7" "scale must be 1e-6..1e6" random --scale 1e7
refused "--resolution 0" "resolution must be >= 1" random --resolution 0
refused "--level on random" "applies to flake only" random --level 2
mkdir "$tmp/all"
"$exe" gen-scene --all "$tmp/all" --seed 2 2> "$tmp/err"
check "--all with --seed exits 2" "[ $? -eq 2 ] && [ -z \"\$(ls '$tmp/all')\" ]"
exit $fail
