/*
** walkinline.h -- the inline pieces of a walk step shared by the faithful
** walk (walk.c) and the accuracy modes (walkmodes.c), not public: the inverse
** bilinear map on a face, a cell's face planes, one glowing-smoke
** compositing step.  Details: docs/DESIGN.md, "renderer/walk/walkinline.h".
*/
#ifndef WALKINLINE_H
#define WALKINLINE_H

#include <math.h>

#include "pvolvis.h"
#include "pvprivate.h"
#include "facetopo.h"
#include "planestore.h"

#define PV_INLINE static inline __attribute__((always_inline))

/* The faces of cell (i, j, k) that the face model makes two triangles, a
   bit each (bit f: face f). */
PV_INLINE int pvCellTriFaces(const pvFaceModel *fm, int i, int j, int k) {
  size_t idx[6];
  int m = 0;
  cellFaceIdx((size_t)fm->ni, (size_t)fm->nj, i, j, k, idx);
  for (int f = 0; f < 6; f++) m |= (fm->tri[f >> 1][idx[f]] ? 1 : 0) << f;
  return m;
}

/* The step bound (pvContext.stepBound): a ray's step number steps within
   it, 0; or the ray stuck, and lost, past it: 1. */
PV_INLINE int pvStepBound(long steps, long bound, pvWalkResult *ray) {
  if (steps <= bound) return 0;
  ray->stuck = 1;
  ray->lost = 1;
  return 1;
}

/* Crossing number *nr of a ray's record rec (if it is below cap): face
   face of cell (in block block) at t, value value. */
PV_INLINE void pvCrossingPut(pvCrossing *rec, long cap, long *nr, double t, size_t cell, int face, int block,
                             float value) {
  if (!rec || *nr >= cap) return;
  pvCrossing *r = &rec[(*nr)++];
  r->t = t;
  r->cell = (uint32_t)cell;
  r->face = (uint8_t)face;
  r->block = (uint16_t)block;
  r->value = value;
}

/* The paper's exit rule, its one definition (walk.c's walks, walkmodes.c's
   plane walk and the watertight walk's planar guess, the float engine's
   double exit): of the faces other than fe whose plane pl[f] the ray
   E + t D goes out through (so[f] n.D > 0), the one whose plane it meets
   first (the lowest t, the lower face on a tie); -1 if none.  *t: that t,
   not clamped (HUGE_VAL if none).  fe: 0 to 5. */
PV_INLINE int pvPlaneExit(const pvPlane *const pl[6], const double so[6], int fe, const double E[3],
                          const double D[3], double *t) {
  static const uint8_t others[6][5] = {{1, 2, 3, 4, 5}, {0, 2, 3, 4, 5}, {0, 1, 3, 4, 5},
                                       {0, 1, 2, 4, 5}, {0, 1, 2, 3, 5}, {0, 1, 2, 3, 4}};
  double best = HUGE_VAL;
  int bf = -1;
  for (int m = 0; m < 5; m++) {
    const int f = others[fe][m];
    const pvPlane *P = pl[f];
    const double nd = (double)P->n[0] * D[0] + (double)P->n[1] * D[1] + (double)P->n[2] * D[2];
    const double no = (double)P->n[0] * E[0] + (double)P->n[1] * E[1] + (double)P->n[2] * E[2];
    const double tf = (P->d - no) / nd;
    if (so[f] * nd > 0 && tf < best) {
      best = tf;
      bf = f;
    }
  }
  *t = best;
  return bf;
}

/* The double plane rule, its one definition (walkmodes.c's plane-double
   walk, the SIMD engine's lanewt.h): the t at which the ray E + t D meets
   double plane P (not finite where the ray runs along it). */
PV_INLINE double pvPlaneDT(const pvPlaneD *P, const double E[3], const double D[3]) {
  return (P->d - (P->n[0] * E[0] + P->n[1] * E[1] + P->n[2] * E[2])) /
         (P->n[0] * D[0] + P->n[1] * D[1] + P->n[2] * D[2]);
}

/* The plane-double exit: of the faces other than fe whose double plane
   pd[f] the ray goes out through (so[f] n.D > 0), the one it meets first
   (the lowest t, the lower face on a tie); -1 if none.  *t: that t, not
   clamped (HUGE_VAL if none). */
PV_INLINE int pvPlaneExitD(const pvPlaneD *const pd[6], const double so[6], int fe, const double E[3],
                           const double D[3], double *t) {
  double best = HUGE_VAL;
  int bf = -1;
  for (int f = 0; f < 6; f++) {
    const pvPlaneD *P = pd[f];
    double nd = P->n[0] * D[0] + P->n[1] * D[1] + P->n[2] * D[2];
    double no = P->n[0] * E[0] + P->n[1] * E[1] + P->n[2] * E[2];
    double tf = (P->d - no) / nd;
    if (f != fe && so[f] * nd > 0 && tf < best) {
      best = tf;
      bf = f;
    }
  }
  *t = best;
  return bf;
}

/* 1 if an entering fragment at t lies behind the walk's last end tDone
   (a re-entry the walk has passed: skipped), the one re-entry test of
   every walk (PV_REENTRY_TOL). */
PV_INLINE int pvReentryBehind(double t, double tDone) { return t < tDone - PV_REENTRY_TOL * fabs(tDone); }

/* Inverse bilinear map of p on the quad P0 P1 P2 P3 (2-D, after dropping
   the axis `ax`, the face normal's dominant one): the (u, v) of p, clamped
   to [0,1], u along P0->P1 and v along P0->P3. */
PV_INLINE void quadUV(const float *P0, const float *P1, const float *P2, const float *P3, int ax,
                      const double p[3], double *uo, double *vo) {
  const int x = ax == 0 ? 1 : 0, y = ax == 2 ? 1 : 2;
  double ex = (double)P1[x] - P0[x], ey = (double)P1[y] - P0[y];
  double fx = (double)P3[x] - P0[x], fy = (double)P3[y] - P0[y];
  double gx = ((double)P0[x] - P1[x]) + ((double)P2[x] - P3[x]),
         gy = ((double)P0[y] - P1[y]) + ((double)P2[y] - P3[y]);
  double hx = p[x] - P0[x], hy = p[y] - P0[y];
  double k2 = gx * fy - gy * fx;
  double k1 = ex * fy - ey * fx + hx * gy - hy * gx;
  double k0 = hx * ey - hy * ex;
  double u, v;
  double scale = fabs(ex * fy - ey * fx) + 1e-300;
  if (fabs(k2) < PV_FACE_INV_LINEAR_TOL * scale) {
    v = k1 != 0 ? -k0 / k1 : 0.5;
  } else {
    double w = k1 * k1 - 4 * k0 * k2;
    w = w > 0 ? sqrt(w) : 0;
    double ik2 = 0.5 / k2;
    v = (-k1 - w) * ik2;
    if (v < -PV_FACE_INV_UV_TOL || v > 1 + PV_FACE_INV_UV_TOL)
      v = (-k1 + w) * ik2;
    else {
      /* both roots may lie in [0,1]: a quad with a collapsed (or nearly
         collapsed) edge, where one root is the spurious apex, at which u
         is undetermined.  Take the root whose (u,v) maps back onto p. */
      double v2 = (-k1 + w) * ik2;
      if (v2 >= -PV_FACE_INV_UV_TOL && v2 <= 1 + PV_FACE_INV_UV_TOL && v2 != v) {
        double r[2], uu[2], vv[2] = {v, v2};
        for (int q = 0; q < 2; q++) {
          double ax_ = ex + gx * vv[q], ay_ = ey + gy * vv[q];
          uu[q] = fabs(ax_) > fabs(ay_) ? (hx - fx * vv[q]) / ax_ : ay_ != 0 ? (hy - fy * vv[q]) / ay_ : 0.5;
          r[q] = fabs(ax_ * uu[q] + fx * vv[q] - hx) + fabs(ay_ * uu[q] + fy * vv[q] - hy);
          if (!(uu[q] >= -PV_FACE_INV_UV_TOL && uu[q] <= 1 + PV_FACE_INV_UV_TOL)) r[q] = HUGE_VAL;
        }
        if (r[1] < r[0]) v = v2;
      }
    }
  }
  double dx = ex + gx * v, dy = ey + gy * v;
  if (fabs(dx) > fabs(dy))
    u = (hx - fx * v) / dx;
  else
    u = dy != 0 ? (hy - fy * v) / dy : 0.5;
  if (!(u >= 0)) u = 0;
  if (!(u <= 1)) u = 1;
  if (!(v >= 0)) v = 0;
  if (!(v <= 1)) v = 1;
  *uo = u;
  *vo = v;
}

/* The bilinear blend of a face's four values at (u, v). */
PV_INLINE double blend4(const float *val4, double u, double v) {
  return (1 - u) * (1 - v) * val4[0] + u * (1 - v) * val4[1] + u * v * val4[2] + (1 - u) * v * val4[3];
}

PV_INLINE int dominantAxis(const float n[3]) {
  float a0 = fabsf(n[0]), a1 = fabsf(n[1]), a2 = fabsf(n[2]);
  return a1 > a0 ? (a2 > a1 ? 2 : 1) : (a2 > a0 ? 2 : 0);
}

/* ... of a double normal (walkmodes.c's plane-double and path walks, the
   SIMD engine's lanewt.h). */
PV_INLINE int domAxisD(const double n[3]) {
  double a0 = fabs(n[0]), a1 = fabs(n[1]), a2 = fabs(n[2]);
  return a1 > a0 ? (a2 > a1 ? 2 : 1) : (a2 > a0 ? 2 : 0);
}

/* The value on face `face` of the cell whose first point is p0, at x. */
PV_INLINE double faceValue(const pvGrid *g, const float *fv, size_t p0, int face, const float *n,
                           const double x[3]) {
  size_t o[4];
  double u, v;
  const size_t sj = (size_t)g->ni, sk = (size_t)g->ni * g->nj;
  faceOffsets(face, sj, sk, o);
  const float val4[4] = {fv[p0 + o[0]], fv[p0 + o[1]], fv[p0 + o[2]], fv[p0 + o[3]]};
  quadUV(g->xyz + 3 * (p0 + o[0]), g->xyz + 3 * (p0 + o[1]), g->xyz + 3 * (p0 + o[2]),
         g->xyz + 3 * (p0 + o[3]), dominantAxis(n), x, &u, &v);
  return blend4(val4, u, v);
}

/* Parametric coordinates of point (u,v) of face f. */
PV_INLINE void faceParam(int f, double u, double v, double rst[3]) {
  const double s = (double)(f & 1);
  switch (f >> 1) {
    case 0:
      rst[0] = s;
      rst[1] = u;
      rst[2] = v;
      break;
    case 1:
      rst[0] = u;
      rst[1] = s;
      rst[2] = v;
      break;
    default:
      rst[0] = u;
      rst[1] = v;
      rst[2] = s;
      break;
  }
}

/* Composite one crossing of value v with weight w (front to back, float
   exp as the faithful walk has always done). */
PV_INLINE void composite(const pvTransfer *tf, pvWalkResult *ray, double *T, double v, double w) {
  double rgb[3], sigma;
  if (!(w > 0)) return;
  pvTransferLookup(tf, v, rgb, &sigma);
  if (!(sigma > 0)) return;
  const double ta = *T * (1.0 - (double)expf((float)(-sigma * w)));
  ray->rgb[0] += ta * rgb[0];
  ray->rgb[1] += ta * rgb[1];
  ray->rgb[2] += ta * rgb[2];
  *T -= ta;
}

#endif
