#!/bin/sh
# memory.sh [PVOLVIS] -- the peak resident set (the stats' peak_rss_kib) of
# one render, 101x101, one thread, on the synthetic blunt fin 96x96x96
# (884,736 points) and its 2x2x2 split, per engine, mode and plane store:
# bytes a point.  CSV to stdout.
P=${1:-build/pvolvis}
T=$(mktemp -d "${TMPDIR:-/tmp}/pvmbm.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT
"$P" gen bluntfin --dims 96x96x96 --out "$T/bf" > /dev/null || exit 1
"$P" convert --xyz "$T/bf.xyz" --q "$T/bf.q" --split 2x2x2 --out-xyz "$T/bf8.xyz" --out-q "$T/bf8.q" > /dev/null 2>&1 || exit 1
N=884736
echo "engine,mode,blocks,planes,peak_rss_kib,bytes_a_point"
for e in scalar simd simd-float; do
  for m in default paper; do
    if [ $m = default ]; then mode="--intersect watertight --sampling preintegrated"; else mode="--intersect plane --sampling face"; fi
    for b in 1 8; do
      if [ $b = 1 ]; then X="--xyz $T/bf.xyz --q $T/bf.q"; else X="--xyz $T/bf8.xyz --q $T/bf8.q --blocks all"; fi
      for pl in stored computed; do
        "$P" render --config configs/table1.ini $X $mode --width 101 --height 101 --threads 1 --engine $e \
          --planes $pl --out "$T/o.png" --stats "$T/s.json" > /dev/null 2>&1 || { echo "$e,$m,$b,$pl,refused,"; continue; }
        k=$(tr -d '\n ' < "$T/s.json" | sed -n 's/.*"peak_rss_kib":\([0-9]*\).*/\1/p')
        echo "$e,$m,$b,$pl,$k,$(echo "$k * 1024 / $N" | bc -l | xargs printf %.1f)"
      done
    done
  done
done
