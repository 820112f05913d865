/*
** itembuf.c -- the item buffer: the grid's boundary faces drawn, in
** software, into a per-pixel list of the cells where each pixel's ray enters
** the grid, every fragment kept and sorted by ray parameter (so a ray finds
** where it enters the non-convex domain again); drawn in bands of rows on
** one thread or several (drawBanded), each face once, only near its
** projection and only where it can face the rays, bitwise the reference
** drawing (drawAll: every pixel of every face's box by the exact test).
** What is drawn, the sample points, the watertight test and why the
** narrowing is exact: docs/DESIGN.md, "renderer/geom/itembuf.c".
*/
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "mproc.h"
#include "pvolvis.h"
#include "watertight.h"
#include "pvgeom.h"

/* One drawable boundary face. */
typedef struct {
  double sx[4], sy[4]; /* projected vertices */
  double nin[3];       /* inward normal (cross of diagonals, oriented) */
  pvPlane pl;          /* the walk's face plane */
  const float *P[4];   /* the vertices (watertight test) */
  int8_t outSign;      /* the face normal's outward sign for its cell */
  uint8_t tri;         /* the face model: 1 = two triangles */
  uint32_t cell;
  uint8_t face;
  int8_t hand;    /* the cell's handedness (pvFrag.hand) */
  uint8_t inView; /* every vertex before the eye within PV_ITEMBUF_NARROW_COS
                     of the view axis: sx, sy its projections (narrowSet) */
  uint16_t block; /* its block (multi-block scenes) */
} bface;

/* The faces of one block to draw: its grid, face planes, face model
   (watertight walks) and, in a multi-block scene, its links (the faces
   shared with another block are not drawn). */
typedef struct {
  const pvGrid *g;
  const pvFacePlanes *fp;
  const pvFaceModel *fm;
  const pvMbBlock *mbb;
  const pvMultiBlock *mb;
  int kOff;  /* a slab of a grid (data-parallel walk): its first point's k */
  int sides; /* the k-sides drawn: 0x10 low, 0x20 high (0x30: both, a whole grid) */
  /* with emit: each face handed to emit as it is made, none kept (the
     data-parallel fragments: no array of a slab's faces in memory) */
  void (*emit)(void *ctx, const bface *bf);
  void *ctx;
} ibSource;

static int edgeTopLeft(double dx, double dy) { return dy < 0 || (dy == 0 && dx > 0); }

/* Is (px,py) inside the triangle p0 p1 p2 under the top-left rule? */
static int triInside(double x0, double y0, double x1, double y1, double x2, double y2, double px, double py) {
  double area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
  if (area == 0 || !isfinite(area)) return 0;
  if (area < 0) {
    double t;
    t = x1;
    x1 = x2;
    x2 = t;
    t = y1;
    y1 = y2;
    y2 = t;
  }
  double xs[3] = {x0, x1, x2}, ys[3] = {y0, y1, y2};
  for (int e = 0; e < 3; e++) {
    double ax = xs[e], ay = ys[e], bx = xs[(e + 1) % 3], by = ys[(e + 1) % 3];
    double E = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
    if (E < 0) return 0;
    if (E == 0 && !edgeTopLeft(bx - ax, by - ay)) return 0;
  }
  return 1;
}

/* Does the ray of pixel centre (px,py) draw face bf, and with what t? */
static int fragOf(const bface *bf, const pvCamera *cam, double px, double py, double *t) {
  int in = triInside(bf->sx[0], bf->sy[0], bf->sx[1], bf->sy[1], bf->sx[2], bf->sy[2], px, py) ||
           triInside(bf->sx[0], bf->sy[0], bf->sx[2], bf->sy[2], bf->sx[3], bf->sy[3], px, py);
  if (!in) return 0;
  double dir[3];
  pvCameraRay(cam, px, py, dir);
  double dn = bf->nin[0] * dir[0] + bf->nin[1] * dir[1] + bf->nin[2] * dir[2];
  if (!(dn > 0)) return 0; /* leaving, grazing or degenerate */
  double nd = (double)bf->pl.n[0] * dir[0] + (double)bf->pl.n[1] * dir[1] + (double)bf->pl.n[2] * dir[2];
  double no = (double)bf->pl.n[0] * cam->eye[0] + (double)bf->pl.n[1] * cam->eye[1] +
              (double)bf->pl.n[2] * cam->eye[2];
  *t = (bf->pl.d - no) / nd;
  return isfinite(*t) && *t > 0;
}

/* fmin and fmax inline (NaN: the other; of two equal, either, whose sign
   of zero no entry depends on: a t of 0 is no entry). */
static inline double minOf(double a, double b) { return a < b || b != b ? a : b; }
static inline double maxOf(double a, double b) { return a > b || b != b ? a : b; }

/* The entries of the watertight test through the triangles of face bf in
   mask (bit 0: a b c, bit 1: a c d; each holding the ray dir, from the
   eye, and facing along it), their t by the face's model (watertight.h)
   settled into the triangle's range of z (z: the vertices' distances
   along the ray, pvWtProject's), t[0] <= t[1].  Returns the entries. */
static int wtEntries(const bface *bf, const pvCamera *cam, const double dir[3], const double z[4], int mask,
                     double t[2]) {
  int hit = 0;
  for (int q = 0; q < 2; q++) {
    if (!(mask >> q & 1)) continue;
    const double za = z[0], zb = z[1 + q], zc = z[2 + q];
    const double lo = minOf(za, minOf(zb, zc)), hi = maxOf(za, maxOf(zb, zc));
    double tq = pvWtFaceT(bf->tri, &bf->pl, cam->eye, dir, bf->P[0], bf->P[1], bf->P[2], bf->P[3], q);
    tq = pvWtSettle(tq, lo, hi, lo);
    if (!(isfinite(tq) && tq > 0)) continue;
    t[hit++] = tq;
  }
  if (hit == 2 && t[1] < t[0]) {
    double u = t[0];
    t[0] = t[1];
    t[1] = u;
  }
  return hit;
}

/* The same for the watertight walk (fm != NULL): the ray of (px,py)
   enters the grid through the face's triangles by the walk's own test, t
   by the face's model (watertight.h); a face folded across the ray is
   entered through each of its two triangles (t[0] <= t[1]).  Returns the
   entries, 0 to 2. */
static int fragOfWt(const bface *bf, const pvCamera *cam, double px, double py, double t[2]) {
  double dir[3];
  pvWtRay r;
  float xy[4][2];
  double z[4];
  int sig[2], m, mask = 0;
  pvCameraRay(cam, px, py, dir);
  pvWtRaySet(&r, cam->eye, dir);
  for (int q = 0; q < 4; q++) pvWtProject(&r, bf->P[q], xy[q], &z[q]);
  if (!(m = pvWtFaceHits(xy[0], xy[1], xy[2], xy[3], sig))) return 0;
  for (int q = 0; q < 2; q++)
    if (m >> q & 1 && bf->outSign * pvWtDirSign(&r, sig[q]) < 0) mask |= 1 << q;
  return wtEntries(bf, cam, dir, z, mask, t);
}

/* fragOfWt where it is known which triangles hold the ray and face along
   it (mask, narrowHeld): the same entries, the same arithmetic (z as
   pvWtProject computes it), without the ray-space test. */
static int fragOfWtHeld(const bface *bf, const pvCamera *cam, double px, double py, int mask, double t[2]) {
  double dir[3], z[4];
  if (!mask) return 0;
  pvCameraRay(cam, px, py, dir);
  /* pvWtRaySet's dominant axis and 1 / D[kz], all of ray space that z needs */
  int kz = 0;
  if (fabs(dir[1]) > fabs(dir[kz])) kz = 1;
  if (fabs(dir[2]) > fabs(dir[kz])) kz = 2;
  const double Sz = 1.0 / dir[kz];
  for (int q = 0; q < 4; q++) z[q] = ((double)bf->P[q][kz] - cam->eye[kz]) * Sz;
  return wtEntries(bf, cam, dir, z, mask, t);
}

/* ---------------------------------------- the pixels a face can draw */

/* Which pixels of a face's box go to the exact test (fragOf, fragOfWt):
   those whose sample point lies within a margin mu of one of the face's
   projected triangles a b c, a c d (the two the exact tests decide on).
   d_e = A[e] x + B[e] y + C[e] is the signed distance of (x,y) from the
   line of edge e (0 a b, 1 b c, 2 c d, 3 d a, 4 a c; positive on its left
   looking along it); triangle t is a b c (edges 0, 1 and 4 reversed) or a c
   d (4, 2, 3), oriented sg[t] (+1: counter-clockwise on the image), or,
   too thin to orient (thin[t]), its box widened by mu.  all: every pixel
   (no narrowing).  held: for the watertight test, where every line is
   farther than mu from the sample point the lines' sides say which
   triangles hold the ray, and toward (bit t: triangle t faces along every
   ray of the box, faceFacing) which of them it enters: fragOfWtHeld. */
typedef struct {
  int all, held, toward;
  double A[5], B[5], C[5];
  double sg[2];
  int thin[2];
  double box[2][4]; /* a thin triangle's x0 x1 y0 y1, widened by mu */
  double mu;
} faceNarrow;

/* The narrowing of face b (facing: faceFacing's, for the held rays).  The
   paper's rule tests the same projected triangles in the same doubles
   (triInside), so a pixel it draws lies in one.  The watertight test
   decides in ray space, on the vertices rounded to float: the signs of
   its edge functions are those of the exact ray-space triangle's except
   within 2^-24 of the vertices' distance from the ray (and 2^-49 of their
   distance from the eye) of an edge's line, which on the image is within
   a like fraction of the face's projected extent of the projected line --
   the projection of a face wholly before the eye and near the view axis
   (b->inView) stretching it by at most 1 / PV_ITEMBUF_NARROW_COS^2 across
   the face; and exactly, a ray holds the ray-space triangle when its
   sample point is in the projected one.  mu is thousands of times that
   rounding; a face not inView is not narrowed. */
static void narrowSet(const bface *b, int wt, const pvCamera *cam, const int facing[2], faceNarrow *nw) {
  static const int ends[5][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}};
  static const int tv[2][3] = {{0, 1, 2}, {0, 2, 3}};
  double minx = b->sx[0], maxx = minx, miny = b->sy[0], maxy = miny;
  memset(nw, 0, sizeof *nw);
  nw->all = wt && !b->inView;
  if (nw->all) return;
  for (int q = 1; q < 4; q++) {
    minx = fmin(minx, b->sx[q]);
    maxx = fmax(maxx, b->sx[q]);
    miny = fmin(miny, b->sy[q]);
    maxy = fmax(maxy, b->sy[q]);
  }
  const double focal = 0.5 * fmax(cam->width / cam->w, cam->height / cam->h);
  nw->mu = PV_ITEMBUF_NARROW_REL * (fmax(maxx - minx, maxy - miny) + 2) + PV_ITEMBUF_NARROW_FOCAL * focal;
  if (!isfinite(nw->mu)) {
    nw->all = 1;
    return;
  }
  int lines = 1;
  for (int e = 0; e < 5; e++) {
    const int i = ends[e][0], j = ends[e][1];
    const double dx = b->sx[j] - b->sx[i], dy = b->sy[j] - b->sy[i], len = sqrt(dx * dx + dy * dy);
    nw->A[e] = -dy / len;
    nw->B[e] = dx / len;
    nw->C[e] = (dy * b->sx[i] - dx * b->sy[i]) / len;
    if (!(len > 0 && isfinite(nw->A[e] + nw->B[e] + nw->C[e]))) lines = 0;
  }
  for (int t = 0; t < 2; t++) {
    double x[3], y[3], l2 = 0;
    for (int e = 0; e < 3; e++) {
      x[e] = b->sx[tv[t][e]];
      y[e] = b->sy[tv[t][e]];
    }
    for (int e = 0; e < 3; e++) {
      const double dx = x[(e + 1) % 3] - x[e], dy = y[(e + 1) % 3] - y[e];
      l2 = fmax(l2, dx * dx + dy * dy);
    }
    const double area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    nw->thin[t] = !lines || !(fabs(area) > 1e-6 * l2);
    nw->sg[t] = area > 0 ? 1 : -1;
    nw->box[t][0] = fmin(x[0], fmin(x[1], x[2])) - nw->mu;
    nw->box[t][1] = fmax(x[0], fmax(x[1], x[2])) + nw->mu;
    nw->box[t][2] = fmin(y[0], fmin(y[1], y[2])) - nw->mu;
    nw->box[t][3] = fmax(y[0], fmax(y[1], y[2])) + nw->mu;
  }
  if (wt && !nw->thin[0] && !nw->thin[1] && facing[0] && facing[1]) {
    nw->held = 1;
    nw->toward = (facing[0] < 0) | (facing[1] < 0) << 1;
  }
}

/* Sample point (px,py) against the narrowing: 0 when it is surely outside
   both triangles; 1 when the exact test is to decide; 2 when the ray is
   held as *mask says (nw->held, every line farther than mu: bit t when
   triangle t holds the ray and faces along it).  rc[e]: B[e] py + C[e],
   the line's distance less its part in px (the same for a row of pixel
   centres). */
static int narrowTest(const faceNarrow *nw, double px, double py, const double rc[5], int *mask) {
  if (nw->all) return 1;
  const double mu = nw->mu;
  const double d0 = nw->A[0] * px + rc[0], d1 = nw->A[1] * px + rc[1], d2 = nw->A[2] * px + rc[2],
               d3 = nw->A[3] * px + rc[3], d4 = nw->A[4] * px + rc[4];
  const double s0 = nw->sg[0], s1 = nw->sg[1];
  const int near0 =
      nw->thin[0] ? px >= nw->box[0][0] && px <= nw->box[0][1] && py >= nw->box[0][2] && py <= nw->box[0][3]
                  : s0 * d0 >= -mu && s0 * d1 >= -mu && -s0 * d4 >= -mu;
  const int near1 =
      nw->thin[1] ? px >= nw->box[1][0] && px <= nw->box[1][1] && py >= nw->box[1][2] && py <= nw->box[1][3]
                  : s1 * d4 >= -mu && s1 * d2 >= -mu && s1 * d3 >= -mu;
  if (!near0 && !near1) return 0;
  if (!nw->held || !(fabs(d0) > mu && fabs(d1) > mu && fabs(d2) > mu && fabs(d3) > mu && fabs(d4) > mu))
    return 1;
  const int in0 = s0 * d0 > 0 && s0 * d1 > 0 && -s0 * d4 > 0;
  const int in1 = s1 * d4 > 0 && s1 * d2 > 0 && s1 * d3 > 0;
  *mask = (in0 | in1 << 1) & nw->toward;
  return 2;
}

/* The columns x0..x1 of a row of pixel centres (rc: narrowTest's at
   py) that narrowTest can pass, narrowed to those within a pixel of where
   the row meets a triangle widened by mu (each triangle's three half-planes
   solved for px, or its box; a pixel skipped is over a pixel from that, so
   narrowTest, right to far less, would say 0 there).  0 if none. */
static int narrowRow(const faceNarrow *nw, double py, const double rc[5], int *x0, int *x1) {
  static const int edge[2][3] = {{0, 1, 4}, {4, 2, 3}};
  static const double dir[2][3] = {{1, 1, -1}, {1, 1, 1}};
  double LO = HUGE_VAL, HI = -HUGE_VAL;
  if (nw->all) return 1;
  for (int t = 0; t < 2; t++) {
    double lo = -HUGE_VAL, hi = HUGE_VAL;
    if (nw->thin[t]) {
      if (!(py >= nw->box[t][2] && py <= nw->box[t][3])) continue;
      lo = nw->box[t][0];
      hi = nw->box[t][1];
    } else
      for (int h = 0; h < 3; h++) {
        const int e = edge[t][h];
        const double a = dir[t][h] * nw->sg[t] * nw->A[e], c = dir[t][h] * nw->sg[t] * rc[e] + nw->mu;
        /* a px + c >= 0 */
        if (a > 0)
          lo = fmax(lo, -c / a);
        else if (a < 0)
          hi = fmin(hi, -c / a);
        else if (!(c >= 0))
          lo = HUGE_VAL;
      }
    if (lo != lo || hi != hi) return 1; /* not sure: the whole row */
    if (!(lo <= hi)) continue;
    LO = fmin(LO, lo);
    HI = fmax(HI, hi);
  }
  if (!(LO <= HI)) return 0;
  /* px = x + 0.5 within [LO - 1, HI + 1], in doubles before ints */
  const double xa = ceil(LO - 1.5), xb = floor(HI + 0.5);
  if (xa > *x0) {
    if (xa > *x1) return 0;
    *x0 = (int)xa;
  }
  if (xb < *x1) {
    if (xb < *x0) return 0;
    *x1 = (int)xb;
  }
  return 1;
}

/* How face b's triangles face the rays of the sample points of columns
   x0..x1, rows y0..y1: facing[t] +1 when triangle t looks away from every
   one (no ray is entered through it), -1 when it looks along every one (a
   ray it holds enters), 0 when that is not sure; returns 1 when the face
   looks away from every ray (both triangles, or for the paper's rule its
   inward normal).  A sample point lies in [x0, x1 + 1] x [y0, y1 + 1], and
   its ray's direction, before pvCameraRay normalizes it, Du = f + a r +
   b u, is affine in it: a function affine in Du less a margin times |Du|
   (convex) is least at a corner of the rectangle, so the four corners
   decide for every ray.  The paper's rule draws where nin . D > 0: away
   when nin . Du is below -1e-9 |nin| |Du| at every corner.  The watertight
   test enters triangle p q r where outSign sign(n . D) < 0, n = (q - p) x
   (r - p), the sign being its ray-space orientation times the ray's (the
   ray-space area is n . D / D[kz]) from the float-rounded vertices: for a
   ray it holds, those lie within 2 L of it (L the triangle's longest
   edge) and rounding moves the area by under 2^-18 L^2 + 2^-45 R L (R: the
   vertices' largest distance from the eye), so outSign n . Du beyond
   (2^-10 L^2 + 2^-40 R L) |Du| at every corner decides. */
static int faceFacing(const bface *b, int wt, const pvCamera *cam, int x0, int x1, int y0, int y1,
                      int facing[2]) {
  double Du[4][3], Dn[4];
  facing[0] = facing[1] = 0;
  for (int c = 0; c < 4; c++) {
    const double px = c & 1 ? x1 + 1.0 : x0, py = c & 2 ? y1 + 1.0 : y0;
    const double a = (2.0 * px / cam->width - 1.0) * cam->w, bb = (1.0 - 2.0 * py / cam->height) * cam->h;
    for (int q = 0; q < 3; q++) Du[c][q] = cam->f[q] + a * cam->r[q] + bb * cam->u[q];
    Dn[c] = sqrt(Du[c][0] * Du[c][0] + Du[c][1] * Du[c][1] + Du[c][2] * Du[c][2]);
  }
  if (!wt) {
    const double nn = sqrt(b->nin[0] * b->nin[0] + b->nin[1] * b->nin[1] + b->nin[2] * b->nin[2]);
    for (int c = 0; c < 4; c++)
      if (!(b->nin[0] * Du[c][0] + b->nin[1] * Du[c][1] + b->nin[2] * Du[c][2] < -1e-9 * nn * Dn[c]))
        return 0;
    return 1;
  }
  double R = 0;
  for (int q = 0; q < 4; q++) {
    const double e0 = b->P[q][0] - cam->eye[0], e1 = b->P[q][1] - cam->eye[1], e2 = b->P[q][2] - cam->eye[2];
    R = fmax(R, sqrt(e0 * e0 + e1 * e1 + e2 * e2));
  }
  for (int t = 0; t < 2; t++) {
    const float *pa = b->P[0], *pb = b->P[1 + t], *pc = b->P[2 + t];
    double u[3], v[3], w[3];
    for (int q = 0; q < 3; q++) {
      u[q] = (double)pb[q] - pa[q];
      v[q] = (double)pc[q] - pa[q];
      w[q] = (double)pc[q] - pb[q];
    }
    const double L2 =
        fmax(u[0] * u[0] + u[1] * u[1] + u[2] * u[2],
             fmax(v[0] * v[0] + v[1] * v[1] + v[2] * v[2], w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
    const double L = sqrt(L2), tau = 0x1p-10 * L2 + 0x1p-40 * R * L;
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    int away = 1, toward = 1;
    for (int c = 0; c < 4; c++) {
      const double g = b->outSign * (n[0] * Du[c][0] + n[1] * Du[c][1] + n[2] * Du[c][2]);
      away &= g > tau * Dn[c];
      toward &= g < -tau * Dn[c];
    }
    facing[t] = away ? 1 : toward ? -1 : 0;
  }
  return facing[0] > 0 && facing[1] > 0;
}

/* A fragment as it is sent between ranks: its pixel and itself. */
typedef struct {
  uint32_t pixel;
  pvFrag fr;
} pixFrag;

/* A fragment as it is found, before its pixel's list is made: its t, its
   face (an index into the faces drawn) and its pixel (16 bytes, a list of
   them the drawing's largest scratch). */
typedef struct {
  double t;
  uint32_t face, pixel;
} found;

/* Fragments as they are found, in the order found. */
typedef struct {
  found *r;
  size_t m, cap;
} foundList;

static int foundPush(foundList *L, double t, uint32_t face, uint32_t pixel) {
  if (L->m == L->cap) {
    const size_t cap = L->cap ? 2 * L->cap : 256;
    found *grown = realloc(L->r, cap * sizeof *grown);
    if (!grown) return pvErrSet(PV_ERESOURCE, "item buffer fragments: cannot allocate %zu", cap);
    L->r = grown;
    L->cap = cap;
  }
  found *r = &L->r[L->m++];
  r->t = t;
  r->face = face;
  r->pixel = pixel;
  return PV_OK;
}

/* The fragment b (the face) and r make. */
static void fragSet(pvFrag *fr, const bface *b, const found *r) {
  fr->t = r->t;
  fr->cell = b->cell;
  fr->face = b->face;
  fr->hand = b->hand;
  fr->block = b->block;
}

/* The fragments of face b over columns x0..x1 of rows y0..y1, appended to
   L in row-major order: every pixel's exact test (fragOf, fragOfWt) where
   narrowSet leaves it possible, or fragOfWtHeld where it says which
   triangles hold the ray (facing: faceFacing's; the caller culls the
   faces it finds looking away); f: the face's index, kept with each. */
static int faceFrags(const bface *b, uint32_t f, int wt, const pvCamera *cam, int n, int s,
                     const int facing[2], int x0, int x1, int y0, int y1, foundList *L) {
  const int W = cam->width;
  faceNarrow nw;
  narrowSet(b, wt, cam, facing, &nw);
  for (int y = y0; y <= y1; y++) {
    double rc[5];
    int xa = x0, xb = x1;
    for (int e = 0; e < 5; e++) rc[e] = nw.B[e] * (y + 0.5) + nw.C[e];
    if (n == 1 && !narrowRow(&nw, y + 0.5, rc, &xa, &xb)) continue;
    for (int x = xa; x <= xb; x++) {
      double t[2] = {0, 0}, px = x + 0.5, py = y + 0.5;
      int mask = 0, nt;
      if (n > 1) {
        pvSamplePoint(x, y, s, n, &px, &py);
        for (int e = 0; e < 5; e++) rc[e] = nw.B[e] * py + nw.C[e];
      }
      const int k = narrowTest(&nw, px, py, rc, &mask);
      if (!k) continue;
      if (k == 2)
        nt = fragOfWtHeld(b, cam, px, py, mask, t);
      else
        nt = wt ? fragOfWt(b, cam, px, py, t) : fragOf(b, cam, px, py, t);
      for (int e = 0; e < nt; e++)
        if (foundPush(L, t[e], f, (uint32_t)((size_t)y * W + x))) return PV_ERESOURCE;
    }
  }
  return PV_OK;
}

static int fragCmp(const void *pa, const void *pb) {
  const pvFrag *a = pa, *b = pb;
  if (a->t != b->t) return a->t < b->t ? -1 : 1;
  if (a->cell != b->cell) return a->cell < b->cell ? -1 : 1;
  if (a->face != b->face) return (int)a->face - (int)b->face;
  return (int)a->block - (int)b->block;
}

/* A face some of whose points are behind the eye (depth[q] <= 0): bf's sx,
   sy made the corners of the box of the projections of its part before
   the eye, that is of its points there and of the points of its edges and
   diagonals just before the eye's plane (at a depth of 1e-12 of the
   edge's; beyond the image, where faceBox clamps).  0 if none is finite. */
static int boxBeforeEye(const pvCamera *cam, double P[4][3], const double depth[4], bface *bf) {
  static const int ends[6][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}, {1, 3}};
  double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
  for (int q = 0; q < 4; q++)
    if (depth[q] > 0) {
      x0 = fmin(x0, bf->sx[q]);
      x1 = fmax(x1, bf->sx[q]);
      y0 = fmin(y0, bf->sy[q]);
      y1 = fmax(y1, bf->sy[q]);
    }
  for (int e = 0; e < 6; e++) {
    const int a = ends[e][0], b = ends[e][1];
    if ((depth[a] > 0) == (depth[b] > 0)) continue;
    const int f = depth[a] > 0 ? a : b, r = f == a ? b : a;
    const double eps = PV_ITEMBUF_EYE_CUT * (depth[f] - depth[r]);
    const double u = (depth[f] - eps) / (depth[f] - depth[r]);
    double X[3], sx, sy, z;
    for (int c = 0; c < 3; c++) X[c] = P[f][c] + u * (P[r][c] - P[f][c]);
    pvCameraProject(cam, X, &sx, &sy, &z);
    if (!(z > 0 && isfinite(sx) && isfinite(sy))) continue;
    x0 = fmin(x0, sx);
    x1 = fmax(x1, sx);
    y0 = fmin(y0, sy);
    y1 = fmax(y1, sy);
  }
  if (!(x0 <= x1 && y0 <= y1)) return 0;
  bf->sx[0] = bf->sx[3] = x0;
  bf->sx[1] = bf->sx[2] = x1;
  bf->sy[0] = bf->sy[1] = y0;
  bf->sy[2] = bf->sy[3] = y1;
  return 1;
}

/* Face `face` of cell (i,j,k) of source src projected into *bf; 0 if it
   is not drawn (behind the eye, not finite, or degenerate for the paper's
   rule). */
static int faceOf(const ibSource *src, int blk, const pvCamera *cam, int i, int j, int k, int face, bface *bf,
                  long *skipped) {
  const pvGrid *g = src->g;
  const pvFacePlanes *fp = src->fp;
  const pvFaceModel *fm = src->fm;
  size_t v[4];
  double P[4][3], cc[3], fc[3] = {0, 0, 0};
  int bad = 0, behind = 0, fam, inView = 1;
  double depth[4];
  pvFaceVertices(g, i, j, k, face, v);
  for (int q = 0; q < 4; q++) {
    double r2 = 0;
    for (int a = 0; a < 3; a++) {
      P[q][a] = g->xyz[3 * v[q] + a];
      fc[a] += 0.25 * P[q][a];
      r2 += (P[q][a] - cam->eye[a]) * (P[q][a] - cam->eye[a]);
    }
    if (!isfinite(P[q][0] + P[q][1] + P[q][2])) bad = 1;
    pvCameraProject(cam, P[q], &bf->sx[q], &bf->sy[q], &depth[q]);
    if (!(depth[q] > 0)) behind++;
    if (!(depth[q] > 0 && depth[q] * depth[q] >= PV_ITEMBUF_NARROW_COS * PV_ITEMBUF_NARROW_COS * r2))
      inView = 0;
  }
  bf->inView = (uint8_t)inView;
  /* the paper's rule draws only faces wholly before the eye; the
     watertight walk's, every face some of which is (an eye near the
     boundary): its box is that of the part before the eye */
  if (bad || behind == 4 || (behind && (!fm || !boxBeforeEye(cam, P, depth, bf)))) {
    (*skipped)++;
    return 0;
  }
  /* the paper's rule: the inward side is the cell centroid's (a
     degenerate face or cell is not drawn); the watertight walk's:
     the grid's handedness (facemodel.c), which a strongly twisted
     cell's centroid need not show (nor nin: its test is fragOfWt's) */
  if (fm) {
    memset(bf->nin, 0, sizeof bf->nin);
    bf->hand = (int8_t)fm->hand;
  } else {
    pvCellCentroid(g, i, j, k, cc);
    double nn[3];
    pvFaceDiagNormal(g->xyz + 3 * v[0], g->xyz + 3 * v[1], g->xyz + 3 * v[2], g->xyz + 3 * v[3], nn);
    double s = nn[0] * (cc[0] - fc[0]) + nn[1] * (cc[1] - fc[1]) + nn[2] * (cc[2] - fc[2]);
    if (s == 0 || !isfinite(s)) return 0;
    for (int a = 0; a < 3; a++) bf->nin[a] = s > 0 ? nn[a] : -nn[a];
    /* inward = -(outward sign of the face in a right-handed cell) x
       hand x nn, the outward signs being - + + - - + for faces 0..5 */
    bf->hand = (int8_t)((face == 0 || face == 3 || face == 4) == (s > 0) ? 1 : -1);
  }
  {
    size_t idx = pvFaceIndex(g, i, j, k, face, &fam);
    pvFacePlaneGet(fp, fam, idx, &bf->pl);
    bf->tri = fm ? fm->tri[fam][idx] : 0;
    bf->outSign = (int8_t)(pvFaceSideOut[face] * bf->hand);
    for (int q = 0; q < 4; q++) bf->P[q] = g->xyz + 3 * v[q];
  }
  bf->cell = (uint32_t)(PV_CIDX(g, i, j, k) + (size_t)src->kOff * (g->ni - 1) * (g->nj - 1));
  bf->face = (uint8_t)face;
  bf->block = (uint16_t)blk;
  return 1;
}

/* One face made (faceOf) into *out, or handed to src->emit: 1 if kept. */
static int collectOne(const ibSource *src, int blk, const pvCamera *cam, int i, int j, int k, int face,
                      bface *out, long *skipped) {
  if (!src->emit) return faceOf(src, blk, cam, i, j, k, face, out, skipped);
  bface one;
  if (faceOf(src, blk, cam, i, j, k, face, &one, skipped)) src->emit(src->ctx, &one);
  return 0;
}

/* Boundary cell (i,j,k)'s face `face` made (collectOne) unless another
   block's unblanked cell shares it (walked across) or its cell is
   blanked: 1 if kept. */
static int boundaryOne(const ibSource *src, int blk, const pvCamera *cam, int i, int j, int k, int face,
                       bface *out, long *skipped) {
  const pvGrid *g = src->g;
  const uint8_t *blank = src->mbb ? src->mbb->cellBlank : NULL;
  if (src->mbb) {
    /* shared with another block's unblanked cell: walked across */
    const pvLink *ln = pvMultiBlockLink(src->mbb, i, j, k, face);
    const uint8_t *ob = ln->block >= 0 ? src->mb->blk[ln->block].cellBlank : NULL;
    if (ln->block >= 0 && !(ob && ob[ln->cell])) return 0;
  }
  if (blank && blank[PV_CIDX(g, i, j, k)]) return 0;
  return collectOne(src, blk, cam, i, j, k, face, out, skipped);
}

/* The boundary cells of the sides drawn, in the serial order (side, then
   k, j, i): side f's first index in that order (start[f], start[6] all). */
static void boundaryStarts(const ibSource *src, size_t start[7]) {
  start[0] = 0;
  for (int face = 0; face < 6; face++) {
    int lo[3], hi[3];
    pvBoundaryCells(src->g, face, lo, hi);
    const int drawn = !(face >= 4 && !(src->sides & (0x10 << (face - 4))));
    start[face + 1] =
        start[face] +
        (drawn ? (size_t)(hi[0] - lo[0]) * (size_t)(hi[1] - lo[1]) * (size_t)(hi[2] - lo[2]) : 0);
  }
}

/* The set-up's parallel loop over the boundary cells: chunk c of
   IB_COLLECT_CHUNK cells writes its kept faces from out + its first
   cell's index on (never past the next chunk's first), with its count
   and its skipped faces; boundaryFaces closes the gaps in order. */
#define IB_COLLECT_CHUNK 2048
typedef struct {
  const ibSource *src;
  int blk;
  const pvCamera *cam;
  bface *out;
  size_t start[7];
  long *kept, *skipped; /* per chunk */
} collectJob;

static void collectChunk(void *ctx, size_t lo, size_t hi, size_t ch) {
  const collectJob *C = ctx;
  int face = 0;
  long n = 0, sk = 0;
  while (C->start[face + 1] <= lo) face++;
  int blo[3], bhi[3];
  pvBoundaryCells(C->src->g, face, blo, bhi);
  for (size_t q = lo; q < hi; q++) {
    while (q >= C->start[face + 1]) pvBoundaryCells(C->src->g, ++face, blo, bhi);
    const size_t r = q - C->start[face], ni = (size_t)(bhi[0] - blo[0]), nj = (size_t)(bhi[1] - blo[1]);
    const int i = blo[0] + (int)(r % ni), j = blo[1] + (int)(r / ni % nj), k = blo[2] + (int)(r / ni / nj);
    n += boundaryOne(C->src, C->blk, C->cam, i, j, k, face, C->out + lo + n, &sk);
  }
  C->kept[ch] = n;
  C->skipped[ch] = sk;
}

/* The boundary faces (boundaryOne over the sides drawn) into out, in the
   serial order, made on the set-up's threads; -1 where out of memory. */
static long boundaryFaces(const ibSource *src, int blk, const pvCamera *cam, bface *out, long *skipped) {
  collectJob C = {src, blk, cam, out, {0}, NULL, NULL};
  boundaryStarts(src, C.start);
  const size_t nc = pvParallelChunks(C.start[6], IB_COLLECT_CHUNK);
  C.kept = pvCalloc(nc ? nc : 1, sizeof *C.kept, "item buffer faces");
  C.skipped = pvCalloc(nc ? nc : 1, sizeof *C.skipped, "item buffer faces");
  if (!C.kept || !C.skipped) {
    free(C.kept);
    free(C.skipped);
    return -1;
  }
  pvParallelFor(C.start[6], IB_COLLECT_CHUNK, collectChunk, &C);
  long n = 0;
  for (size_t c = 0; c < nc; c++) {
    const size_t at = c * IB_COLLECT_CHUNK;
    if ((size_t)n != at && C.kept[c]) memmove(out + n, out + at, (size_t)C.kept[c] * sizeof *out);
    n += C.kept[c];
    *skipped += C.skipped[c];
  }
  free(C.kept);
  free(C.skipped);
  return n;
}

/* Collect the boundary faces, projected (of a slab: its k-sides only
   where they are the grid's, src->sides): in a multi-block scene those not
   shared with another block, and, where a block has IBLANK, the faces of
   its unblanked cells only, with the faces between its blanked and
   unblanked cells (a hole's surface, entered into the unblanked cell).
   Kept faces go into out on the set-up's threads (boundaryFaces), faces
   handed to src->emit one by one on this one; -1 where out of memory. */
static long collectFaces(const ibSource *src, int blk, const pvCamera *cam, bface *out, long *skipped) {
  const pvGrid *g = src->g;
  const uint8_t *blank = src->mbb ? src->mbb->cellBlank : NULL;
  const int ci = g->ni - 1, cj = g->nj - 1, ck = g->nk - 1;
  long n = 0;
  if (!src->emit) {
    if ((n = boundaryFaces(src, blk, cam, out, skipped)) < 0) return -1;
  } else
    for (int face = 0; face < 6; face++) {
      if (face >= 4 && !(src->sides & (0x10 << (face - 4)))) continue;
      int lo[3], hi[3];
      pvBoundaryCells(g, face, lo, hi);
      for (int k = lo[2]; k < hi[2]; k++)
        for (int j = lo[1]; j < hi[1]; j++)
          for (int i = lo[0]; i < hi[0]; i++)
            n += boundaryOne(src, blk, cam, i, j, k, face, out + n, skipped);
    }
  if (blank)
    for (int k = 0; k < ck; k++)
      for (int j = 0; j < cj; j++)
        for (int i = 0; i < ci; i++) {
          if (blank[PV_CIDX(g, i, j, k)]) continue;
          for (int face = 0; face < 6; face++) {
            int at[3] = {i, j, k};
            const int nc[3] = {ci, cj, ck}, ax = face >> 1;
            at[ax] += face & 1 ? 1 : -1;
            if (at[ax] < 0 || at[ax] >= nc[ax] || !blank[PV_CIDX(g, at[0], at[1], at[2])]) continue;
            n += collectOne(src, blk, cam, i, j, k, face, out + n, skipped);
          }
        }
  return n;
}

/* The most faces the sources can give (IBLANK holes' faces included). */
static long maxFacesOf(const ibSource *src, int nsrc) {
  long maxFaces = 0;
  for (int b = 0; b < nsrc; b++) {
    const pvGrid *g = src[b].g;
    const long ci = g->ni - 1, cj = g->nj - 1, ck = g->nk - 1;
    maxFaces += 2L * (cj * ck + ci * ck + ci * cj);
    if (src[b].mbb && src[b].mbb->cellBlank) maxFaces += 6L * ci * cj * ck; /* hole faces */
  }
  return maxFaces ? maxFaces : 1;
}

/* The pixels of the W x H image whose sample point can lie in face b's
   projected box: columns x0..x1, rows y0..y1; 0 if none. */
static int faceBox(const bface *b, int wt, int n, int W, int H, int *x0, int *x1, int *y0, int *y1) {
  double minx = b->sx[0], maxx = minx, miny = b->sy[0], maxy = miny;
  for (int q = 1; q < 4; q++) {
    if (b->sx[q] < minx) minx = b->sx[q];
    if (b->sx[q] > maxx) maxx = b->sx[q];
    if (b->sy[q] < miny) miny = b->sy[q];
    if (b->sy[q] > maxy) maxy = b->sy[q];
  }
  if (maxx < 0 || maxy < 0 || minx > W || miny > H) return 0;
  /* the pixels whose sample point can lie in the face's box: the
     centre (n = 1), or anywhere in the pixel */
  double fx0, fx1, fy0, fy1;
  if (wt) {
    /* the exact test decides: every pixel the projection's rounding
       could put inside */
    fx0 = floor(minx) - 1;
    fx1 = floor(maxx) + 1;
    fy0 = floor(miny) - 1;
    fy1 = floor(maxy) + 1;
  } else if (n == 1) {
    fx0 = ceil(minx - 0.5);
    fx1 = floor(maxx - 0.5);
    fy0 = ceil(miny - 0.5);
    fy1 = floor(maxy - 0.5);
  } else {
    fx0 = floor(minx);
    fx1 = floor(maxx);
    fy0 = floor(miny);
    fy1 = floor(maxy);
  }
  /* clamped to the image before the conversion (a face beside the
     eye's plane projects far beyond any int) */
  if (!(fx0 >= 0)) fx0 = 0;
  if (!(fy0 >= 0)) fy0 = 0;
  if (!(fx1 <= W - 1)) fx1 = W - 1;
  if (!(fy1 <= H - 1)) fy1 = H - 1;
  *x0 = (int)fx0;
  *x1 = (int)fx1;
  *y0 = (int)fy0;
  *y1 = (int)fy1;
  return *x0 <= *x1 && *y0 <= *y1;
}

/* Draw face b over columns x0..x1 of rows y0..y1 by the exact test at
   every pixel, none narrowed or culled (the reference, drawAll): pass 0
   counts each pixel's fragments in ib->start, pass 1 stores them at
   cursor. */
static void drawFaceAll(const bface *b, int wt, const pvCamera *cam, int n, int s, pvItemBuffer *ib,
                        uint32_t *cursor, int pass, int x0, int x1, int y0, int y1) {
  const int W = ib->width;
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++) {
      double t[2] = {0, 0}, px, py;
      pvSamplePoint(x, y, s, n, &px, &py);
      const int nt = wt ? fragOfWt(b, cam, px, py, t) : fragOf(b, cam, px, py, t);
      if (!nt) continue;
      size_t p = (size_t)y * W + x;
      if (pass == 0)
        ib->start[p] += (uint32_t)nt;
      else
        for (int e = 0; e < nt; e++) {
          pvFrag *fr = &ib->frag[cursor[p]++];
          fr->t = t[e];
          fr->cell = b->cell;
          fr->face = b->face;
          fr->hand = b->hand;
          fr->block = b->block;
        }
    }
}

/* Sort pixel p's fragments and drop repeats of one face at one t (a folded
   quad drawn twice), in place; returns how many are kept.  fragCmp orders
   distinct fragments totally (two that compare equal are one face's
   repeat, alike in every field), so the list is the same whatever order
   the fragments came in; a short list is sorted by insertion. */
static uint32_t sortPixel(pvItemBuffer *ib, size_t p) {
  const uint32_t b0 = ib->start[p], e = ib->start[p + 1];
  pvFrag *f = ib->frag;
  uint32_t w = b0;
  if (e - b0 < 2) return e - b0; /* most pixels: nothing to sort or drop */
  if (e - b0 > 16)
    qsort(f + b0, e - b0, sizeof(pvFrag), fragCmp);
  else
    for (uint32_t q = b0 + 1; q < e; q++) {
      const pvFrag x = f[q];
      uint32_t r = q;
      for (; r > b0 && fragCmp(&f[r - 1], &x) > 0; r--) f[r] = f[r - 1];
      f[r] = x;
    }
  for (uint32_t q = b0; q < e; q++) {
    const pvFrag *fr = &f[q];
    int dup = 0;
    for (uint32_t r = b0; r < w; r++)
      if (f[r].cell == fr->cell && f[r].face == fr->face && f[r].t == fr->t && f[r].block == fr->block)
        dup = 1;
    if (!dup) f[w++] = *fr;
  }
  return w - b0;
}

/* Pass 0's counts in ib->start made offsets (ib->start[npix] the total),
   and room for that many fragments. */
static int fragOffsets(pvItemBuffer *ib, size_t npix) {
  size_t total = 0;
  for (size_t p = 0; p < npix; p++) {
    uint32_t c = ib->start[p];
    ib->start[p] = (uint32_t)total;
    total += c;
  }
  ib->start[npix] = (uint32_t)total;
  if (total >= 0xffffffffu) return pvErrSet(PV_ERESOURCE, "item buffer: %zu fragments, too many", total);
  ib->nfrag = total;
  ib->frag = pvMalloc(total ? total : 1, sizeof(pvFrag), "item buffer fragments");
  return ib->frag ? PV_OK : PV_ERESOURCE;
}

/* Close the gaps sortPixel left: pixel p keeps its first kept[p]
   fragments, moved down to follow the pixel before. */
static void closeGaps(pvItemBuffer *ib, const uint32_t *kept, size_t npix) {
  size_t w = 0;
  for (size_t p = 0; p < npix; p++) {
    const uint32_t b0 = ib->start[p], k = kept[p];
    ib->start[p] = (uint32_t)w;
    memmove(ib->frag + w, ib->frag + b0, (size_t)k * sizeof(pvFrag));
    w += k;
  }
  ib->start[npix] = (uint32_t)w;
  ib->nfrag = w;
}

/* A new item buffer of W x H pixels with no fragments yet (its counts
   zeroed), or NULL (out of memory, said). */
static pvItemBuffer *ibNew(int W, int H, long skipped) {
  pvItemBuffer *ib = pvCalloc(1, sizeof *ib, "item buffer");
  if (!ib) return NULL;
  ib->width = W;
  ib->height = H;
  ib->skippedFaces = skipped;
  if (!(ib->start = pvCalloc((size_t)W * H + 1, sizeof(uint32_t), "item buffer"))) {
    pvItemBufferNix(ib);
    return NULL;
  }
  return ib;
}

/* Once each pixel's fragments are counted: their offsets, and a cursor at
   each pixel's first slot (to be freed), or NULL with *rc set. */
static uint32_t *ibCursor(pvItemBuffer *ib, size_t npix, int *rc) {
  uint32_t *cursor;
  if ((*rc = fragOffsets(ib, npix))) return NULL;
  *rc = PV_ERESOURCE;
  if (!(cursor = pvMalloc(npix ? npix : 1, sizeof(uint32_t), "item buffer"))) return NULL;
  memcpy(cursor, ib->start, npix * sizeof(uint32_t));
  return cursor;
}

/* The end of a build: on rc = PV_OK each pixel's fragments sorted, the
   repeats of one face at one t dropped (a folded quad drawn twice) and
   ib handed out; otherwise ib freed.  The cursor is freed; rc returned. */
static int ibDone(pvItemBuffer *ib, uint32_t *cursor, size_t npix, int rc, pvItemBuffer **out) {
  if (rc == PV_OK) {
    for (size_t p = 0; p < npix; p++) cursor[p] = sortPixel(ib, p);
    closeGaps(ib, cursor, npix);
    *out = ib;
  } else
    pvItemBufferNix(ib);
  free(cursor);
  return rc;
}

/* The reference item buffer of stratum s of n x n (n = 1: the pixel
   centres) from the nb collected faces bf (wt: drawn by the watertight
   test), on this thread: every face's box drawn by the exact test at
   every pixel, twice (count, then fill).  The drawing in bands
   (drawBanded) makes the same item buffer with far fewer tests. */
static int drawAll(const bface *bf, long nb, long skipped, int wt, const pvCamera *cam, int n, int s,
                   pvItemBuffer **out) {
  const int W = cam->width, H = cam->height;
  const size_t npix = (size_t)W * H;
  uint32_t *cursor = NULL;
  int rc = PV_ERESOURCE;
  pvItemBuffer *ib = ibNew(W, H, skipped);
  if (!ib) return PV_ERESOURCE;

  /* two passes over the faces: count, then fill */
  for (int pass = 0; pass < 2; pass++) {
    if (pass == 1) {
      if (!(cursor = ibCursor(ib, npix, &rc))) goto fail;
    }
    for (long f = 0; f < nb; f++) {
      int x0, x1, y0, y1;
      if (faceBox(&bf[f], wt, n, W, H, &x0, &x1, &y0, &y1))
        drawFaceAll(&bf[f], wt, cam, n, s, ib, cursor, pass, x0, x1, y0, y1);
    }
  }
  return ibDone(ib, cursor, npix, PV_OK, out);
fail:
  return ibDone(ib, cursor, npix, rc, out);
}

/* ------------------------------------------------------ drawn in bands */

/* The shared state of a drawing: the faces binned by bands of
   PV_ITEMBUF_BAND_ROWS rows (each band's faces in collection order),
   each band's fragments as found, the item buffer being filled.  A band's
   pixels are written only by the thread that drew the band, so nothing
   is locked. */
typedef struct {
  const bface *bf;
  const pvCamera *cam;
  int wt, n, s, nbands;
  int (*box)[6];   /* per face: x0 x1 y0 y1, and faceFacing's two */
  long *bandStart; /* nbands + 1 offsets into bandFace */
  long *bandFace;
  foundList *band; /* per band: its fragments (pass 0), put in place (pass 1) */
  pvItemBuffer *ib;
  uint32_t *cursor; /* pass 1: each pixel's next slot, then its kept count */
  long dups;        /* fragments dropped as repeats (m_lock) */
  int failed;       /* a band ran out of memory (m_lock) */
} drawJob;

/* Band b of a drawing: pass 0 finds its faces' fragments (faceFrags, once
   each) and counts them per pixel; pass 1 puts them in their pixels'
   slots and sorts and de-duplicates each pixel's list.  Returns the
   repeats dropped, or -1 (out of memory, said). */
static long drawBand(drawJob *job, int b, int pass) {
  const int W = job->ib->width, H = job->ib->height, r0 = b * PV_ITEMBUF_BAND_ROWS,
            r1 = r0 + PV_ITEMBUF_BAND_ROWS - 1 < H - 1 ? r0 + PV_ITEMBUF_BAND_ROWS - 1 : H - 1;
  foundList *L = &job->band[b];
  long dups = 0;
  if (pass == 0) {
    for (long q = job->bandStart[b]; q < job->bandStart[b + 1]; q++) {
      const long f = job->bandFace[q];
      const int *bx = job->box[f];
      if (faceFrags(&job->bf[f], (uint32_t)f, job->wt, job->cam, job->n, job->s, bx + 4, bx[0], bx[1],
                    bx[2] > r0 ? bx[2] : r0, bx[3] < r1 ? bx[3] : r1, L))
        return -1;
    }
    for (size_t q = 0; q < L->m; q++) job->ib->start[L->r[q].pixel]++;
    return 0;
  }
  /* the band's cursors: its pixels' first slots */
  memcpy(job->cursor + (size_t)r0 * W, job->ib->start + (size_t)r0 * W,
         (size_t)(r1 - r0 + 1) * W * sizeof(uint32_t));
  for (size_t q = 0; q < L->m; q++)
    fragSet(&job->ib->frag[job->cursor[L->r[q].pixel]++], &job->bf[L->r[q].face], &L->r[q]);
  free(L->r);
  L->r = NULL;
  L->m = L->cap = 0;
  for (size_t p = (size_t)r0 * W; p < (size_t)(r1 + 1) * W; p++) {
    job->cursor[p] = sortPixel(job->ib, p);
    dups += (long)(job->ib->start[p + 1] - job->ib->start[p]) - (long)job->cursor[p];
  }
  return dups;
}

/* One thread's share of a pass: bands dealt by m_next. */
static void drawBands(drawJob *job, void *passp) {
  const int pass = (int)(intptr_t)passp;
  long dups = 0;
  int failed = 0;
  unsigned b;
  while ((b = m_next()) < (unsigned)job->nbands) {
    const long d = failed ? 0 : drawBand(job, (int)b, pass);
    if (d < 0)
      failed = 1;
    else
      dups += d;
  }
  if (dups || failed) {
    m_lock();
    job->dups += dups;
    job->failed |= failed;
    m_unlock();
  }
}

/* A pass over the bands on `threads` threads (m_fork), or on this one
   (threads 0: a caller that may be inside an m_fork). */
static int bandPass(drawJob *job, int threads, int pass) {
  if (!threads) {
    for (int b = 0; b < job->nbands; b++) {
      const long d = drawBand(job, b, pass);
      if (d < 0) return PV_ERESOURCE;
      job->dups += d;
    }
    return PV_OK;
  }
  if (m_set_procs(threads) || m_fork(drawBands, job, (void *)(intptr_t)pass)) return PV_ERESOURCE;
  /* the message was the failing thread's */
  if (job->failed) return pvErrSet(PV_ERESOURCE, "item buffer fragments: out of memory");
  return PV_OK;
}

/* The item buffer of stratum s of n x n from the nb collected faces bf
   (wt: the watertight test), drawn in bands of rows on `threads` threads
   (0: on this one): each face's box (faceBox) binned by band, a face that
   looks away from every ray of its box (faceFacing) dropped, each band's
   faces drawn once (faceFrags), their fragments counted, placed, sorted
   and de-duplicated pixel by pixel.  drawAll's item buffer, bitwise, for
   every thread count (test_itembuf). */
static int drawBanded(const bface *bf, long nb, long skipped, int wt, const pvCamera *cam, int n, int s,
                      int threads, pvItemBuffer **out) {
  const int W = cam->width, H = cam->height;
  const size_t npix = (size_t)W * H;
  drawJob job;
  int rc = PV_ERESOURCE;
  memset(&job, 0, sizeof job);
  job.bf = bf;
  job.cam = cam;
  job.wt = wt;
  job.n = n;
  job.s = s;
  job.nbands = (H + PV_ITEMBUF_BAND_ROWS - 1) / PV_ITEMBUF_BAND_ROWS;
  job.box = pvMalloc(nb ? (size_t)nb : 1, sizeof *job.box, "item buffer faces");
  job.bandStart = pvCalloc((size_t)job.nbands + 1, sizeof *job.bandStart, "item buffer bands");
  job.band = pvCalloc(job.nbands ? (size_t)job.nbands : 1, sizeof *job.band, "item buffer bands");
  job.cursor = pvMalloc(npix ? npix : 1, sizeof(uint32_t), "item buffer");
  if (!job.box || !job.bandStart || !job.band || !job.cursor || !(job.ib = ibNew(W, H, skipped))) goto done;

  /* every face's pixel box, and the faces of each band in face order */
  for (long f = 0; f < nb; f++) {
    int *bx = job.box[f];
    if (!faceBox(&bf[f], wt, n, W, H, &bx[0], &bx[1], &bx[2], &bx[3]) ||
        faceFacing(&bf[f], wt, cam, bx[0], bx[1], bx[2], bx[3], bx + 4)) {
      bx[2] = 1;
      bx[3] = 0;
      continue;
    }
    for (int b = bx[2] / PV_ITEMBUF_BAND_ROWS; b <= bx[3] / PV_ITEMBUF_BAND_ROWS; b++) job.bandStart[b + 1]++;
  }
  for (int b = 0; b < job.nbands; b++) job.bandStart[b + 1] += job.bandStart[b];
  job.bandFace = pvMalloc(job.bandStart[job.nbands] ? (size_t)job.bandStart[job.nbands] : 1,
                          sizeof *job.bandFace, "item buffer bands");
  if (!job.bandFace) goto done;
  {
    long *fill = pvMalloc(job.nbands ? (size_t)job.nbands : 1, sizeof *fill, "item buffer bands");
    if (!fill) goto done;
    memcpy(fill, job.bandStart, (size_t)job.nbands * sizeof *fill);
    for (long f = 0; f < nb; f++)
      for (int b = job.box[f][2] / PV_ITEMBUF_BAND_ROWS;
           job.box[f][2] <= job.box[f][3] && b <= job.box[f][3] / PV_ITEMBUF_BAND_ROWS; b++)
        job.bandFace[fill[b]++] = f;
    free(fill);
  }

  /* find and count, offsets, place and sort */
  if ((rc = bandPass(&job, threads, 0))) goto done;
  if ((rc = fragOffsets(job.ib, npix))) goto done;
  if ((rc = bandPass(&job, threads, 1))) goto done;
  if (job.dups) closeGaps(job.ib, job.cursor, npix); /* the gaps the repeats left */
  *out = job.ib;
  job.ib = NULL;
  rc = PV_OK;
done:
  for (int b = 0; job.band && b < job.nbands; b++) free(job.band[b].r);
  free(job.box);
  free(job.bandStart);
  free(job.bandFace);
  free(job.band);
  free(job.cursor);
  pvItemBufferNix(job.ib);
  return rc;
}

/* The item buffer of the sources' boundary faces: drawn in bands on this
   thread, or (reference) by drawAll. */
static int build(const ibSource *src, int nsrc, const pvCamera *cam, int n, int s, int reference,
                 pvItemBuffer **out) {
  long nb = 0, skipped = 0;
  bface *bf;
  int rc;
  for (int b = 0; b < nsrc; b++)
    if (pvGridCells(src[b].g) >= 0xffffffffu)
      return pvErrSet(PV_ERESOURCE, "grid has %zu cells: the item buffer holds at most 2^32-1",
                      pvGridCells(src[b].g));
  if (!(bf = pvMalloc((size_t)maxFacesOf(src, nsrc), sizeof *bf, "item buffer faces"))) return PV_ERESOURCE;
  for (int b = 0; b < nsrc; b++) {
    const long nf = collectFaces(&src[b], b, cam, bf + nb, &skipped);
    if (nf < 0) {
      free(bf);
      return PV_ERESOURCE;
    }
    nb += nf;
  }
  rc = reference ? drawAll(bf, nb, skipped, src[0].fm != NULL, cam, n, s, out)
                 : drawBanded(bf, nb, skipped, src[0].fm != NULL, cam, n, s, 0, out);
  free(bf);
  return rc;
}

size_t pvItemFragBytes(void) { return sizeof(pixFrag); }

/* The fragments of faces as they are made (pvItemFragsOfSlab). */
typedef struct {
  const pvCamera *cam;
  int n, s, wt;
  foundList L;  /* one face's */
  pixFrag *out; /* all faces' */
  size_t m, cap;
  int failed;
} fragSink;

/* drawBanded's fragments of face b, each kept with its pixel. */
static void emitFrags(void *ctx, const bface *b) {
  fragSink *F = ctx;
  const int W = F->cam->width, H = F->cam->height;
  int x0, x1, y0, y1, facing[2];
  if (F->failed || !faceBox(b, F->wt, F->n, W, H, &x0, &x1, &y0, &y1) ||
      faceFacing(b, F->wt, F->cam, x0, x1, y0, y1, facing))
    return;
  F->L.m = 0;
  if (faceFrags(b, 0, F->wt, F->cam, F->n, F->s, facing, x0, x1, y0, y1, &F->L)) {
    F->failed = 1;
    return;
  }
  for (size_t q = 0; q < F->L.m; q++) {
    if (F->m == F->cap) {
      const size_t cap = F->cap ? 2 * F->cap : 1024;
      pixFrag *grown = realloc(F->out, cap * sizeof *grown);
      if (!grown) {
        F->failed = 1;
        pvErrSet(PV_ERESOURCE, "item buffer fragments: cannot allocate %zu", cap);
        return;
      }
      F->out = grown;
      F->cap = cap;
    }
    pixFrag *r = &F->out[F->m++];
    memset(r, 0, sizeof *r); /* no stray bytes (sent between ranks) */
    r->pixel = F->L.r[q].pixel;
    fragSet(&r->fr, b, &F->L.r[q]);
  }
}

int pvItemFragsOfSlab(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam,
                      const pvSlab *slab, int n, int s, void **frags, long *nfrags, long *skipped) {
  fragSink F = {cam, n, s, fm != NULL, {NULL, 0, 0}, NULL, 0, 0, 0};
  const ibSource src = {g,
                        fp,
                        fm,
                        NULL,
                        NULL,
                        slab->k0,
                        (slab->k0 == 0 ? 0x10 : 0) | (slab->k1 == slab->nk - 1 ? 0x20 : 0),
                        emitFrags,
                        &F};
  *frags = NULL;
  *nfrags = 0;
  *skipped = 0;
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  (void)collectFaces(&src, 0, cam, NULL, skipped);
  free(F.L.r);
  if (F.failed) {
    free(F.out);
    return PV_ERESOURCE;
  }
  /* an empty list is still an allocation (the caller frees it) */
  if (!F.out && !(F.out = pvMalloc(1, sizeof *F.out, "item buffer fragments"))) return PV_ERESOURCE;
  *frags = F.out;
  *nfrags = (long)F.m;
  return PV_OK;
}

int pvItemBufferOfFrags(const void *frags, long nfrags, long skipped, size_t cells, const pvCamera *cam,
                        pvItemBuffer **out) {
  const int W = cam->width, H = cam->height;
  const size_t npix = (size_t)W * H;
  const pixFrag *pf = frags;
  uint32_t *cursor = NULL;
  int rc = PV_ERESOURCE;
  if (cells >= 0xffffffffu)
    return pvErrSet(PV_ERESOURCE, "grid has %zu cells: the item buffer holds at most 2^32-1", cells);
  pvItemBuffer *ib = ibNew(W, H, skipped);
  if (!ib) return PV_ERESOURCE;
  /* draw's two passes over the fragments instead of the faces, then its
     sort and de-duplication: the same item buffer whatever their order */
  for (long q = 0; q < nfrags; q++) {
    if (pf[q].pixel >= npix) {
      rc =
          pvErrSet(PV_EINTERNAL, "item buffer: a fragment of pixel %u in an image of %zu", pf[q].pixel, npix);
      goto fail;
    }
    ib->start[pf[q].pixel]++;
  }
  if (!(cursor = ibCursor(ib, npix, &rc))) goto fail;
  for (long q = 0; q < nfrags; q++) ib->frag[cursor[pf[q].pixel]++] = pf[q].fr;
  return ibDone(ib, cursor, npix, PV_OK, out);
fail:
  return ibDone(ib, cursor, npix, rc, out);
}

int pvItemBufferDraw(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam,
                     int n, int s, int threads, pvItemBuffer **out) {
  const ibSource src = {g, fp, fm, NULL, NULL, 0, 0x30, NULL, NULL};
  long nb, skipped = 0;
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  if (threads < 1 || threads > PV_MAX_PROCS)
    return pvErrSet(PV_EARG, "item buffer: threads %d: expected 1 to %d", threads, PV_MAX_PROCS);
  if (pvGridCells(g) >= 0xffffffffu)
    return pvErrSet(PV_ERESOURCE, "grid has %zu cells: the item buffer holds at most 2^32-1", pvGridCells(g));
  bface *bf = pvMalloc((size_t)maxFacesOf(&src, 1), sizeof *bf, "item buffer faces");
  if (!bf) return PV_ERESOURCE;
  /* the faces made on the draw's threads (where no m_fork runs already) */
  (void)m_set_procs(threads);
  if ((nb = collectFaces(&src, 0, cam, bf, &skipped)) < 0) {
    free(bf);
    return PV_ERESOURCE;
  }
  const int rc = drawBanded(bf, nb, skipped, fm != NULL, cam, n, s, threads, out);
  free(bf);
  return rc;
}

int pvItemBufferReference(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam,
                          int n, int s, pvItemBuffer **out) {
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  const ibSource src = {g, fp, fm, NULL, NULL, 0, 0x30, NULL, NULL};
  return build(&src, 1, cam, n, s, 1, out);
}

int pvItemBufferNew(const pvGrid *g, const pvFacePlanes *fp, const pvCamera *cam, pvItemBuffer **out) {
  const ibSource src = {g, fp, NULL, NULL, NULL, 0, 0x30, NULL, NULL};
  return build(&src, 1, cam, 1, 0, 0, out);
}

int pvItemBufferBuild(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam,
                      int n, int s, pvItemBuffer **out) {
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  const ibSource src = {g, fp, fm, NULL, NULL, 0, 0x30, NULL, NULL};
  return build(&src, 1, cam, n, s, 0, out);
}

int pvItemBufferBuildBlocks(const pvMultiBlock *mb, int watertight, const pvCamera *cam, int n, int s,
                            pvItemBuffer **out) {
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  ibSource *src = pvMalloc((size_t)mb->nb, sizeof *src, "item buffer blocks");
  if (!src) return PV_ERESOURCE;
  for (int b = 0; b < mb->nb; b++) {
    const pvMbBlock *B = &mb->blk[b];
    src[b].g = B->grid;
    src[b].fp = B->planes;
    src[b].fm = watertight ? B->model : NULL;
    src[b].mbb = B;
    src[b].mb = mb;
    src[b].kOff = 0;
    src[b].sides = 0x30;
    src[b].emit = NULL;
    src[b].ctx = NULL;
    if (watertight && !B->model) {
      free(src);
      return pvErrSet(PV_EINTERNAL, "item buffer: block %s has no face model for the watertight walk",
                      B->name);
    }
  }
  int rc = build(src, mb->nb, cam, n, s, 0, out);
  free(src);
  return rc;
}

int pvItemBufferNewStratum(const pvGrid *g, const pvFacePlanes *fp, const pvCamera *cam, int n, int s,
                           pvItemBuffer **out) {
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  const ibSource src = {g, fp, NULL, NULL, NULL, 0, 0x30, NULL, NULL};
  return build(&src, 1, cam, n, s, 0, out);
}

void pvItemBufferNix(pvItemBuffer *ib) {
  if (!ib) return;
  free(ib->start);
  free(ib->frag);
  free(ib);
}
