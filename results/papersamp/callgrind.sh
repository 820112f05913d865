#!/bin/sh
# callgrind.sh [BUILD] -- instructions of the render (pvRender, one thread) by
# engine = scalar and engine = simd on the paper's planes (intersect = plane)
# with trilinear and pre-integrated sampling, Table 1 view and twisted duct at
# 81 x 81; each pair's PNGs compared with cmp.  Prints one line per run.
B=${1:-build}
T=$(mktemp -d)
for c in table1 twisted; do
  for s in trilinear preintegrated; do
    for e in scalar simd; do
      valgrind --tool=callgrind --callgrind-out-file=$T/$c-$s-$e.out --toggle-collect=pvRender \
        $B/pvolvis render --config configs/$c.ini --engine $e --intersect plane --sampling $s \
        --width 81 --height 81 --threads 1 --out $T/$c-$s-$e.png > $T/$c-$s-$e.log 2>&1
      echo "$c plane $s engine $e: $(grep -o 'Collected : [0-9]*' $T/$c-$s-$e.log | sed 's/Collected : //') instructions"
    done
    cmp -s $T/$c-$s-scalar.png $T/$c-$s-simd.png && echo "$c plane $s: PNGs cmp-identical" || echo "$c plane $s: PNGs DIFFER"
  done
done
rm -rf "$T"
