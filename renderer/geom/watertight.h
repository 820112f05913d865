/*
** watertight.h -- the watertight face crossing test (inline, private to
** libpvolvis): the ray carried into ray space (Woop, Benthin and Wald 2013),
** grid points projected to 2-D floats, a face triangle holding the ray when
** the ray is on one side of its three edges, shared edges deciding alike
** for both faces.  The test, its slack and settling: docs/DESIGN.md,
** "renderer/geom/watertight.h".
*/
#ifndef WATERTIGHT_H
#define WATERTIGHT_H

#include <math.h>

#include "facetopo.h"
#include "pvolvis.h"

#define PV_WT_INLINE static inline __attribute__((always_inline))

/* A ray in ray space. */
typedef struct {
  double E[3];    /* origin */
  double Sx, Sy;  /* shear of the two minor axes */
  double Sz;      /* 1 / D[kz]: z in units of t */
  int kx, ky, kz; /* the axes, kz the ray's dominant one */
  int sgnz;       /* sign of D[kz]: +1 when ray space keeps orientation */
} pvWtRay;

PV_WT_INLINE void pvWtRaySet(pvWtRay *r, const double E[3], const double D[3]) {
  int kz = 0;
  if (fabs(D[1]) > fabs(D[kz])) kz = 1;
  if (fabs(D[2]) > fabs(D[kz])) kz = 2;
  r->kz = kz;
  r->kx = (kz + 1) % 3; /* a cyclic order keeps the orientation */
  r->ky = (kz + 2) % 3;
  r->Sx = D[r->kx] / D[kz];
  r->Sy = D[r->ky] / D[kz];
  r->Sz = 1.0 / D[kz];
  r->sgnz = D[kz] < 0 ? -1 : 1;
  r->E[0] = E[0];
  r->E[1] = E[1];
  r->E[2] = E[2];
}

/* s = a + b exactly as s + e (Knuth's two-sum). */
PV_WT_INLINE void pvWtTwoSum(double a, double b, double *s, double *e) {
  const double x = a + b, bv = x - a, av = x - bv;
  *s = x;
  *e = (a - av) + (b - bv);
}

/* The ray-space coordinate (p - e) - s (pz - ez) of a grid point (p, pz
   its coordinates on the minor and the dominant axis, e, ez the eye's, s
   the shear) exactly, rounded once to double: the six doubles it is the
   sum of (two two-sums, two products split by fma) summed as a
   nonoverlapping expansion (Shewchuk's grow-expansion), whose components
   are then added from the smallest up.  Zero exactly when the point is on
   the ray, and of the right sign when it is near it. */
static __attribute__((noinline, cold)) double pvWtCoordExact(float p, double e, double s, float pz,
                                                             double ez) {
  double ah, al, ch, cl;
  pvWtTwoSum((double)p, -e, &ah, &al);
  pvWtTwoSum((double)pz, -ez, &ch, &cl);
  const double ph = s * ch, pl = fma(s, ch, -ph), qh = s * cl, ql = fma(s, cl, -qh);
  const double term[6] = {al, -pl, -ql, -qh, -ph, ah};
  double h[7];
  int n = 0;
  for (int k = 0; k < 6; k++) {
    double q = term[k];
    int m = 0;
    for (int i = 0; i < n; i++) {
      double hh;
      pvWtTwoSum(q, h[i], &q, &hh);
      if (hh != 0) h[m++] = hh;
    }
    if (q != 0) h[m++] = q;
    n = m;
  }
  double x = 0;
  for (int i = 0; i < n; i++) x += h[i];
  return x;
}

/* 1 when the double ray-space coordinate x = a - sc (a = p - e, sc =
   s (pz - ez), pvWtProject's arithmetic) may be off by more than half
   a float's rounding, or of the wrong sign: |x| within 2^-26 of |a|.
   Its error is at most about 3 x 2^-53 of |a| + |x| (|sc| <= |a| + |x|),
   so elsewhere it is right to 3 x 2^-27 of itself.  Such a point is near
   the ray, where the edge signs of its triangles are decided by its
   coordinates' rounding; pvWtCoordExact gives them.  (Not finite inputs
   give a coordinate that is not finite either way.) */
PV_WT_INLINE int pvWtCoordNear(double x, double a) { return fabs(x) <= 0x1p-26 * fabs(a); }

/* One ray-space coordinate of P (pvWtProject's): the double arithmetic
   where it is within half a float's rounding, else pvWtCoordExact; and 0
   where that is within 2^-50 of |s (pz - ez)|, the rounding of the ray
   itself (its shear s = D[kx] / D[kz] is rounded to 2^-53 of itself, and
   D was rounded when it was made): the point is on the ray as given, its
   side of it no more than that rounding.  Every face and cell through the
   point see the same 0 (it is the point's, not the triangle's), and
   pvWtSide settles the ties it makes by one rule, the ray moved by (eps,
   eps^2): a ray through grid points along a face diagonal goes on through
   the cells it runs in, as the exact ray would. */
PV_WT_INLINE double pvWtCoord(float p, double e, double s, float pz, double ez) {
  const double a = (double)p - e, sc = s * ((double)pz - ez), x = a - sc;
  if (!pvWtCoordNear(x, a)) return x;
  const double xe = pvWtCoordExact(p, e, s, pz, ez);
  return fabs(xe) <= 0x1p-50 * fabs(sc) ? 0.0 : xe;
}

/* Point P in ray space: (x, y) rounded to float (both NaN if either is
   not finite: such a point bounds no triangle), and its distance along
   the ray in units of t, *z.  A coordinate near zero is computed exactly
   (pvWtCoord): a grid point on the ray projects to exactly 0, so the edge
   functions through it are exact ties, settled by pvWtSide's rule (the
   ray moved by (eps, eps^2)), the same for every face and cell that share
   the point, instead of by the noise of its rounding. */
PV_WT_INLINE void pvWtProject(const pvWtRay *r, const float *P, float xy[2], double *z) {
  const double c = (double)P[r->kz] - r->E[r->kz];
  const float x = (float)pvWtCoord(P[r->kx], r->E[r->kx], r->Sx, P[r->kz], r->E[r->kz]);
  const float y = (float)pvWtCoord(P[r->ky], r->E[r->ky], r->Sy, P[r->kz], r->E[r->kz]);
  const int ok = isfinite(x) && isfinite(y);
  xy[0] = ok ? x : NAN;
  xy[1] = ok ? y : NAN;
  *z = c * r->Sz;
}

/* The crossing's t made consistent with the crossed triangle's range of
   z, [lo, hi]: a crossing lies between its vertices along the ray.  A t
   just outside (rounding at an edge or vertex, or a face plane that passes
   a little off its vertices) is moved to the range's end; a t further out
   than the range is wide, or NaN, comes from a plane the ray nearly lies in
   (its t is then meaningless) and is replaced by `here` (the walk's
   current t) brought into the range: the ray crosses where it is. */
PV_WT_INLINE double pvWtSettle(double t, double lo, double hi, double here) {
  if (t >= lo && t <= hi) return t;
  const double w = hi - lo;
  if (t < lo && lo - t <= w) return lo;
  if (t > hi && t - hi <= w) return hi;
  return here < lo ? lo : here > hi ? hi : here;
}

/* The side of the ray from the directed edge p -> q: +1 left, -1 right,
   0 only when p and q coincide in ray space (or are not finite). */
PV_WT_INLINE int pvWtSide(const float p[2], const float q[2]) {
  const double e = (double)p[0] * q[1] - (double)p[1] * q[0];
  if (e > 0) return 1;
  if (e < 0) return -1;
  if (e != e) return 0;
  if (p[1] != q[1]) return p[1] > q[1] ? 1 : -1;
  if (q[0] != p[0]) return q[0] > p[0] ? 1 : -1;
  return 0;
}

/* Which triangles of the face a b c d (ray-space points) hold the ray:
   bit 0 the triangle a b c, bit 1 a c d; sig[t] the orientation of each
   (+1: counter-clockwise in ray space). */
PV_WT_INLINE int pvWtFaceHits(const float *a, const float *b, const float *c, const float *d, int sig[2]) {
  const int sac = pvWtSide(a, c);
  int m = 0;
  if (!sac) return 0;
  const int sab = pvWtSide(a, b);
  if (sab == -sac && pvWtSide(b, c) == sab) {
    m |= 1;
    sig[0] = sab;
  }
  const int scd = pvWtSide(c, d);
  if (scd == sac && pvWtSide(d, a) == sac) {
    m |= 2;
    sig[1] = sac;
  }
  return m;
}

/* The sign of D . n for a face triangle of ray-space orientation sig, n
   its normal, oriented as the face's (c - a) x (d - b): +1 when the ray
   crosses it along the normal. */
PV_WT_INLINE int pvWtDirSign(const pvWtRay *r, int sig) { return r->sgnz * sig; }

/* 1 if triangle p q r (ray-space points) is within rounding of holding
   the ray edge-on: its ray-space area no larger than the change that
   moving each vertex by the float rounding of its coordinates (2^-24 of
   the largest, M) can make, 2^-19 M^2 bounding 2 x perimeter x 2^-24 M.
   Such a triangle lies in a plane the ray (nearly) lies in: which side of
   it the ray is on, and where it would cross, are rounding. */
PV_WT_INLINE int pvWtEdgeOn(const float *p, const float *q, const float *r) {
  const double det =
      ((double)q[0] - p[0]) * ((double)r[1] - p[1]) - ((double)q[1] - p[1]) * ((double)r[0] - p[0]);
  double M = fabs((double)p[0]);
  const double c[5] = {p[1], q[0], q[1], r[0], r[1]};
  for (int k = 0; k < 5; k++) M = fabs(c[k]) > M ? fabs(c[k]) : M;
  return fabs(det) <= 0x1p-19 * M * M;
}

/* The ray parameter on triangle t (0: a b c, 1: a c d) of the face, in
   double. */
PV_WT_INLINE double pvWtTriangleT(const double E[3], const double D[3], const float *a, const float *b,
                                  const float *c, const float *d, int t) {
  const float *p = t ? c : b, *q = t ? d : c;
  double u[3], v[3], w[3];
  for (int k = 0; k < 3; k++) {
    u[k] = (double)p[k] - a[k];
    v[k] = (double)q[k] - a[k];
    w[k] = (double)a[k] - E[k];
  }
  const double n0 = u[1] * v[2] - u[2] * v[1], n1 = u[2] * v[0] - u[0] * v[2], n2 = u[0] * v[1] - u[1] * v[0];
  return (n0 * w[0] + n1 * w[1] + n2 * w[2]) / (n0 * D[0] + n1 * D[1] + n2 * D[2]);
}

/* How far along the ray a crossing's t may be from the true crossing of
   the triangle p q r: for a face plane, the farthest of the triangle's
   vertices from the plane, measured along the ray (the plane passes within
   PV_FACE_PLANAR_TOL of its face's vertices, not through them); for the
   triangle itself, the rounding of its double t (2^-40 of the range).
   Two crossings through one vertex or edge are the same point when their
   t differ by less than the sum of their slacks. */
PV_WT_INLINE double pvWtSlack(int triangles, const pvPlane *P, const double D[3], const float *p,
                              const float *q, const float *r, double lo, double hi) {
  const double rnd = 0x1p-40 * (fabs(lo) + fabs(hi));
  if (triangles) return rnd;
  const double nd = fabs((double)P->n[0] * D[0] + (double)P->n[1] * D[1] + (double)P->n[2] * D[2]);
  const float *v[3] = {p, q, r};
  double dev = 0;
  for (int k = 0; k < 3; k++)
    dev = fmax(
        dev, fabs((double)P->n[0] * v[k][0] + (double)P->n[1] * v[k][1] + (double)P->n[2] * v[k][2] - P->d));
  const double s = dev / nd;
  return rnd + (s == s ? s : 0);
}

/* The ray parameter on a face plane (walk.c's arithmetic). */
PV_WT_INLINE double pvWtPlaneT(const pvPlane *P, const double E[3], const double D[3]) {
  const double nd = (double)P->n[0] * D[0] + (double)P->n[1] * D[1] + (double)P->n[2] * D[2];
  const double no = (double)P->n[0] * E[0] + (double)P->n[1] * E[1] + (double)P->n[2] * E[2];
  return (P->d - no) / nd;
}

/* The crossing's ray parameter under the face's model: its face plane, or
   triangle t of its two. */
PV_WT_INLINE double pvWtFaceT(int triangles, const pvPlane *P, const double E[3], const double D[3],
                              const float *a, const float *b, const float *c, const float *d, int t) {
  return triangles ? pvWtTriangleT(E, D, a, b, c, d, t) : pvWtPlaneT(P, E, D);
}

/* The exits a watertight walk took at one point (wtExit), each a cell's
   first point and face as p0 * 8 + face: none is taken twice at no
   advance in t, so a ray at a point where several cells meet (a vertex,
   or a collapsed layer's sheet) goes on through them instead of round
   them.  The point starts with the exit that reached it and holds every
   exit after it that advanced by no more than rounding
   (pvWtSamePoint): the crossings of one vertex by different cells'
   triangles differ in their last bits; t is the latest exit's. */
typedef struct {
  double t;
  int n;
  uint64_t key[PV_WT_STILL_MAX];
} pvWtStill;

/* 1 if an exit at t1 from a cell entered at t0 <= t1 stays at the point
   of t0: t1 beyond it by no more than the rounding of a triangle's t
   (pvWtSlack's 2^-40 of the magnitudes). */
PV_WT_INLINE int pvWtSamePoint(double t0, double t1) { return t1 <= t0 + 0x1p-40 * (fabs(t0) + fabs(t1)); }

/* Note exit key (p0 * 8 + face) at t, from a cell entered at tPrev, in
   st: a new point where it advanced by more than rounding. */
PV_WT_INLINE void pvWtStillNote(pvWtStill *st, double tPrev, double t, uint64_t key) {
  if (!pvWtSamePoint(tPrev, t)) st->n = 0;
  st->t = t;
  if (st->n < PV_WT_STILL_MAX) st->key[st->n++] = key;
}

/* The last exit of a watertight walk, for the slack of the next cell's
   crossings (pvWtSlack): face (-1: none, as after an entry) of the cell
   whose first point is p0, its face model tri, plane index in its family,
   which of its triangles (0: a b c, 1: a c d) and that triangle's extent
   [lo, hi] along the ray; returned: 1 when that exit went back through
   its cell's entry face at no advance in t (wtExit's return); still: the
   walk's exits at no advance (NULL: none kept). */
typedef struct {
  int face, tri, which;
  size_t p0, plane;
  double lo, hi;
  int returned;
  pvWtStill *still;
  int block;        /* a multi-block scene: the block of that cell */
  int kOff, kCells; /* a data-parallel slab (kCells > 0): the whole grid's k of sc's grid's layer 0 and
                       its cell layers (the grid's boundary), as pvWalkModesSlab's walker keeps them */
} pvWtLast;

/* The watertight exit (walkmodes.c's rule) from cell (i,j,k) of sc's grid
   (blk >= 0: of block blk of sc's multi-block scene, whose linked faces
   are not its boundary; -1: one grid) entered through face fe at tPrev by
   the ray E + t D (wr: in ray space) in a cell of handedness hand, after
   the exit *last (updated to this one; its face in block last->block,
   which may be another than blk after a hand-over): the face (-1: none)
   and its t, *tOut.  For walks that keep the ray their own way (the SIMD
   engine, simdwalk.c). */
int pvWtExitCell(const pvContext *sc, int blk, const pvWtRay *wr, const double E[3], const double D[3],
                 int hand, int i, int j, int k, int fe, double tPrev, pvWtLast *last, double *tOut);

#endif
