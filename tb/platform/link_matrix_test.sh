#!/usr/bin/env bash
# Every link protocol at message and character fidelity on a small distributed machine
# finishes the frame with the native image.  Regression: a DS link at character fidelity
# lost a send's completion when a receive was posted on the other end at the very
# instant the send finished (hw/link/engine_link.cpp, input), and the frame never ended.
set -u
exe=$1
scene=$2
arch=$3
# shellcheck source=../common/cli_check.sh
source "$(dirname "$0")/../common/cli_check.sh"

"$exe" render "$scene" --native --resolution 16x16 --out "$tmp/n.png" --stats "$tmp/n.json" >/dev/null
check "native exit 0" "[ $? -eq 0 ]"
# rays.total of a pretty-printed stats document.
total() { awk '/^  "rays": \{/ { r = 1 } r && /"total":/ { gsub(/[^0-9]/, ""); print; exit }' "$1"; }
for grid in 1x2 2x2; do
  for link in os ds; do
    for fid in message character; do
      name=$grid-$link-$fid
      # 1x2 without the display and the LBU is the case that hung; 2x2 as shipped.
      extra=()
      [ $grid = 1x2 ] && extra=(--set display.enabled=false --set lbu.enabled=false)
      "$exe" render "$scene" --arch "$arch" --grid $grid --link $link --fidelity $fid --resolution 16x16 \
        "${extra[@]}" --out "$tmp/$name.png" --stats "$tmp/$name.json" --progress off >/dev/null 2>"$tmp/$name.err"
      check "$name exit 0" "[ $? -eq 0 ]"
      check "$name image = native" "cmp -s '$tmp/n.png' '$tmp/$name.png'"
      check "$name ray count = native" "[ \"\$(total '$tmp/$name.json')\" = \"\$(total '$tmp/n.json')\" ]"
      check "$name frame finished" "grep -q '\"frame_finished\": true' '$tmp/$name.json'"
    done
  done
done
# A cable delay (link.cable_delay_seconds) on every link: the same machine at every
# fidelity, to the picosecond, with the native image; an OS-link's byte-by-byte
# handshake pays the delay twice a byte, a DS-link's credit (even one FCT's) much less.
sim() { awk '/^  "simulated_seconds":/ { v = $2; sub(/,$/, "", v); print v }' "$1"; }
for link in "os 20e6" "ds 100e6"; do
  for fid in message character bit; do
    # DS at bit level steps every NULL of every wire: that one on a 1x2 machine below.
    [ "$link" = "ds 100e6" ] && [ $fid = bit ] && continue
    name=cable-${link% *}-$fid
    "$exe" render "$scene" --arch "$arch" --link "${link% *}" --link-rate "${link#* }" --fidelity $fid --resolution 8x8 \
      --set link.cable_delay_seconds=3us --set link.ds_rx_buffer_fcts=1 --out "$tmp/$name.png" --stats "$tmp/$name.json" \
      --progress off >/dev/null 2>"$tmp/$name.err"
    check "$name exit 0" "[ $? -eq 0 ]"
    check "$name image = native" "cmp -s '$tmp/cable-os-message.png' '$tmp/$name.png'"
    check "$name = message fidelity" "[ -n \"\$(sim '$tmp/$name.json')\" ] && [ \"\$(sim '$tmp/$name.json')\" = \"\$(sim '$tmp/cable-${link% *}-message.json')\" ]"
  done
done
for fid in message bit; do
  "$exe" render "$scene" --arch "$arch" --grid 1x2 --set display.enabled=false --set lbu.enabled=false --link ds \
    --link-rate 100e6 --fidelity $fid --resolution 4x4 --set link.cable_delay_seconds=3us --set link.ds_rx_buffer_fcts=1 \
    --out "$tmp/c12-$fid.png" --stats "$tmp/c12-$fid.json" --progress off >/dev/null 2>&1
done
check "cable delay, DS at bit level = message level (1x2)" "[ -n \"\$(sim '$tmp/c12-bit.json')\" ] && \
  [ \"\$(sim '$tmp/c12-bit.json')\" = \"\$(sim '$tmp/c12-message.json')\" ] && cmp -s '$tmp/c12-bit.png' '$tmp/c12-message.png'"
"$exe" render "$scene" --native --resolution 8x8 --out "$tmp/n8.png" >/dev/null
check "cable delay keeps the native image" "cmp -s '$tmp/n8.png' '$tmp/cable-os-message.png'"
"$exe" render "$scene" --arch "$arch" --resolution 8x8 --set link.ds_rx_buffer_fcts=1 --out "$tmp/plain.png" \
  --stats "$tmp/plain.json" --progress off >/dev/null
check "the cable delay lengthens an OS frame several times" "awk -v a=\"\$(sim '$tmp/plain.json')\" \
  -v b=\"\$(sim '$tmp/cable-os-message.json')\" 'BEGIN { exit !(b > 2 * a) }'"
check "and a DS frame less" "awk -v a=\"\$(sim '$tmp/cable-os-message.json')\" \
  -v b=\"\$(sim '$tmp/cable-ds-message.json')\" 'BEGIN { exit !(b < a / 2) }'"
exit $fail
