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
exit $fail
