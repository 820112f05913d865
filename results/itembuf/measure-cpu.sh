#!/bin/sh
# measure-cpu.sh -- ibtime.c built against two trees' libraries and run
# in turns (results/itembuf/README.md): CPU seconds of the item buffer and
# of the walk on one thread, default mode, Table 1 view, both engines.
#   sh results/itembuf/measure-cpu.sh OLD_TREE NEW_TREE [REPS] [ROUNDS]
# (each tree built: its build/libpv*.a; run from a tree whose configs/
# reach ../shared/data/bluntfin)
OLD=$1 NEW=$2 REPS=${3:-7} ROUNDS=${4:-3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
for b in old new; do
  if [ "$b" = old ]; then R=$OLD; else R=$NEW; fi
  cc -O2 -std=gnu11 -pthread -I"$R/renderer" -I"$R/renderer/base" -I"$R/renderer/data" -I"$R/renderer/geom" \
    -I"$R/harness/reference" -I"$R/harness/scene" -o "$T/ibtime-$b" results/itembuf/ibtime.c \
    "$R/build/libpvscene.a" "$R/build/libpvref.a" "$R/build/libpvolvis.a" \
    -lembree3 -lcgns -ljson-c -lexpat -lz -lpng -linih -lm -pthread || exit 1
done
r=1
while [ "$r" -le "$ROUNDS" ]; do
  for e in scalar simd-float; do
    for b in old new; do
      printf '%s round %d load %s: ' "$b" "$r" "$(cut -d' ' -f1 /proc/loadavg)"
      "$T/ibtime-$b" "$e" "$REPS" || exit 1
    done
  done
  r=$((r + 1))
done
