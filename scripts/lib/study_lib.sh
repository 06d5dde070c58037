# Functions of scripts/study (sourced after lib/setup.sh).  CSV in, CSV/Markdown/PNG out;
# awk and gnuplot only, so a bare Debian needs nothing beyond gnuplot-nox.

# Configure (once) and build only what the study runs.
study_build() {
  if [ ! -f "$TRANSRAY_BUILD/CMakeCache.txt" ]; then
    cmake -S "$TRANSRAY_ROOT" -B "$TRANSRAY_BUILD" -DCMAKE_BUILD_TYPE=Release >&2
  fi
  cmake --build "$TRANSRAY_BUILD" -j "$(nproc 2>/dev/null || echo 2)" --target transray numerics_study >&2
}

# json_num KEY < json: the first number after "KEY": (top-level keys of our outputs are
# unique; nested ones have other names).
json_num() {
  grep -o "\"$1\": *-\?[0-9][0-9.eE+-]*" | head -n 1 | sed 's/.*: *//'
}

# study_links CSV SIZE...: bench-link at every fidelity, OS at 20 Mbit/s and DS at
# 100 Mbit/s, one direction, and both directions at once for the largest size.
study_links() {
  local csv=$1; shift
  local tmp="$csv.tmp" proto rate bytes fid j sim host bidir flag
  echo "protocol,rate,bytes,bidirectional,fidelity,simulated_ps,simulated_seconds,host_seconds,payload_MBps" > "$tmp"
  local largest=${*: -1}
  for proto in os ds; do
    rate=20000000; [ $proto = ds ] && rate=100000000
    for bytes in "$@"; do
      for bidir in 0 1; do
        [ $bidir = 1 ] && [ "$bytes" != "$largest" ] && continue
        flag=""; [ $bidir = 1 ] && flag=--bidirectional
        for fid in message character bit; do
          # Host time: the least of 3 runs for small transfers (the machine is shared),
          # one run from 1e5 bytes on.  The simulated time must not change between runs.
          local reps=3 k best="" sim0=""
          [ "$bytes" -ge 100000 ] && reps=1
          for ((k = 0; k < reps; ++k)); do
            # shellcheck disable=SC2086
            j=$(SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1 "$TRANSRAY_BUILD/transray" bench-link --protocol $proto \
                  --rate $rate --bytes "$bytes" --fidelity $fid $flag)
            sim=$(json_num simulated_ps <<<"$j")
            host=$(json_num host_seconds <<<"$j")
            [ -n "$sim0" ] && [ "$sim" != "$sim0" ] && { echo "scripts/study: bench-link not deterministic: $sim vs $sim0 ps" >&2; exit 1; }
            sim0=$sim
            if [ -z "$best" ] || awk -v a="$host" -v b="$best" 'BEGIN{exit !(a < b)}'; then best=$host; fi
          done
          host=$best
          echo "$proto,$rate,$bytes,$bidir,$fid,$sim,$(awk -v p="$sim" 'BEGIN{printf "%.9g", p*1e-12}'),$host,$(awk -v b="$bytes" -v p="$sim" 'BEGIN{printf "%.6g", b/(p*1e-12)/1e6}')" >> "$tmp"
          echo "  bench-link $proto $rate bit/s $bytes B bidir=$bidir $fid: simulated ${sim} ps, host ${host} s" >&2
        done
      done
    done
  done
  mv "$tmp" "$csv"
}

# study_machine CSV RES QUANTUM...: the simulated machine (`transray render --arch`), if
# it exists yet: each link fidelity, then a quantum sweep at message fidelity, plain and
# with t800.sync_on_communication (each run cut off after $STUDY_MACHINE_TIMEOUT s).  Without
# it, the CSV holds the header only and the tables say so.
study_machine() {
  local csv=$1 res=$2; shift 2
  local tmp="$csv.tmp" scene="$TRANSRAY_ROOT/scenes/flake1.nff" arch="$TRANSRAY_ROOT/hw/configs/grid2x2.json"
  echo "scene,arch,res,fidelity,quantum,sync_on_communication,simulated_seconds,host_seconds,identical_to_native,charged_work_seconds,parallel_efficiency,priced_native_seconds" > "$tmp"
  rm -f "$csv.failures"
  if ! "$TRANSRAY_BUILD/transray" render --help 2>&1 | grep -q -- '--arch'; then
    echo "  transray render has no --arch yet: machine rows skipped" >&2
    mv "$tmp" "$csv"
    return 0
  fi
  local r=$res fid q stats png sim host same
  local native="$csv.native.png" priced work eff
  "$TRANSRAY_BUILD/transray" render "$scene" --native --resolution ${r}x${r} --out "$native" >/dev/null
  # The same frame priced on one T800 from the native renderer's op counts (float, as
  # the machine renders by default): the machine's charged work should match it.
  mkdir -p "$csv.priced"
  SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1 "$TRANSRAY_BUILD/numerics_study" --out "$csv.priced" --res "$r" --ref-spp 1 \
    --spps 1 --depths 5 "$scene" 2>/dev/null
  priced=$(awk -F, '$4 == "float" { print $14 }' "$csv.priced/precision.csv")
  rm -rf "$csv.priced"
  run_one() {  # fidelity quantum sync_on_communication
    stats="$csv.$1.$2.$3.json"; png="$csv.$1.$2.$3.png"
    if SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1 timeout "$STUDY_MACHINE_TIMEOUT" "$TRANSRAY_BUILD/transray" render "$scene" --arch "$arch" \
         --fidelity "$1" --set "quantum=$2" --set "t800.sync_on_communication=$3" --resolution ${r}x${r} \
         --out "$png" --stats "$stats" >/dev/null 2>"$csv.err"; then
      sim=$(json_num simulated_seconds < "$stats"); host=$(json_num host_seconds < "$stats")
      work=$(json_num charged_work_seconds < "$stats"); eff=$(json_num parallel_efficiency < "$stats")
      same=no; cmp -s "$png" "$native" && same=yes
      echo "flake1,grid2x2,${r},$1,$2,$3,$sim,$host,$same,$work,$eff,$priced" >> "$tmp"
      echo "  machine $1 quantum=$2 sync_on_communication=$3: simulated $sim s, host $host s, image identical: $same" >&2
    else
      echo "  machine $1 quantum=$2 sync_on_communication=$3 failed: $(head -c 300 "$csv.err")" >&2
      echo "$1 quantum=$2 sync_on_communication=$3: $(head -n 1 "$csv.err")" >> "$csv.failures"
    fi
    rm -f "$stats" "$png" "$csv.err"
  }
  for fid in message character bit; do run_one $fid 10us false; done
  for q in "$@"; do run_one message "$q" false; done
  for q in "$@"; do run_one message "$q" true; done
  rm -f "$native"
  mv "$tmp" "$csv"
}

# replace_block DOC NAME FILE: the text between <!-- study:NAME:begin --> and
# <!-- study:NAME:end --> in DOC becomes FILE's contents.
replace_block() {
  local doc=$1 name=$2 file=$3
  grep -q "<!-- study:$name:begin -->" "$doc" || { echo "scripts/study: $doc: marker study:$name:begin missing" >&2; exit 1; }
  awk -v b="<!-- study:$name:begin -->" -v e="<!-- study:$name:end -->" -v f="$file" '
    $0 == b { print; while ((getline l < f) > 0) print l; skip = 1; next }
    $0 == e { skip = 0 }
    !skip { print }' "$doc" > "$doc.tmp" && mv "$doc.tmp" "$doc"
}

study_tables() {
  local dir=$1 doc=$2 quick=$3 t
  t=$(mktemp -d)
  # Run description.
  {
    echo "Generated by \`scripts/study$([ "$quick" = 1 ] && echo " --quick")\` on $(date -u +%Y-%m-%d) at commit"\
         "\`$(git -C "$TRANSRAY_ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)\`;"\
         "host: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | sed 's/.*: //')."
  } > "$t/meta"
  # Precision table: one row per scene.
  awk -F, 'NR == 1 { next }
    { k = $1; if (!(k in seen)) { seen[k] = 1; order[++n] = k }
      P[k] = $2; R[k] = $3; rays[k, $4] = $7; ps[k, $4] = $8; vis[k, $4] = $9
      psd[k, $4] = $10; visd[k, $4] = $11; spk[k, $4] = $12; t8[k, $4] = $14; us[k, $4] = $15; host[k, $4] = $16; hus[k, $4] = $17; ref = $18 }
    END {
      printf "Resolution %dx%d, depth 5, 1 spp at pixel centres; reference: double, %d jittered spp (seed 1).\n\n", R[order[1]], R[order[1]], ref
      print "| scene | prims | rays | PSNR float vs ref (dB) | PSNR double vs ref (dB) | PSNR float vs double (dB) | visible float vs double | speckles float vs double (off edge / outliers on edges) | T800 float (s) | T800 double (s) | double / float | T800 float us/ray | host float (s) | host us/ray |"
      print "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
      for (i = 1; i <= n; ++i) { k = order[i]
        printf "| %s | %s | %s | %.2f | %.2f | %s | %.3f %% | %s | %.3f | %.3f | %.3f | %.1f | %.4f | %.3f |\n", k, P[k], rays[k, "float"],
          ps[k, "float"], ps[k, "double"], psd[k, "float"], 100 * visd[k, "float"], spk[k, "float"], t8[k, "float"], t8[k, "double"],
          t8[k, "double"] / t8[k, "float"], us[k, "float"], host[k, "float"], hus[k, "float"] }
    }' "$dir/precision.csv" > "$t/precision"
  # spp and depth sweeps: one row per scene and precision, PSNR / T800 seconds per column.
  sweep_table() {  # file column-name
    awk -F, -v what="$2" 'NR == 1 { next }
      { k = $1 " | " $2; if (!(k in seen)) { seen[k] = 1; order[++n] = k }
        if (!($3 in cs)) { cs[$3] = 1; cols[++m] = $3 }
        ps[k, $3] = $5; vis[k, $3] = $6; t8[k, $3] = $7 }
      END {
        printf "| scene | precision |"; for (j = 1; j <= m; ++j) printf " %s %s |", what, cols[j]; print ""
        printf "|---|---|"; for (j = 1; j <= m; ++j) printf "---:|"; print ""
        for (i = 1; i <= n; ++i) { k = order[i]; printf "| %s |", k
          for (j = 1; j <= m; ++j) printf " %.2f dB, %.1f %%, %.2f s |", ps[k, cols[j]], 100 * vis[k, cols[j]], t8[k, cols[j]]
          print "" }
      }' "$1"
  }
  sweep_table "$dir/spp.csv" spp > "$t/spp"
  sweep_table "$dir/depth.csv" depth > "$t/depth"
  # Links.
  awk -F, 'NR == 1 { next }
    { key = $1 "," $3 "," $4; if ($5 == "message") msg[key] = $6
      rows[++n] = $0 }
    END {
      print "| link | rate (bit/s) | bytes | both ways | fidelity | simulated (s) | vs message (ps) | host (s) | host / message host | payload MB/s |"
      print "|---|---:|---:|---|---|---:|---:|---:|---:|---:|"
      for (i = 1; i <= n; ++i) { split(rows[i], f, ","); key = f[1] "," f[3] "," f[4]
        if (f[5] == "message") mh[key] = f[8] }
      for (i = 1; i <= n; ++i) { split(rows[i], f, ","); key = f[1] "," f[3] "," f[4]
        printf "| %s | %s | %s | %s | %s | %.9g | %+d | %.4g | %.3g | %.4g |\n", toupper(f[1]), f[2], f[3], f[4] ? "yes" : "no",
          f[5], f[7], f[6] - msg[key], f[8], (mh[key] > 0 ? f[8] / mh[key] : 0), f[9] }
    }' "$dir/links.csv" > "$t/links"
  # Machine.
  if [ "$(wc -l < "$dir/machine.csv")" -le 1 ] && [ -f "$dir/machine.csv.failures" ]; then
    { echo "_Not measured: every \`transray render --arch\` run failed when the study ran (the simulated machine, issue 4, is in progress):_"
      echo; sed 's/^/    /' "$dir/machine.csv.failures" | head -n 3; } > "$t/machine"
  elif [ "$(wc -l < "$dir/machine.csv")" -le 1 ]; then
    echo "_Not measured: \`transray render --arch\` (the simulated machine, issue 4) did not exist when the study ran._" > "$t/machine"
  else
    awk -F, 'NR == 1 { next }
      NR == 2 { print "| scene | machine | resolution | link fidelity | quantum | sync on communication | simulated (s) | host (s) | image = native | charged work (s) | parallel efficiency | native ops priced on one T800 (s) |"; print "|---|---|---:|---|---:|---|---:|---:|---|---:|---:|---:|" }
      { printf "| %s | %s | %sx%s | %s | %s | %s | %.6g | %.4g | %s | %.4g | %.3f | %.4g |\n", $1, $2, $3, $3, $4, $5, ($6 == "true" ? "yes" : "no"), $7, $8, $9, $10, $11, $12 }' "$dir/machine.csv" > "$t/machine"
  fi
  for b in meta precision spp depth links machine; do replace_block "$doc" "$b" "$t/$b"; done
  rm -rf "$t"
}

study_plots() {
  local dir=$1 plots=$2
  mkdir -p "$plots"
  local term="set terminal pngcairo size 900,560 font 'sans,10' noenhanced"
  # 1. Cost of precision per scene: T800 seconds, float vs double.
  awk -F, 'NR > 1 && $4 == "float" { f[$1] = $14; o[++n] = $1 } NR > 1 && $4 == "double" { d[$1] = $14 }
    END { for (i = 1; i <= n; ++i) print o[i], f[o[i]], d[o[i]] }' "$dir/precision.csv" > "$dir/plot_precision.dat"
  gnuplot <<EOF
$term
set output '$plots/precision_cost.png'
set title 'Simulated render time on one T800-20 (1 spp, depth 5): float vs double'
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set ylabel 'simulated T800 seconds'
set yrange [0:*]
set xtics rotate by -30
set key top left
set grid ytics
plot '$dir/plot_precision.dat' using 2:xtic(1) title 'float (single length)', '' using 3 title 'double (double length)'
EOF
  # 2. spp sweep: PSNR vs simulated time, one line per scene and precision.
  local scenes_list
  scenes_list=$(awk -F, 'NR > 1 { if (!($1 in s)) { s[$1] = 1; printf "%s ", $1 } }' "$dir/spp.csv")
  sweep_plot() {  # csv out title xlabel-col
    local csv=$1 out=$2 title=$3 cmd="" sc p idx=0
    for sc in $scenes_list; do
      idx=$((idx + 1))  # one colour per scene; float solid, double dashed
      for p in float double; do
        awk -F, -v s="$sc" -v p="$p" 'NR > 1 && $1 == s && $2 == p { print $7, $5, $3 }' "$csv" > "$dir/plot_${sc}_${p}_$(basename "$out" .png).dat"
        local dt=1; [ $p = double ] && dt=2
        cmd="$cmd '$dir/plot_${sc}_${p}_$(basename "$out" .png).dat' using 1:2 with linespoints dt $dt lc $idx pt $((dt * 5)) title '$sc $p',"
      done
    done
    gnuplot <<EOF
$term
set output '$out'
set title '$title'
set logscale x
set xlabel 'simulated T800 seconds (one T800-20, whole frame)'
set ylabel 'PSNR vs reference (dB)'
set key outside right
set grid
plot ${cmd%,}
EOF
  }
  sweep_plot "$dir/spp.csv" "$plots/spp_vs_time.png" 'Samples per pixel: accuracy vs simulated time (points: spp)'
  sweep_plot "$dir/depth.csv" "$plots/depth_vs_time.png" 'Recursion depth 1..5: accuracy vs simulated time'
  # 3. Link fidelity: host seconds vs bytes, one line per link and fidelity.
  local cmd="" proto fid
  for proto in os ds; do
    for fid in message character bit; do
      awk -F, -v p=$proto -v f=$fid 'NR > 1 && $1 == p && $5 == f && $4 == 0 { print $3, $8, $7 }' "$dir/links.csv" > "$dir/plot_link_${proto}_${fid}.dat"
      local dt=1; [ $proto = ds ] && dt=2
      cmd="$cmd '$dir/plot_link_${proto}_${fid}.dat' using 1:2 with linespoints dt $dt title '${proto^^} $fid',"
    done
  done
  gnuplot <<EOF
$term
set output '$plots/link_fidelity_host_time.png'
set title 'Link model fidelity: host time of one transfer (OS 20 Mbit/s, DS 100 Mbit/s)'
set logscale xy
set xlabel 'payload bytes'
set ylabel 'host seconds'
set key top left
set grid
plot ${cmd%,}
EOF
  # 4. Quantum sweep, if the machine ran.
  if [ "$(wc -l < "$dir/machine.csv")" -gt 1 ]; then
    # Columns: quantum (us), host and simulated seconds plain, then with sync on communication.
    awk -F, 'NR > 1 && $4 == "message" { q = $5; v = q + 0
      if (q ~ /ms$/) v *= 1e3; else if (q ~ /ns$/) v *= 1e-3; else if (q ~ /s$/ && q !~ /us$/) v *= 1e6
      if ($6 == "true") { hs[v] = $8; ss[v] = $7 } else { h[v] = $8; s[v] = $7 } }
      END { for (v in h) print v, h[v], s[v], (v in hs ? hs[v] : "?"), (v in ss ? ss[v] : "?") }' \
      "$dir/machine.csv" | sort -n > "$dir/plot_quantum.dat"
    gnuplot <<EOF
$term
set output '$plots/quantum_host_time.png'
set title 'Machine: temporal-decoupling quantum vs host time and simulated time'
set logscale x
set xlabel 'quantum (us)'
set ylabel 'host seconds'
set y2label 'simulated seconds'
set ytics nomirror
set y2tics
set grid
set datafile missing '?'
plot '$dir/plot_quantum.dat' using 1:2 with linespoints title 'host seconds', \
     '' using 1:3 axes x1y2 with linespoints title 'simulated seconds', \
     '' using 1:4 with linespoints title 'host seconds, sync on communication', \
     '' using 1:5 axes x1y2 with linespoints title 'simulated seconds, sync on communication'
EOF
  else
    rm -f "$plots/quantum_host_time.png"
  fi
  rm -f "$dir"/plot_*.dat
}
