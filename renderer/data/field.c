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
  D->guarded[c] = pvFieldDerivePoints(D->q + lo, D->n, hi - lo, D->fn, D->gamma, D->v + lo);
}

#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__)
#include <immintrin.h>
#define FIELD_MACH_LANES 1
/* derive1's Mach number four points at a time in AVX2's double lanes: its
   operations in its order (no fused multiply-add), so each lane is
   derive1's bits, and the float rounding and clamp of
   pvFieldDerivePoints.  Four with a guard (density or pressure <= 0) are
   derive1's point by point.  The points done: m less m % 4, *guarded
   their guards. */
__attribute__((target("avx2"))) static size_t machLanes(const float *q, size_t stride, size_t m, double gamma,
                                                        float *v, long *guarded) {
  const __m256d g = _mm256_set1_pd(gamma), g1 = _mm256_set1_pd(gamma - 1), half = _mm256_set1_pd(0.5),
                zero = _mm256_setzero_pd(), big = _mm256_set1_pd(FLT_MAX), nbig = _mm256_set1_pd(-FLT_MAX);
  const __m256d inf = _mm256_set1_pd(INFINITY), ninf = _mm256_set1_pd(-INFINITY);
  size_t p = 0;
  for (; m - p >= 4; p += 4) {
    const __m256d rho = _mm256_cvtps_pd(_mm_loadu_ps(q + p)),
                  mu = _mm256_cvtps_pd(_mm_loadu_ps(q + stride + p)),
                  mv = _mm256_cvtps_pd(_mm_loadu_ps(q + 2 * stride + p)),
                  mw = _mm256_cvtps_pd(_mm_loadu_ps(q + 3 * stride + p)),
                  re0 = _mm256_cvtps_pd(_mm_loadu_ps(q + 4 * stride + p));
    const __m256d m2 =
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(mu, mu), _mm256_mul_pd(mv, mv)), _mm256_mul_pd(mw, mw));
    const __m256d vel = _mm256_div_pd(_mm256_sqrt_pd(m2), rho);
    const __m256d pr = _mm256_mul_pd(g1, _mm256_sub_pd(re0, _mm256_div_pd(_mm256_mul_pd(half, m2), rho)));
    if (_mm256_movemask_pd(
            _mm256_or_pd(_mm256_cmp_pd(rho, zero, _CMP_LE_OQ), _mm256_cmp_pd(pr, zero, _CMP_LE_OQ)))) {
      for (size_t e = p; e < p + 4; e++) {
        int guard = 0;
        const double x = derive1(q, stride, e, PV_FN_MACH, gamma, &guard);
        v[e] = x > FLT_MAX ? INFINITY : x < -FLT_MAX ? -INFINITY : (float)x;
        *guarded += guard;
      }
      continue;
    }
    const __m256d a2 = _mm256_div_pd(_mm256_mul_pd(g, pr), rho);
    const __m256d x = _mm256_div_pd(vel, _mm256_sqrt_pd(a2));
    /* past the float range: an infinity, which converts to itself */
    __m256d c = _mm256_blendv_pd(x, inf, _mm256_cmp_pd(x, big, _CMP_GT_OQ));
    c = _mm256_blendv_pd(c, ninf, _mm256_cmp_pd(x, nbig, _CMP_LT_OQ));
    _mm_storeu_ps(v + p, _mm256_cvtpd_ps(c));
  }
  return p;
}

static int haveAvx2(void) {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}
#endif

long pvFieldDerivePoints(const float *q, size_t stride, size_t m, pvFunction fn, double gamma, float *v) {
  long guarded = 0;
  size_t p = 0;
#ifdef FIELD_MACH_LANES
  if (fn == PV_FN_MACH && haveAvx2()) p = machLanes(q, stride, m, gamma, v, &guarded);
#endif
  for (; p < m; p++) {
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
