# Sourced by the end-to-end shell tests (tb/*/*_test.sh): `check NAME CONDITION` records a
# failure and goes on (the test exits with $fail), $tmp is a scratch folder removed on
# exit, and `undated FILE.vcd` prints a VCD without its $date block (the wall clock), for
# comparing two waveforms.
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; fi; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
undated() { sed '/^\$date/,/^\$end/d' "$1"; }
