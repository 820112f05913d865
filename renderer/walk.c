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
** where alpha = 1 - (1 - a)^w for the transfer opacity a of one unit and the
** crossing's weight w: the distance from the previous crossing over the
** unit length (distance weighting; the entry crossing weighs 0) or 1 for
** every face crossed (equal weighting, entry included).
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

/* Inverse bilinear map of p on the quad a b c d (2-D, after dropping the
   face normal's dominant axis), then the bilinear blend of the values. */
static double interpQuad(const double P[4][3], const double val[4], const double n[3], const double p[3]) {
  int ax = 0;
  double an[3] = {fabs(n[0]), fabs(n[1]), fabs(n[2])};
  if (an[1] > an[ax]) ax = 1;
  if (an[2] > an[ax]) ax = 2;
  int x = (ax + 1) % 3, y = (ax + 2) % 3;
  double ex = P[1][x] - P[0][x], ey = P[1][y] - P[0][y];
  double fx = P[3][x] - P[0][x], fy = P[3][y] - P[0][y];
  double gx = P[0][x] - P[1][x] + P[2][x] - P[3][x], gy = P[0][y] - P[1][y] + P[2][y] - P[3][y];
  double hx = p[x] - P[0][x], hy = p[y] - P[0][y];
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
  return (1 - u) * (1 - v) * val[0] + u * (1 - v) * val[1] + u * v * val[2] + (1 - u) * v * val[3];
}

double pvFaceInterp(const pvGrid *g, const pvField *f, int i, int j, int k, int face, const double p[3]) {
  size_t v[4];
  double P[4][3], val[4], e1[3], e2[3], n[3];
  pvFaceVertices(g, i, j, k, face, v);
  for (int q = 0; q < 4; q++) {
    for (int a = 0; a < 3; a++) P[q][a] = g->xyz[3 * v[q] + a];
    val[q] = f->v[v[q]];
  }
  for (int a = 0; a < 3; a++) { e1[a] = P[2][a] - P[0][a]; e2[a] = P[3][a] - P[1][a]; }
  n[0] = e1[1] * e2[2] - e1[2] * e2[1];
  n[1] = e1[2] * e2[0] - e1[0] * e2[2];
  n[2] = e1[0] * e2[1] - e1[1] * e2[0];
  return interpQuad(P, val, n, p);
}

/* Composite one crossing of value v with weight w. */
static void composite(const pvScene *sc, pvRay *ray, double *T, double v, double w) {
  double rgb[3], a, alpha;
  if (!(w > 0)) return;
  pvTransferEval(sc->tf, v, rgb, &a);
  if (a <= 0) return;
  if (w == 1) alpha = a;
  else alpha = a >= 1 ? 1 : -expm1(w * log1p(-a));
  for (int q = 0; q < 3; q++) ray->rgb[q] += *T * alpha * rgb[q];
  *T *= 1 - alpha;
}

void pvWalkPixel(const pvScene *sc, int x, int y, pvRay *ray, pvCrossing *rec, long cap, long *nrec) {
  const pvGrid *g = sc->grid;
  const pvItemBuffer *ib = sc->ib;
  const int ci = g->ni - 1, cj = g->nj - 1, ck = g->nk - 1;
  const size_t p = (size_t)y * ib->width + x;
  uint32_t q = ib->start[p];
  const uint32_t qe = ib->start[p + 1];
  const int equal = sc->weighting == PV_WEIGHT_EQUAL;
  const double invUnit = 1.0 / sc->unit;
  double dir[3], T = 1, tDone = -HUGE_VAL;
  long nr = 0, steps = 0;

  memset(ray, 0, sizeof *ray);
  if (nrec) *nrec = 0;
  if (q == qe) return;
  ray->covered = 1;
  pvCameraRay(sc->cam, x + 0.5, y + 0.5, dir);
  const double *eye = sc->cam->eye;

  for (; q < qe; q++) {
    const pvFrag *fr = &ib->frag[q];
    if (fr->t < tDone - PV_REENTRY_TOL * fabs(tDone)) continue; /* already behind the walk */
    int i, j, k, fe = fr->face;
    size_t cell = fr->cell;
    double tPrev = fr->t, X[3];
    pvGridCellIJK(g, cell, &i, &j, &k);
    ray->entries++;
    for (int a = 0; a < 3; a++) X[a] = eye[a] + tPrev * dir[a];
    double v = pvFaceInterp(g, sc->field, i, j, k, fe, X);
    ray->walls++;
    if (rec && nr < cap) { rec[nr].t = tPrev; rec[nr].cell = (uint32_t)cell; rec[nr].face = (uint8_t)fe; rec[nr].value = (float)v; nr++; }
    if (equal && !(sc->cellBlank && sc->cellBlank[cell])) composite(sc, ray, &T, v, 1.0);

    for (;;) {
      if (++steps > sc->stepBound) { ray->stuck = 1; ray->lost = 1; goto done; }
      double best = HUGE_VAL;
      int bf = -1;
      for (int f = 0; f < 6; f++) {
        if (f == fe) continue;
        int fam;
        size_t idx = pvFaceIndex(g, i, j, k, f, &fam);
        const pvPlane *pl = &sc->planes->fam[fam][idx];
        double nd = (double)pl->n[0] * dir[0] + (double)pl->n[1] * dir[1] + (double)pl->n[2] * dir[2];
        double no = (double)pl->n[0] * eye[0] + (double)pl->n[1] * eye[1] + (double)pl->n[2] * eye[2];
        double t = ((double)pl->d - no) / nd;
        ray->tests++;
        if (t > tPrev && t < best) { best = t; bf = f; }
      }
      if (bf < 0) { ray->lost = 1; tDone = tPrev; break; }
      for (int a = 0; a < 3; a++) X[a] = eye[a] + best * dir[a];
      v = pvFaceInterp(g, sc->field, i, j, k, bf, X);
      ray->walls++;
      if (!(sc->cellBlank && sc->cellBlank[cell]))
        composite(sc, ray, &T, v, equal ? 1.0 : (best - tPrev) * invUnit);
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
    }
  }
done:
  ray->alpha = 1 - T;
  if (nrec) *nrec = nr;
}
