#!/bin/sh
# callgrind.sh [BUILD] [WIDTH] -- instructions per crossing of the float
# engine's watertight walk (engine = simd-float, intersect = watertight) in
# each sampling (preintegrated, face, trilinear), the scalar walk's beside
# them: callgrind's instructions inside scanlineLoop (render.c), one
# thread, the Table 1 view at WIDTH x WIDTH (201), divided by the stats'
# intersections (walls).  valgrind runs no AVX-512: the float engine's are
# its AVX2 lanes.  Prints a line a variant: engine, sampling, instructions,
# intersections, instructions per intersection, handoffs.
B=${1:-build}; W=${2:-201}
P=$B/pvolvis
T=$(mktemp -d /tmp/pv_floatsamp_cg_XXXXXX) || exit 1
trap 'rm -rf "$T"' EXIT
dir=$(cd configs && pwd)
grep -v -E '^(intersect|sampling|engine) *=' configs/table1.ini |
  sed -E "s#^(xyz|q|file) *= *([^/ ].*)#\1 = $dir/\2#" > "$T/t1.ini"
jget() { sed -n "s/^ *\"$2\": *\([^,]*\),*$/\1/p" "$1" | head -n 1; }
echo "engine sampling instructions intersections per_intersection handoffs"
for e in simd-float scalar; do
  for s in preintegrated face trilinear; do
    simd=; [ $e = simd-float ] && simd="--simd avx2"
    valgrind --tool=callgrind --toggle-collect=scanlineLoop --callgrind-out-file="$T/cg" \
      $P render --config "$T/t1.ini" --width $W --height $W --threads 1 --engine $e $simd \
      --intersect watertight --sampling $s --out "$T/o.png" --stats "$T/s.json" > /dev/null 2>&1 ||
      { echo "callgrind.sh: $e $s failed" >&2; exit 1; }
    ir=$(callgrind_annotate "$T/cg" 2>/dev/null | awk '/PROGRAM TOTALS/{gsub(",","",$1); print $1}')
    n=$(jget "$T/s.json" intersections)
    echo "$e $s $ir $n $(awk -v a=$ir -v b=$n 'BEGIN{printf "%.1f", a / b}') $(jget "$T/s.json" handoffs)"
  done
done
