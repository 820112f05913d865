#!/bin/sh
# growth.sh -- `make growth`: set-up time, whole-render time and peak
# resident set against grid points, and cost per crossing against grid
# size, for the synthetic blunt fin written as PLOT3D files (pvolvis gen)
# from 40x32x32 to 320x256x256 (GROWTH_SIZES to change), rendered at
# 501 x 501 from the synthetic accuracy config's view on GROWTH_THREADS (2)
# threads in the paper's mode (plane, face) and the default mode, with each
# face-plane store of GROWTH_PLANES (default "auto": the store a user gets;
# "auto stored computed" for all three).  Rounds are interleaved (every
# size, mode and store once per round, GROWTH_ROUNDS of them); each row
# records the load average beside its timings.  Then the targets of issue
# 31 (targets.csv): at the largest size in the default mode, set-up (the
# render's setup_s: field, face planes and mode data; the load, which now
# derives the field as it reads, beside it) at most 0.5 s, the whole
# process at most 2 s, the peak resident set at most 24 bytes a point, the
# cost per crossing (thread CPU) at most 1.25 times the 40x32x32 grid's;
# and pvolvis-mpi --distribute data on 3 ranks (GROWTH_RANKS) of the
# largest grid, each rank's peak at most 0.4 of the threaded process's,
# its PNG bitwise the threaded one.  Grids are kept in GROWTH_DATA (default
# /tmp/pvolvis_growth) for later runs; results into GROWTH_OUT (default
# results/growth).  The 200M-point grid: growth-big.sh (make growth-big).
# Every timing is wall time on whatever else the machine runs (load1
# beside it); the CPU columns (process CPU, the walk's thread CPU, the
# set-up's: process CPU less the walk's) carry comparisons under load.
# Results: results/growth/growth.csv, summary.csv (medians; check_s is
# the grid check's part of the set-up, with the face model in its pass in
# the default mode; engine, the engine auto took; load_cpu_s,
# render_setup_cpu_s, itembuf_cpu_s the process CPU, every thread's, of
# the load, the render's set-up and the item buffer), targets.csv,
# mpi3.json, *.png.
set -u
B=${1:-build}
OUT=${GROWTH_OUT:-results/growth}
DATA=${GROWTH_DATA:-/tmp/pvolvis_growth}
SIZES=${GROWTH_SIZES:-"40x32x32 80x64x64 160x128x128 240x192x192 320x256x256"}
ROUNDS=${GROWTH_ROUNDS:-2}
T=${GROWTH_THREADS:-2}
PLANES=${GROWTH_PLANES:-"auto"}
RANKS=${GROWTH_RANKS:-3}
CFG=configs/accuracy_synthetic.ini
mkdir -p "$OUT" "$DATA" || exit 1
for d in $SIZES; do
  [ -s "$DATA/bf$d.q" ] || "$B/pvolvis" gen bluntfin --dims "$d" --out "$DATA/bf$d" >/dev/null || exit 1
done
CSV=$OUT/growth.csv.tmp
echo "round,dims,points,mode,planes,threads,setup_s,read_s,field_s,planes_s,modes_s,itembuf_s,render_s,whole_s,process_cpu_s,walk_cpu_s,setup_cpu_s,intersections,ns_per_crossing,cpu_ns_per_crossing,peak_rss_kib,bytes_per_point,load1,render_setup_s,load_s,check_s,engine,load_cpu_s,render_setup_cpu_s,itembuf_cpu_s" > "$CSV"
r=1
while [ "$r" -le "$ROUNDS" ]; do
  for d in $SIZES; do
    for mode in paper default; do for pl in $PLANES; do
      if [ "$mode" = paper ]; then flags="--intersect plane --sampling face"; else flags=""; fi
      flags="$flags --planes $pl"
      js=$DATA/run.json
      rm -f "$js"
      t0=$(date +%s.%N)
      # shellcheck disable=SC2086
      /usr/bin/time -f "%U %S" -o "$DATA/time.txt" "$B/pvolvis" render --config "$CFG" --xyz "$DATA/bf$d.xyz" \
        --q "$DATA/bf$d.q" --threads "$T" $flags --out "$DATA/run.png" --stats "$js" >/dev/null 2>&1 || {
        echo "growth: render of $d ($mode, $pl planes) failed" >&2; exit 1; }
      t1=$(date +%s.%N)
      load=$(cut -d' ' -f1 /proc/loadavg)
      awk -v r="$r" -v d="$d" -v mode="$mode" -v pl="$pl" -v t0="$t0" -v t1="$t1" -v load="$load" -v tf="$DATA/time.txt" '
        { if (match($0, /"[a-z_0-9]+": /)) { k = substr($0, RSTART + 1, RLENGTH - 4); v = substr($0, RSTART + RLENGTH);
          gsub(/[",]/, "", v); J[k] = v } }
        END {
          getline tl < tf; split(tl, tc, " ");
          split(d, n, "x"); pts = n[1] * n[2] * n[3];
          setup = J["setup_read_s"] + J["setup_field_s"] + J["setup_planes_s"] + J["setup_modes_s"] + J["itembuf_s"];
          pcpu = tc[1] + tc[2];
          printf "%d,%s,%d,%s,%s,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f,%.6f,%.3f,%d,%.3f,%.3f,%d,%.2f,%s,%.6f,%.6f,%.6f,%s,%.6f,%.6f,%.6f\n",
            r, d, pts, mode, J["planes"], J["threads"], setup, J["setup_read_s"], J["setup_field_s"], J["setup_planes_s"],
            J["setup_modes_s"], J["itembuf_s"], J["elapsed_s"], t1 - t0, pcpu, J["cpu_s"], pcpu - J["cpu_s"],
            J["intersections"], J["ns_per_intersection"], 1e9 * J["cpu_s"] / J["intersections"], J["peak_rss_kib"],
            1024.0 * J["peak_rss_kib"] / pts, load, J["setup_s"], J["load_s"], J["setup_check_s"], J["engine"],
            J["load_cpu_s"], J["setup_cpu_s"], J["itembuf_cpu_s"] }' "$js" >> "$CSV" || exit 1
      [ "$mode" = default ] && cp "$DATA/run.png" "$DATA/default_$d.png"
      tail -1 "$CSV"
    done; done
  done
  r=$((r + 1))
done
mv "$CSV" "$OUT/growth.csv"
# medians over the rounds, per size and mode
awk -F, 'NR > 1 { k = $3 "," $4 "," $5; n[k]++; for (c = 7; c <= 30; c++) v[k, c, n[k]] = $c; key[k] = $2 }
  function med(k, c,   m, i, j, a, t) { m = n[k]; for (i = 1; i <= m; i++) a[i] = v[k, c, i];
    for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
    return m % 2 ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2 }
  function lo(k, c,   i, x) { x = v[k, c, 1]; for (i = 2; i <= n[k]; i++) if (v[k, c, i] < x) x = v[k, c, i]; return x }
  function hi(k, c,   i, x) { x = v[k, c, 1]; for (i = 2; i <= n[k]; i++) if (v[k, c, i] > x) x = v[k, c, i]; return x }
  END { for (k in n) printf "%s,%s,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.3f,%.2f,%.2f,%.4f,%.4f,%.4f,%.3f,%s,%.4f,%.4f,%.4f\n", k, key[k], n[k], med(k, 7), lo(k, 7), hi(k, 7),
      med(k, 14), med(k, 17), med(k, 19), med(k, 20), lo(k, 20), hi(k, 20), med(k, 22), med(k, 23), med(k, 24), med(k, 25),
      med(k, 26), med(k, 15), v[k, 27, 1], med(k, 28), med(k, 29), med(k, 30) }' "$OUT/growth.csv" |
  sort -t, -k2,2 -k3,3 -k1,1n > "$OUT/summary.csv.tmp"
{ echo "points,mode,planes,dims,rounds,setup_s_med,setup_s_min,setup_s_max,whole_s_med,setup_cpu_s_med,ns_per_crossing_med,cpu_ns_per_crossing_med,cpu_ns_min,cpu_ns_max,bytes_per_point_med,load1_med,render_setup_s_med,load_s_med,check_s_med,process_cpu_s_med,engine,load_cpu_s_med,render_setup_cpu_s_med,itembuf_cpu_s_med"
  cat "$OUT/summary.csv.tmp"; } > "$OUT/summary.csv" && rm -f "$OUT/summary.csv.tmp"
cat "$OUT/summary.csv"
# the plots (gnuplot, pngcairo), one script kept beside them
cat > "$OUT/growth.gp" <<'GP'
set terminal pngcairo size 800,560
set datafile separator ","
set key top left
set logscale x
set grid
set xlabel "grid points"
# the four lines of each plot: the paper's and the default mode, stored and computed planes
modes = "paper default"
planes = system("echo ${GROWTH_PLANES:-auto}")
src(m, p) = p eq "auto" ? sprintf("< grep ',%s,' summary.csv | sort -t, -k1,1n", m) : sprintf("< grep ',%s,%s,' summary.csv", m, p)
name(m, p) = sprintf("%s, %s planes", m eq "paper" ? "paper's mode" : "default mode", p)
set output "setup.png"
set title "set-up (read, field, face planes, mode data, item buffer) on 2 threads, median of rounds"
set ylabel "seconds"
set logscale y
plot for [m in modes] for [p in planes] src(m, p) using 1:6:7:8 with yerrorlines title name(m, p).", wall", \
     0.5 with lines dt 2 title "target (issue 31, render set-up)"
set output "memory.png"
set title "peak resident set per grid point"
set ylabel "bytes per point"
plot for [m in modes] for [p in planes] src(m, p) using 1:15 with linespoints title name(m, p), \
     24 with lines dt 2 title "target (issue 31)"
set output "crossing.png"
set title "cost per crossing (thread CPU time / crossings), 501 x 501, same view"
set ylabel "ns per crossing"
unset logscale y
plot for [m in modes] for [p in planes] src(m, p) using 1:12:13:14 with yerrorlines title name(m, p)
GP
(cd "$OUT" && GROWTH_PLANES="$PLANES" gnuplot growth.gp) || echo "growth: gnuplot failed; growth.gp kept" >&2

# ---- the targets (issue 31), from the medians: the largest size against 40x32x32
BIG=$(echo $SIZES | awk '{ print $NF }')
SMALL=$(echo $SIZES | awk '{ print $1 }')
PL=$(echo $PLANES | awk '{ print $1 }')
# pvolvis-mpi --distribute data on RANKS ranks of the largest grid, the default mode, 1 thread a rank
MPIJ=$OUT/mpi$RANKS.json
rm -f "$MPIJ"
if command -v mpirun > /dev/null && [ -x "$B/pvolvis-mpi" ]; then
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe --bind-to none -np "$RANKS" \
    "$B/pvolvis-mpi" render --config "$CFG" --xyz "$DATA/bf$BIG.xyz" --q "$DATA/bf$BIG.q" --threads 1 --distribute data \
    --timeout 600 --out "$DATA/mpi.png" --stats "$MPIJ" > "$DATA/mpi.out" 2>&1 || echo "growth: the $RANKS-rank render failed" >&2
fi
mpiSame=no
[ -s "$DATA/mpi.png" ] && cmp -s "$DATA/mpi.png" "$DATA/default_$BIG.png" && mpiSame=yes
echo "$mpiSame" > "$OUT/mpi${RANKS}_same.txt"
GROWTH_OUT=$OUT GROWTH_SIZES=$SIZES GROWTH_RANKS=$RANKS sh "$(dirname "$0")/growth-targets.sh"
