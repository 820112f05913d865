#!/bin/sh
# measure.sh NEW OLD [DATA] -- engine = scalar's cost in the cases the one
# lane took over from the old walks (issue 26): callgrind instructions in
# the engine table's scalar scanline (engine.c's scalarScanline, one
# thread), the paper's Table 1 view (configs/table1.ini) at 81 x 81 on the
# real blunt fin (DATA: the folder with bluntfinxyz.bin and bluntfinq.bin;
# default /work/shared/data/bluntfin), and whether the two PNGs are
# cmp-identical.  NEW: this branch's pvolvis (the one lane), OLD: its
# parent's (the old walks there).  Writes CSV rows to stdout; instruction
# counts are load-independent.
NEW=${1:?usage: measure.sh NEW OLD [DATA]}
OLD=${2:?usage: measure.sh NEW OLD [DATA]}
D=${3:-/work/shared/data/bluntfin}
T=$(mktemp -d "${TMPDIR:-/tmp}/pvol2.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT
G="--xyz $D/bluntfinxyz.bin --q $D/bluntfinq.bin"
"$NEW" convert $G --split 2x2x2 --out-xyz "$T/bf8.xyz" --out-q "$T/bf8.q" > /dev/null 2>&1 || exit 1
G8="--xyz $T/bf8.xyz --q $T/bf8.q --blocks all"
for r in 4 9; do
  { cat configs/table1.ini; printf '[render]\nrays = %s\n' $r; } > "$T/rays$r.ini"
done
ir() { # callgrind's instructions inside scalarScanline
  out=$1; shift
  valgrind --tool=callgrind --toggle-collect=scalarScanline --callgrind-out-file="$out" "$@" > /dev/null 2>&1 || { echo NA; return; }
  callgrind_annotate "$out" 2>/dev/null | sed -n 's/^ *\([0-9,]*\) .*PROGRAM TOTALS.*/\1/p' | tr -d ,
}
echo "case,old_ir,new_ir,new_over_old,png_identical"
run() { # name, config, flags...
  name=$1; cfg=$2; shift 2
  R="render --config $cfg --width 81 --height 81 --threads 1 --engine scalar $*"
  o=$(ir "$T/co" "$OLD" $R --out "$T/old.png")
  n=$(ir "$T/cn" "$NEW" $R --out "$T/new.png")
  same=no; cmp -s "$T/old.png" "$T/new.png" && same=yes
  ratio=$(awk -v a="$o" -v b="$n" 'BEGIN { if (a > 0) printf "%.3f", b / a; else print "NA" }')
  echo "$name,$o,$n,$ratio,$same"
}
PAP="--intersect plane --sampling face"
DEF="--intersect watertight --sampling preintegrated"
run "rays 4 paper" "$T/rays4.ini" $G $PAP
run "rays 9 paper" "$T/rays9.ini" $G $PAP
run "rays 4 default" "$T/rays4.ini" $G $DEF
run "rays 9 default" "$T/rays9.ini" $G $DEF
run "plane trilinear" configs/table1.ini $G --intersect plane --sampling trilinear
run "plane preintegrated" configs/table1.ini $G --intersect plane --sampling preintegrated
run "2x2x2 computed paper" configs/table1.ini $G8 --planes computed $PAP
run "2x2x2 computed default" configs/table1.ini $G8 --planes computed $DEF
run "2x2x2 stored paper (both one lane: control)" configs/table1.ini $G8 --planes stored $PAP
