/*
** cellquality.c -- the grid check of the set-up: every cell that is not
** blanked measured for what a meshing tool reports first (VTK's
** vtkMeshQuality with the Verdict metrics): the scaled Jacobian at its
** eight corners (folded, inverted cells), its volume (degenerate cells, a
** collapsed layer), the warp of its faces and its edge ratio; the bad
** cells (folded or degenerate: the walk cannot vouch for a ray through
** them) listed with their corners, and the rays of a view that cross one
** marked (pvBadRaysNew).  The thresholds: pvconf.h, PV_CQ_*.  Details:
** docs/GUIDE.md, "Bad cells".
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "facetopo.h"
#include "pvbase.h"
#include "pvolvis.h"
#include "pvgeom.h"

/* Corners of a cell: c = di + 2 dj + 4 dk. */

/* The four corners of each face, around it (0 = -i, ... 5 = +k). */
static const int faceCorner[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                     {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};

/* One cell's geometry. */
typedef struct {
  double P[8][3];        /* its corners less corner 0 */
  double detMin, detMax; /* least and largest Jacobian (the determinant of
                            the three edges along +i, +j, +k) over the
                            corners whose edges are not collapsed,
                            right-handed positive (HUGE_VAL / -HUGE_VAL:
                            no such corner) */
  double V;              /* volume (a fixed split into six tetrahedra), right-handed
                    positive */
  double scale2;         /* the squared product of the RMS i, j, k edge lengths */
  double aspect2;        /* squared edge ratio (HUGE_VAL: every edge collapsed) */
  int collapsed;         /* an edge collapsed */
} cellGeom;

#define CQ_INLINE static inline __attribute__((always_inline))

CQ_INLINE double det3(const double a[3], const double b[3], const double c[3]) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}

/* The 12 edges: direction d = e / 4, lower corner edgeLo[e], upper
   edgeLo[e] | 1 << d; and each corner's edges along +i, +j, +k. */
static const int edgeLo[12] = {0, 2, 4, 6, 0, 1, 4, 5, 0, 1, 2, 3};
static const int cornerEdge[8][3] = {{0, 4, 8}, {0, 5, 9}, {1, 4, 10}, {1, 5, 11},
                                     {2, 6, 8}, {2, 7, 9}, {3, 6, 10}, {3, 7, 11}};

/* The Jacobian at the centre of cell (i,j,k) by pvGridHand's rule
   (cellmap.c): the same sums in the same order, so the same sign. */
CQ_INLINE double centreJacobian(const pvGrid *g, int i, int j, int k) {
  const float *p0 = g->xyz + 3 * PV_PIDX(g, i, j, k);
  const size_t dj = 3 * (size_t)g->ni, dk = dj * (size_t)g->nj;
  double di[3] = {0, 0, 0}, dJ[3] = {0, 0, 0}, dK[3] = {0, 0, 0};
#pragma GCC unroll 8
  for (int c = 0; c < 8; c++) {
    const float *p = p0 + (c & 1 ? 3 : 0) + (c & 2 ? dj : 0) + (c & 4 ? dk : 0);
    for (int a = 0; a < 3; a++) {
      di[a] += (c & 1 ? 1 : -1) * (double)p[a];
      dJ[a] += ((c >> 1) & 1 ? 1 : -1) * (double)p[a];
      dK[a] += (c >> 2 ? 1 : -1) * (double)p[a];
    }
  }
  return (di[1] * dJ[2] - di[2] * dJ[1]) * dK[0] + (di[2] * dJ[0] - di[0] * dJ[2]) * dK[1] +
         (di[0] * dJ[1] - di[1] * dJ[0]) * dK[2];
}

/* The geometry of cell (i,j,k).  Square roots are left to the metrics
   (cellSJ, cellVol), so the set-up's pass takes none. */
CQ_INLINE void cellGeomAt(const pvGrid *g, int i, int j, int k, cellGeom *cg) {
  const float *p0 = g->xyz + 3 * PV_PIDX(g, i, j, k);
  const size_t dj = 3 * (size_t)g->ni, dk = dj * (size_t)g->nj;
  const float *pc[8] = {p0,      p0 + 3,      p0 + dj,      p0 + dj + 3,
                        p0 + dk, p0 + dk + 3, p0 + dk + dj, p0 + dk + dj + 3};
  const double x0 = p0[0], y0 = p0[1], z0 = p0[2];
#pragma GCC unroll 8
  for (int c = 0; c < 8; c++) {
    cg->P[c][0] = (double)pc[c][0] - x0;
    cg->P[c][1] = (double)pc[c][1] - y0;
    cg->P[c][2] = (double)pc[c][2] - z0;
  }
  const double(*P)[3] = cg->P;
  double E[12][3], L2[12], l2max = 0, sum[3] = {0, 0, 0};
#pragma GCC unroll 12
  for (int e = 0; e < 12; e++) {
    const int lo = edgeLo[e], hi = lo | 1 << (e >> 2);
    E[e][0] = P[hi][0] - P[lo][0];
    E[e][1] = P[hi][1] - P[lo][1];
    E[e][2] = P[hi][2] - P[lo][2];
    L2[e] = E[e][0] * E[e][0] + E[e][1] * E[e][1] + E[e][2] * E[e][2];
    sum[e >> 2] += L2[e];
    l2max = L2[e] > l2max ? L2[e] : l2max;
  }
  const double tol2 = PV_CQ_COLLAPSE_TOL * PV_CQ_COLLAPSE_TOL * l2max;
  double l2min = HUGE_VAL;
  int ok[12], collapsed = 0;
#pragma GCC unroll 12
  for (int e = 0; e < 12; e++) {
    ok[e] = L2[e] > tol2;
    collapsed |= !ok[e];
    l2min = ok[e] && L2[e] < l2min ? L2[e] : l2min;
  }
  cg->collapsed = collapsed;
  cg->aspect2 = l2min < HUGE_VAL ? l2max / l2min : HUGE_VAL;
  /* the corners: each one's three edges pointing along +i, +j, +k */
  double jmin = HUGE_VAL, jmax = -HUGE_VAL;
#pragma GCC unroll 8
  for (int c = 0; c < 8; c++) {
    const int a = cornerEdge[c][0], b = cornerEdge[c][1], e = cornerEdge[c][2];
    const double J = det3(E[a], E[b], E[e]);
    const int use = ok[a] & ok[b] & ok[e];
    jmin = use && J < jmin ? J : jmin;
    jmax = use && J > jmax ? J : jmax;
  }
  cg->detMin = jmin;
  cg->detMax = jmax;
  /* the volume of a fixed split into six tetrahedra about the diagonal
     from corner 0 to corner 7 (P[0] = 0) */
  static const int ring[7] = {1, 3, 2, 6, 4, 5, 1};
  double cr[3] = {0, 0, 0};
#pragma GCC unroll 6
  for (int q = 0; q < 6; q++) {
    const double *a = P[ring[q]], *b = P[ring[q + 1]];
    cr[0] += a[1] * b[2] - a[2] * b[1];
    cr[1] += a[2] * b[0] - a[0] * b[2];
    cr[2] += a[0] * b[1] - a[1] * b[0];
  }
  cg->V = (cr[0] * P[7][0] + cr[1] * P[7][1] + cr[2] * P[7][2]) / 6.0;
  cg->scale2 = sum[0] * sum[1] * sum[2] / 64.0;
}

/* The scaled Jacobian's least value over the corners (hand's sign; NaN:
   no corner whose edges all have length). */
static double cellSJ(const cellGeom *cg, int hand) {
  const double(*P)[3] = cg->P;
  double best = HUGE_VAL, l2max = 0;
  for (int c = 0; c < 8; c++)
    for (int d = 0; d < 3; d++) {
      const int o = c ^ (1 << d);
      double s = 0;
      for (int a = 0; a < 3; a++) s += (P[o][a] - P[c][a]) * (P[o][a] - P[c][a]);
      if (s > l2max) l2max = s;
    }
  const double tol2 = PV_CQ_COLLAPSE_TOL * PV_CQ_COLLAPSE_TOL * l2max;
  for (int c = 0; c < 8; c++) {
    double e[3][3], l2[3];
    int ok = 1;
    for (int d = 0; d < 3; d++) {
      const int lo = c & ~(1 << d), hi = c | (1 << d);
      l2[d] = 0;
      for (int a = 0; a < 3; a++) {
        e[d][a] = P[hi][a] - P[lo][a];
        l2[d] += e[d][a] * e[d][a];
      }
      if (!(l2[d] > tol2)) ok = 0;
    }
    if (!ok) continue;
    const double s = hand * det3(e[0], e[1], e[2]) / sqrt(l2[0] * l2[1] * l2[2]);
    if (s < best) best = s;
  }
  return best < HUGE_VAL ? best : NAN;
}

/* The classes of a cell of geometry cg in handedness hand (+1, -1). */
CQ_INLINE int cellFlags(const cellGeom *cg, int hand) {
  int f = 0;
  const double V = hand * cg->V;
  const double jmin = hand > 0 ? cg->detMin : -cg->detMax;
  /* |V| / sqrt(scale2) against the tolerance, squared */
  const int zero = !(V * V > PV_CQ_VOLUME_TOL * PV_CQ_VOLUME_TOL * cg->scale2);
  /* folded: a corner's scaled Jacobian at or below PV_CQ_FOLD_SJ (at 0 its
     sign, the unscaled Jacobian's, is enough), or a negative volume */
  const int folded = PV_CQ_FOLD_SJ == 0.0 ? jmin <= 0 : cellSJ(cg, hand) <= PV_CQ_FOLD_SJ;
  if (folded || (V < 0 && !zero)) f |= PV_CQ_FOLDED;
  if (zero) f |= PV_CQ_DEGENERATE;
  if (cg->collapsed) f |= PV_CQ_COLLAPSED;
  if (cg->aspect2 > PV_CQ_ASPECT * PV_CQ_ASPECT && cg->aspect2 < HUGE_VAL) f |= PV_CQ_STRETCHED;
  return f;
}

/* The parts of face f's warp (pvFaceNonPlanarity's: the largest distance
   of a corner from the plane through the centroid with the diagonals'
   normal n, over the longer diagonal; with that normal all four corners
   lie |n . (b - a)| / 2 from it): |n|^2, the longer diagonal squared and
   n . (b - a) / 2. */
CQ_INLINE void faceWarpParts(const cellGeom *cg, int f, double *nl2out, double *size2out, double *devout) {
  const double *a = cg->P[faceCorner[f][0]], *b = cg->P[faceCorner[f][1]], *c = cg->P[faceCorner[f][2]],
               *d = cg->P[faceCorner[f][3]];
  const double e1[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]},
               e2[3] = {d[0] - b[0], d[1] - b[1], d[2] - b[2]};
  const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                       e1[0] * e2[1] - e1[1] * e2[0]};
  const double nl2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
  const double l1 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2],
               l2 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
  const double size2 = l1 > l2 ? l1 : l2;
  const double dev = 0.5 * (n[0] * (b[0] - a[0]) + n[1] * (b[1] - a[1]) + n[2] * (b[2] - a[2]));
  *nl2out = nl2;
  *size2out = size2;
  *devout = dev;
}

/* Face f's warp squared; -1 for a face of no area. */
CQ_INLINE double faceWarp2(const cellGeom *cg, int f) {
  double nl2, size2, dev;
  faceWarpParts(cg, f, &nl2, &size2, &dev);
  if (!(nl2 > 0 && size2 > 0 && nl2 * size2 < HUGE_VAL)) return -1;
  return dev * dev / (nl2 * size2);
}

/* Face f is warped beyond PV_CQ_WARP (faceWarp2's test without its
   division; a face of no area or not finite is not). */
CQ_INLINE int faceWarped(const cellGeom *cg, int f) {
  double nl2, size2, dev;
  faceWarpParts(cg, f, &nl2, &size2, &dev);
  const double lim = PV_CQ_WARP * PV_CQ_WARP * nl2 * size2;
  return nl2 > 0 && size2 > 0 && lim < HUGE_VAL && dev * dev > lim;
}

/* ------------------------------------------------ four cells at once */

/* cellGeomAt, centreJacobian and faceWarped for the four cells i .. i+3
   of a row, in lanes: the same operations in the same order on each lane
   (GCC's vector extensions; the AVX2 clone where the processor has it, no
   fused multiply-adds in either), so each lane's numbers are the one
   cell's bit for bit. */
typedef double v4d __attribute__((vector_size(32)));
typedef long long v4l __attribute__((vector_size(32)));

typedef struct {
  v4d V, scale2, aspect2, detMin, detMax, J;
  v4l collapsed;
  int warped[4]; /* of the -i, -j, -k faces */
  v4l unsure[3]; /* the face model (tolm2 >= 0): faces 0, 2, 4 that
                       pvFaceSurelyPlanar does not pass */
} cellGeom4;

CQ_INLINE v4d sel4(v4l m, v4d a, v4d b) { return (v4d)((m & (v4l)a) | (~m & (v4l)b)); }

CQ_INLINE v4d det4(const v4d a[3], const v4d b[3], const v4d c[3]) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}

/* Face f's warp test on lanes (faceWarped's). */
CQ_INLINE v4l faceWarped4(const v4d P[8][3], int f) {
  const v4d *a = P[faceCorner[f][0]], *b = P[faceCorner[f][1]], *c = P[faceCorner[f][2]],
            *d = P[faceCorner[f][3]];
  const v4d e1[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]}, e2[3] = {d[0] - b[0], d[1] - b[1], d[2] - b[2]};
  const v4d n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                    e1[0] * e2[1] - e1[1] * e2[0]};
  const v4d nl2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
  const v4d l1 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2],
            l2 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
  const v4d size2 = sel4(l1 > l2, l1, l2);
  const v4d half = {0.5, 0.5, 0.5, 0.5}, w2 = {PV_CQ_WARP * PV_CQ_WARP, PV_CQ_WARP * PV_CQ_WARP,
                                               PV_CQ_WARP * PV_CQ_WARP, PV_CQ_WARP * PV_CQ_WARP};
  const v4d zero = {0, 0, 0, 0}, huge = {HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL};
  const v4d dev = half * (n[0] * (b[0] - a[0]) + n[1] * (b[1] - a[1]) + n[2] * (b[2] - a[2]));
  const v4d lim = w2 * nl2 * size2;
  return (nl2 > zero) & (size2 > zero) & (lim < huge) & (dev * dev > lim);
}

/* pvFaceSurelyPlanar of face f on lanes (A: the corners, not relative to
   corner 0): the same operations in the same order; -1 where not sure.
   *warpable: -1 where the face may be warped past PV_CQ_WARP (faceWarped4
   decides), 0 where it surely is not: surely planar within tol (<= 1e-3,
   far below PV_CQ_WARP) and |n| >= 1e-8 L2, the face not a sliver.  Both
   tests measure the same thing (|n.(a - b)| / (2 |n| size), a corner's
   distance from the plane over the longer diagonal), here from the
   corners, there from the corners less corner 0; the differences of the
   float corners are exact in double but where their exponents are 29
   apart, and then within 2^-53 of 1e4 L (pvFaceSurelyPlanar's bound on
   the face's distance from the origin), so the two normals and offsets
   differ by about 1e-11 L2 and 1e-11 L^3, a thousandth of |n| and |n| L
   at most: the warp test would see at most 2e-3, not 0.1. */
CQ_INLINE v4l faceUnsure4(const v4d A[8][3], int f, v4d tolm2, v4l *warpable) {
  const v4d *a = A[faceCorner[f][0]], *b = A[faceCorner[f][1]], *c = A[faceCorner[f][2]],
            *d = A[faceCorner[f][3]];
  const v4d e10 = c[0] - a[0], e11 = c[1] - a[1], e12 = c[2] - a[2];
  const v4d e20 = d[0] - b[0], e21 = d[1] - b[1], e22 = d[2] - b[2];
  const v4d n0 = e11 * e22 - e12 * e21, n1 = e12 * e20 - e10 * e22, n2 = e10 * e21 - e11 * e20;
  const v4d nn = n0 * n0 + n1 * n1 + n2 * n2;
  const v4d l1 = e10 * e10 + e11 * e11 + e12 * e12, l2 = e20 * e20 + e21 * e21 + e22 * e22;
  const v4d L2 = sel4(l1 > l2, l1, l2);
  const v4d s = n0 * (a[0] - b[0]) + n1 * (a[1] - b[1]) + n2 * (a[2] - b[2]);
  const v4l absMask = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL,
                       0x7fffffffffffffffLL};
  const v4d far = (v4d)((v4l)a[0] & absMask) + (v4d)((v4l)a[1] & absMask) + (v4d)((v4l)a[2] & absMask);
  const v4d four = {4, 4, 4, 4}, tiny = {1e-250, 1e-250, 1e-250, 1e-250}, e8 = {1e8, 1e8, 1e8, 1e8},
            huge = {HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL};
  const v4d rhs = four * tolm2 * nn * L2;
  const v4l unsure = ~((rhs > tiny) & (rhs < huge) & (far * far <= e8 * L2) & (s * s <= rhs));
  const v4d e16 = {1e-16, 1e-16, 1e-16, 1e-16}, tolMax = {1e-6, 1e-6, 1e-6, 1e-6};
  *warpable = unsure | ~(nn >= e16 * L2 * L2) | ~(tolm2 <= tolMax);
  return unsure;
}

PV_CLONES_AVX2 static void cellGeom4At(const pvGrid *g, int i, int j, int k, double tolm2, cellGeom4 *cg) {
  const float *p0 = g->xyz + 3 * PV_PIDX(g, i, j, k);
  const size_t dj = 3 * (size_t)g->ni, dk = dj * (size_t)g->nj;
  const float *pc[8] = {p0,      p0 + 3,      p0 + dj,      p0 + dj + 3,
                        p0 + dk, p0 + dk + 3, p0 + dk + dj, p0 + dk + dj + 3};
  v4d A[8][3], P[8][3];
#pragma GCC unroll 12
  for (int c = 0; c < 8; c++)
#pragma GCC unroll 12
    for (int a = 0; a < 3; a++) {
      const float *p = pc[c] + a;
      A[c][a] = (v4d){p[0], p[3], p[6], p[9]};
    }
#pragma GCC unroll 12
  for (int c = 0; c < 8; c++)
#pragma GCC unroll 12
    for (int a = 0; a < 3; a++) P[c][a] = A[c][a] - A[0][a];
  /* centreJacobian's sums, in its order */
  {
    v4d di[3] = {{0}, {0}, {0}}, dJ[3] = {{0}, {0}, {0}}, dK[3] = {{0}, {0}, {0}};
    const v4d one = {1, 1, 1, 1}, mone = {-1, -1, -1, -1};
#pragma GCC unroll 12
    for (int c = 0; c < 8; c++)
#pragma GCC unroll 12
      for (int a = 0; a < 3; a++) {
        di[a] += (c & 1 ? one : mone) * A[c][a];
        dJ[a] += ((c >> 1) & 1 ? one : mone) * A[c][a];
        dK[a] += (c >> 2 ? one : mone) * A[c][a];
      }
    cg->J = (di[1] * dJ[2] - di[2] * dJ[1]) * dK[0] + (di[2] * dJ[0] - di[0] * dJ[2]) * dK[1] +
            (di[0] * dJ[1] - di[1] * dJ[0]) * dK[2];
  }
  v4d E[12][3], L2[12], l2max = {0, 0, 0, 0}, sum[3] = {{0}, {0}, {0}};
#pragma GCC unroll 12
  for (int e = 0; e < 12; e++) {
    const int lo = edgeLo[e], hi = lo | 1 << (e >> 2);
    E[e][0] = P[hi][0] - P[lo][0];
    E[e][1] = P[hi][1] - P[lo][1];
    E[e][2] = P[hi][2] - P[lo][2];
    L2[e] = E[e][0] * E[e][0] + E[e][1] * E[e][1] + E[e][2] * E[e][2];
    sum[e >> 2] += L2[e];
    l2max = sel4(L2[e] > l2max, L2[e], l2max);
  }
  const v4d tc = {PV_CQ_COLLAPSE_TOL * PV_CQ_COLLAPSE_TOL, PV_CQ_COLLAPSE_TOL * PV_CQ_COLLAPSE_TOL,
                  PV_CQ_COLLAPSE_TOL * PV_CQ_COLLAPSE_TOL, PV_CQ_COLLAPSE_TOL * PV_CQ_COLLAPSE_TOL};
  const v4d tol2 = tc * l2max, huge = {HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL};
  v4d l2min = huge;
  v4l ok[12], collapsed = {0, 0, 0, 0};
#pragma GCC unroll 12
  for (int e = 0; e < 12; e++) {
    ok[e] = L2[e] > tol2;
    collapsed |= ~ok[e];
    l2min = sel4(ok[e] & (L2[e] < l2min), L2[e], l2min);
  }
  cg->collapsed = collapsed;
  cg->aspect2 = sel4(l2min < huge, l2max / l2min, huge);
  v4d jmin = huge, jmax = -huge;
#pragma GCC unroll 12
  for (int c = 0; c < 8; c++) {
    const int a = cornerEdge[c][0], b = cornerEdge[c][1], e = cornerEdge[c][2];
    const v4d J = det4(E[a], E[b], E[e]);
    const v4l use = ok[a] & ok[b] & ok[e];
    jmin = sel4(use & (J < jmin), J, jmin);
    jmax = sel4(use & (J > jmax), J, jmax);
  }
  cg->detMin = jmin;
  cg->detMax = jmax;
  static const int ring[7] = {1, 3, 2, 6, 4, 5, 1};
  v4d cr[3] = {{0}, {0}, {0}};
#pragma GCC unroll 12
  for (int q = 0; q < 6; q++) {
    const v4d *a = P[ring[q]], *b = P[ring[q + 1]];
    cr[0] += a[1] * b[2] - a[2] * b[1];
    cr[1] += a[2] * b[0] - a[0] * b[2];
    cr[2] += a[0] * b[1] - a[1] * b[0];
  }
  const v4d six = {6, 6, 6, 6}, s64 = {64, 64, 64, 64};
  cg->V = (cr[0] * P[7][0] + cr[1] * P[7][1] + cr[2] * P[7][2]) / six;
  cg->scale2 = sum[0] * sum[1] * sum[2] / s64;
  /* the warp of faces 0, 2, 4; with the face model, only of a face that
     some lane's planarity test (faceUnsure4) does not clear of it */
  v4l w = {0, 0, 0, 0};
  if (tolm2 >= 0) {
    const v4d t = {tolm2, tolm2, tolm2, tolm2};
#pragma GCC unroll 12
    for (int f = 0; f < 3; f++) {
      v4l warpable;
      cg->unsure[f] = faceUnsure4(A, 2 * f, t, &warpable);
      if (warpable[0] | warpable[1] | warpable[2] | warpable[3]) w -= faceWarped4(P, 2 * f);
    }
  } else
    w = -(faceWarped4(P, 0) + faceWarped4(P, 2) + faceWarped4(P, 4));
#pragma GCC unroll 12
  for (int l = 0; l < 4; l++) cg->warped[l] = (int)w[l];
}

/* The lanes' plain cells (plain[l] 1 or -1): cellFlags' tests on the same
   numbers find no volume of zero, no collapsed edge and no edge ratio past
   PV_CQ_ASPECT, and every corner's Jacobian and the volume of one sign,
   positive (1: cellFlags(+1) is 0 and cellFlags(-1) PV_CQ_FOLDED) or
   negative (-1: the other way about); 0 for any other cell, which
   cellFlags classes. */
static void plainCells4(const cellGeom4 *c4, int plain[4]) {
  for (int l = 0; l < 4; l++) {
    const double V = c4->V[l], a2 = c4->aspect2[l];
    const int zero = !(V * V > PV_CQ_VOLUME_TOL * PV_CQ_VOLUME_TOL * c4->scale2[l]);
    const int odd = zero || c4->collapsed[l] || (a2 > PV_CQ_ASPECT * PV_CQ_ASPECT && a2 < HUGE_VAL) ||
                    PV_CQ_FOLD_SJ != 0.0;
    plain[l] = odd ? 0 : c4->detMin[l] > 0 && V > 0 ? 1 : c4->detMax[l] < 0 && V < 0 ? -1 : 0;
  }
}

/* pvFaceSurelyPlanar of face f of the cell whose first point is p0, one
   cell (the rows' last cells, the grid's + faces). */
static int faceSure(const pvGrid *g, size_t p0, int f, double tolm2) {
  const size_t sj = (size_t)g->ni, sk = sj * (size_t)g->nj;
  double C[4][3];
  for (int q = 0; q < 4; q++) {
    const float *P = g->xyz + 3 * (p0 + pvCornerOffset(pvFaceCorner[f][q], sj, sk));
    C[q][0] = P[0];
    C[q][1] = P[1];
    C[q][2] = P[2];
  }
  return pvFaceSurelyPlanar(C[0], C[1], C[2], C[3], tolm2);
}

/* The neighbour of cell (i,j,k) across face f is outside the grid or
   blanked. */
CQ_INLINE int faceOwned(const pvGrid *g, const uint8_t *blank, int i, int j, int k, int f) {
  if (!(f & 1)) return 1;
  const int d = f >> 1,
            at = d == 0   ? i
                 : d == 1 ? j
                          : k,
            last = (d == 0   ? g->ni
                    : d == 1 ? g->nj
                             : g->nk) -
                   2;
  if (at >= last) return 1;
  if (!blank) return 0;
  return blank[PV_CIDX(g, i + (d == 0), j + (d == 1), k + (d == 2))];
}

/* ------------------------------------------------------------ the pass */

/* A chunk's partial counts: for each handedness h (0: +1, 1: -1) the
   folded and bad cells and the first bad one. */
typedef struct {
  long cells, blanked, faces, warped, stretched, collapsed, degenerate, pos, neg;
  long folded[2], bad[2];
  size_t first[2];
  long tri[3]; /* the face model's faces made triangles, per family */
} qPart;

typedef struct {
  const pvGrid *g;
  const uint8_t *blank;
  qPart *part;
  int hand;        /* the metric pass: the handedness found */
  pvCellMetric *m; /* the metric pass: one per cell */
  pvFaceModel *fm; /* the face model made in the same pass, or NULL */
  double tolm2;    /* its pvFaceSurelyTol2 */
} qJob;

static void countLayers(void *ctx, size_t lo, size_t hi, size_t ch) {
  const qJob *Q = ctx;
  const pvGrid *g = Q->g;
  qPart P;
  memset(&P, 0, sizeof P);
  P.first[0] = P.first[1] = (size_t)-1;
  const int ci = g->ni - 1;
  pvFaceModel *fm = Q->fm;
  const double tolm2 = fm ? Q->tolm2 : -1;
  cellGeom4 c4;
  int plain[4] = {0, 0, 0, 0};
  for (int k = (int)lo; k < (int)hi; k++)
    for (int j = 0; j < g->nj - 1; j++)
      for (int i = 0; i < ci; i++) {
        const size_t cell = PV_CIDX(g, i, j, k);
        /* four cells at once where four are left in the row (lane l of
           c4 is cell i0 + l); the last few one by one: the same numbers */
        const int l = i & 3, lanes = (i & ~3) + 4 <= ci;
        if (lanes && l == 0) {
          cellGeom4At(g, i, j, k, tolm2, &c4);
          plainCells4(&c4, plain);
          /* four plain cells inside the grid, not blanked, with no face
             for the face model to decide: the counts of the cell-by-cell
             code below, four at once (a plain cell of hand +1 is folded,
             and so bad, in hand -1 only, and the other way about; it has
             no degenerate, collapsed or stretched class; it owns its
             -i, -j, -k faces only) */
          if (!Q->blank && i + 3 < ci - 1 && j < g->nj - 2 && k < g->nk - 2 && plain[0] && plain[1] &&
              plain[2] && plain[3] &&
              (!fm || !(((c4.unsure[0] | c4.unsure[1]) | c4.unsure[2])[0] |
                        ((c4.unsure[0] | c4.unsure[1]) | c4.unsure[2])[1] |
                        ((c4.unsure[0] | c4.unsure[1]) | c4.unsure[2])[2] |
                        ((c4.unsure[0] | c4.unsure[1]) | c4.unsure[2])[3]))) {
            for (int q = 0; q < 4; q++) {
              const double J = c4.J[q];
              P.pos += J > 0;
              P.neg += J < 0;
              const int h = plain[q] > 0; /* the hand it is folded in: 1 (-1) or 0 (+1) */
              P.folded[h]++;
              if (P.bad[h]++ == 0) P.first[h] = cell + (size_t)q;
              P.warped += c4.warped[q];
            }
            P.cells += 4;
            P.faces += 12;
            i += 3;
            continue;
          }
        }
        if (fm) {
          /* the face model (facemodel.c's modelLayers): faces 0, 2, 4 of
             every cell, blanked or not, and 1, 3, 5 on the grid's last
             column, row and layer; a face not surely planar decided */
          const int edge = i == ci - 1 || j == g->nj - 2 || k == g->nk - 2;
          if (!lanes || edge || c4.unsure[0][l] | c4.unsure[1][l] | c4.unsure[2][l]) {
            const size_t p0 = PV_PIDX(g, i, j, k);
            const int last[6] = {1, i == ci - 1, 1, j == g->nj - 2, 1, k == g->nk - 2};
            for (int f = 0; f < 6; f++) {
              if (!last[f]) continue;
              const int unsure = lanes && !(f & 1) ? c4.unsure[f >> 1][l] != 0 : !faceSure(g, p0, f, tolm2);
              if (!unsure) continue;
              size_t idx[6];
              cellFaceIdx((size_t)g->ni, (size_t)g->nj, i, j, k, idx);
              P.tri[f >> 1] += pvFaceModelDecide(fm, g, p0, f, idx[f]);
            }
          }
        }
        cellGeom cg;
        double J;
        if (lanes) {
          J = c4.J[l];
          cg.V = c4.V[l];
          cg.scale2 = c4.scale2[l];
          cg.aspect2 = c4.aspect2[l];
          cg.detMin = c4.detMin[l];
          cg.detMax = c4.detMax[l];
          cg.collapsed = c4.collapsed[l] != 0;
          if (PV_CQ_FOLD_SJ != 0.0) cellGeomAt(g, i, j, k, &cg); /* cellSJ reads the corners */
        } else {
          J = centreJacobian(g, i, j, k);
          cellGeomAt(g, i, j, k, &cg);
        }
        /* the handedness: every cell's, blanked or not, as pvGridHand */
        P.pos += J > 0;
        P.neg += J < 0;
        if (Q->blank && Q->blank[cell]) {
          P.blanked++;
          continue;
        }
        P.cells++;
        const int pl = lanes ? plain[l] : 0;
        const int fp = pl > 0   ? 0
                       : pl < 0 ? PV_CQ_FOLDED
                                : cellFlags(&cg, 1),
                  fn = pl > 0   ? PV_CQ_FOLDED
                       : pl < 0 ? 0
                                : cellFlags(&cg, -1);
        if (fp & PV_CQ_DEGENERATE) P.degenerate++;
        if (fp & PV_CQ_COLLAPSED) P.collapsed++;
        if (fp & PV_CQ_STRETCHED) P.stretched++;
        for (int h = 0; h < 2; h++) {
          const int f = h ? fn : fp;
          if (f & PV_CQ_FOLDED) P.folded[h]++;
          if (f & PV_CQ_BAD && P.bad[h]++ == 0) P.first[h] = cell;
        }
        /* the faces this cell owns: its -i, -j, -k faces, and a + face
           on the grid's boundary or a blanked neighbour's */
        P.faces += 3;
        P.warped += lanes ? c4.warped[l] : faceWarped(&cg, 0) + faceWarped(&cg, 2) + faceWarped(&cg, 4);
        /* (inside the grid with no blanking a cell owns no + face) */
        if (Q->blank || i == ci - 1 || j == g->nj - 2 || k == g->nk - 2)
          for (int f = 1; f < 6; f += 2)
            if (faceOwned(g, Q->blank, i, j, k, f)) {
              if (lanes) cellGeomAt(g, i, j, k, &cg); /* the corners, for this face */
              P.faces++;
              P.warped += faceWarped(&cg, f);
            }
      }
  Q->part[ch] = P;
}

static void metricLayers(void *ctx, size_t lo, size_t hi, size_t ch) {
  const qJob *Q = ctx;
  const pvGrid *g = Q->g;
  (void)ch;
  for (int k = (int)lo; k < (int)hi; k++)
    for (int j = 0; j < g->nj - 1; j++)
      for (int i = 0; i < g->ni - 1; i++) {
        const size_t cell = PV_CIDX(g, i, j, k);
        pvCellMetric *m = &Q->m[cell];
        if (Q->blank && Q->blank[cell]) {
          m->sj = m->vol = m->aspect = m->warp = NAN;
          m->flags = PV_CQ_BLANKED;
          continue;
        }
        cellGeom cg;
        cellGeomAt(g, i, j, k, &cg);
        m->sj = (float)cellSJ(&cg, Q->hand);
        m->vol = (float)(cg.scale2 > 0 ? Q->hand * cg.V / sqrt(cg.scale2) : (isfinite(cg.V) ? 0.0 : NAN));
        m->aspect = (float)(cg.aspect2 < HUGE_VAL ? sqrt(cg.aspect2) : HUGE_VAL);
        double w = 0;
        for (int f = 0; f < 6; f++) {
          const double fw = faceWarp2(&cg, f);
          if (fw > w) w = fw;
        }
        m->warp = (float)sqrt(w);
        m->flags = (uint8_t)cellFlags(&cg, Q->hand);
        if (w > PV_CQ_WARP * PV_CQ_WARP) m->flags |= PV_CQ_WARPED;
      }
}

/* The check (metrics into m where m is not NULL; the face model of tol
   into *model where model is not NULL). */
static int checkCells(const pvGrid *g, const uint8_t *blank, int block, pvCellQuality *q, pvCellMetric *m,
                      double tol, pvFaceModel **model) {
  const double t0 = pvClockWall();
  const size_t layers = g->nk > 1 ? (size_t)g->nk - 1 : 0;
  const size_t nc = pvParallelChunks(layers, 1);
  qJob Q = {g, blank, pvCalloc(nc ? nc : 1, sizeof(qPart), "grid check"), 1, m, NULL, pvFaceSurelyTol2(tol)};
  memset(q, 0, sizeof *q);
  q->first[0] = q->first[1] = q->first[2] = q->first[3] = -1;
  if (!Q.part) return PV_ERESOURCE;
  if (model) {
    int rc = pvFaceModelAlloc(g, tol, 1, &Q.fm);
    *model = NULL;
    if (rc) {
      free(Q.part);
      return rc;
    }
  }
  if (g->ni > 1 && g->nj > 1) pvParallelFor(layers, 1, countLayers, &Q);
  long pos = 0, neg = 0;
  for (size_t c = 0; c < nc; c++) {
    pos += Q.part[c].pos;
    neg += Q.part[c].neg;
  }
  /* the grid's handedness: that of most cells' Jacobian at the centre
     (pvGridHand's rule and numbers: the face model takes it from here) */
  const int h = neg > pos ? 1 : 0;
  q->hand = h ? -1 : 1;
  size_t first = (size_t)-1;
  for (size_t c = 0; c < nc; c++) {
    const qPart *P = &Q.part[c];
    q->cells += P->cells;
    q->blanked += P->blanked;
    q->faces += P->faces;
    q->warped += P->warped;
    q->stretched += P->stretched;
    q->collapsed += P->collapsed;
    q->degenerate += P->degenerate;
    q->folded += P->folded[h];
    if (P->bad[h] && first == (size_t)-1) first = P->first[h];
    q->bad += P->bad[h];
    if (Q.fm)
      for (int f = 0; f < 3; f++) Q.fm->triangles[f] += (size_t)P->tri[f];
  }
  free(Q.part);
  if (Q.fm) {
    Q.fm->hand = q->hand; /* pvFaceModelNewHand's: the hand found, no votes */
    *model = Q.fm;
  }
  if (q->bad) {
    int i, j, k;
    pvGridCellIJK(g, first, &i, &j, &k);
    q->first[0] = block;
    q->first[1] = i;
    q->first[2] = j;
    q->first[3] = k;
  }
  if (m && g->ni > 1 && g->nj > 1) {
    Q.hand = q->hand;
    pvParallelFor(layers, 1, metricLayers, &Q);
  }
  q->blocks = 1;
  q->check_s = pvClockWall() - t0;
  return PV_OK;
}

int pvCellQualityCheck(const pvGrid *g, const uint8_t *blank, int block, pvCellQuality *q, pvCellMetric *m) {
  return checkCells(g, blank, block, q, m, 0, NULL);
}

int pvCellQualityCheckModel(const pvGrid *g, const uint8_t *blank, int block, double tol, pvCellQuality *q,
                            pvFaceModel **model) {
  return checkCells(g, blank, block, q, NULL, tol, model);
}

void pvCellQualityMerge(pvCellQuality *into, const pvCellQuality *from) {
  if (!into->blocks) {
    *into = *from;
    return;
  }
  if (!into->bad && from->bad) memcpy(into->first, from->first, sizeof into->first);
  into->cells += from->cells;
  into->blanked += from->blanked;
  into->faces += from->faces;
  into->warped += from->warped;
  into->stretched += from->stretched;
  into->collapsed += from->collapsed;
  into->degenerate += from->degenerate;
  into->folded += from->folded;
  into->bad += from->bad;
  into->blocks += from->blocks;
  into->check_s += from->check_s;
}

const char *pvCellQualityJSON(const pvCellQuality *q, char *buf, size_t n) {
  int o =
      snprintf(buf, n,
               "  \"cells_checked\": %ld,\n  \"cells_blanked\": %ld,\n  \"bad_cells\": %ld,\n"
               "  \"folded_cells\": %ld,\n  \"degenerate_cells\": %ld,\n  \"collapsed_edge_cells\": %ld,\n"
               "  \"stretched_cells\": %ld,\n  \"faces_checked\": %ld,\n  \"warped_faces\": %ld,\n"
               "  \"first_bad_cell\": ",
               q->cells, q->blanked, q->bad, q->folded, q->degenerate, q->collapsed, q->stretched, q->faces,
               q->warped);
  if (o < 0 || (size_t)o >= n) return buf;
  if (q->bad)
    o += snprintf(buf + o, n - (size_t)o, "{\"block\": %d, \"i\": %d, \"j\": %d, \"k\": %d}", q->first[0],
                  q->first[1], q->first[2], q->first[3]);
  else
    o += snprintf(buf + o, n - (size_t)o, "null");
  if (o >= 0 && (size_t)o < n) snprintf(buf + o, n - (size_t)o, ",\n  \"setup_check_s\": %.6f", q->check_s);
  return buf;
}

void pvCellQualityWarn(const pvCellQuality *q, const char *what) {
  if (!q->bad) return;
  pvWarn("%s: %ld of %ld cells are bad (%ld folded, %ld degenerate), the first block %d cell (%d,%d,%d): the "
         "walk cannot vouch for a ray through them (counted as lost; pvolvis check lists them)",
         what, q->bad, q->cells, q->folded, q->degenerate, q->first[0], q->first[1], q->first[2],
         q->first[3]);
}

/* --------------------------------------------------------- the bad list */

/* Cell (i,j,k)'s corners onto bc's list. */
static int listCell(pvBadCells *bc, const pvGrid *g, int i, int j, int k) {
  if (bc->n >= PV_CQ_LIST_MAX) return PV_OK;
  if (bc->n == bc->cap) {
    const long cap = bc->cap ? 2 * bc->cap : 64;
    void *nc = realloc(bc->corner, (size_t)cap * sizeof *bc->corner);
    if (!nc) return pvErrSet(PV_ERESOURCE, "out of memory for the list of bad cells");
    bc->corner = nc;
    bc->cap = cap;
  }
  for (int c = 0; c < 8; c++) {
    const float *p = g->xyz + 3 * PV_PIDX(g, i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2));
    for (int a = 0; a < 3; a++) bc->corner[bc->n][c][a] = p[a];
  }
  bc->n++;
  return PV_OK;
}

int pvBadCellsAdd(pvBadCells *bc, const pvGrid *g, const uint8_t *blank, int hand) {
  const int ci = g->ni - 1, cj = g->nj - 1, ck = g->nk - 1, R = PV_CQ_HALO;
  uint8_t *mark = pvCalloc(pvGridCells(g) ? pvGridCells(g) : 1, 1, "the list of bad cells");
  int rc = PV_OK;
  if (!mark) return PV_ERESOURCE;
  /* the bad cells (mark 1), then the cells within R steps of one (2) */
  for (int k = 0; k < ck; k++)
    for (int j = 0; j < cj; j++)
      for (int i = 0; i < ci; i++) {
        const size_t cell = PV_CIDX(g, i, j, k);
        if (blank && blank[cell]) continue;
        cellGeom cg;
        cellGeomAt(g, i, j, k, &cg);
        if (!(cellFlags(&cg, hand) & PV_CQ_BAD)) continue;
        mark[cell] = 1;
        bc->total++;
      }
  for (int k = 0; k < ck; k++)
    for (int j = 0; j < cj; j++)
      for (int i = 0; i < ci; i++) {
        if (mark[PV_CIDX(g, i, j, k)] != 1) continue;
        for (int c = k - R; c <= k + R; c++)
          for (int b = j - R; b <= j + R; b++)
            for (int a = i - R; a <= i + R; a++) {
              if (a < 0 || b < 0 || c < 0 || a >= ci || b >= cj || c >= ck) continue;
              const size_t n = PV_CIDX(g, a, b, c);
              if (!mark[n] && !(blank && blank[n])) mark[n] = 2;
            }
      }
  for (int k = 0; k < ck && !rc; k++)
    for (int j = 0; j < cj && !rc; j++)
      for (int i = 0; i < ci && !rc; i++) {
        const int m = mark[PV_CIDX(g, i, j, k)];
        if (!m) continue;
        bc->halo += m == 2;
        if (bc->n >= PV_CQ_LIST_MAX) bc->full = 1;
        rc = listCell(bc, g, i, j, k);
      }
  free(mark);
  return rc;
}

void pvBadCellsFree(pvBadCells *bc) {
  free(bc->corner);
  memset(bc, 0, sizeof *bc);
}

/* ------------------------------------------------- the rays that cross */

/* Cross product of (b - a) and (c - a) in 2-D. */
static inline double cross2(const double a[2], const double b[2], const double c[2]) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

static int cmpPt(const void *pa, const void *pb) {
  const double *a = pa, *b = pb;
  if (a[0] != b[0]) return a[0] < b[0] ? -1 : 1;
  return a[1] < b[1] ? -1 : a[1] > b[1];
}

/* The convex hull of n 2-D points (Andrew's monotone chain), counter-
   clockwise, into h (room for n + 1); returns its points. */
static int hull2(double (*pt)[2], int n, double (*h)[2]) {
  qsort(pt, (size_t)n, sizeof *pt, cmpPt);
  int m = 0;
  for (int q = 0; q < n; q++) {
    while (m >= 2 && cross2(h[m - 2], h[m - 1], pt[q]) <= 0) m--;
    memcpy(h[m++], pt[q], sizeof *h);
  }
  for (int q = n - 2, lo = m + 1; q >= 0; q--) {
    while (m >= lo && cross2(h[m - 2], h[m - 1], pt[q]) <= 0) m--;
    memcpy(h[m++], pt[q], sizeof *h);
  }
  return m > 1 ? m - 1 : m;
}

int pvBadRaysNew(const pvBadCells *bc, const pvCamera *cam, int rays, uint8_t **out) {
  const int W = cam->width, H = cam->height, n = pvRaysSide(rays) ? pvRaysSide(rays) : 1;
  uint8_t *mask = pvCalloc((size_t)W * H, 1, "rays through bad cells");
  *out = NULL;
  if (!mask) return PV_ERESOURCE;
  int all = bc->full; /* the list is not every bad cell */
  for (long c = 0; c < bc->n && !all; c++) {
    double pt[8][2], h[9][2], lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
    int front = 0, behind = 0;
    for (int v = 0; v < 8; v++) {
      double d;
      pvCameraProject(cam, bc->corner[c][v], &pt[v][0], &pt[v][1], &d);
      if (d > 0 && isfinite(pt[v][0]) && isfinite(pt[v][1]))
        front++;
      else if (d <= 0)
        behind++;
    }
    if (behind == 8) continue; /* wholly behind the eye: no ray meets it */
    if (front < 8) {
      /* the eye among its corners, or a corner not finite: every ray may */
      all = 1;
      break;
    }
    for (int v = 0; v < 8; v++)
      for (int a = 0; a < 2; a++) {
        if (pt[v][a] < lo[a]) lo[a] = pt[v][a];
        if (pt[v][a] > hi[a]) hi[a] = pt[v][a];
      }
    const int m = hull2(pt, 8, h);
    const double eps = 1e-9 * (1 + fabs(lo[0]) + fabs(hi[0]) + fabs(lo[1]) + fabs(hi[1]));
    int x0 = (int)floor(lo[0] - 1), x1 = (int)ceil(hi[0] + 1), y0 = (int)floor(lo[1] - 1),
        y1 = (int)ceil(hi[1] + 1);
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > W - 1) x1 = W - 1;
    if (y1 > H - 1) y1 = H - 1;
    for (int y = y0; y <= y1; y++)
      for (int x = x0; x <= x1; x++) {
        if (mask[(size_t)y * W + x]) continue;
        for (int s = 0; s < n * n; s++) {
          double p[2];
          pvSamplePoint(x, y, s, n, &p[0], &p[1]);
          if (p[0] < lo[0] - eps || p[0] > hi[0] + eps || p[1] < lo[1] - eps || p[1] > hi[1] + eps) continue;
          int in = 1;
          for (int e = 0; e < m && in; e++) {
            const double *a = h[e], *b = h[(e + 1) % m];
            const double len = fabs(b[0] - a[0]) + fabs(b[1] - a[1]);
            if (cross2(a, b, p) < -eps * len) in = 0;
          }
          if (in) {
            mask[(size_t)y * W + x] = 1;
            break;
          }
        }
      }
  }
  if (all) memset(mask, 1, (size_t)W * H);
  *out = mask;
  return PV_OK;
}
