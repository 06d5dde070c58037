#!/usr/bin/env bash
# golden.sh EXE ROOT [--update]: render every run of ROOT/tb/golden/cases.txt and compare
# its stats with the kept ROOT/tb/golden/NAME.json (transray compare: exit 0 only if no
# model figure moved), or with --update write them anew.  Plain shell: the test machines
# have no python.  Used by the suite (golden_stats) and by scripts/golden.
set -u
exe=$1
root=$2
update=${3:-}
dir=$root/tb/golden
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cd "$root" || exit 2  # the cases name scenes and machines relative to the checkout
fail=0
while read -r name opts; do
  case "$name" in '' | '#'*) continue ;; esac
  # shellcheck disable=SC2086
  if ! "$exe" render $opts --out "$out/$name.png" --stats "$out/$name.json" --progress off >"$out/$name.log" 2>&1; then
    echo "golden $name: the render failed:"
    cat "$out/$name.log"
    fail=1
    continue
  fi
  if [ "$update" = --update ]; then
    cp "$out/$name.json" "$dir/$name.json"
    echo "golden $name: written"
  elif [ ! -e "$dir/$name.json" ]; then
    echo "golden $name: no kept stats ($dir/$name.json); scripts/golden --update writes them"
    fail=1
  elif "$exe" compare "$dir/$name.json" "$out/$name.json" --ignore scene >"$out/$name.diff"; then
    echo "golden $name: $(tail -1 "$out/$name.diff")"
  else
    echo "golden $name: the model moved (kept -> now; scripts/golden --update if that is meant):"
    head -40 "$out/$name.diff"
    fail=1
  fi
done <"$dir/cases.txt"
exit $fail
