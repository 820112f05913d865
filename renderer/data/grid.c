/*
** grid.c -- the structured curvilinear grid: allocation, bounds, indices.
*/
#include <math.h>
#include <stdlib.h>

#include "pvbase.h"
#include "pvolvis.h"
#include "pvdata.h"

int pvPointsCheck(const char *what, int ni, int nj, int nk, int min, int code, size_t *n) {
  *n = 0;
  if (ni < min || nj < min || nk < min)
    return pvErrSet(code, "%s dimensions %d x %d x %d: expected at least %d point%s in each direction", what,
                    ni, nj, nk, min, min == 1 ? "" : "s");
  const size_t m = (size_t)ni * nj * nk;
  if (m > (size_t)PV_MAX_POINTS)
    return pvErrSet(PV_ERESOURCE, "%s dimensions %d x %d x %d: %zu points, more than the %ld allowed", what,
                    ni, nj, nk, m, (long)PV_MAX_POINTS);
  *n = m;
  return PV_OK;
}

int pvGridNew(int ni, int nj, int nk, int withIblank, pvGrid **out) {
  pvGrid *g;
  size_t n;
  int rc;
  *out = NULL;
  if ((rc = pvPointsCheck("grid", ni, nj, nk, 2, PV_EFORMAT, &n))) return rc;
  if (!(g = pvCalloc(1, sizeof *g, "grid"))) return PV_ERESOURCE;
  g->ni = ni;
  g->nj = nj;
  g->nk = nk;
  if (!(g->xyz = pvMalloc(3 * n, sizeof(float), "grid coordinates"))) {
    free(g);
    return PV_ERESOURCE;
  }
  if (withIblank) {
    if (!(g->iblank = pvMalloc(n, sizeof(int), "grid IBLANK"))) {
      free(g->xyz);
      free(g);
      return PV_ERESOURCE;
    }
    for (size_t p = 0; p < n; p++) g->iblank[p] = 1;
  }
  *out = g;
  return PV_OK;
}

void pvGridNix(pvGrid *g) {
  if (!g) return;
  free(g->xyz);
  free(g->iblank);
  free(g);
}

size_t pvGridPoints(const pvGrid *g) { return (size_t)g->ni * g->nj * g->nk; }

size_t pvGridCells(const pvGrid *g) { return (size_t)(g->ni - 1) * (g->nj - 1) * (g->nk - 1); }

/* Points per work item of the parallel bounds. */
#define BOUNDS_CHUNK ((size_t)1 << 18)

typedef struct {
  const float *xyz;
  double (*part)[7]; /* per chunk: min x y z, max x y z, points not finite */
} boundsJob;

static void boundsChunk(void *ctx, size_t lo, size_t hi, size_t ch) {
  const boundsJob *B = ctx;
  double mn[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, mx[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  long bad = 0;
  double *o = B->part[ch];
  float fmn[3], fmx[3];
  /* every coordinate finite: the lanes' range is the loop's below */
  if (!pvFloatsNonFinite(B->xyz + 3 * lo, 3 * (hi - lo))) {
    pvFloatsRange(B->xyz + 3 * lo, 3 * (hi - lo), 3, fmn, fmx);
    for (int a = 0; a < 3; a++) {
      o[a] = fmn[a];
      o[3 + a] = fmx[a];
    }
    o[6] = 0;
    return;
  }
  for (size_t p = lo; p < hi; p++) {
    const float *x = B->xyz + 3 * p;
    if (!isfinite(x[0]) || !isfinite(x[1]) || !isfinite(x[2])) {
      bad++;
      continue;
    }
    for (int a = 0; a < 3; a++) {
      if (x[a] < mn[a]) mn[a] = x[a];
      if (x[a] > mx[a]) mx[a] = x[a];
    }
  }
  for (int a = 0; a < 3; a++) {
    o[a] = mn[a];
    o[3 + a] = mx[a];
  }
  o[6] = (double)bad;
}

/* On the set-up's threads, in chunks merged in order by the same strict
   comparisons: each bound is the first point's in order that has it, as
   one pass over the points gives (a -0 and a +0 kept as they come). */
long pvGridBounds(pvGrid *g) {
  size_t n = pvGridPoints(g);
  long bad = 0;
  for (int a = 0; a < 3; a++) {
    g->bmin[a] = HUGE_VAL;
    g->bmax[a] = -HUGE_VAL;
  }
  const size_t nc = pvParallelChunks(n, BOUNDS_CHUNK);
  boundsJob B = {g->xyz, nc > 1 ? malloc(nc * sizeof *B.part) : NULL};
  if (B.part) {
    pvParallelFor(n, BOUNDS_CHUNK, boundsChunk, &B);
    for (size_t c = 0; c < nc; c++) {
      for (int a = 0; a < 3; a++) {
        if (B.part[c][a] < g->bmin[a]) g->bmin[a] = B.part[c][a];
        if (B.part[c][3 + a] > g->bmax[a]) g->bmax[a] = B.part[c][3 + a];
      }
      bad += (long)B.part[c][6];
    }
    free(B.part);
    return bad;
  }
  for (size_t p = 0; p < n; p++) {
    const float *x = g->xyz + 3 * p;
    if (!isfinite(x[0]) || !isfinite(x[1]) || !isfinite(x[2])) {
      bad++;
      continue;
    }
    for (int a = 0; a < 3; a++) {
      if (x[a] < g->bmin[a]) g->bmin[a] = x[a];
      if (x[a] > g->bmax[a]) g->bmax[a] = x[a];
    }
  }
  return bad;
}

void pvGridCellIJK(const pvGrid *g, size_t cell, int *i, int *j, int *k) {
  size_t ci = (size_t)(g->ni - 1), cj = (size_t)(g->nj - 1);
  *i = (int)(cell % ci);
  *j = (int)((cell / ci) % cj);
  *k = (int)(cell / (ci * cj));
}

int pvGridRecentre(const double lo[3], const double hi[3], double c[3]) {
  double big = 0, ext = 0;
  for (int a = 0; a < 3; a++) {
    c[a] = 0;
    if (!(lo[a] <= hi[a]) || !isfinite(lo[a]) || !isfinite(hi[a])) return 0;
    big = fmax(big, fmax(fabs(lo[a]), fabs(hi[a])));
    ext = fmax(ext, hi[a] - lo[a]);
  }
  if (!(big > PV_RECENTRE_RATIO * ext)) return 0;
  for (int a = 0; a < 3; a++) c[a] = 0.5 * (lo[a] + hi[a]);
  return 1;
}
