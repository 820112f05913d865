#!/bin/sh
# measure.sh -- the data-parallel walk (pvolvis-mpi render --distribute data)
# against one process on a big-ish synthetic blunt fin, the paper's walk:
# the image (bitwise), each rank's peak resident set (VmHWM) against the
# single process's, messages, bytes, rays forwarded per slab boundary.
# Usage: sh results/dpmpi/measure.sh [DIMS] [RANKS]   (from the repository
# root, after make; writes results/dpmpi/; the grid goes to $TMPDIR).
DIMS=${1:-200x160x160}
N=${2:-3}
R=results/dpmpi
D=${TMPDIR:-/tmp}/dpmpi_measure
mkdir -p "$D" "$R"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
build/pvolvis gen bluntfin --dims "$DIMS" --out "$D/bf" > "$R/gen.txt" || exit 1
cat > "$R/bluntfin_big.ini" <<EOF
; the synthetic blunt fin of $DIMS points (pvolvis gen bluntfin), the paper's walk
[grid]
xyz = $D/bf.xyz
q = $D/bf.q
function = mach
[view]
width = 501
height = 501
[render]
intersect = plane
sampling = face
EOF
# one process, 1 thread (each rank below runs 1 thread too)
/usr/bin/time -f "peak_rss_kib %M" build/pvolvis render --config "$R/bluntfin_big.ini" --threads 1 \
  --out "$D/single.png" --stats "$R/single.json" > "$R/single.txt" 2>&1 || { cat "$R/single.txt"; exit 1; }
# the image distribution: every rank holds the whole grid
/usr/bin/time -f "mpirun_peak_rss_kib %M" mpirun --oversubscribe --bind-to none -np "$N" build/pvolvis-mpi render \
  --config "$R/bluntfin_big.ini" --threads 1 --distribution static --out "$D/image.png" --stats "$R/image_np$N.json" \
  > "$R/image_np$N.txt" 2>&1 || { cat "$R/image_np$N.txt"; exit 1; }
# the data distribution: a slab each
mpirun --oversubscribe --bind-to none -np "$N" build/pvolvis-mpi render --config "$R/bluntfin_big.ini" --threads 1 \
  --distribute data --out "$D/data.png" --stats "$R/data_np$N.json" > "$R/data_np$N.txt" 2>&1 || { cat "$R/data_np$N.txt"; exit 1; }
single=$(sed -n 's/^peak_rss_kib //p' "$R/single.txt")
{
  echo "grid: $DIMS synthetic blunt fin, 501 x 501, paper's walk, $N ranks x 1 thread (machine shared; no timing is kept)"
  if cmp -s "$D/single.png" "$D/data.png"; then echo "image: data distribution PNG bitwise identical to the single process's"
  else echo "image: data distribution PNG DIFFERS from the single process's"; fi
  if cmp -s "$D/single.png" "$D/image.png"; then echo "image: image distribution PNG bitwise identical to the single process's"
  else echo "image: image distribution PNG DIFFERS"; fi
  echo "single process peak RSS: $single KiB"
  sed -n 's/^ *"rank_peak_rss_kib": \[\(.*\)\],*$/\1/p' "$R/data_np$N.json" | tr ',' '\n' | awk -v s="$single" \
    '{ printf "data rank %d peak RSS: %d KiB = %.3f x the single process\n", NR - 1, $1, $1 / s }'
  for k in rounds rays_forwarded reentries_forwarded crossings_per_boundary messages bytes setup_bytes gather_bytes slabs pixels_covered walls; do
    printf '%s: %s\n' "$k" "$(sed -n "s/^ *\"$k\": *\(.*\)$/\1/p" "$R/data_np$N.json" | sed 's/,$//')"
  done
} > "$R/summary.txt"
cat "$R/summary.txt"
