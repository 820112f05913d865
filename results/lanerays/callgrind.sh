#!/bin/sh
# callgrind.sh -- instructions per crossing of each engine at one ray and at
# 4 rays a pixel (lanedrive.h's (pixel, ray) pairs): callgrind's instructions
# inside scanlineLoop (render.c; the walk, the item buffers are drawn
# before it), one thread, over the stats' intersections, on the Table 1 view
# at SIZE x SIZE (default 101; the NASA blunt fin where ../shared/data is
# there, else the config's synthetic fallback), in the default mode
# (watertight, pre-integrated) and the paper's mode (plane, face), AVX2
# lanes.  Load-independent.  Writes callgrind.txt beside this script.
#   sh results/lanerays/callgrind.sh [BUILD] [SIZE]
B=${1:-build}
S=${2:-101}
P=$B/pvolvis
O=$(dirname "$0")
T=$(mktemp -d /tmp/pv_lanerays_XXXXXX) || exit 1
trap 'rm -rf "$T"' EXIT
dir=$(cd configs && pwd)
jget() { sed -n "s/^ *\"$2\": *\([^,]*\),*$/\1/p" "$1" | head -n 1; }
for r in 1 4; do
  grep -v -E '^(intersect|sampling|engine|rays|width|height) *=' configs/table1.ini |
    sed -E "s#^(xyz|q|file) *= *([^/ ].*)#\1 = $dir/\2#; s#^\[view\]#[view]\nwidth = $S\nheight = $S#; s#^\[render\]#[render]\nrays = $r#" > "$T/r$r.ini"
done
{
  echo "mode engine rays instructions intersections instructions_per_intersection pixels_covered walls lost_rays handoffs"
  for m in default paper; do
    mf=""
    [ $m = paper ] && mf="--intersect plane --sampling face"
    for e in scalar simd simd-float; do
      ef="--engine $e"
      [ $e = scalar ] || ef="$ef --simd avx2"
      for r in 1 4; do
        # shellcheck disable=SC2086
        valgrind --tool=callgrind --toggle-collect=scanlineLoop --callgrind-out-file="$T/cg" \
          $P render --config "$T/r$r.ini" --threads 1 $mf $ef --out "$T/o.png" --stats "$T/o.json" > "$T/log" 2>&1 ||
          { echo "callgrind.sh: $m $e rays $r failed: $(tail -n 1 "$T/log")" >&2; exit 1; }
        ir=$(callgrind_annotate "$T/cg" 2>/dev/null | awk '/PROGRAM TOTALS/{gsub(",","",$1); print $1}')
        n=$(jget "$T/o.json" intersections)
        echo "$m $e $r $ir $n $(awk -v a="$ir" -v b="$n" 'BEGIN{printf "%.1f", a / b}') $(jget "$T/o.json" pixels_covered) $(jget "$T/o.json" walls) $(jget "$T/o.json" lost_rays) $(jget "$T/o.json" handoffs)"
      done
    done
  done
} > "$O/callgrind.txt"
cat "$O/callgrind.txt"
