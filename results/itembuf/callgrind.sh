#!/bin/sh
# callgrind.sh -- instruction counts of the item buffer and of the frame's
# walk (results/itembuf/README.md): `pvolvis render` of the Table 1 view
# (501 x 501) on one thread under callgrind, the inclusive counts of
# pvItemBufferDraw (the item buffer, drawn when the view is set) and of
# pvRender (walk and compositing), and the item buffer's share of their sum.
#   sh results/itembuf/callgrind.sh PVOLVIS LABEL [render flags...]
# prints: LABEL itembuf_Ir walk_Ir share
P=$1 L=$2
shift 2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$T/cg.out" "$P" render --config configs/table1.ini --threads 1 \
  --out "$T/i.png" --stats "$T/s.json" "$@" > /dev/null 2>&1 || { echo "$L: callgrind run failed" >&2; exit 1; }
callgrind_annotate --inclusive=yes "$T/cg.out" 2>/dev/null | awk -v l="$L" '
  /itembuf.c:pvItemBufferDraw( |$)/ && !ib { gsub(",", "", $1); ib = $1 }
  /render.c:pvRender( |$)/ && !wk { gsub(",", "", $1); wk = $1 }
  END { printf "%s %.0f %.0f %.2f%%\n", l, ib, wk, 100 * ib / (ib + wk) }'
