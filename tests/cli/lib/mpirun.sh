# mpirun.sh -- what the MPI checks (tests/cli/mpi.sh, mpidata.sh, mpidatafloat.sh) share,
# sourced after they set $T (their temporary folder): $PVOLVIS, $BUILD,
# $PVMPI, fail/ok, the checks that pvolvis-mpi and mpirun are there, the
# environment Open MPI needs under root and the sanitizers, $MPIRUN,
# runmpi (mpirun bounded) and jget (a value of the flat stats JSON).
PVOLVIS=${PVOLVIS:-build/pvolvis}
case "$PVOLVIS" in /*) ;; *) PVOLVIS=$(pwd)/$PVOLVIS ;; esac
BUILD=${BUILD:-$(dirname "$PVOLVIS")}
case "$BUILD" in /*) ;; *) BUILD=$(pwd)/$BUILD ;; esac
PVMPI=$BUILD/pvolvis-mpi
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }

[ -x "$PVMPI" ] || { echo "FAIL: $PVMPI is missing (make builds it from harness/mpi/*.c)"; exit 1; }
command -v mpirun > /dev/null || { echo "FAIL: mpirun is not on PATH (make deps installs openmpi-bin)"; exit 1; }
# as root, Open MPI wants to be told; sanitizer builds: MPI_Init's leaks are not ours
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# ThreadSanitizer builds: Open MPI's own locking (mca_btl_tcp's lock order,
# its progress engine) is not ours to report
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
printf 'deadlock:mca_btl_tcp\nrace:libopen-pal.so\nrace:libopen-rte.so\nrace:libmpi.so\nrace:mca_\n' > "$T/tsan.supp"
export TSAN_OPTIONS="${TSAN_OPTIONS:+$TSAN_OPTIONS:}suppressions=$T/tsan.supp"
MPIRUN="mpirun --oversubscribe --bind-to none -x ASAN_OPTIONS -x TSAN_OPTIONS"

# mpirun in its own session, in the background: its status; 124 if it ran
# past the bound; 200 if it reported a failed job and then did not exit
# within 30 s -- Open MPI 4.1's mpirun can hang in PMIx_server_finalize after
# a rank has died (seen about once in 25 failed runs) -- both killed.  (The
# grace was 5 s: under a load of about 4, an orderly refusal's mpirun once
# took longer than that to exit and was counted as a hang.)
runmpi() { # bound log command...
  bound=$1; log=$2; shift 2
  setsid "$@" > "$log" 2>&1 &
  pid=$!
  start=$(date +%s); said=""
  while kill -0 $pid 2>/dev/null; do
    now=$(date +%s)
    if [ -z "$said" ] && grep -q 'mpirun noticed\|mpirun detected\|Primary job  terminated\|ORTE was unable' "$log"; then said=$now; fi
    if [ $((now - start)) -ge "$bound" ] || { [ -n "$said" ] && [ $((now - said)) -ge 30 ]; }; then
      env kill -KILL -- -$pid 2>/dev/null || kill -9 $pid 2>/dev/null  # (dash's kill takes no group)
      wait $pid 2>/dev/null
      [ -n "$said" ] && return 200
      return 124
    fi
    sleep 0.1
  done
  wait $pid
}

# a value of our flat stats JSON
jget() { sed -n "s/^ *\"$2\": *\(.*\)$/\1/p" "$1" | sed 's/,$//' | head -n 1; }
