#!/bin/sh
# measure.sh [PVOLVIS] [BASE] -- the SIMD engines on stored and computed face
# planes, on a small grid (the synthetic blunt fin 40x32x32, one block and
# cut 2x2x2; 101x101, one thread): callgrind instructions in the frame's
# set-up (the engine's frame function) and in the scanlines (the engine
# table's scanline function), and the PNG bytes of computed against stored.
# BASE (optional): a binary of main to count the stored cells again.
# Writes CSV rows to stdout.  Instruction counts are load-independent.
P=${1:-build/pvolvis}
BASE=$2
T=$(mktemp -d "${TMPDIR:-/tmp}/pvmbc.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT
"$P" gen bluntfin --dims 40x32x32 --out "$T/bf" > /dev/null || exit 1
"$P" convert --xyz "$T/bf.xyz" --q "$T/bf.q" --split 2x2x2 --out-xyz "$T/bf8.xyz" --out-q "$T/bf8.q" > /dev/null 2>&1 || exit 1
DEF="--intersect watertight --sampling preintegrated"
PAP="--intersect plane --sampling face"
ir() { # callgrind's instructions in the functions named (toggle-collect)
  out=$1; shift
  valgrind --tool=callgrind --callgrind-out-file="$out" "$@" > /dev/null 2>&1 || { echo NA; return; }
  callgrind_annotate "$out" 2>/dev/null | sed -n 's/^ *\([0-9,]*\) .*PROGRAM TOTALS.*/\1/p' | tr -d ,
}
echo "binary,engine,mode,blocks,planes,frame_ir,scanline_ir,png_same_as_stored"
for e in simd simd-float; do
  for m in default paper; do
    if [ $m = default ]; then mode=$DEF; else mode=$PAP; fi
    for b in 1 8; do
      if [ $b = 1 ]; then X="--xyz $T/bf.xyz --q $T/bf.q"; else X="--xyz $T/bf8.xyz --q $T/bf8.q --blocks all"; fi
      for bin in "$P" $BASE; do
        for pl in stored computed; do
          R="render --config configs/table1.ini $X $mode --width 101 --height 101 --threads 1 --engine $e --planes $pl"
          "$bin" $R --out "$T/$pl.png" > /dev/null 2>&1 || { echo "$bin,$e,$m,$b,$pl,refused,refused,"; continue; }
          case $e in simd) fn=pvSimdFrameNew; sl=simdScanline ;; *) fn=pvSimdFloatFrameNew; sl=floatScanline ;; esac
          f=$(ir "$T/cf" --toggle-collect=$fn "$bin" $R --out "$T/x.png")
          s=$(ir "$T/cs" --toggle-collect=$sl "$bin" $R --out "$T/x.png")
          same=; [ $pl = computed ] && { cmp -s "$T/stored.png" "$T/computed.png" && same=yes || same=no; }
          echo "$(basename "$bin"),$e,$m,$b,$pl,$f,$s,$same"
        done
      done
    done
  done
done
