/*
** planestore.h -- the face planes as every mode reads them (inline,
** private to libpvolvis): the plane rule itself (pvFacePlaneOf, which the
** set-up's faceplane.c also uses) and the one accessor of a cell's six
** planes, from either store: stored (pvFacePlanes.fam, made at set-up) or
** computed (fam NULL: each plane made from the cell's corners by the same
** rule when the walk reaches the cell, so the walk sees the same bits).
** Stepping into a neighbour keeps the plane of the face crossed (the
** neighbour's entry face) and computes the other five.
*/
#ifndef PLANESTORE_H
#define PLANESTORE_H

#include <math.h>

#include "facetopo.h"
#include "pvolvis.h"

#define PV_PS_INLINE static inline __attribute__((always_inline))

/* The face plane of the quadrilateral a b c d: the diagonals' cross product
   rounded to float, the offset in double through the centroid from that
   float normal; a collapsed or non-finite face gets n = 0, d = 0. */
PV_PS_INLINE void pvFacePlaneOf(const float *a, const float *b, const float *c, const float *d, pvPlane *pl) {
  double n[3], off;
  pvFaceDiagNormal(a, b, c, d, n);
  pl->n[0] = (float)n[0]; pl->n[1] = (float)n[1]; pl->n[2] = (float)n[2];
  pl->spare = 0;
  off = 0;
  for (int q = 0; q < 3; q++)
    off += (double)pl->n[q] * (((double)a[q] + b[q]) + ((double)c[q] + d[q]));
  off *= 0.25;
  if (!isfinite(off) || !isfinite(pl->n[0]) || !isfinite(pl->n[1]) || !isfinite(pl->n[2])) {
    pl->n[0] = pl->n[1] = pl->n[2] = 0; off = 0;
  }
  pl->d = off;
}

/* A cell's six face planes: p[f] points into the store or at buf[f]. */
typedef struct {
  const pvPlane *p[6];
  pvPlane buf[6];
} pvCellPlanes;

/* The plane of face f of the cell whose first point is p0 (computed). */
PV_PS_INLINE void cellPlaneCompute(const pvGrid *g, size_t p0, int f, pvPlane *pl) {
  size_t o[4];
  const float *x = g->xyz + 3 * p0;
  faceOffsets(f, (size_t)g->ni, (size_t)g->ni * g->nj, o);
  pvFacePlaneOf(x + 3 * o[0], x + 3 * o[1], x + 3 * o[2], x + 3 * o[3], pl);
}

/* The six planes of cell (i,j,k). */
PV_PS_INLINE void pvCellPlanesAt(const pvFacePlanes *fp, int i, int j, int k, pvCellPlanes *cp) {
  if (!fp->computed) {
    size_t idx[6];
    cellFaceIdx((size_t)fp->ni, (size_t)fp->nj, i, j, k, idx);
    for (int f = 0; f < 6; f++) cp->p[f] = fp->fam[f >> 1] + idx[f];
    return;
  }
  const pvGrid *g = fp->grid;
  const size_t p0 = (size_t)i + (size_t)g->ni * ((size_t)j + (size_t)g->nj * (size_t)k);
  for (int f = 0; f < 6; f++) {
    cellPlaneCompute(g, p0, f, &cp->buf[f]);
    cp->p[f] = &cp->buf[f];
  }
}

/* The planes of the neighbour across face bf, whose first point is p0;
   dPl: each family's plane-index change across bf (the stored form). */
PV_PS_INLINE void pvCellPlanesStep(const pvFacePlanes *fp, pvCellPlanes *cp, int bf, const ptrdiff_t dPl[3], size_t p0) {
  if (!fp->computed) {
    cp->p[0] += dPl[0]; cp->p[1] += dPl[0];
    cp->p[2] += dPl[1]; cp->p[3] += dPl[1];
    cp->p[4] += dPl[2]; cp->p[5] += dPl[2];
    return;
  }
  const int fe = bf ^ 1;
  cp->buf[fe] = cp->buf[bf];
  for (int f = 0; f < 6; f++)
    if (f != fe) cellPlaneCompute(fp->grid, p0, f, &cp->buf[f]);
}

#endif
