#!/bin/sh
# bench-multiblock.sh -- a multi-block scene's speed per intersection
# against the single block's: configs/table1.ini's view of the blunt fin
# (the real one when present, else table1's synthetic fallback grid), as one
# block and cut into 8 abutting blocks (2x2x2), in interleaved rounds, one
# thread, under the paper's walk and the default (watertight,
# preintegrated).  Writes results/multiblock/bench.csv and prints the
# median ns per intersection of each with its spread (min-max).
B=${1:-build}
P=$B/pvolvis
ROUNDS=${ROUNDS:-7}
OUT=results/multiblock
TMP=$(mktemp -d /tmp/pv_mbbench_XXXXXX) || exit 1
trap 'rm -rf "$TMP"' EXIT
mkdir -p "$OUT"
XYZ=../shared/data/bluntfin/bluntfinxyz.bin
Q=../shared/data/bluntfin/bluntfinq.bin
if [ -f "$XYZ" ]; then
  "$P" convert --xyz "$XYZ" --q "$Q" --split 2x2x2 --out-xyz "$TMP/b8.xyz" --out-q "$TMP/b8.q" >/dev/null || exit 1
  ONE="--xyz $XYZ --q $Q"
  src="real blunt fin"
else
  "$P" gen bluntfin --dims 40x32x32 --out "$TMP/one" >/dev/null || exit 1
  "$P" gen bluntfin --dims 40x32x32 --split 2x2x2 --out "$TMP/b8" >/dev/null || exit 1
  ONE="--xyz $TMP/one.xyz --q $TMP/one.q"
  src="synthetic blunt fin 40x32x32"
fi
VIEW="--config configs/table1.ini"
echo "scene,mode,round,ns_per_intersection,intersections" > "$OUT/bench.csv"
r=1
while [ $r -le "$ROUNDS" ]; do
  for mode in "plane face" "watertight preintegrated"; do
    set -- $mode
    for scene in one b8; do
      if [ $scene = one ]; then D="$ONE"; else D="--xyz $TMP/b8.xyz --q $TMP/b8.q --blocks all"; fi
      "$P" render $VIEW $D --intersect "$1" --sampling "$2" --threads 1 --out "$TMP/x.png" --stats "$TMP/s.json" \
        >/dev/null 2>&1 || { echo "bench-multiblock: render failed ($scene $1)"; exit 1; }
      ns=$(sed -n 's/.*"ns_per_intersection": \([0-9.]*\).*/\1/p' "$TMP/s.json")
      n=$(sed -n 's/.*"intersections": \([0-9]*\).*/\1/p' "$TMP/s.json")
      echo "$scene,$1,$r,$ns,$n" >> "$OUT/bench.csv"
    done
  done
  r=$((r + 1))
done
echo "source: $src, $ROUNDS interleaved rounds, 1 thread" > "$OUT/bench.txt"
for mode in plane watertight; do
  for scene in one b8; do
    grep "^$scene,$mode," "$OUT/bench.csv" | cut -d, -f4 | sort -n |
      awk -v s=$scene -v m=$mode '{v[NR]=$1} END {printf "%s %s: median %.2f ns per intersection (min %.2f, max %.2f)\n", s, m, v[int((NR+1)/2)], v[1], v[NR]}'
  done
done >> "$OUT/bench.txt"
cat "$OUT/bench.txt"
