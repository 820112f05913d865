#!/bin/sh
# sweep.sh -- `pvolvis sweep`: a sweep of configs/tiny.ini (synthetic grid,
# 64 x 64, procs 1-3, 2 reps, paper Table 1) writes every output with
# consistent numbers; the oversubscribed mark follows the machine's cores;
# bad lists, a missing gnuplot and differing images fail without leaving
# files.  Run by tests/run.sh with $PVOLVIS (the binary) and $BUILD; exits
# non-zero on failure, naming what failed.  Timings never decide anything.
PVOLVIS=${PVOLVIS:-build/pvolvis}
case "$PVOLVIS" in /*) ;; *) PVOLVIS=$(pwd)/$PVOLVIS ;; esac
REPO=$(pwd)
T=$(mktemp -d "${TMPDIR:-/tmp}/pvsweep.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }

cores=$(getconf _NPROCESSORS_ONLN)
[ "$cores" -gt 256 ] && cores=256

# ---- the tiny sweep
O=$T/out
if "$PVOLVIS" sweep configs/tiny.ini --wait 0 --out "$O" > "$T/stdout" 2> "$T/stderr"; then
  ok "sweep configs/tiny.ini exits 0"
else
  fail "sweep configs/tiny.ini exited $?"; cat "$T/stderr"; exit 1
fi
for f in sweep.csv table.md speedup.png efficiency.png image.png env.json \
         sweep.dat paper.dat speedup.gp efficiency.gp; do
  [ -s "$O/$f" ] || fail "$f missing or empty"
done
for f in speedup.png efficiency.png image.png; do
  [ "$(od -An -c -j1 -N3 "$O/$f" 2>/dev/null | tr -d ' ')" = "PNG" ] || fail "$f is not a PNG"
done
leftover=$(ls -a "$O" | grep -c '\.tmp')
[ "$leftover" -eq 0 ] || fail "temporary files left in the output folder: $(ls -a "$O" | grep '\.tmp')"

# sweep.csv: the header, a row per p, consistent numbers
hdr='p,oversubscribed,reps,elapsed_min,elapsed_median,cpu_min,cpu_median,speedup,efficiency,pixels_covered,walls_per_ray,intersections,s_per_intersection,messages,bytes,elapsed_max,elapsed_spread,speedup_min,speedup_max,speedup_spread,efficiency_min,efficiency_max,rounds_run,other_median,other_max,steal_max,noisy'
[ "$(head -n 1 "$O/sweep.csv")" = "$hdr" ] || fail "sweep.csv header: $(head -n 1 "$O/sweep.csv")"
[ "$(tail -n +2 "$O/sweep.csv" | cut -d, -f1 | tr '\n' ' ')" = "1 2 3 " ] || fail "sweep.csv rows are not p = 1 2 3"
msg=$(awk -F, -v cores="$cores" '
  NR == 1 { next }
  function abs(x) { return x < 0 ? -x : x }
  {
    p = $1
    if ($2 != (p > cores ? 1 : 0)) print "p=" p ": oversubscribed " $2 " with " cores " cores"
    if ($3 != 2) print "p=" p ": reps " $3 ", expected 2"
    if ($4 <= 0 || $5 <= 0 || $6 <= 0 || $7 <= 0) print "p=" p ": a time is not positive"
    if ($4 > $5 + 1e-12) print "p=" p ": elapsed_min > elapsed_median"
    if ($6 > $7 + 1e-12) print "p=" p ": cpu_min > cpu_median"
    if (p == 1 && $8 != 1) print "p=1: speedup " $8 ", expected 1"
    if (p == 1 && $9 != 1) print "p=1: efficiency " $9 ", expected 1"
    if (abs($9 - $8 / p) > 2e-6) print "p=" p ": efficiency " $9 " != speedup/p " $8 / p
    if (NR == 2) { t1 = $5; cov = $10; wpr = $11; n = $12 }
    if ($18 > $8 + 1e-6 || $19 < $8 - 1e-6) print "p=" p ": speedup " $8 " outside its rounds min-max " $18 "-" $19
    if (abs($20 - $19 / $18) > 1e-4 * $20) print "p=" p ": speedup_spread != max/min"
    if (abs($17 - $16 / $4) > 1e-4 * $17) print "p=" p ": elapsed_spread != max/min"
    if ($16 < $5 - 1e-12) print "p=" p ": elapsed_max < elapsed_median"
    if ($23 < $3) print "p=" p ": rounds_run " $23 " < kept " $3
    if (($24 != -1 && ($24 < 0 || $24 > 1 || $25 < $24 - 1e-9)) || $26 < 0 || $26 > 1) print "p=" p ": load fractions out of [0,1] (or -1, unknown)"
    if (($27 % 2 == 1) != ($17 > 1.10 + 1e-9)) print "p=" p ": noisy " $27 " disagrees with spread " $17
    if ($10 != cov) print "p=" p ": pixels_covered " $10 " != p=1 " cov
    if ($11 != wpr) print "p=" p ": walls_per_ray " $11 " != p=1 " wpr
    if ($12 != n) print "p=" p ": intersections " $12 " != p=1 " n
    if ($10 <= 0 || $12 <= 0) print "p=" p ": nothing covered"
    if (abs($13 - $5 / $12) > 1e-5 * ($5 / $12)) print "p=" p ": s_per_intersection " $13 " != elapsed_median/intersections"
    if (abs($11 - $12 / $10) > 1e-5) print "p=" p ": walls_per_ray != intersections/pixels_covered"
  }' "$O/sweep.csv")
[ -z "$msg" ] && ok "sweep.csv numbers consistent" || fail "sweep.csv: $msg"

# rounds.csv: every render once, every round a permutation holding p = 1;
# the kept rounds' paired speed-ups give sweep.csv's median, min and max
[ "$(head -n 1 "$O/rounds.csv")" = "round,position,p,elapsed,cpu,other,steal,round_other,round_contention,round_loaded,kept" ] \
  || fail "rounds.csv header: $(head -n 1 "$O/rounds.csv")"
msg=$(awk -F, 'NR == 1 { next }
  { k = $1 SUBSEP $3; if (k in seen) print "round " $1 " runs p = " $3 " twice"; seen[k] = 1
    if ($3 == 1) one[$1] = $4; has1[$1] += ($3 == 1); el[$1, $3] = $4; kept[$1, $3] = $11; ps[$3] = 1; R = $1 > R ? $1 : R }
  END { for (r = 1; r <= R; r++) if (!has1[r]) print "round " r " has no p = 1"
        for (p in ps) { n = 0; for (r = 1; r <= R; r++) if (kept[r, p] == 1) v[++n] = one[r] / el[r, p]
          for (i = 2; i <= n; i++) { x = v[i]; j = i - 1; while (j > 0 && v[j] > x) { v[j + 1] = v[j]; j-- } v[j + 1] = x }
          med = n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
          printf "%d %.6f %.6f %.6f %d\n", p, med, v[1], v[n], n } }' "$O/rounds.csv" | sort -n > "$T/paired"
  awk -F, 'NR > 1 { printf "%d %s %s %s %d\n", $1, $8, $18, $19, $3 }' "$O/sweep.csv" > "$T/csvpaired"
  awk 'NR == FNR { a[$1] = $0; next }
       { split(a[$1], x, " "); for (i = 2; i <= 4; i++) if ((x[i] - $i) > 2e-6 * $i || ($i - x[i]) > 2e-6 * $i) print "p=" $1 ": paired column " i ": rounds.csv gives " x[i] ", sweep.csv " $i
         if (x[5] != $5) print "p=" $1 ": " x[5] " kept rounds in rounds.csv, " $5 " in sweep.csv" }' "$T/paired" "$T/csvpaired")
[ -z "$msg" ] && ok "rounds.csv: permuted rounds, paired speed-ups match sweep.csv" || fail "rounds.csv: $msg"
# the order is shuffled from the seed: the same seed gives the same order
"$PVOLVIS" sweep configs/tiny.ini --procs 1-4 --reps 3 --seed 7 --wait 0 --out "$T/s7a" > /dev/null 2>&1
"$PVOLVIS" sweep configs/tiny.ini --procs 1-4 --reps 3 --seed 7 --wait 0 --out "$T/s7b" > /dev/null 2>&1
"$PVOLVIS" sweep configs/tiny.ini --procs 1-4 --reps 3 --seed 8 --wait 0 --out "$T/s8" > /dev/null 2>&1
order() { awk -F, 'NR > 1 && $1 <= 3 { printf "%s ", $3 }' "$1/rounds.csv"; }
[ -n "$(order "$T/s7a")" ] && [ "$(order "$T/s7a")" = "$(order "$T/s7b")" ] || fail "seed 7 twice gave orders '$(order "$T/s7a")' and '$(order "$T/s7b")'"
[ "$(order "$T/s7a")" != "$(order "$T/s8")" ] || fail "seeds 7 and 8 gave the same order '$(order "$T/s8")'"
[ "$(order "$T/s7a")" != "1 2 3 4 1 2 3 4 1 2 3 4 " ] || fail "seed 7: the rounds are not shuffled"
grep -q '"seed": 7' "$T/s7a/env.json" || fail "env.json does not record the seed"
grep -q 'shuffled from seed 7' "$T/s7a/table.md" || fail "table.md does not state the seed"
ok "rounds shuffled from the seed"

# table.md: our rows, the paper's Table 1 beside them, run facts
for s in '| Num Procs | seconds elapsed | cpu seconds | speed up | efficiency |' \
         'Table 1' '1846.51' '1846.35' '928.43' '7.84' '0.980' '235.56' \
         '220969' '33.75' '2.5e-4' 'bitwise identical'; do
  grep -qF -- "$s" "$O/table.md" || fail "table.md lacks '$s'"
done
for p in 1 2 3; do
  grep -Eq "^\| $p( \\\\\*)?( †)? \| [0-9]" "$O/table.md" || fail "table.md has no measured row for p = $p"
done
cov=$(sed -n 2p "$O/sweep.csv" | cut -d, -f10)
grep -q "| pixels covered | 220969 | $cov |" "$O/table.md" || fail "table.md run facts: pixels covered 220969 beside $cov"
if [ "$cores" -lt 3 ]; then
  grep -q '^| 3 \\\* ' "$O/table.md" || fail "table.md: p = 3 not marked oversubscribed on $cores cores"
  grep -q 'oversubscribed' "$O/speedup.gp" || fail "speedup.gp has no oversubscribed note"
else
  grep -q '\\\*' "$O/table.md" && fail "table.md marks a count oversubscribed on $cores cores"
fi

# env.json
grep -q "\"cores\": $cores," "$O/env.json" || fail "env.json cores is not $cores"
for k in cpu_model compiler cflags git_commit date hostname machine; do
  grep -q "\"$k\": \"" "$O/env.json" || fail "env.json lacks $k"
done
if command -v python3 > /dev/null; then
  python3 -m json.tool "$O/env.json" > /dev/null 2>&1 || fail "env.json is not valid JSON"
fi

# progress: one line per finished count when stderr is not a terminal
[ "$(grep -c '^sweep tiny: p = [0-9]* done' "$T/stderr")" -eq 3 ] || fail "stderr: not one progress line per count"
nr=$(tail -n +2 "$O/rounds.csv" | wc -l)
grep -q "images: all $nr renders bitwise identical" "$T/stdout" || fail "stdout does not report the image check of $nr renders"
ok "tiny sweep outputs"

# ---- oversubscription forced: a count above the cores, whatever the machine
over=$((cores + 1))
O2=$T/over
if "$PVOLVIS" sweep configs/tiny.ini --procs "1,$over" --reps 1 --width 16 --height 16 --wait 0 --out "$O2" > /dev/null 2>&1; then
  [ "$(sed -n 3p "$O2/sweep.csv" | cut -d, -f1,2)" = "$over,1" ] || fail "p = $over not flagged oversubscribed in sweep.csv"
  [ "$(sed -n 2p "$O2/sweep.csv" | cut -d, -f1,2)" = "1,0" ] || fail "p = 1 flagged oversubscribed"
  grep -q "^| $over \\\\\* " "$O2/table.md" || fail "table.md does not mark p = $over"
  grep -q "oversubscribed: more threads than the machine's $cores core" "$O2/table.md" || fail "table.md has no oversubscribed footnote"
  grep -q "oversubscribed" "$O2/efficiency.gp" || fail "efficiency.gp has no oversubscribed note"
else
  fail "sweep --procs 1,$over failed"
fi

# ---- no paper table: no paper columns, no paper.dat; default output folder
printf '[grid]\ndims = 12x10x10\n[view]\nwidth = 16\nheight = 16\n[sweep]\nprocs = 1,2\nreps = 1\n' > "$T/plain.ini"
if (cd "$T" && "$PVOLVIS" sweep plain.ini --wait 0 > /dev/null 2>&1); then
  [ -s "$T/results/plain/table.md" ] || fail "default output folder results/plain/ not written"
  grep -q 'paper' "$T/results/plain/table.md" && grep -q 'paper:' "$T/results/plain/table.md" && fail "table.md has paper columns without [sweep] table"
  [ -e "$T/results/plain/paper.dat" ] && fail "paper.dat written without [sweep] table"
  [ "$(tail -n +2 "$T/results/plain/sweep.csv" | wc -l)" -eq 2 ] || fail "plain sweep: not 2 rows"
else
  fail "sweep plain.ini (default --out) failed"
fi

# ---- failures leave nothing behind
expect() { # expect STATUS DESCRIPTION COMMAND...
  want=$1; what=$2; shift 2
  "$@" > "$T/fail.out" 2>&1; got=$?
  if [ "$got" -ne "$want" ]; then fail "$what: exit $got, expected $want: $(tail -n 2 "$T/fail.out")"; else ok "$what: exit $want"; fi
}
expect 2 "procs without 1" "$PVOLVIS" sweep configs/tiny.ini --procs 2-3 --wait 0 --out "$T/f1"
expect 2 "procs twice" "$PVOLVIS" sweep configs/tiny.ini --procs 1,2,2 --wait 0 --out "$T/f1"
expect 2 "procs malformed" "$PVOLVIS" sweep configs/tiny.ini --procs 1-x --wait 0 --out "$T/f1"
expect 2 "reps 0" "$PVOLVIS" sweep configs/tiny.ini --reps 0 --wait 0 --out "$T/f1"
expect 2 "no config" "$PVOLVIS" sweep --wait 0 --out "$T/f1"
expect 3 "missing config" "$PVOLVIS" sweep "$T/nonexistent.ini" --wait 0 --out "$T/f1"
printf '[sweep]\nprocs = 0-2\n' > "$T/bad.ini"
expect 5 "config procs 0-2" "$PVOLVIS" sweep "$T/bad.ini" --wait 0 --out "$T/f1"
[ -e "$T/f1" ] && fail "a refused sweep created its output folder"
expect 6 "no gnuplot on PATH" env PATH=/nonexistent "$PVOLVIS" sweep configs/tiny.ini --wait 0 --out "$T/f2"
grep -q gnuplot "$T/fail.out" || fail "the missing-gnuplot message does not name gnuplot"
[ -e "$T/f2" ] && fail "a sweep without gnuplot wrote $T/f2"
expect 8 "differing images" env PVOLVIS_TEST_CORRUPT_P=2 "$PVOLVIS" sweep configs/tiny.ini --wait 0 --out "$T/f3"
grep -q 'differs from the 1-processor image' "$T/fail.out" || fail "the differing-image message is missing"
[ -e "$T/f3" ] && fail "a sweep with differing images wrote $T/f3"

# an existing result is not touched by a failed sweep
cp "$O/sweep.csv" "$T/keep.csv"
env PVOLVIS_TEST_CORRUPT_P=3 "$PVOLVIS" sweep configs/tiny.ini --wait 0 --out "$O" > /dev/null 2>&1
cmp -s "$O/sweep.csv" "$T/keep.csv" || fail "a failed sweep changed an earlier sweep.csv"

# ---- [sweep] backend = mpi: rank sweeps with the same outputs, every image
# checked bitwise against the threaded one, messages and bytes reported
if command -v mpirun > /dev/null 2>&1 && [ -x "$(dirname "$PVOLVIS")/pvolvis-mpi" ]; then
  # the paper's face sampling here (tests/cli/mpi.sh covers the default mode)
  printf '[view]\nwidth = 48\nheight = 40\n[render]\nsampling = face\n[sweep]\nprocs = 1-2\nreps = 1\nbackend = mpi\n' > "$T/mpi.ini"
  # sanitizer builds: MPI_Init's leaks and Open MPI's own locking are not
  # ours to report (as in tests/cli/mpi.sh)
  printf 'deadlock:mca_btl_tcp\nrace:libopen-pal.so\nrace:libopen-rte.so\nrace:libmpi.so\nrace:mca_\n' > "$T/tsan.supp"
  if env ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
      TSAN_OPTIONS="${TSAN_OPTIONS:+$TSAN_OPTIONS:}suppressions=$T/tsan.supp" \
      "$PVOLVIS" sweep "$T/mpi.ini" --wait 0 --out "$T/mpi" > "$T/mpi.out" 2>&1; then
    ok "mpi sweep ran"
    grep -q 'bitwise identical to the threaded 1-processor image' "$T/mpi.out" || fail "mpi sweep: no bitwise check against the threaded image"
    awk -F, 'NR == 1 { for (c = 1; c <= NF; c++) col[$c] = c; next }
             $1 == 2 && $(col["messages"]) > 0 && $(col["bytes"]) > 0 { found = 1 }
             END { exit !found }' "$T/mpi/sweep.csv" || fail "mpi sweep: no messages and bytes for 2 ranks in sweep.csv"
    grep -q '"backend": "mpi"' "$T/mpi/env.json" || fail "mpi sweep: env.json does not name the mpi backend"
  else
    fail "mpi sweep: $(tail -n 2 "$T/mpi.out")"
  fi
else
  echo "skip: mpi sweep (mpirun or pvolvis-mpi not built)"
fi

cd "$REPO"
if [ "$fails" -ne 0 ]; then echo "$fails check(s) failed"; exit 1; fi
echo "all sweep checks passed"
