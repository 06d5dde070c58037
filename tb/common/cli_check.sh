# Sourced by the end-to-end shell tests (tb/*/*_test.sh): `check NAME CONDITION` records a
# failure and goes on (the test exits with $fail), $tmp is a scratch folder removed on
# exit, `undated FILE.vcd` prints a VCD without its $date block (the wall clock), for
# comparing two waveforms, and `block FILE.json KEY` one top-level key of a
# pretty-printed stats document.  Plain shell and awk: a fresh machine has no python.
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; fi; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
undated() { sed '/^\$date/,/^\$end/d' "$1"; }
# One top-level key of a pretty-printed stats document (scalar or whole object/array).
block() {
  awk -v k="$2" '
    !p && index($0, "  \"" k "\":") == 1 { p = 1; print; if ($0 !~ /[{[]$/) exit; next }
    p { print; if ($0 ~ /^  [}\]]/) exit }' "$1"
}
