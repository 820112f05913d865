/*
** pvprivate.h -- inline pieces shared by libpvolvis's own files (not part of
** the public interface): the transfer-function lookup of the inner loop,
** and the pre-integrated segment's lookup and one-part integral (preint.c;
** the walk's common segment, in one piece, inline).
*/
#ifndef PVPRIVATE_H
#define PVPRIVATE_H

#include <math.h>

#include "pvgeom.h"
#include "pvolvis.h"
#include "pvwalk.h"

/* A covered ray's lost flag into *st: lost (the walk's own flag) or bad
   (it crosses a bad cell: the frame's pvBadRaysNew mask) makes it a ray
   the walk cannot vouch for, counted in pvStats.lostRays. */
static inline void pvStatsLost(pvStats *st, int lost, int bad) {
  st->walkLostRays += lost;
  st->raysThroughBadCells += bad;
  st->lostRays += lost || bad;
}

/* Segment lookup: the bin of v gives the segment holding the bin's start;
   a step or two finds v's.  Returns s with xs[s] <= v < xs[s+1], or the end
   point (and *out 0) outside the curve's range. */
static inline __attribute__((always_inline)) int pvTfLocate(const double *xs, int n, const uint8_t *bin,
                                                            double lo, double scale, double v, int *inside) {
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
static inline __attribute__((always_inline)) void pvTransferLookup(const pvTransfer *tf, double v,
                                                                   double rgb[3], double *sigma) {
  const int nm = tf->nm;
  int r;
  if (!(v > tf->mx[0]))
    r = 0;
  else if (v >= tf->mx[nm - 1])
    r = nm;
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

/* Face plane P as the SIMD engines' frames keep it, relative to the eye e:
   its normal and d - n.e (n.e in double: walk.c's numbers, the ray's t on
   it (d - n.e) / n.d). */
static inline __attribute__((always_inline)) void pvPlaneEyeRow(const pvPlane *P, const double e[3],
                                                                double o[4]) {
  const double no = (double)P->n[0] * e[0] + (double)P->n[1] * e[1] + (double)P->n[2] * e[2];
  o[0] = P->n[0];
  o[1] = P->n[1];
  o[2] = P->n[2];
  o[3] = P->d - no;
}

/* The grid's points as the SIMD engines' frames keep them: per point x y z
   relative to o (in double, rounded to float once; o = 0: the points
   themselves) and the field's value; NULL if out of memory (said). */
static inline float *pvPointRows(const pvContext *sc, const double o[3], const char *what) {
  const pvGrid *g = sc->data->grid;
  const size_t np = pvGridPoints(g);
  float *r = pvMalloc(4 * (np ? np : 1), sizeof(float), what);
  if (r)
    for (size_t q = 0; q < np; q++) {
      for (int a = 0; a < 3; a++) r[4 * q + a] = (float)((double)g->xyz[3 * q + a] - o[a]);
      r[4 * q + 3] = sc->data->field->v[q];
    }
  return r;
}

/* The outputs of a lane engine's scanline context, as PV_LANE_LINE sets
   them: pixel x at row + 4 (x - x0), the statistics, pixel x's result at
   rays[x - x0] (or NULL), its crossings at rec + (x - x0) cap (or NULL)
   and their counts in nrec; side: the lanes walk side x side rays a
   pixel (pvLaneSide). */
#define PV_LANE_OUT                                                                                          \
  float *row;                                                                                                \
  pvStats *st;                                                                                               \
  pvWalkResult *rays;                                                                                        \
  pvCrossing *rec;                                                                                           \
  long cap, *nrec;                                                                                           \
  int side

/* The side of the n x n rays a lane engine walks a pixel (lanedrive.h):
   the mode's rays per pixel (pvRaysSide), one (the centre's) where the
   crossings are recorded (rec not NULL), as pvWalkPixelRecord walks. */
static inline int pvLaneSide(const pvContext *sc, const void *rec) {
  return sc->mode.rays > 1 && !rec ? pvRaysSide(sc->mode.rays) : 1;
}

/* Pixel (x, y)'s ray s of n x n: through its sample point (pvSamplePoint;
   n 1: the pixel's centre), as pvWalkModesPixel takes it. */
static inline void pvLaneRay(const pvContext *sc, int x, int y, int s, int n, double dir[3]) {
  if (n <= 1) {
    pvCameraRay(sc->frame.cam, x + 0.5, y + 0.5, dir);
    return;
  }
  double px, py;
  pvSamplePoint(x, y, s, n, &px, &py);
  pvCameraRay(sc->frame.cam, px, py, dir);
}

/* The paper's walk's arithmetic (intersect = plane, sampling = face) at
   any rays per pixel: the mode the SIMD engines' paper lanes walk
   (lanepaper.h; pvContextFaithful is the one-ray case, walk.c's). */
static inline int pvModePaper(const pvContext *sc) {
  return sc->mode.intersect == PV_ISECT_PLANE && sc->mode.sampling == PV_SAMPLE_FACE;
}

/* A pixel's several rays averaged (pvWalkModesPixel's and the lanes'
   rule, in one place): ray r added to the pixel's sum *p (zeroed first),
   in the rays' order s = 0, 1, ...; then the sum of n rays made their
   mean (colour and opacity; walls, tests and entries stay sums; covered,
   lost and stuck are 1 if any ray's is). */
static inline void pvRayAdd(pvWalkResult *p, const pvWalkResult *r) {
  for (int a = 0; a < 3; a++) p->rgb[a] += r->rgb[a];
  p->alpha += r->alpha;
  p->walls += r->walls;
  p->tests += r->tests;
  p->entries += r->entries;
  p->covered |= r->covered;
  p->lost |= r->lost;
  p->stuck |= r->stuck;
}
static inline void pvRaysMean(pvWalkResult *p, int n) {
  if (n <= 1) return;
  const double inv = 1.0 / n;
  for (int a = 0; a < 3; a++) p->rgb[a] *= inv;
  p->alpha *= inv;
}

/* What every SIMD engine's scanline context (lanecore.h's LC_CTX) takes
   from the scene and the call: the eye, the weighting, pixels [x0, x1) of
   scanline y, the grid's cell counts, the step bound (within the lanes'
   integers), the row, statistics, per-ray results and the crossing record
   (cap a pixel). */
#define PV_LANE_LINE(C, sc, Y, X0, X1, ROW, ST, RAYS, REC, CAP, NREC)                                        \
  do {                                                                                                       \
    const pvGrid *g_ = (sc)->data->grid;                                                                     \
    for (int a_ = 0; a_ < 3; a_++) (C).e[a_] = (sc)->frame.cam->eye[a_];                                     \
    (C).invUnit = 1.0 / (sc)->mode.unit;                                                                     \
    (C).equal = (sc)->mode.weighting == PV_WEIGHT_EQUAL;                                                     \
    (C).y = (Y), (C).x0 = (X0), (C).x1 = (X1);                                                               \
    (C).ci = g_->ni - 1, (C).cj = g_->nj - 1, (C).ck = g_->nk - 1;                                           \
    (C).stepBound = sizeof(C).stepBound < sizeof(long) && (sc)->stepBound > INT32_MAX - 1 ? INT32_MAX - 1    \
                                                                                          : (sc)->stepBound; \
    (C).row = (ROW), (C).st = (ST), (C).rays = (RAYS);                                                       \
    (C).rec = (REC), (C).cap = (REC) ? (CAP) : 0, (C).nrec = (REC) ? (NREC) : NULL;                          \
    (C).side = pvLaneSide(sc, REC);                                                                          \
  } while (0)

/* Pixel (x, y) of a lane engine by its span function SPAN(sc, fr, y, x0,
   x1, row, st, rays, rec, cap, nrec) (pixels [x0, x1) of scanline y: the
   same bits as in its scanline), its crossings recorded: at most cap in
   rec, their number in *nrec (NREC may be NULL). */
#define PV_LANE_PIXEL(SPAN, sc, fr, X, Y, RAY, REC, CAP, NREC)                                               \
  do {                                                                                                       \
    float px_[4];                                                                                            \
    pvStats st_;                                                                                             \
    long n_ = 0;                                                                                             \
    memset(&st_, 0, sizeof st_);                                                                             \
    SPAN(sc, fr, Y, X, (X) + 1, px_, &st_, RAY, REC, (REC) ? (CAP) : 0, &n_);                                \
    if (NREC) *(NREC) = (REC) ? n_ : 0;                                                                      \
  } while (0)

/* The float engines' 32-bit lanes (lanecore.h, LC_IT int32_t) read from
   the scene: the grid's points and values, the blanked cells, the image's
   width, the plane families' sizes and the family steps dJ dK; dTab[q][f],
   lanedrive.h's cross: the change across face f (entries 6, 7: none) of the
   cell index (q 0) and, times S (LC_ISCALE), of the first point (1) and
   each plane family's base (2-4); offs32[c][f]: vertex c of face f at p0 +
   offs32[c][f] (times S; 6, 7: face 0's). */
#define PV_LANE_GRID32(C, sc, S)                                                                             \
  do {                                                                                                       \
    const pvGrid *G_ = (sc)->data->grid;                                                                     \
    (C).sc = (sc), (C).xyz = G_->xyz, (C).fv = (sc)->data->field->v, (C).blank = (sc)->data->cellBlank;      \
    (C).width = (sc)->frame.cam->width;                                                                      \
    (C).fni = (int32_t)(sc)->data->planes->ni, (C).fnj = (int32_t)(sc)->data->planes->nj;                    \
    (C).dJ = (C).fni - 1, (C).dK = ((C).fni - 1) * ((C).fnj - 1);                                            \
    ptrdiff_t c_[3], p_[3], d_[3][3];                                                                        \
    pvAxisDeltas(G_->ni, G_->nj, (C).fni, (C).fnj, c_, p_, d_);                                              \
    for (int f_ = 0; f_ < 8; f_++) {                                                                         \
      const int a_ = f_ > 5 ? 0 : f_ >> 1, s_ = f_ > 5 ? 0 : f_ & 1 ? 1 : -1;                                \
      const ptrdiff_t q_[5] = {c_[a_], p_[a_], d_[a_][0], d_[a_][1], d_[a_][2]};                             \
      for (int k_ = 0; k_ < 5; k_++) (C).dTab[k_][f_] = (int32_t)(s_ * (k_ ? (S) : 1) * q_[k_]);             \
    }                                                                                                        \
    for (int f_ = 0; f_ < 6; f_++) {                                                                         \
      size_t o_[4];                                                                                          \
      faceOffsets(f_, (size_t)G_->ni, (size_t)G_->ni * G_->nj, o_);                                          \
      for (int c2_ = 0; c2_ < 4; c2_++) (C).offs32[c2_][f_] = (int32_t)((S)*o_[c2_]);                        \
    }                                                                                                        \
    for (int c2_ = 0; c2_ < 4; c2_++) (C).offs32[c2_][6] = (C).offs32[c2_][7] = (C).offs32[c2_][0];          \
  } while (0)

/* One pixel's walk result into its place in a row (4 floats) and st's
   counters: the pixel as pvRender stores it (render.c, segments.c); bad:
   its ray crosses a bad cell (the frame's pvBadRaysNew mask). */
static inline __attribute__((always_inline)) void pvPixelOut(const pvWalkResult *ray, float *px, pvStats *st,
                                                             int bad) {
  px[0] = (float)ray->rgb[0];
  px[1] = (float)ray->rgb[1];
  px[2] = (float)ray->rgb[2];
  px[3] = (float)ray->alpha;
  st->pixelsTotal++;
  if (ray->covered) {
    st->pixelsCovered++;
    st->walls += ray->walls;
    st->planeTests += ray->tests;
    pvStatsLost(st, ray->lost, bad);
    st->stuckRays += ray->stuck;
  }
}

/* ------------------------------------------- pre-integrated segments */

/* The number of points at or below v (0 .. n). */
static inline __attribute__((always_inline)) int pvPreintLocate(const pvPreint *pi, double v) {
  const int n = pi->n;
  if (!(v >= pi->x[0])) return 0;
  if (v >= pi->x[n - 1]) return n;
  int b = (int)((v - pi->lo) * pi->scale);
  if (b > PV_TF_BINS - 1) b = PV_TF_BINS - 1;
  const int e = pi->bin[b];
  int c = e & ~PV_PREINT_BIN_MANY;
  if (!(e & PV_PREINT_BIN_MANY)) /* at most one point in the bin: one step either way, no branch */
    return c + (pi->x[c] <= v) - (c > 0 && pi->x[c - 1] > v);
  while (c < n && pi->x[c] <= v) c++; /* points inside the bin (a spike) */
  while (c > 0 && pi->x[c - 1] > v) c--;
  return c;
}

/* A segment end at v (pvPreintEndAt): the points at or below it, colour
   and extinction there. */
static inline __attribute__((always_inline)) void pvPreintEndSet(const pvPreint *pi, double v,
                                                                 pvPreintEnd *e) {
  const int n = pi->n;
  e->v = v;
  if (n < 1) {
    e->c = 0;
    e->rgb[0] = e->rgb[1] = e->rgb[2] = e->sig = 0;
    return;
  }
  const int c = e->c = pvPreintLocate(pi, v);
  if (c <= 0 || c >= n) {
    const int q = c <= 0 ? 0 : n - 1;
    e->rgb[0] = pi->rgb[q][0];
    e->rgb[1] = pi->rgb[q][1];
    e->rgb[2] = pi->rgb[q][2];
    e->sig = pi->sig[q];
    return;
  }
  const double dv = v - pi->x[c - 1];
  for (int a = 0; a < 3; a++) e->rgb[a] = pi->rgb[c - 1][a] + dv * pi->rgbSlope[c - 1][a];
  e->sig = pi->sig[c - 1] + dv * pi->sigSlope[c - 1];
}

/* K(A, B) = int_0^1 x p'(x) exp(-p(x)) dx, p = Ax + Bx^2, for a part of
   depth d = A + B <= PV_PREINT_PIECE_DEPTH: the series
   K = sum over m >= 1, j = 0..m of k(m,j) A^(m-j) B^j,
   k(m,j) = (-1)^(m+1) C(m,j) (m+j) / ((m+j+1) m!) (exp(-p) expanded: the
   terms of order m integrate x p' p^(m-1)), to order 6, as rows in A of
   polynomials in B.  Its remainder is below d^7 / 7!, 1.3e-10 at d = 1/8
   (times the part's colour change). */
#define PV_PREINT_K_BODY(T, A, B)                                                                            \
  const T r0 =                                                                                               \
      B * (2.0 / 3 + B * (-2.0 / 5 + B * (1.0 / 7 + B * (-1.0 / 27 + B * (1.0 / 132 + B * (-1.0 / 780)))))); \
  const T r1 =                                                                                               \
      1.0 / 2 + B * (-3.0 / 4 + B * (5.0 / 12 + B * (-7.0 / 48 + B * (3.0 / 80 + B * (-11.0 / 1440)))));     \
  const T r2 = -1.0 / 3 + B * (2.0 / 5 + B * (-3.0 / 14 + B * (2.0 / 27 + B * (-5.0 / 264))));               \
  const T r3 = 1.0 / 8 + B * (-5.0 / 36 + B * (7.0 / 96 + B * (-1.0 / 40)));                                 \
  const T r4 = -1.0 / 30 + B * (1.0 / 28 + B * (-1.0 / 54));                                                 \
  const T r5 = 1.0 / 144 + B * (-7.0 / 960);                                                                 \
  const double r6 = -1.0 / 840;                                                                              \
  return r0 + A * (r1 + A * (r2 + A * (r3 + A * (r4 + A * (r5 + A * r6)))))
/* (the body is written once for any arithmetic type T, double or a GCC
   vector of doubles: the SIMD engines' lanes use it, lanewt.h and
   segments.c) */
static inline __attribute__((always_inline)) double pvPreintK(double A, double B) {
  PV_PREINT_K_BODY(double, A, B);
}

/* 1 - exp(-d) for 0 <= d <= PV_PREINT_PIECE_DEPTH (a little beyond by
   rounding): its series to order 10, nested (no difference of nearly equal
   numbers); the remainder is below d^11 / 11!, 3e-18 at d = 1/8. */
#define PV_PREINT_ALPHA_BODY(T, d)                                                                           \
  const T d2 = d * d, d4 = d2 * d2;                                                                          \
  const T p0 = 1 - d * (1.0 / 2), p1 = 1.0 / 6 - d * (1.0 / 24), p2 = 1.0 / 120 - d * (1.0 / 720);           \
  const T p3 = 1.0 / 5040 - d * (1.0 / 40320), p4 = 1.0 / 362880 - d * (1.0 / 3628800);                      \
  return d * ((p0 + d2 * p1) + d4 * ((p2 + d2 * p3) + d4 * p4))
static inline __attribute__((always_inline)) double pvPreintAlpha(double d) {
  PV_PREINT_ALPHA_BODY(double, d);
}

/* One part of a piece, colour ca -> cb and extinction sa -> sb linear over
   length hh: composited behind what the segment has (acc, *T, *D). */
static inline __attribute__((always_inline)) void pvPreintPart(const double ca[3], const double cb[3],
                                                               double sa, double sb, double hh, int dc,
                                                               double acc[3], double *T, double *D) {
  const double A = sa * hh, B = 0.5 * (sb - sa) * hh, dd = A + B;
  if (!(dd > 0)) return;
  const double alpha = pvPreintAlpha(dd), w = *T;
  if (dc) {
    const double K = pvPreintK(A, B);
    for (int a = 0; a < 3; a++) acc[a] += w * (ca[a] * alpha + (cb[a] - ca[a]) * K);
  } else
    for (int a = 0; a < 3; a++) acc[a] += w * ca[a] * alpha;
  *T = w - w * alpha;
  *D += dd;
}

/* The pre-integrated segment of length wt (opacity units) from the front
   end fe to be, composited behind what the ray has (rgb, *T, its optical
   depth *depth): in one part inline when no transfer point lies between
   its ends and it is shallow (pvPreintSegmentEnds' numbers, bit for bit),
   else by pvPreintSegmentEnds.  The one rule of the watertight walk
   (walkmodes.c) and the SIMD engine (simdwalk.c). */
static inline __attribute__((always_inline)) void pvPreintAdd(const pvPreint *pi, const pvPreintEnd *fe,
                                                              const pvPreintEnd *be, double wt,
                                                              double rgbAcc[3], double *T, double *depth) {
  double rgb[3] = {0, 0, 0}, a, d;
  if (!(wt > 0)) return;
  const double dp = 0.5 * (fe->sig + be->sig) * wt;
  if (fe->c == be->c && *depth < PV_PREINT_DEPTH_END && dp <= PV_PREINT_PIECE_DEPTH) {
    if (!(dp > 0)) return;
    const int dc = fe->rgb[0] != be->rgb[0] || fe->rgb[1] != be->rgb[1] || fe->rgb[2] != be->rgb[2];
    double Tp = 1;
    d = 0;
    pvPreintPart(fe->rgb, be->rgb, fe->sig, be->sig, wt, dc, rgb, &Tp, &d);
    a = 1 - Tp;
  } else
    pvPreintSegmentEnds(pi, fe, be, wt, PV_PREINT_DEPTH_END - *depth, rgb, &a, &d);
  if (!(d > 0)) return;
  const double Tw = *T;
  rgbAcc[0] += Tw * rgb[0];
  rgbAcc[1] += Tw * rgb[1];
  rgbAcc[2] += Tw * rgb[2];
  *T = Tw - Tw * a;
  *depth += d;
}

/* ------------------------------------------------------- walkmodes.c */

/* The trilinear samples of the segment [t0, t1] of the ray E + t D in cell
   (i,j,k) (of block blk of a multi-block scene; -1: of the one grid), from
   parametric coordinates p0 to p1, composited with float exp behind rgb,
   *T (walkmodes.c's segment, the watertight walk's; *lastValue: the last
   sample's value, unchanged if none).  For the SIMD engine. */
void pvWalkCellSegment(const pvContext *sc, int blk, const double E[3], const double D[3], int i, int j,
                       int k, double t0, double t1, const double p0[3], const double p1[3], double rgb[3],
                       double *T, float *lastValue);
/* ... composited as the plane-double and patch walks composite (libm's
   expm1 in double: walkmodes.c's compositeD) */
void pvWalkCellSegmentD(const pvContext *sc, int blk, const double E[3], const double D[3], int i, int j,
                        int k, double t0, double t1, const double p0[3], const double p1[3], double rgb[3],
                        double *T, float *lastValue);
/* One face crossing of value v and weight wt composited behind rgb, *T as
   the plane-double and patch walks composite (walkmodes.c's compositeD). */
void pvWalkAddD(const pvTransfer *tf, double rgb[3], double *T, double v, double wt);

/* ------------------------------------------------------- walkpatch.c */

/* The exact patch walk's entry (pvWalkPatchEntry's rule) of grid g for
   the ray of frame rf, the cell's handedness hand: face fe of cell ijk
   (moved to the cell entered) near tGuess, or with after = 1 a re-entry
   beyond it; 1 with *t and (*u, *v) on the face, else 0. */
int pvPatchEntryCell(const pvGrid *g, const pvRayFrame *rf, int hand, int ijk[3], int fe, double tGuess,
                     int after, double *t, double *u, double *v);
/* The exact patch walk's exit (pvWalkPatchExit's rule) from the cell of g
   whose first point is p0, entered at tPrev, its faces' outward signs so:
   the face (or -1), *best (enter HUGE_VAL), (*bu, *bv) on the face. */
int pvPatchExitCell(const pvGrid *g, const pvRayFrame *rf, size_t p0, const double so[6], double tPrev,
                    double *best, double *bu, double *bv);

#endif
