#!/bin/sh
# samebits.sh OLD NEW [WIDTH] -- the SIMD engines' images of two trees bit for
# bit: samebits.c linked against OLD/build's and NEW/build's libraries (each
# tree built with make), then every case below rendered by both from NEW's
# configs (so both read the same data), the raw RGBA floats compared with cmp
# and the counts (walls, hand-offs, lane steps in double, covered, lost) with
# each other.  Cases: the float default mode (AVX2, AVX-512, auto at 3
# threads, equal weighting, a 10-point transfer function), the float paper's
# mode (with and without FMA), the double SIMD engine's watertight walk
# (pre-integrated on AVX2, SSE2 and one lane; face; trilinear; a 10-point
# function) and its paper's walk, on table1, table2 and the twisted duct.
# Prints a line a case and "N cases, M differ"; exit 1 if any differ.
OLD=$1; NEW=$2; W=${3:-201}
[ -d "$OLD/build" ] && [ -d "$NEW/build" ] || { echo "usage: samebits.sh OLD_TREE NEW_TREE [WIDTH] (each built)" >&2; exit 2; }
T=$(mktemp -d /tmp/pv_samebits_XXXXXX) || exit 1
trap 'rm -rf "$T"' EXIT
here=$(cd "$(dirname "$0")" && pwd)
for k in old new; do
  eval "d=\$$(echo $k | tr a-z A-Z)"
  (cd "$d" && cc -O1 -std=gnu11 -Irenderer -Iharness/reference -Iharness/scene -Iharness/experiments \
    -o "$T/samebits_$k" "$here/samebits.c" build/libpvcli.a build/libpvexperiments.a build/libpvscene.a \
    build/libpvref.a build/libpvolvis.a -lembree3 -lcgns -ljson-c -lexpat -lz -lpng -linih -lmicrohttpd -lm \
    -pthread) || { echo "samebits.sh: cannot build against $d" >&2; exit 1; }
done
cd "$NEW" || exit 1
n=0; bad=0
run() { # name config width engine simd intersect sampling weighting threads bigtf
  name=$1; shift
  a=$("$T/samebits_old" "$@" "$T/a.raw" 2>&1); b=$("$T/samebits_new" "$@" "$T/b.raw" 2>&1)
  n=$((n + 1))
  if cmp -s "$T/a.raw" "$T/b.raw" && [ "$a" = "$b" ]; then echo "same  $name: $b"
  else bad=$((bad + 1)); echo "DIFF  $name: old [$a] new [$b]"; fi
}
# engine 0 scalar 1 simd 2 simd-float; simd 0 auto 1 avx2 2 sse 3 scalar 4 avx512;
# intersect 0 plane 4 watertight; sampling 0 face 1 trilinear 2 preintegrated
for cfg in configs/table1.ini configs/twisted.ini configs/table2.ini; do
  for simd in 1 4; do run "$cfg simd-float default simd=$simd" $cfg $W 2 $simd 4 2 0 1 0; done
  run "$cfg simd-float default equal" $cfg $W 2 1 4 2 1 1 0
  run "$cfg simd-float default 10-point tf" $cfg $W 2 1 4 2 0 1 1
  run "$cfg simd-float default 3 threads" $cfg $W 2 0 4 2 0 3 0
  run "$cfg simd-float paper fma" $cfg $W 2 0 0 0 0 1 0
  run "$cfg simd-float paper no fma" $cfg $W 2 1 0 0 0 1 0
  for simd in 1 2 3; do run "$cfg simd watertight preint simd=$simd" $cfg $W 1 $simd 4 2 0 1 0; done
  run "$cfg simd watertight face" $cfg $W 1 1 4 0 0 1 0
  run "$cfg simd watertight trilinear" $cfg $W 1 1 4 1 0 1 0
  run "$cfg simd watertight preint 10-point tf" $cfg $W 1 1 4 2 0 1 1
  run "$cfg simd paper" $cfg $W 1 1 0 0 0 1 0
done
echo "$n cases, $bad differ"
[ "$bad" -eq 0 ]
