#!/bin/sh
# run.sh -- `make fuzz`: the libFuzzer targets (fuzz_plot3d, fuzz_config,
# fuzz_vts, fuzz_cgns, fuzz_walk once per mode) run at once for FUZZ_SECONDS
# each, at nice 10, from their seed corpora into working corpora under
# BUILD; prints each target's numbers and exits non-zero on a finding.
# Targets, limits and where findings go: docs/DESIGN.md, "tests/fuzz/run.sh".
#   FUZZ_SECONDS=60 FUZZ_TARGETS="walk-default walk-paper" make fuzz
B=${1:-build-fuzz}
S=${FUZZ_SECONDS:-600}
T=${FUZZ_TARGETS:-plot3d config vts cgns walk-default walk-paper}
found=0
for t in $T; do
  bin=fuzz_${t%%-*}
  [ -x "$B/$bin" ] || { echo "run.sh: $B/$bin missing: run make fuzz-build first"; exit 2; }
  # a run's findings are its own (earlier ones are kept as regressions)
  rm -rf "$B/artifacts_$t"
  mkdir -p "$B/work_$t" "$B/artifacts_$t"
  # fuzz_walk: 60 s per input (an input takes under 0.2 s of CPU, but on
  # the shared machine at nice 10 under a load of 18, 10 s of wall time
  # went by for 0.13 s of CPU)
  case $t in walk-*) to=60 ;; *) to=10 ;; esac
  opts="-max_total_time=$S -timeout=$to -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix=$B/artifacts_$t/"
  case $t in
    plot3d) opts="$opts -max_len=8192" ;;
    config) opts="$opts -max_len=4096 -dict=tests/fuzz/config.dict" ;;
    vts) opts="$opts -max_len=16384" ;;
    cgns) opts="$opts -max_len=65536 -detect_leaks=0" ;;  # libhdf5 leaks on corrupt files
    walk-*) opts="$opts -max_len=256"; mkdir -p "$B/lost_$t" ;;
    *) echo "run.sh: unknown target $t: expected plot3d, config, vts, cgns or walk-default|paper|bytes"; exit 2 ;;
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
