/*
** field.c -- derived scalar fields of a PLOT3D solution (density,
** velocity, pressure, Mach number, energy): the value the renderer maps to
** colour and opacity, one per grid point, computed in double and stored as
** float.  The formulas: docs/DESIGN.md, "renderer/data/field.c".
*/
#include <math.h>
#include <stdlib.h>
#include <strings.h>

#include <float.h>

#include "pvbase.h"
#include "pvolvis.h"
#include "pvdata.h"

static const char *const fnName[PV_FN_COUNT] = {"density", "pressure", "mach", "velocity", "energy"};

int pvFunctionParse(const char *name, pvFunction *out) {
  if (name) {
    for (int f = 0; f < PV_FN_COUNT; f++)
      if (strcasecmp(name, fnName[f]) == 0) {
        if (out) *out = (pvFunction)f;
        return PV_OK;
      }
    if (strcasecmp(name, "local_mach") == 0) {
      if (out) *out = PV_FN_MACH;
      return PV_OK;
    }
  }
  return pvErrSet(
      PV_EARG,
      "unknown function '%s': expected one of density, pressure, mach (or local_mach), velocity, energy",
      name ? name : "(null)");
}

const char *pvFunctionName(pvFunction f) {
  if ((int)f < 0 || f >= PV_FN_COUNT) return "unknown";
  return fnName[f];
}

int pvFieldNew(int ni, int nj, int nk, pvField **out) {
  pvField *f;
  size_t n;
  int rc;
  *out = NULL;
  if ((rc = pvPointsCheck("field", ni, nj, nk, 1, PV_EARG, &n))) return rc;
  if (!(f = pvCalloc(1, sizeof *f, "field"))) return PV_ERESOURCE;
  f->ni = ni;
  f->nj = nj;
  f->nk = nk;
  if (!(f->v = pvCalloc(n, sizeof(float), "field values"))) {
    free(f);
    return PV_ERESOURCE;
  }
  *out = f;
  return PV_OK;
}

void pvFieldNix(pvField *f) {
  if (!f) return;
  free(f->v);
  free(f);
}

/* Points per work item of the parallel loops here (parfor.c). */
#define FIELD_CHUNK ((size_t)1 << 16)

typedef struct {
  const float *v;
  double (*mm)[2];
} rangeJob;

static void rangeChunk(void *ctx, size_t lo, size_t hi, size_t c) {
  const rangeJob *R = ctx;
  double mn = HUGE_VAL, mx = -HUGE_VAL;
  float fmn, fmx;
  /* every value finite: the lanes' range is the loop's below */
  if (!pvFloatsNonFinite(R->v + lo, hi - lo)) {
    pvFloatsRange(R->v + lo, hi - lo, 1, &fmn, &fmx);
    R->mm[c][0] = fmn;
    R->mm[c][1] = fmx;
    return;
  }
  for (size_t p = lo; p < hi; p++) {
    double v = R->v[p];
    if (!isfinite(v)) continue;
    if (v < mn) mn = v;
    if (v > mx) mx = v;
  }
  R->mm[c][0] = mn;
  R->mm[c][1] = mx;
}

void pvFieldRange(pvField *f) {
  size_t n, nc;
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  if (!f) return;
  n = (size_t)f->ni * f->nj * f->nk;
  nc = pvParallelChunks(n, FIELD_CHUNK);
  rangeJob R = {f->v, malloc((nc ? nc : 1) * sizeof *R.mm)};
  if (R.mm) {
    pvParallelFor(n, FIELD_CHUNK, rangeChunk, &R);
    for (size_t c = 0; c < nc; c++) {
      if (R.mm[c][0] < lo) lo = R.mm[c][0];
      if (R.mm[c][1] > hi) hi = R.mm[c][1];
    }
    free(R.mm);
  } else {
    double one[1][2];
    R.mm = one;
    for (size_t c = 0; c < nc; c++) { /* no memory for the partials: one chunk at a time */
      rangeChunk(&R, c * FIELD_CHUNK, (c + 1) * FIELD_CHUNK < n ? (c + 1) * FIELD_CHUNK : n, 0);
      if (one[0][0] < lo) lo = one[0][0];
      if (one[0][1] > hi) hi = one[0][1];
    }
  }
  if (lo > hi) lo = hi = 0; /* no finite value */
  f->vmin = lo;
  f->vmax = hi;
}

/* One point's value; *guard set when a guard replaced the formula. */
static double derive1(const float *q, size_t n, size_t p, pvFunction fn, double gamma, int *guard) {
  double rho = q[p], mu = q[n + p], mv = q[2 * n + p], mw = q[3 * n + p], re0 = q[4 * n + p];
  double m2, v, pr, a2;
  switch (fn) {
    case PV_FN_DENSITY: return rho;
    case PV_FN_ENERGY: return re0;
    default: break;
  }
  if (rho <= 0) {
    *guard = 1;
    return 0;
  }
  m2 = mu * mu + mv * mv + mw * mw; /* |rho v|^2 */
  v = sqrt(m2) / rho;
  if (fn == PV_FN_VELOCITY) return v;
  pr = (gamma - 1) * (re0 - 0.5 * m2 / rho);
  if (fn == PV_FN_PRESSURE) return pr;
  if (pr <= 0) {
    *guard = 1;
    return 0;
  }
  a2 = gamma * pr / rho;
  return v / sqrt(a2);
}

typedef struct {
  const float *q;
  float *v;
  size_t n;
  pvFunction fn;
  double gamma;
  long *guarded; /* per chunk */
} deriveJob;

static void deriveChunk(void *ctx, size_t lo, size_t hi, size_t c) {
  const deriveJob *D = ctx;
  long guarded = 0;
  for (size_t p = lo; p < hi; p++) {
    int guard = 0;
    double v = derive1(D->q, D->n, p, D->fn, D->gamma, &guard);
    /* clamp so the float conversion is defined for huge values */
    D->v[p] = v > FLT_MAX ? INFINITY : v < -FLT_MAX ? -INFINITY : (float)v;
    guarded += guard;
  }
  D->guarded[c] = guarded;
}

long pvFieldDerivePoints(const float *q, size_t stride, size_t m, pvFunction fn, double gamma, float *v) {
  long guarded = 0;
  for (size_t p = 0; p < m; p++) {
    int guard = 0;
    double x = derive1(q, stride, p, fn, gamma, &guard);
    /* clamp so the float conversion is defined for huge values (deriveChunk's) */
    v[p] = x > FLT_MAX ? INFINITY : x < -FLT_MAX ? -INFINITY : (float)x;
    guarded += guard;
  }
  return guarded;
}

int pvFieldDeriveCheck(pvFunction fn, double gamma) {
  if ((int)fn < 0 || fn >= PV_FN_COUNT)
    return pvErrSet(PV_EARG, "derived field %d: expected one of density, pressure, mach, velocity, energy",
                    (int)fn);
  if (!isfinite(gamma) || gamma <= 1)
    return pvErrSet(PV_EARG, "ratio of specific heats gamma = %g: expected a finite value above 1", gamma);
  return PV_OK;
}

void pvFieldGuardWarn(pvFunction fn, long guarded, size_t n) {
  if (guarded)
    pvWarn("%s: %ld of %zu points have %s, set to 0", pvFunctionName(fn), guarded, n,
           fn == PV_FN_MACH ? "density or pressure <= 0" : "density <= 0");
}

int pvFieldDerive(const pvSolution *s, pvFunction fn, double gamma, pvField **out) {
  pvField *f;
  size_t n;
  long guarded = 0;
  if (out) *out = NULL;
  if (!out || !s || !s->q) return pvErrSet(PV_EINTERNAL, "pvFieldDerive: no solution or no output pointer");
  int rc = pvFieldDeriveCheck(fn, gamma);
  if (rc) return rc;
  if (pvFieldNew(s->ni, s->nj, s->nk, &f)) return PV_ERESOURCE;
  n = (size_t)s->ni * s->nj * s->nk;
  {
    const size_t nc = pvParallelChunks(n, FIELD_CHUNK);
    deriveJob D = {s->q, f->v, n, fn, gamma, pvCalloc(nc ? nc : 1, sizeof(long), "field")};
    if (!D.guarded) {
      pvFieldNix(f);
      return PV_ERESOURCE;
    }
    pvParallelFor(n, FIELD_CHUNK, deriveChunk, &D);
    for (size_t c = 0; c < nc; c++) guarded += D.guarded[c];
    free(D.guarded);
  }
  pvFieldGuardWarn(fn, guarded, n);
  pvFieldRange(f);
  *out = f;
  return PV_OK;
}
