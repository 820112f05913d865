#!/bin/sh
# callgrind.sh [BUILD] -- instructions of the render (pvRender, one thread) by
# engine = scalar, simd and simd-float on the paper's planes (intersect =
# plane) with trilinear and pre-integrated sampling, Table 1 view and twisted
# duct at 81 x 81, and the float engine's walls and intersections (its stats);
# valgrind runs no AVX-512, so the float lanes measured are AVX2 ([render] simd
# = avx2). Prints one line per run: instructions, intersections, instructions
# per intersection.
B=${1:-build}
T=$(mktemp -d)
for c in table1 twisted; do
  for s in trilinear preintegrated; do
    for e in scalar simd simd-float; do
      valgrind --tool=callgrind --callgrind-out-file=$T/$c-$s-$e.out --toggle-collect=pvRender \
        $B/pvolvis render --config configs/$c.ini --engine $e --simd avx2 --intersect plane --sampling $s \
        --width 81 --height 81 --threads 1 --out $T/$c-$s-$e.png --stats $T/$c-$s-$e.json > $T/$c-$s-$e.log 2>&1
      n=$(grep -o 'Collected : [0-9]*' $T/$c-$s-$e.log | sed 's/Collected : //')
      x=$(sed -n 's/.*"intersections": *\([0-9]*\).*/\1/p' $T/$c-$s-$e.json | head -n 1)
      echo "$c plane $s engine $e: $n instructions, $x intersections, $(echo "scale=1; $n / $x" | bc) a crossing"
    done
    cmp -s $T/$c-$s-scalar.png $T/$c-$s-simd.png && echo "$c plane $s: scalar and simd PNGs cmp-identical" ||
      echo "$c plane $s: scalar and simd PNGs DIFFER"
  done
done
rm -rf "$T"
