#!/bin/sh
# measure.sh -- the item buffer's time and share of the frame, two builds
# side by side (results/itembuf/README.md): interleaved rounds of
# `pvolvis render` on the Table 1 view (configs/table1.ini, 501 x 501) in
# the default mode (intersect watertight, sampling preintegrated), engines
# scalar and simd-float, 1 and 2 threads; the stats JSON's itembuf_s and
# frame_s per run into a CSV, medians printed.  Wall times: label them
# with the machine's load.
#   sh results/itembuf/measure.sh OLD_PVOLVIS NEW_PVOLVIS [ROUNDS] > out.csv
OLD=$1 NEW=$2 ROUNDS=${3:-5}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
echo "build,engine,threads,round,itembuf_s,frame_s,walk_s,load1"
r=1
while [ "$r" -le "$ROUNDS" ]; do
  for e in scalar simd-float; do
    for p in 1 2; do
      for b in old new; do
        if [ "$b" = old ]; then X=$OLD; else X=$NEW; fi
        "$X" render --config configs/table1.ini --intersect watertight --sampling preintegrated \
          --engine "$e" --threads "$p" --out "$T/i.png" --stats "$T/s.json" > /dev/null 2>&1 || exit 1
        python3 -c "
import json,sys; s=json.load(open('$T/s.json')); l=open('/proc/loadavg').read().split()[0]
print('$b,$e,$p,$r,%.6f,%.6f,%.6f,%s' % (s['itembuf_s'], s['frame_s'], s['walk_s'], l))"
      done
    done
  done
  r=$((r + 1))
done
