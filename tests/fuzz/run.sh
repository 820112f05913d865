#!/bin/sh
# run.sh -- `make fuzz`: the libFuzzer targets, the PLOT3D reader
# (fuzz_plot3d), the config reader (fuzz_config), the VTK XML readers
# (fuzz_vts) and the CGNS reader (fuzz_cgns), run at once for
# FUZZ_SECONDS each (default 600), at nice 10 (the machine is shared), each
# from its seed corpus (tests/fuzz/corpus_*; read-only) into a working
# corpus under BUILD (build-fuzz/work_*), with a 10 s per-input timeout and
# a 2 GiB memory limit.  Findings (crash-*, leak-*, timeout-*, oom-*) land
# in BUILD/artifacts_*/; each must become a regression file in
# tests/fuzz/regressions/{plot3d,config,vts,cgns}/, replayed by
# tests/test_badinput.c and tests/test_formats.c.
# Prints, per target, the time, executions, coverage and findings (the
# numbers results/fuzz/summary.md records) and exits non-zero if anything
# was found.
#
#   make fuzz                       (builds build-fuzz/fuzz_*, then this)
#   FUZZ_SECONDS=60 make fuzz
#   sh tests/fuzz/run.sh build-fuzz
B=${1:-build-fuzz}
S=${FUZZ_SECONDS:-600}
found=0
for t in plot3d config vts cgns; do
  [ -x "$B/fuzz_$t" ] || { echo "run.sh: $B/fuzz_$t missing: run make fuzz-build first"; exit 2; }
  mkdir -p "$B/work_$t" "$B/artifacts_$t"
  opts="-max_total_time=$S -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix=$B/artifacts_$t/"
  case $t in
    plot3d) opts="$opts -max_len=8192" ;;
    config) opts="$opts -max_len=4096 -dict=tests/fuzz/config.dict" ;;
    vts) opts="$opts -max_len=16384" ;;
    cgns) opts="$opts -max_len=65536 -detect_leaks=0" ;;  # libhdf5 leaks on corrupt files
  esac
  echo "fuzz_$t: $S s, log $B/fuzz_$t.log"
  # shellcheck disable=SC2086
  nice -n 10 "$B/fuzz_$t" $opts "$B/work_$t" "tests/fuzz/corpus_$t" > "$B/fuzz_$t.log" 2>&1 &
done
wait
for t in plot3d config vts cgns; do
  log=$B/fuzz_$t.log
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -n 1)
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -n 1)
  corp=$(grep -o 'corp: [0-9]*/[0-9]*[a-zA-Z]*' "$log" | tail -n 1)
  arts=$(ls "$B/artifacts_$t" 2>/dev/null | wc -l)
  echo "fuzz_$t: ${secs:-?} s, ${execs:-?} executions, ${cov:-cov ?}, ${corp:-corp ?}, $arts finding(s)"
  [ "$arts" -eq 0 ] || { found=1; ls "$B/artifacts_$t"; grep -m 3 -E 'ERROR|SUMMARY|timeout' "$log"; }
done
exit $found
