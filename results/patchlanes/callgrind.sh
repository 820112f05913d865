#!/bin/sh
# callgrind.sh [BUILD] -- instructions of the render (pvRender, one thread) by
# engine = scalar and engine = simd under intersect = plane-double and patch
# with face, trilinear and pre-integrated sampling, Table 1 view and twisted
# duct at 81 x 81; each pair's PNGs compared with cmp.  Prints one line per
# run: its instructions, its intersections (walls), instructions per one.
B=${1:-build}
T=$(mktemp -d)
for c in table1 twisted; do
  for i in plane-double patch; do
    for s in face trilinear preintegrated; do
      for e in scalar simd; do
        n=$c-$i-$s-$e
        valgrind --tool=callgrind --callgrind-out-file=$T/$n.out --toggle-collect=pvRender \
          $B/pvolvis render --config configs/$c.ini --engine $e --intersect $i --sampling $s \
          --width 81 --height 81 --threads 1 --out $T/$n.png > $T/$n.log 2>&1
        ins=$(grep -o 'Collected : [0-9]*' $T/$n.log | sed 's/Collected : //')
        w=$(grep -o 'intersections [0-9]*' $T/$n.log | head -1 | sed 's/intersections //')
        echo "$c $i $s engine $e: $ins instructions, $w intersections, $(awk "BEGIN{printf \"%.0f\", $ins/$w}") per intersection"
      done
      cmp -s $T/$c-$i-$s-scalar.png $T/$c-$i-$s-simd.png && echo "$c $i $s: PNGs cmp-identical" || echo "$c $i $s: PNGs DIFFER"
    done
  done
done
rm -rf "$T"
