#!/bin/sh
# run.sh -- `make fuzz`: the libFuzzer targets, the PLOT3D reader
# (fuzz_plot3d), the config reader (fuzz_config) and the traversal
# (fuzz_walk, once per mode: walk-default is the config default's intersect
# and sampling, walk-paper the paper's plane and face, walk-bytes the
# input's choice), run at once for FUZZ_SECONDS each (default 600), at nice
# 10 (the machine is shared), each from its seed corpus (tests/fuzz/corpus_*;
# read-only) into a working corpus under BUILD (build-fuzz/work_*), with a
# 10 s per-input timeout (fuzz_walk 60 s) and a 2 GiB memory limit.  FUZZ_TARGETS picks
# (default: plot3d config walk-default walk-paper).  Findings (crash-*,
# leak-*, timeout-*, oom-*) land in BUILD/artifacts_*/; each must become a
# regression file in tests/fuzz/regressions/{plot3d,config,walk}/, replayed
# by tests/test_badinput.c and tests/test_walkfuzz.c.  fuzz_walk keeps the
# inputs whose rays are lost against Embree, or that reach the step bound on
# a sound grid, in BUILD/lost_walk-*/ (findings only in the watertight
# mode, and there too only counted and kept with PV_FUZZ_EXITS=keep).
# Prints, per target, the time, executions, coverage and findings (the
# numbers results/fuzz/summary.md records) and exits non-zero if anything
# was found.
#
#   make fuzz                       (builds build-fuzz/fuzz_*, then this)
#   FUZZ_SECONDS=60 FUZZ_TARGETS="walk-default walk-paper" make fuzz
#   sh tests/fuzz/run.sh build-fuzz
B=${1:-build-fuzz}
S=${FUZZ_SECONDS:-600}
T=${FUZZ_TARGETS:-plot3d config walk-default walk-paper}
found=0
for t in $T; do
  bin=fuzz_${t%%-*}
  [ -x "$B/$bin" ] || { echo "run.sh: $B/$bin missing: run make fuzz-build first"; exit 2; }
  mkdir -p "$B/work_$t" "$B/artifacts_$t"
  # fuzz_walk: 60 s per input (an input takes under 0.2 s of CPU, but on
  # the shared machine at nice 10 under a load of 18, 10 s of wall time
  # went by for 0.13 s of CPU)
  case $t in walk-*) to=60 ;; *) to=10 ;; esac
  opts="-max_total_time=$S -timeout=$to -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix=$B/artifacts_$t/"
  case $t in
    plot3d) opts="$opts -max_len=8192" ;;
    config) opts="$opts -max_len=4096 -dict=tests/fuzz/config.dict" ;;
    walk-*) opts="$opts -max_len=256"; mkdir -p "$B/lost_$t" ;;
    *) echo "run.sh: unknown target $t: expected plot3d, config or walk-default|paper|bytes"; exit 2 ;;
  esac
  echo "$bin ($t): $S s, log $B/fuzz_$t.log"
  # shellcheck disable=SC2086
  PV_FUZZ_MODE=${t#walk-} PV_FUZZ_LOST_DIR=$B/lost_$t \
    nice -n 10 "$B/$bin" $opts "$B/work_$t" "tests/fuzz/corpus_${t%%-*}" > "$B/fuzz_$t.log" 2>&1 &
done
wait
for t in $T; do
  log=$B/fuzz_$t.log
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -n 1)
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -n 1)
  corp=$(grep -o 'corp: [0-9]*/[0-9]*[a-zA-Z]*' "$log" | tail -n 1)
  # slow-unit-* (an input past 10 s of wall time) is kept but not a finding
  arts=$(ls "$B/artifacts_$t" 2>/dev/null | grep -vc '^slow-unit-')
  slow=$(ls "$B/artifacts_$t" 2>/dev/null | grep -c '^slow-unit-')
  [ "$slow" -eq 0 ] || echo "fuzz_$t: $slow slow unit(s) (past 10 s of wall time) in $B/artifacts_$t"
  echo "fuzz_$t: ${secs:-?} s, ${execs:-?} executions, ${cov:-cov ?}, ${corp:-corp ?}, $arts finding(s)"
  grep '^fuzz_walk:' "$log" | tail -n 1
  [ "$arts" -eq 0 ] || { found=1; ls "$B/artifacts_$t"; grep -m 3 -E 'ERROR|SUMMARY|timeout|fuzz_walk: a ' "$log"; }
done
exit $found
