#!/bin/sh
# run.sh -- runs every test program in BUILD/tests and the CLI checks, then
# prints one closing line "N passed, N failed".
B=${1:-build}
pass=0; fail=0; failed=""
for t in "$B"/tests/test_*; do
  [ -x "$t" ] || continue
  name=$(basename "$t")
  if PVOLVIS=$B/pvolvis "$t" > "$B/tests/$name.log" 2>&1; then
    pass=$((pass+1)); echo "ok   $name"
  else
    fail=$((fail+1)); failed="$failed $name"; echo "FAIL $name"; tail -n 30 "$B/tests/$name.log"
  fi
done
for t in tests/cli/*.sh; do
  [ -f "$t" ] || continue
  name=$(basename "$t" .sh)
  if PVOLVIS=$B/pvolvis BUILD=$B sh "$t" > "$B/tests/cli_$name.log" 2>&1; then
    pass=$((pass+1)); echo "ok   cli/$name"
  else
    fail=$((fail+1)); failed="$failed cli/$name"; echo "FAIL cli/$name"; tail -n 30 "$B/tests/cli_$name.log"
  fi
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
