#!/bin/sh
# bench-peer.sh -- `make bench-peer`: pvolvis against VTK's unstructured-grid
# volume ray caster on the table1 view (scripts/bench_peer.py), offscreen
# under Xvfb.  Installs Debian's python3-vtk9 and xvfb if they are missing.
B=${1:-build}
for p in python3-vtk9 xvfb; do
  dpkg -s "$p" >/dev/null 2>&1 || { DEBIAN_FRONTEND=noninteractive apt-get install -y -q python3-vtk9 xvfb || exit 7; break; }
done
mkdir -p results/bench
xvfb-run -a /usr/bin/python3 scripts/bench_peer.py "$B" configs/table1.ini 3 > results/bench/peer.txt.tmp
rc=$?
cat results/bench/peer.txt.tmp
mv results/bench/peer.txt.tmp results/bench/peer.txt
exit $rc
