/*
** test_field.c -- derived fields: name parsing, each formula against hand
** values, the p <= 0 / rho <= 0 guards and their warning, ranges over
** finite values, and the real blunt fin's ranges (when the files are at
** ../shared/data/bluntfin, relative to the repo root).
*/
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>
#include <sys/stat.h>

#include <float.h>

#include "pvolvis.h"
#include "pvdata.h"

#define REAL_Q "../shared/data/bluntfin/bluntfinq.bin"

static int setupQuiet(void **state) {
  (void)state;
  pvWarnQuiet = 1;
  return 0;
}

static void test_parse_names(void **state) {
  static const struct {
    const char *name;
    pvFunction f;
  } ok[] = {{"density", PV_FN_DENSITY}, {"PRESSURE", PV_FN_PRESSURE}, {"Mach", PV_FN_MACH},
            {"local_mach", PV_FN_MACH}, {"Local_Mach", PV_FN_MACH},   {"velocity", PV_FN_VELOCITY},
            {"energy", PV_FN_ENERGY}};
  pvFunction f;
  (void)state;
  for (size_t n = 0; n < sizeof ok / sizeof ok[0]; n++) {
    f = PV_FN_COUNT;
    assert_int_equal(pvFunctionParse(ok[n].name, &f), PV_OK);
    assert_int_equal(f, ok[n].f);
  }
  for (int k = 0; k < PV_FN_COUNT; k++) {
    assert_int_equal(pvFunctionParse(pvFunctionName((pvFunction)k), &f), PV_OK);
    assert_int_equal(f, k);
  }
  assert_string_equal(pvFunctionName(PV_FN_MACH), "mach");
  assert_string_equal(pvFunctionName(PV_FN_COUNT), "unknown");
  assert_int_not_equal(pvFunctionParse("vorticity", &f), PV_OK);
  assert_non_null(strstr(pvErrMsg(), "vorticity"));
  for (int k = 0; k < PV_FN_COUNT; k++) assert_non_null(strstr(pvErrMsg(), pvFunctionName((pvFunction)k)));
  assert_int_not_equal(pvFunctionParse("", &f), PV_OK);
  assert_int_not_equal(pvFunctionParse("mach2", &f), PV_OK);
  assert_int_not_equal(pvFunctionParse(NULL, &f), PV_OK);
}

/* One point per case: q given, expected values by hand. */
static void setPoint(pvSolution *s, size_t p, double rho, double u, double v, double w, double pr,
                     double gamma) {
  size_t n = (size_t)s->ni * s->nj * s->nk;
  s->q[p] = (float)rho;
  s->q[n + p] = (float)(rho * u);
  s->q[2 * n + p] = (float)(rho * v);
  s->q[3 * n + p] = (float)(rho * w);
  s->q[4 * n + p] = (float)(pr / (gamma - 1) + 0.5 * rho * (u * u + v * v + w * w));
}

static void test_formulas(void **state) {
  const double gamma = 1.4;
  pvSolution *s = NULL;
  assert_int_equal(pvSolutionNew(2, 2, 2, &s), PV_OK);
  pvField *f[PV_FN_COUNT];
  (void)state;
  assert_non_null(s);
  /* |v| = 5 (3-4-0), rho 2, p 1: a = sqrt(1.4 * 1 / 2), M = 5 / a */
  setPoint(s, 0, 2, 3, 4, 0, 1, gamma);
  /* at rest: M = 0 */
  setPoint(s, 1, 1.5, 0, 0, 0, 0.7, gamma);
  /* 3-D velocity (1, 2, 2): |v| = 3 */
  setPoint(s, 2, 0.5, 1, -2, 2, 2, gamma);
  for (size_t p = 3; p < 8; p++) setPoint(s, p, 1, 2.95, 0, 0, 1 / gamma, gamma);
  for (int k = 0; k < PV_FN_COUNT; k++)
    assert_int_equal(pvFieldDerive(s, (pvFunction)k, gamma, &f[k]), PV_OK);
  assert_float_equal(f[PV_FN_DENSITY]->v[0], 2, 1e-6);
  assert_float_equal(f[PV_FN_VELOCITY]->v[0], 5, 1e-5);
  assert_float_equal(f[PV_FN_PRESSURE]->v[0], 1, 1e-5);
  assert_float_equal(f[PV_FN_MACH]->v[0], 5 / sqrt(0.7), 1e-5);
  assert_float_equal(f[PV_FN_ENERGY]->v[0], 2.5 + 25, 1e-5);
  assert_float_equal(f[PV_FN_MACH]->v[1], 0, 0);
  assert_float_equal(f[PV_FN_PRESSURE]->v[1], 0.7, 1e-6);
  assert_float_equal(f[PV_FN_VELOCITY]->v[2], 3, 1e-6);
  assert_float_equal(f[PV_FN_MACH]->v[2], 3 / sqrt(1.4 * 2 / 0.5), 1e-5);
  /* free stream: M = 2.95 exactly as built */
  assert_float_equal(f[PV_FN_MACH]->v[5], 2.95, 1e-5);
  /* ranges */
  assert_float_equal(f[PV_FN_MACH]->vmin, 0, 0);
  assert_float_equal(f[PV_FN_MACH]->vmax, 5 / sqrt(0.7), 1e-5);
  assert_float_equal(f[PV_FN_DENSITY]->vmin, 0.5, 1e-7);
  assert_float_equal(f[PV_FN_DENSITY]->vmax, 2, 1e-7);
  assert_int_equal(f[PV_FN_MACH]->ni, 2);
  for (int k = 0; k < PV_FN_COUNT; k++) pvFieldNix(f[k]);
  /* gamma changes pressure: (gamma-1) scale */
  assert_int_equal(pvFieldDerive(s, PV_FN_PRESSURE, 1.2, &f[0]), PV_OK);
  assert_float_equal(f[0]->v[0], 0.2 * (1 / 0.4), 1e-5);
  pvFieldNix(f[0]);
  pvSolutionNix(s);
}

static void test_guards_warn_once(void **state) {
  pvSolution *s = NULL;
  assert_int_equal(pvSolutionNew(3, 1, 1, &s), PV_OK);
  pvField *f;
  size_t n = 3;
  int before;
  (void)state;
  setPoint(s, 0, 1, 1, 0, 0, 1, 1.4);
  /* rho = 0 */
  s->q[1] = 0;
  s->q[n + 1] = 1;
  s->q[4 * n + 1] = 3;
  /* p < 0: kinetic energy above the total */
  s->q[2] = 1;
  s->q[n + 2] = 3;
  s->q[4 * n + 2] = 1;
  before = pvWarnCount;
  assert_int_equal(pvFieldDerive(s, PV_FN_MACH, 1.4, &f), PV_OK);
  assert_int_equal(pvWarnCount, before + 1);
  assert_float_equal(f->v[1], 0, 0);
  assert_float_equal(f->v[2], 0, 0);
  assert_true(f->v[0] > 0);
  pvFieldNix(f);
  before = pvWarnCount;
  assert_int_equal(pvFieldDerive(s, PV_FN_VELOCITY, 1.4, &f), PV_OK);
  assert_int_equal(pvWarnCount, before + 1); /* rho = 0 only */
  assert_float_equal(f->v[1], 0, 0);
  assert_float_equal(f->v[2], 3, 1e-6);
  pvFieldNix(f);
  /* pressure is the formula, negative values included */
  assert_int_equal(pvFieldDerive(s, PV_FN_PRESSURE, 1.4, &f), PV_OK);
  assert_true(f->v[2] < 0);
  pvFieldNix(f);
  /* density and energy need no guard: no warning */
  before = pvWarnCount;
  assert_int_equal(pvFieldDerive(s, PV_FN_DENSITY, 1.4, &f), PV_OK);
  assert_int_equal(pvWarnCount, before);
  pvFieldNix(f);
  /* bad arguments */
  assert_int_not_equal(pvFieldDerive(s, PV_FN_MACH, 1.0, &f), PV_OK);
  assert_null(f);
  assert_non_null(strstr(pvErrMsg(), "gamma"));
  assert_int_not_equal(pvFieldDerive(s, PV_FN_MACH, NAN, &f), PV_OK);
  assert_int_not_equal(pvFieldDerive(s, PV_FN_COUNT, 1.4, &f), PV_OK);
  assert_int_not_equal(pvFieldDerive(NULL, PV_FN_MACH, 1.4, &f), PV_OK);
  pvSolutionNix(s);
}

static void test_range_finite_only(void **state) {
  pvField *f = NULL;
  assert_int_equal(pvFieldNew(4, 1, 1, &f), PV_OK);
  (void)state;
  assert_non_null(f);
  f->v[0] = NAN;
  f->v[1] = -2;
  f->v[2] = INFINITY;
  f->v[3] = 7;
  pvFieldRange(f);
  assert_float_equal(f->vmin, -2, 0);
  assert_float_equal(f->vmax, 7, 0);
  for (int p = 0; p < 4; p++) f->v[p] = NAN;
  pvFieldRange(f);
  assert_float_equal(f->vmin, 0, 0);
  assert_float_equal(f->vmax, 0, 0);
  pvFieldNix(f);
  /* the constructors' convention: a status, the object or NULL in *out,
     the message naming what was wrong */
  f = (pvField *)&f;
  assert_int_equal(pvFieldNew(0, 2, 2, &f), PV_EARG);
  assert_null(f);
  assert_non_null(strstr(pvErrMsg(), "field dimensions 0 x 2 x 2"));
  {
    pvGrid *g = NULL;
    pvSolution *s = NULL;
    pvDataset *d = NULL;
    pvImage *im = NULL;
    uint8_t *blank = (uint8_t *)&blank;
    assert_int_equal(pvGridNew(1, 2, 2, 0, &g), PV_EFORMAT);
    assert_null(g);
    assert_int_equal(pvSolutionNew(2, -1, 2, &s), PV_EFORMAT);
    assert_null(s);
    assert_int_equal(pvDatasetNew(0, &d), PV_EFORMAT);
    assert_null(d);
    assert_int_equal(pvImageNew(0, 5, &im), PV_EARG);
    assert_null(im);
    assert_non_null(strstr(pvErrMsg(), "image of 0 x 5 pixels"));
    assert_int_equal(pvGridNew(2, 2, 2, 0, &g), PV_OK);
    assert_int_equal(pvCellBlankNew(g, &blank), PV_OK);
    assert_null(blank); /* no IBLANK: no flags */
    pvGridNix(g);
  }
  /* non-finite inputs give non-finite values, skipped by the range */
  {
    pvSolution *s = NULL;
    assert_int_equal(pvSolutionNew(2, 1, 1, &s), PV_OK);
    pvField *m;
    setPoint(s, 0, 1, 1, 0, 0, 1, 1.4);
    setPoint(s, 1, 1, 2, 0, 0, 1, 1.4);
    s->q[1] = NAN;
    assert_int_equal(pvFieldDerive(s, PV_FN_MACH, 1.4, &m), PV_OK);
    assert_true(isnan(m->v[1]));
    assert_float_equal(m->vmax, m->v[0], 0);
    pvFieldNix(m);
    pvSolutionNix(s);
  }
}

static void test_real_bluntfin_ranges(void **state) {
  struct stat st;
  pvSolution *s = NULL;
  pvField *f;
  (void)state;
  if (stat(REAL_Q, &st) != 0) skip();
  assert_int_equal(pvPlot3dReadSolution(REAL_Q, 0, &s, NULL), PV_OK);
  assert_int_equal(pvFieldDerive(s, PV_FN_MACH, PV_GAMMA_DEFAULT, &f), PV_OK);
  assert_float_equal(f->vmin, 0, 1e-3);
  assert_float_equal(f->vmax, 3.3854, 1e-3);
  pvFieldNix(f);
  assert_int_equal(pvFieldDerive(s, PV_FN_DENSITY, PV_GAMMA_DEFAULT, &f), PV_OK);
  assert_float_equal(f->vmin, 0.1926, 1e-3);
  assert_float_equal(f->vmax, 4.9775, 1e-3);
  pvFieldNix(f);
  assert_int_equal(pvFieldDerive(s, PV_FN_ENERGY, PV_GAMMA_DEFAULT, &f), PV_OK);
  assert_float_equal(f->vmin, 0.768957, 1e-3);
  assert_float_equal(f->vmax, 25.161, 1e-3);
  pvFieldNix(f);
  assert_int_equal(pvFieldDerive(s, PV_FN_PRESSURE, PV_GAMMA_DEFAULT, &f), PV_OK);
  assert_true(f->vmin > 0); /* no guard needed on the real data */
  pvFieldNix(f);
  pvSolutionNix(s);
}

/* The Mach number in lanes (field.c's machLanes, where the processor has
   AVX2) is the formula's bits point by point: 4099 points (a tail of 3),
   values spread over 2^40 in magnitude, pressures near 0 among them,
   guarded points (density or pressure <= 0) from point 2001 on (four
   with one go point by point); the guards counted. */
static void test_mach_lanes_bitwise(void **state) {
  (void)state;
  enum { N = 4099 };
  static float q[5 * N], v[N];
  unsigned seed = 777;
  long guards = 0;
  const double gamma = 1.4;
  for (int p = 0; p < N; p++) {
    float r[5];
    for (int a = 0; a < 5; a++) {
      seed = seed * 1103515245u + 12345u;
      r[a] = (float)ldexp(1.0 + (seed >> 8) % 1000 / 1000.0, (int)(seed >> 20) % 40 - 20);
      if (a >= 1 && a <= 3 && (seed & 1)) r[a] = -r[a];
    }
    /* energy above the kinetic part: a positive pressure, some nearly 0 */
    const double m2 = (double)r[1] * r[1] + (double)r[2] * r[2] + (double)r[3] * r[3];
    r[4] = (float)(0.5 * m2 / r[0] * (1 + (p % 7 == 0 ? 1e-6 : (double)r[4])));
    if (p > 2000 && p % 97 == 0) r[0] = p % 2 ? 0.0f : -r[0];
    if (p > 2000 && p % 89 == 0) r[4] = 0;
    for (int a = 0; a < 5; a++) q[a * N + p] = r[a];
  }
  long got = pvFieldDerivePoints(q, N, N, PV_FN_MACH, gamma, v);
  for (int p = 0; p < N; p++) {
    const double rho = q[p], mu = q[N + p], mv = q[2 * N + p], mw = q[3 * N + p], re0 = q[4 * N + p];
    double x;
    const double m2 = mu * mu + mv * mv + mw * mw, vel = sqrt(m2) / rho;
    const double pr = (gamma - 1) * (re0 - 0.5 * m2 / rho);
    if (rho <= 0 || pr <= 0) {
      x = 0;
      guards++;
    } else
      x = vel / sqrt(gamma * pr / rho);
    const float want = x > FLT_MAX ? INFINITY : x < -FLT_MAX ? -INFINITY : (float)x;
    assert_memory_equal(&v[p], &want, sizeof want);
  }
  assert_int_equal(got, guards);
  assert_true(guards > 10);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_parse_names),          cmocka_unit_test(test_formulas),
      cmocka_unit_test(test_guards_warn_once),     cmocka_unit_test(test_range_finite_only),
      cmocka_unit_test(test_real_bluntfin_ranges), cmocka_unit_test(test_mach_lanes_bitwise),
  };
  return cmocka_run_group_tests(tests, setupQuiet, NULL);
}
