#!/bin/sh
# growth-targets.sh -- issue 31's targets from make growth's results
# (growth.sh runs it last; alone, it reads what is in GROWTH_OUT): at the
# largest of GROWTH_SIZES in the default mode (the planes auto picks), the
# render's set-up (setup_s) at most 0.5 s, the whole process at most 2 s,
# the peak resident set at most 24 bytes a point, the cost per crossing
# (thread CPU) at most 1.25 times the smallest size's; GROWTH_RANKS (3) ranks
# of pvolvis-mpi --distribute data on the largest grid: the largest rank's
# peak at most 0.4 of the threaded process's, the PNG bitwise the threaded
# one.  A value not measured is a miss; rows with no target ("-") are
# there to read beside them.  Result: GROWTH_OUT/targets.csv.
set -u
OUT=${GROWTH_OUT:-results/growth}
SIZES=${GROWTH_SIZES:-"40x32x32 80x64x64 160x128x128 240x192x192 320x256x256"}
RANKS=${GROWTH_RANKS:-3}
BIG=$(echo $SIZES | awk '{ print $NF }')
SMALL=$(echo $SIZES | awk '{ print $1 }')
MPIJ=$OUT/mpi$RANKS.json
peaks=$([ -s "$MPIJ" ] && sed -n 's/^ *"rank_peak_rss_kib": *\[\(.*\)\].*/\1/p' "$MPIJ" | tr -d ' ')
balance=$([ -s "$MPIJ" ] && sed -n 's/^ *"balance": *\([0-9.]*\).*/\1/p' "$MPIJ")
same=$(cat "$OUT/mpi${RANKS}_same.txt" 2> /dev/null || echo "not run")
awk -F, -v big="$BIG" -v small="$SMALL" -v peaks="$peaks" -v same="$same" -v ranks="$RANKS" -v bal="$balance" '
  NR > 1 && $2 == "default" && $4 == big { su = $17; ld = $18; whole = $9; bpp = $15; ns = $12; peakPt = $15 * $1 / 1024; pl = $3
    ck = $19; pcpu = $20; scpu = $10; eng = $21; lf = $16; lcpu = $22; rcpu = $23; icpu = $24 }
  NR > 1 && $2 == "default" && $4 == small { ns0 = $12; pl0 = $3 }
  function row(t, m, l, ok) { printf "%s,%s,%s,%s\n", t, m == "" ? "not measured" : m, l, l == "-" ? "-" : m != "" && ok ? "met" : "MISSED" }
  END {
    print "target,measured,limit,result"
    row("set-up at " big " (default mode; the render setup_s: the grid check with the face model in its pass; face planes; mode data; s)", su, 0.5, su <= 0.5)
    row("set-up CPU at " big " (the render setup_cpu_s: its process CPU, every thread; s; no target)", rcpu, "-", 1)
    row("load at " big " (read; the field derived as it is read; s; no target)", ld, "-", 1)
    row("load CPU at " big " (load_cpu_s: its process CPU, every thread; s; no target)", lcpu, "-", 1)
    row("item buffer CPU at " big " (itembuf_cpu_s: its process CPU, every thread; s; no target)", icpu, "-", 1)
    row("grid check at " big " (part of the set-up; with the face model in its pass; s; no target)", ck, "-", 1)
    row("whole process at " big " (s; load average " lf ")", whole, 2, whole <= 2)
    row("whole process CPU at " big " (user + system; engine " eng "; s; no target)", pcpu, "-", 1)
    row("set-up CPU at " big " (process CPU less the walk threads CPU: read; field; check; item buffer; s; no target)", scpu, "-", 1)
    row("peak resident set at " big " (bytes per point)", bpp, 24, bpp <= 24)
    row("cost per crossing at " big " (" pl " planes) / at " small " (" pl0 "; thread CPU ns: " ns " / " ns0 ")", ns0 > 0 && ns != "" ? sprintf("%.3f", ns / ns0) : "", 1.25, ns0 > 0 && ns / ns0 <= 1.25)
    n = split(peaks, p, ","); worst = 0
    for (i = 1; i <= n; i++) if (peakPt > 0 && p[i] / peakPt > worst) worst = p[i] / peakPt
    pk = peaks; gsub(",", " / ", pk)
    row(ranks " ranks --distribute data: largest rank peak / the threaded process peak (ranks " pk " KiB; walls balance max/mean " bal ")", n && peakPt > 0 ? sprintf("%.3f", worst) : "", 0.4, worst <= 0.4)
    row(ranks " ranks --distribute data: PNG bitwise the threaded one", same == "yes" || same == "no" ? same : "", "yes", same == "yes")
  }' "$OUT/summary.csv" > "$OUT/targets.csv"
cat "$OUT/targets.csv"
