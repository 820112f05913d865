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

/* The face plane of the quadrilateral a b c d (its corners widened to
   double): the diagonals' cross product rounded to float, the offset in
   double through the centroid from that float normal; a collapsed or
   non-finite face gets n = 0, d = 0. */
PV_PS_INLINE void pvFacePlaneOfD(const double *a, const double *b, const double *c, const double *d,
                                 pvPlane *pl) {
  double n[3], off;
  pvFaceDiagNormalD(a, b, c, d, n);
  pl->n[0] = (float)n[0];
  pl->n[1] = (float)n[1];
  pl->n[2] = (float)n[2];
  pl->spare = 0;
  off = 0;
  for (int q = 0; q < 3; q++) off += (double)pl->n[q] * ((a[q] + b[q]) + (c[q] + d[q]));
  off *= 0.25;
  if (!isfinite(off) || !isfinite(pl->n[0]) || !isfinite(pl->n[1]) || !isfinite(pl->n[2])) {
    pl->n[0] = pl->n[1] = pl->n[2] = 0;
    off = 0;
  }
  pl->d = off;
}

/* The same of float corners (the grid's points). */
PV_PS_INLINE void pvFacePlaneOf(const float *a, const float *b, const float *c, const float *d, pvPlane *pl) {
  const double A[3] = {a[0], a[1], a[2]}, B[3] = {b[0], b[1], b[2]}, C[3] = {c[0], c[1], c[2]},
               D[3] = {d[0], d[1], d[2]};
  pvFacePlaneOfD(A, B, C, D, pl);
}

/* Face f's plane of the cell whose first point is p0 (fi: its index in
   family f >> 1): the stored plane, or in the computed store the plane
   made from the face's corners by the rule above (the same bits). */
PV_PS_INLINE void pvFacePlaneAt(const pvFacePlanes *fp, int f, size_t fi, size_t p0, pvPlane *out) {
  if (!fp->computed) {
    *out = fp->fam[f >> 1][fi];
    return;
  }
  const pvGrid *g = fp->grid;
  const size_t sj = (size_t)g->ni, sk = sj * (size_t)g->nj;
  const float *x = g->xyz + 3 * p0;
  const uint8_t *fc = pvFaceCorner[f];
  pvFacePlaneOf(x + 3 * pvCornerOffset(fc[0], sj, sk), x + 3 * pvCornerOffset(fc[1], sj, sk),
                x + 3 * pvCornerOffset(fc[2], sj, sk), x + 3 * pvCornerOffset(fc[3], sj, sk), out);
}

/* A cell's six face planes: p[f] points into the store or at buf[f]. */
typedef struct {
  const pvPlane *p[6];
  pvPlane buf[6];
} pvCellPlanes;

/* The planes of the faces other than `skip` (-1: all six) of the cell
   whose first point is p0, into buf (the computed store): its eight
   corners found once, each face's a b c d by pvFaceCorner. */
PV_PS_INLINE void cellPlanesCompute(const pvGrid *g, size_t p0, int skip, pvPlane buf[6]) {
  const size_t sj = (size_t)g->ni, sk = sj * (size_t)g->nj;
  const float *x = g->xyz + 3 * p0;
  double C[8][3];
#pragma GCC unroll 8
  for (int q = 0; q < 8; q++) {
    const float *P = x + 3 * pvCornerOffset(q, sj, sk);
    C[q][0] = P[0];
    C[q][1] = P[1];
    C[q][2] = P[2];
  }
#pragma GCC unroll 6
  for (int f = 0; f < 6; f++)
    if (f != skip)
      pvFacePlaneOfD(C[pvFaceCorner[f][0]], C[pvFaceCorner[f][1]], C[pvFaceCorner[f][2]],
                     C[pvFaceCorner[f][3]], &buf[f]);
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
  cellPlanesCompute(g, (size_t)i + (size_t)g->ni * ((size_t)j + (size_t)g->nj * (size_t)k), -1, cp->buf);
  for (int f = 0; f < 6; f++) cp->p[f] = &cp->buf[f];
}

/* The planes of the neighbour across face bf, whose first point is p0;
   dPl: each family's plane-index change across bf (the stored form). */
PV_PS_INLINE void pvCellPlanesStep(const pvFacePlanes *fp, pvCellPlanes *cp, int bf, const ptrdiff_t dPl[3],
                                   size_t p0) {
  if (!fp->computed) {
    cp->p[0] += dPl[0];
    cp->p[1] += dPl[0];
    cp->p[2] += dPl[1];
    cp->p[3] += dPl[1];
    cp->p[4] += dPl[2];
    cp->p[5] += dPl[2];
    return;
  }
  cp->buf[bf ^ 1] = cp->buf[bf];
  cellPlanesCompute(fp->grid, p0, bf ^ 1, cp->buf);
}

#endif
