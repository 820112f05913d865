/*
** walkpatch.c -- the exact patch walk's steps (PV_ISECT_PATCH, walkmodes.c):
** where a ray enters the grid on a face's bilinear patch (patch.c) or one
** of the boundary patches around it, and where it leaves a cell: the
** rules of grid, ray frame and cell (pvPatchEntryCell, pvPatchExitCell),
** which the SIMD engine's lanes call too (lanewt.h), and the walker's.
*/
#include "walkmodes.h"
#include "pvgeom.h"

/* Patch entry for the item buffer's fragment (cell c, boundary face fe,
   plane parameter tGuess): the inward root of that face's patch nearest
   tGuess, or, if that patch has none (the pixel's centre lies in the
   face's projected triangles but the ray misses the curved patch: its
   silhouette is not the quad's), of one of the eight boundary faces around
   it on the same side of the grid.  *c is moved to the cell entered.
   Returns 0 if none of them is hit going in: not an entry of the exact
   geometry.  With after = 1 (c, fe the cell and boundary face the ray has
   just left through at tGuess): the nearest inward root beyond tGuess of
   those nine faces, a re-entry through a folded (twisted) boundary that
   the item buffer, drawing each face once, does not list. */
int pvPatchEntryCell(const pvGrid *g, const pvRayFrame *rf, int hand, int ijk[3], int fe, double tGuess,
                     int after, double *t, double *u, double *v) {
  const int ax = fe >> 1;
  const int n[3] = {g->ni - 1, g->nj - 1, g->nk - 1};
  const size_t sj = (size_t)g->ni, sk = (size_t)g->ni * g->nj;
  size_t o[4];
  faceOffsets(fe, sj, sk, o);
  int bi = -1, bj = 0, bk = 0;
  double bd = HUGE_VAL;
  for (int r = 0; r < 9; r++) {
    /* r = 0: the face itself; then its neighbours in the two directions
       across the boundary side */
    int d1 = r == 0 ? 0 : (r - 1) % 3 - 1, d2 = r == 0 ? 0 : (r - 1) / 3 - 1;
    if (r > 0 && d1 == 0 && d2 == 0) continue;
    if (r > 0 && bi >= 0 && !after) break; /* the face itself is hit */
    int at[3] = {ijk[0], ijk[1], ijk[2]};
    at[ax == 0 ? 1 : 0] += d1;
    at[ax == 2 ? 1 : 2] += d2;
    if (at[0] < 0 || at[1] < 0 || at[2] < 0 || at[0] >= n[0] || at[1] >= n[1] || at[2] >= n[2]) continue;
    const size_t p0 = PV_PIDX(g, at[0], at[1], at[2]);
    const float *P[4];
    pvPatchHit h[2];
    for (int q = 0; q < 4; q++) P[q] = g->xyz + 3 * (p0 + o[q]);
    int nh = pvPatchIntersect(rf, P[0], P[1], P[2], P[3], h);
    for (int q = 0; q < nh; q++) {
      if (!(pvFaceSideOut[fe] * hand * h[q].nd < 0)) continue;
      double d = fabs(h[q].t - tGuess);
      if (after && !(h[q].t > tGuess + PV_PATCH_T_TOL * fabs(tGuess))) continue;
      if (d < bd) {
        bd = d;
        bi = at[0];
        bj = at[1];
        bk = at[2];
        *t = h[q].t;
        *u = h[q].u;
        *v = h[q].v;
      }
    }
    if (after && r == 0) continue; /* look at all nine */
  }
  if (bi < 0) return 0;
  ijk[0] = bi;
  ijk[1] = bj;
  ijk[2] = bk;
  return 1;
}

int pvWalkPatchEntry(walker *w, wcell *c, int fe, double tGuess, int after, double *t, double *u, double *v) {
  int ijk[3] = {c->i, c->j, c->k};
  if (!pvPatchEntryCell(w->g, &w->rf, w->hand, ijk, fe, tGuess, after, t, u, v)) return 0;
  if (ijk[0] != c->i || ijk[1] != c->j || ijk[2] != c->k) cellAt(w, c, ijk[0], ijk[1], ijk[2]);
  return 1;
}

/* The patch exit from cell c entered at tPrev: every root of the six
   patches at which the ray goes out of the cell (the patch normal oriented
   outward by so, along the ray), beyond the entry less PV_PATCH_T_TOL of
   it; the nearest (*best, at (*bu, *bv) on its face), clamped to the
   entry.  Returns the face, or -1 (no way out: a lost ray). */
int pvPatchExitCell(const pvGrid *g, const pvRayFrame *rf, size_t p0, const double so[6], double tPrev,
                    double *best, double *bu, double *bv) {
  int bf = -1;
  const double tol = PV_PATCH_T_TOL * fabs(tPrev);
  const size_t sj = (size_t)g->ni, sk = (size_t)g->ni * g->nj;
  for (int f = 0; f < 6; f++) {
    size_t o[4];
    const float *P[4];
    pvPatchHit h[2];
    faceOffsets(f, sj, sk, o);
    for (int q = 0; q < 4; q++) P[q] = g->xyz + 3 * (p0 + o[q]);
    int n = pvPatchIntersect(rf, P[0], P[1], P[2], P[3], h);
    for (int r = 0; r < n; r++)
      if (so[f] * h[r].nd > 0 && h[r].t > tPrev - tol && h[r].t < *best) {
        *best = h[r].t;
        bf = f;
        *bu = h[r].u;
        *bv = h[r].v;
      }
  }
  if (bf >= 0 && *best < tPrev) *best = tPrev;
  return bf;
}

int pvWalkPatchExit(walker *w, const wcell *c, const double so[6], double tPrev, double *best, double *bu,
                    double *bv) {
  return pvPatchExitCell(w->g, &w->rf, c->p0, so, tPrev, best, bu, bv);
}
