/*
** pvprivate.h -- inline pieces shared by libpvolvis's own files (not part of
** the public interface): the transfer-function lookup of the inner loop.
*/
#ifndef PVPRIVATE_H
#define PVPRIVATE_H

#include "pvolvis.h"

/* Segment lookup: the bin of v gives the segment holding the bin's start;
   a step or two finds v's.  Returns s with xs[s] <= v < xs[s+1], or the end
   point (and *out 0) outside the curve's range. */
static inline __attribute__((always_inline)) int pvTfLocate(const double *xs, int n, const uint8_t *bin, double lo, double scale, double v,
                             int *inside) {
  *inside = 0;
  if (n == 1 || !(v > xs[0])) return 0;
  if (v >= xs[n - 1]) return n - 1;
  int b = (int)((v - lo) * scale);
  if (b > PV_TF_BINS - 1) b = PV_TF_BINS - 1;
  int s = bin[b];
  while (s < n - 2 && v >= xs[s + 1]) s++;
  while (s > 0 && v < xs[s]) s--;
  *inside = 1;
  return s;
}

/* Colour and extinction per unit at value v (see pvTransferEval): one
   lookup in the merged table, the same numbers as a lookup in each curve
   (pvTfLocate) would give.  Outside the points (or for a NaN) the end
   points' values, without arithmetic. */
static inline __attribute__((always_inline)) void pvTransferLookup(const pvTransfer *tf, double v, double rgb[3], double *sigma) {
  const int nm = tf->nm;
  int r;
  if (!(v > tf->mx[0])) r = 0;
  else if (v >= tf->mx[nm - 1]) r = nm;
  else {
    int b = (int)((v - tf->mLo) * tf->mScale);
    if (b > PV_TF_BINS - 1) b = PV_TF_BINS - 1;
    r = tf->mBin[b];
    while (r < nm - 1 && v >= tf->mx[r]) r++;
    while (r > 1 && v < tf->mx[r - 1]) r--;
    const double dc = v - tf->mSeg[r].cx;
    rgb[0] = tf->mSeg[r].rgb[0] + dc * tf->mSeg[r].slope[0];
    rgb[1] = tf->mSeg[r].rgb[1] + dc * tf->mSeg[r].slope[1];
    rgb[2] = tf->mSeg[r].rgb[2] + dc * tf->mSeg[r].slope[2];
    *sigma = tf->mSeg[r].sig + (v - tf->mSeg[r].ax) * tf->mSeg[r].sigSlope;
    return;
  }
  rgb[0] = tf->mSeg[r].rgb[0];
  rgb[1] = tf->mSeg[r].rgb[1];
  rgb[2] = tf->mSeg[r].rgb[2];
  *sigma = tf->mSeg[r].sig;
}

#endif
