/*
** walk.c -- the grid-coherence walk of one ray, and its compositing.
**
** A ray enters a cell through one face; assuming planar faces it must leave
** through one of the other five.  The ray parameter of each of the five face
** planes is computed, and the smallest one beyond the entry is the exit
** (the paper's Figure 1).  At each crossing the data is interpolated
** bilinearly on the face, mapped through the transfer functions and
** composited front to back as glowing smoke (emission and absorption):
**     C += T * alpha * colour,   T *= 1 - alpha,
** where alpha = 1 - exp(-sigma w) for the transfer's extinction sigma of
** one unit (-ln(1 - a) at a point of opacity a, linear between points, see
** transfer.c) and the crossing's weight w: the distance from the previous
** crossing over the unit length (distance weighting; the entry crossing
** weighs 0) or 1 for every face crossed (equal weighting, entry included).
**
** Leaving through a boundary face, the ray looks in the item buffer for the
** next place it enters the grid at or beyond the exit: that is how it crosses
** the gaps of the non-convex blunt-fin domain and the seam of an O-grid.  A
** walk with no exit plane beyond its entry is lost; it resumes at the next
** entry beyond, if any.  A walk is bounded (pvScene.stepBound).
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pvolvis.h"
#include "pvprivate.h"

void pvSceneDefaults(pvScene *sc) {
  memset(sc, 0, sizeof *sc);
  sc->weighting = PV_WEIGHT_DISTANCE;
  sc->unit = 1.0;
  sc->stepBound = PV_WALK_STEP_FLOOR;
}

uint8_t *pvCellBlankNew(const pvGrid *g) {
  if (!g->iblank) return NULL;
  uint8_t *b = pvCalloc(pvGridCells(g), 1, "cell IBLANK flags");
  if (!b) return NULL;
  for (int k = 0; k < g->nk - 1; k++)
    for (int j = 0; j < g->nj - 1; j++)
      for (int i = 0; i < g->ni - 1; i++) {
        int blank = 0;
        for (int c = 0; c < 8; c++)
          if (g->iblank[PV_PIDX(g, i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2))] == 0) blank = 1;
        b[PV_CIDX(g, i, j, k)] = (uint8_t)blank;
      }
  return b;
}

/* Inverse bilinear map of p on the quad P0 P1 P2 P3 (2-D, after dropping
   the axis `ax`, the face normal's dominant one), then the bilinear blend
   of the four values. */
static inline __attribute__((always_inline)) double interpQuad(const float *P0, const float *P1, const float *P2, const float *P3,
                                const float *val4, int ax, const double p[3]) {
  const int x = ax == 0 ? 1 : 0, y = ax == 2 ? 1 : 2;
  double ex = (double)P1[x] - P0[x], ey = (double)P1[y] - P0[y];
  double fx = (double)P3[x] - P0[x], fy = (double)P3[y] - P0[y];
  double gx = ((double)P0[x] - P1[x]) + ((double)P2[x] - P3[x]), gy = ((double)P0[y] - P1[y]) + ((double)P2[y] - P3[y]);
  double hx = p[x] - P0[x], hy = p[y] - P0[y];
  double k2 = gx * fy - gy * fx;
  double k1 = ex * fy - ey * fx + hx * gy - hy * gx;
  double k0 = hx * ey - hy * ex;
  double u, v;
  double scale = fabs(ex * fy - ey * fx) + 1e-300;
  if (fabs(k2) < 1e-9 * scale) {
    v = k1 != 0 ? -k0 / k1 : 0.5;
  } else {
    double w = k1 * k1 - 4 * k0 * k2;
    w = w > 0 ? sqrt(w) : 0;
    double ik2 = 0.5 / k2;
    v = (-k1 - w) * ik2;
    if (v < -1e-6 || v > 1 + 1e-6) v = (-k1 + w) * ik2;
  }
  double dx = ex + gx * v, dy = ey + gy * v;
  if (fabs(dx) > fabs(dy)) u = (hx - fx * v) / dx;
  else u = dy != 0 ? (hy - fy * v) / dy : 0.5;
  if (!(u >= 0)) u = 0;
  if (!(u <= 1)) u = 1;
  if (!(v >= 0)) v = 0;
  if (!(v <= 1)) v = 1;
  return (1 - u) * (1 - v) * val4[0] + u * (1 - v) * val4[1] + u * v * val4[2] + (1 - u) * v * val4[3];
}

/* Point-index offsets of the vertices a b c d of each cell face from the
   cell's first point, for point strides sj = ni, sk = ni*nj. */
static inline void faceOffsets(int face, size_t sj, size_t sk, size_t o[4]) {
  switch (face) {
  case 0: o[0] = 0; o[1] = sj; o[2] = sj + sk; o[3] = sk; break;
  case 1: o[0] = 1; o[1] = 1 + sj; o[2] = 1 + sj + sk; o[3] = 1 + sk; break;
  case 2: o[0] = 0; o[1] = 1; o[2] = 1 + sk; o[3] = sk; break;
  case 3: o[0] = sj; o[1] = sj + 1; o[2] = sj + 1 + sk; o[3] = sj + sk; break;
  case 4: o[0] = 0; o[1] = 1; o[2] = 1 + sj; o[3] = sj; break;
  default: o[0] = sk; o[1] = sk + 1; o[2] = sk + 1 + sj; o[3] = sk + sj; break;
  }
}

static inline int dominantAxis(const float n[3]) {
  float a0 = fabsf(n[0]), a1 = fabsf(n[1]), a2 = fabsf(n[2]);
  return a1 > a0 ? (a2 > a1 ? 2 : 1) : (a2 > a0 ? 2 : 0);
}

/* The value on face `face` of the cell whose first point is p0, at x. */
static inline __attribute__((always_inline)) double faceValue(const pvGrid *g, const float *fv, size_t p0, int face, const float *n,
                               const double x[3]) {
  size_t o[4];
  const size_t sj = (size_t)g->ni, sk = (size_t)g->ni * g->nj;
  faceOffsets(face, sj, sk, o);
  const float val4[4] = {fv[p0 + o[0]], fv[p0 + o[1]], fv[p0 + o[2]], fv[p0 + o[3]]};
  return interpQuad(g->xyz + 3 * (p0 + o[0]), g->xyz + 3 * (p0 + o[1]), g->xyz + 3 * (p0 + o[2]),
                    g->xyz + 3 * (p0 + o[3]), val4, dominantAxis(n), x);
}

/* The face plane of each face of cell (i,j,k). */
static inline void cellPlanes(const pvFacePlanes *fp, int i, int j, int k, const pvPlane *pl[6]) {
  const size_t ni = (size_t)fp->ni, nj = (size_t)fp->nj;
  const size_t bi = (size_t)i + ni * ((size_t)j + (nj - 1) * (size_t)k);
  const size_t bj = (size_t)i + (ni - 1) * ((size_t)j + nj * (size_t)k);
  const size_t bk = (size_t)i + (ni - 1) * ((size_t)j + (nj - 1) * (size_t)k);
  pl[0] = fp->fam[0] + bi;
  pl[1] = fp->fam[0] + bi + 1;
  pl[2] = fp->fam[1] + bj;
  pl[3] = fp->fam[1] + bj + (ni - 1);
  pl[4] = fp->fam[2] + bk;
  pl[5] = fp->fam[2] + bk + (ni - 1) * (nj - 1);
}

double pvFaceInterp(const pvGrid *g, const pvField *f, int i, int j, int k, int face, const double p[3]) {
  size_t v[4];
  double e1[3], e2[3];
  float n[3];
  pvFaceVertices(g, i, j, k, face, v);
  for (int a = 0; a < 3; a++) {
    e1[a] = (double)g->xyz[3 * v[2] + a] - g->xyz[3 * v[0] + a];
    e2[a] = (double)g->xyz[3 * v[3] + a] - g->xyz[3 * v[1] + a];
  }
  n[0] = (float)(e1[1] * e2[2] - e1[2] * e2[1]);
  n[1] = (float)(e1[2] * e2[0] - e1[0] * e2[2]);
  n[2] = (float)(e1[0] * e2[1] - e1[1] * e2[0]);
  return faceValue(g, f->v, PV_PIDX(g, i, j, k), face, n, p);
}

/* Composite one crossing of value v with weight w. */
static inline void composite(const pvTransfer *tf, pvRay *ray, double *T, double v, double w) {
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

void pvWalkPixel(const pvScene *sc, int x, int y, pvRay *ray, pvCrossing *rec, long cap, long *nrec) {
  const pvGrid *g = sc->grid;
  const pvItemBuffer *ib = sc->ib;
  const pvTransfer *tf = sc->tf;
  const float *fv = sc->field->v;
  const uint8_t *blank = sc->cellBlank;
  const int ci = g->ni - 1, cj = g->nj - 1, ck = g->nk - 1;
  const size_t p = (size_t)y * ib->width + x;
  uint32_t q = ib->start[p];
  const uint32_t qe = ib->start[p + 1];
  const int equal = sc->weighting == PV_WEIGHT_EQUAL;
  const double invUnit = 1.0 / sc->unit;
  double dir[3], T = 1, tDone = -HUGE_VAL;
  long nr = 0, steps = 0, walls = 0, tests = 0;

  memset(ray, 0, sizeof *ray);
  if (nrec) *nrec = 0;
  if (q == qe) return;
  ray->covered = 1;
  pvCameraRay(sc->cam, x + 0.5, y + 0.5, dir);
  const double e0 = sc->cam->eye[0], e1 = sc->cam->eye[1], e2 = sc->cam->eye[2];
  const double d0 = dir[0], d1 = dir[1], d2 = dir[2];

  for (; q < qe; q++) {
    const pvFrag *fr = &ib->frag[q];
    if (fr->t < tDone - PV_REENTRY_TOL * fabs(tDone)) continue; /* already behind the walk */
    int i, j, k, fe = fr->face;
    size_t cell = fr->cell;
    double tPrev = fr->t, X[3];
    const pvPlane *pl[6];
    pvGridCellIJK(g, cell, &i, &j, &k);
    size_t p0 = PV_PIDX(g, i, j, k);
    cellPlanes(sc->planes, i, j, k, pl);
    ray->entries++;
    X[0] = e0 + tPrev * d0; X[1] = e1 + tPrev * d1; X[2] = e2 + tPrev * d2;
    double v = faceValue(g, fv, p0, fe, pl[fe]->n, X);
    walls++;
    if (rec && nr < cap) { rec[nr].t = tPrev; rec[nr].cell = (uint32_t)cell; rec[nr].face = (uint8_t)fe; rec[nr].value = (float)v; nr++; }
    if (equal && !(blank && blank[cell])) composite(tf, ray, &T, v, 1.0);

    for (;;) {
      if (++steps > sc->stepBound) { ray->stuck = 1; ray->lost = 1; goto done; }
      double best = HUGE_VAL;
      int bf = -1;
      for (int f = 0; f < 6; f++) {
        const pvPlane *P = pl[f];
        double nd = (double)P->n[0] * d0 + (double)P->n[1] * d1 + (double)P->n[2] * d2;
        double no = (double)P->n[0] * e0 + (double)P->n[1] * e1 + (double)P->n[2] * e2;
        double t = ((double)P->d - no) / nd;
        if (f != fe && t > tPrev && t < best) { best = t; bf = f; }
      }
      tests += 5;
      if (bf < 0) { ray->lost = 1; tDone = tPrev; break; }
      X[0] = e0 + best * d0; X[1] = e1 + best * d1; X[2] = e2 + best * d2;
      v = faceValue(g, fv, p0, bf, pl[bf]->n, X);
      walls++;
      if (!(blank && blank[cell])) composite(tf, ray, &T, v, equal ? 1.0 : (best - tPrev) * invUnit);
      if (rec && nr < cap) { rec[nr].t = best; rec[nr].cell = (uint32_t)cell; rec[nr].face = (uint8_t)bf; rec[nr].value = (float)v; nr++; }
      tPrev = best;
      /* step into the neighbour, or leave the grid */
      int leave = 0;
      switch (bf) {
      case 0: if (i == 0) leave = 1; else i--; break;
      case 1: if (i == ci - 1) leave = 1; else i++; break;
      case 2: if (j == 0) leave = 1; else j--; break;
      case 3: if (j == cj - 1) leave = 1; else j++; break;
      case 4: if (k == 0) leave = 1; else k--; break;
      default: if (k == ck - 1) leave = 1; else k++; break;
      }
      if (leave) { tDone = tPrev; break; }
      fe = bf ^ 1;
      cell = PV_CIDX(g, i, j, k);
      p0 = PV_PIDX(g, i, j, k);
      cellPlanes(sc->planes, i, j, k, pl);
    }
  }
done:
  ray->walls = walls;
  ray->tests = tests;
  ray->alpha = 1 - T;
  if (nrec) *nrec = nr;
}
