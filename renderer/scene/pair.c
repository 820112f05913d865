/*
** pair.c -- data read for a scene and checked: the memory a grid's scene
** needs against the machine's, before anything is allocated; every
** coordinate and solution value finite (a non-finite coordinate would
** make NaN face planes and lost rays, a non-finite value a field the
** transfer functions cannot map); a PLOT3D pair read and compared, or
** read as its grid and the field derived chunk by chunk as the solution
** is read (the solution's 20 bytes a point never held whole).
*/
#include <math.h>
#include <stdlib.h>
#include <unistd.h>

#include "pvbase.h"
#include "pvscene.h"
#include "pvdata.h"

/* Rough bytes a scene needs per grid point: coordinates (12), solution
   (20), field (4), face planes (3 x 16), item buffer and the rest. */
#define SCENE_BYTES_PER_POINT 100.0

int pvSceneMemoryCheck(int ni, int nj, int nk, const char *what) {
  double need = SCENE_BYTES_PER_POINT * ni * nj * nk;
  long pages = sysconf(_SC_PHYS_PAGES), psize = sysconf(_SC_PAGESIZE);
  double have = pages > 0 && psize > 0 ? (double)pages * psize : 0;
  if (have > 0 && need > have)
    return pvErrSet(
        PV_ERESOURCE,
        "%s: a %d x %d x %d grid needs about %.1f GiB for its scene, more than the machine's %.1f GiB: "
        "expected a smaller grid",
        what, ni, nj, nk, need / 1073741824.0, have / 1073741824.0);
  return PV_OK;
}

/* Values per work item of the parallel finiteness check. */
#define FINITE_CHUNK ((size_t)1 << 18)

typedef struct {
  const float *v;
  size_t (*part)[2]; /* per chunk: how many are not finite, the first */
} finiteJob;

static void finiteChunk(void *ctx, size_t lo, size_t hi, size_t c) {
  const finiteJob *F = ctx;
  size_t bad = 0, first = 0;
  /* counted in lanes first: the first one looked for only where there is one */
  if (pvFloatsNonFinite(F->v + lo, hi - lo))
    for (size_t p = lo; p < hi; p++)
      if (!isfinite(F->v[p]) && bad++ == 0) first = p;
  F->part[c][0] = bad;
  F->part[c][1] = first;
}

/* How many of v[0..n) are not finite, and the first of them, checked on
   the set-up's threads (-1: no memory for the partial counts). */
static int countNonFinite(const float *v, size_t n, size_t *bad, size_t *first) {
  const size_t nc = pvParallelChunks(n, FINITE_CHUNK);
  finiteJob F = {v, pvCalloc(nc ? nc : 1, sizeof *F.part, "finiteness check")};
  *bad = *first = 0;
  if (!F.part) return -1;
  pvParallelFor(n, FINITE_CHUNK, finiteChunk, &F);
  for (size_t c = 0; c < nc; c++) {
    if (F.part[c][0] && !*bad) *first = F.part[c][1];
    *bad += F.part[c][0];
  }
  free(F.part);
  return 0;
}

static int finiteGrid(const pvGrid *g, const char *path, int kOff) {
  size_t n = pvGridPoints(g), bad, first;
  if (countNonFinite(g->xyz, 3 * n, &bad, &first)) return PV_ERESOURCE;
  if (!bad) return PV_OK;
  {
    size_t pt = first / 3;
    int i = (int)(pt % (size_t)g->ni), j = (int)(pt / (size_t)g->ni % (size_t)g->nj),
        k = kOff + (int)(pt / ((size_t)g->ni * g->nj));
    return pvErrSet(PV_EFORMAT,
                    "%s: %zu of the grid's %zu coordinates are not finite (the first, %c of point i=%d j=%d "
                    "k=%d, is %g): "
                    "expected finite x, y, z at every point",
                    path, bad, 3 * n, "xyz"[first % 3], i, j, k, (double)g -> xyz[first]);
  }
}

static int finiteSolution(const pvSolution *s, const char *path, int kOff) {
  static const char *const var[5] = {"rho", "rho u", "rho v", "rho w", "rho e0"};
  size_t n = (size_t)s->ni * s->nj * s->nk, bad, first;
  if (countNonFinite(s->q, 5 * n, &bad, &first)) return PV_ERESOURCE;
  if (!bad) return PV_OK;
  {
    size_t pt = first % n;
    int i = (int)(pt % (size_t)s->ni), j = (int)(pt / (size_t)s->ni % (size_t)s->nj),
        k = kOff + (int)(pt / ((size_t)s->ni * s->nj));
    return pvErrSet(
        PV_EFORMAT,
        "%s: %zu of the solution's %zu values are not finite (the first, %s at point i=%d j=%d k=%d, is %g): "
        "expected finite values",
        path, bad, 5 * n, var[first / n], i, j, k, (double)s->q[first]);
  }
}

int pvDataCheckFinite(const pvGrid *g, const pvSolution *s, int k0, const char *xyz, const char *q) {
  int rc = g ? finiteGrid(g, xyz, k0) : PV_OK;
  return rc || !s ? rc : finiteSolution(s, q, k0);
}

int pvPlot3dReadPair(const char *xyz, const char *q, int block, pvGrid **g, pvSolution **s) {
  int dg[3], dq[3], rc, quiet = pvWarnQuiet;
  pvPlot3dLayout lg, lq;
  *g = NULL;
  *s = NULL;
  if (xyz) {
    if ((rc = pvPlot3dReadDims(xyz, 0, block, dg, &lg))) return rc;
    if ((rc = pvSceneMemoryCheck(dg[0], dg[1], dg[2], xyz))) return rc;
  }
  if ((rc = pvPlot3dReadDims(q, 1, block, dq, &lq))) return rc;
  if (!xyz && (rc = pvSceneMemoryCheck(dq[0], dq[1], dq[2], q))) return rc;
  if (xyz && (dg[0] != dq[0] || dg[1] != dq[1] || dg[2] != dq[2]))
    return pvErrSet(
        PV_EFORMAT,
        "%s: solution is %d x %d x %d but the grid %s is %d x %d x %d: expected the same dimensions", q,
        dq[0], dq[1], dq[2], xyz, dg[0], dg[1], dg[2]);
  if (xyz && lg.trailing > 0) pvWarn("%s: %ld bytes follow the data; ignored", xyz, lg.trailing);
  if (lq.trailing > 0) pvWarn("%s: %ld bytes follow the data; ignored", q, lq.trailing);
  pvWarnQuiet = 1;
  rc = xyz ? pvPlot3dReadGrid(xyz, block, g, NULL) : PV_OK;
  if (!rc) rc = pvPlot3dReadSolution(q, block, s, NULL);
  pvWarnQuiet = quiet;
  if (!rc && *g) rc = finiteGrid(*g, xyz, 0);
  if (!rc) rc = finiteSolution(*s, q, 0);
  if (!rc && *g && ((*s)->ni != (*g)->ni || (*s)->nj != (*g)->nj || (*s)->nk != (*g)->nk))
    rc = pvErrSet(PV_EINTERNAL, "%s: solution dimensions changed between header and read", q);
  if (rc) {
    pvGridNix(*g);
    pvSolutionNix(*s);
    *g = NULL;
    *s = NULL;
  }
  return rc;
}

/* The field derived chunk by chunk as the solution is read
   (pvPlot3dReadSolutionChunks): per chunk its non-finite values (how many,
   the first in the solution's order, variable-major, and its value) and
   its guarded points. */
typedef struct {
  pvField *f;
  pvFunction fn;
  double gamma;
  size_t ns;       /* the slab's points */
  long (*part)[2]; /* per chunk: non-finite values, guarded points */
  size_t *first;   /* per chunk: its first non-finite value's index */
  float *firstValue;
  double fileGamma; /* the file's own (GAMINF), 0: none; set before the first chunk */
} fieldChunks;

static void fieldChunk(void *ctx, const float *q, size_t m, size_t p0, size_t c) {
  fieldChunks *F = ctx;
  long bad = 0;
  size_t first = 0;
  float fv = 0;
  /* the chunk's 5 m values counted in lanes first */
  const int any = pvFloatsNonFinite(q, 5 * m) != 0;
  for (int v = 0; v < 5 && any; v++)
    for (size_t p = 0; p < m; p++)
      if (!isfinite(q[v * m + p])) {
        const size_t at = (size_t)v * F->ns + p0 + p;
        if (!bad++ || at < first) {
          first = at;
          fv = q[v * m + p];
        }
      }
  F->part[c][0] = bad;
  F->first[c] = first;
  F->firstValue[c] = fv;
  F->part[c][1] =
      pvFieldDerivePoints(q, m, m, F->fn, F->fileGamma > 0 ? F->fileGamma : F->gamma, F->f->v + p0);
}

int pvPlot3dReadSlabField(const char *q, int block, int k0, int k1, const int dims[3], pvFunction fn,
                          double gamma, pvField **out) {
  static const char *const var[5] = {"rho", "rho u", "rho v", "rho w", "rho e0"};
  int rc, quiet = pvWarnQuiet;
  *out = NULL;
  /* the function now; gamma once the file's header is read (its own
     GAMINF, where it has one, is the one used) */
  if ((rc = pvFieldDeriveCheck(fn, 1.4))) return rc;
  const int nk = k1 < 0 ? dims[2] : k1 - k0 + 1, kOff = k1 < 0 ? 0 : k0;
  pvField *f = NULL;
  if (pvFieldNew(dims[0], dims[1], nk, &f)) return PV_ERESOURCE;
  const size_t ns = (size_t)dims[0] * dims[1] * nk, nc = pvParallelChunks(ns, PV_SOLUTION_CHUNK_POINTS);
  fieldChunks F = {f,
                   fn,
                   gamma,
                   ns,
                   pvCalloc(nc ? nc : 1, sizeof *F.part, "field chunks"),
                   pvCalloc(nc ? nc : 1, sizeof *F.first, "field chunks"),
                   pvCalloc(nc ? nc : 1, sizeof *F.firstValue, "field chunks"),
                   0};
  if (!F.part || !F.first || !F.firstValue) {
    rc = PV_ERESOURCE;
    goto done;
  }
  pvWarnQuiet = 1;
  rc = pvPlot3dReadSolutionChunks(q, block, k0, k1, fieldChunk, &F, &F.fileGamma, NULL);
  pvWarnQuiet = quiet;
  if (rc) goto done;
  if ((rc = pvFieldDeriveCheck(fn, F.fileGamma > 0 ? F.fileGamma : gamma))) goto done;
  size_t bad = 0, first = 0;
  float fv = 0;
  long guarded = 0;
  for (size_t c = 0; c < nc; c++) {
    if (F.part[c][0] && (!bad || F.first[c] < first)) {
      first = F.first[c];
      fv = F.firstValue[c];
    }
    bad += (size_t)F.part[c][0];
    guarded += F.part[c][1];
  }
  if (bad) {
    /* finiteSolution's message */
    size_t pt = first % ns;
    int i = (int)(pt % (size_t)dims[0]), j = (int)(pt / (size_t)dims[0] % (size_t)dims[1]),
        k = kOff + (int)(pt / ((size_t)dims[0] * dims[1]));
    rc = pvErrSet(
        PV_EFORMAT,
        "%s: %zu of the solution's %zu values are not finite (the first, %s at point i=%d j=%d k=%d, is %g): "
        "expected finite values",
        q, bad, 5 * ns, var[first / ns], i, j, k, (double)fv);
    goto done;
  }
  pvFieldGuardWarn(fn, guarded, ns);
  pvFieldRange(f);
  *out = f;
  f = NULL;
done:
  pvFieldNix(f);
  free(F.part);
  free(F.first);
  free(F.firstValue);
  return rc;
}

int pvPlot3dReadPairField(const char *xyz, const char *q, int block, pvFunction fn, double gamma, pvGrid **g,
                          pvField **field) {
  int dg[3], dq[3], rc, quiet = pvWarnQuiet;
  pvPlot3dLayout lg, lq;
  *g = NULL;
  *field = NULL;
  if ((rc = pvPlot3dReadDims(xyz, 0, block, dg, &lg))) return rc;
  if ((rc = pvSceneMemoryCheck(dg[0], dg[1], dg[2], xyz))) return rc;
  if ((rc = pvPlot3dReadDims(q, 1, block, dq, &lq))) return rc;
  if (dg[0] != dq[0] || dg[1] != dq[1] || dg[2] != dq[2])
    return pvErrSet(
        PV_EFORMAT,
        "%s: solution is %d x %d x %d but the grid %s is %d x %d x %d: expected the same dimensions", q,
        dq[0], dq[1], dq[2], xyz, dg[0], dg[1], dg[2]);
  if (lg.trailing > 0) pvWarn("%s: %ld bytes follow the data; ignored", xyz, lg.trailing);
  if (lq.trailing > 0) pvWarn("%s: %ld bytes follow the data; ignored", q, lq.trailing);
  pvWarnQuiet = 1;
  rc = pvPlot3dReadGrid(xyz, block, g, NULL);
  pvWarnQuiet = quiet;
  if (!rc) rc = finiteGrid(*g, xyz, 0);
  if (!rc && ((*g)->ni != dq[0] || (*g)->nj != dq[1] || (*g)->nk != dq[2]))
    rc = pvErrSet(PV_EINTERNAL, "%s: grid dimensions changed between header and read", xyz);
  if (!rc) rc = pvPlot3dReadSlabField(q, block, 0, -1, dq, fn, gamma, field);
  if (rc) {
    pvGridNix(*g);
    *g = NULL;
  }
  return rc;
}
