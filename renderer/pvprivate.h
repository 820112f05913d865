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

/* Colour and extinction per unit at value v (see pvTransferEval). */
static inline __attribute__((always_inline)) void pvTransferLookup(const pvTransfer *tf, double v, double rgb[3], double *sigma) {
  int in;
  int s = pvTfLocate(tf->cv, tf->nc, tf->cBin, tf->cLo, tf->cScale, v, &in);
  double dv = in ? v - tf->cv[s] : 0;
  rgb[0] = tf->crgb[s][0] + dv * tf->cSlope[s][0];
  rgb[1] = tf->crgb[s][1] + dv * tf->cSlope[s][1];
  rgb[2] = tf->crgb[s][2] + dv * tf->cSlope[s][2];
  s = pvTfLocate(tf->av, tf->na, tf->aBin, tf->aLo, tf->aScale, v, &in);
  *sigma = tf->sig[s] + (in ? (v - tf->av[s]) * tf->sigSlope[s] : 0);
}

#endif
