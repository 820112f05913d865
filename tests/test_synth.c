/*
** test_synth.c -- the synthetic blunt-fin grid and flow (dimensions,
** extents, topology, wall clustering, the collapsed line, handedness of
** every cell corner, the Mach field: free stream 2.95, bow shock, zero at
** the walls; determinism) and the Cartesian grids for analytic tests.
*/
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "pvolvis.h"

#define XMIN -7.81575
#define XMAX 14.3622
#define YMAX 8.32756
#define ZMAX 5.72425

static int setupQuiet(void **state) {
  (void)state;
  pvWarnQuiet = 1;
  return 0;
}

static const float *P(const pvGrid *g, int i, int j, int k) { return g->xyz + 3 * PV_PIDX(g, i, j, k); }

static double dist(const float *a, const float *b) {
  double d0 = (double)a[0] - b[0], d1 = (double)a[1] - b[1], d2 = (double)a[2] - b[2];
  return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

/* Corner Jacobians (triple products of the three edges leaving each
   corner, oriented along +i, +j, +k) of every cell, in double.  Counts
   negative ones and zero ones (the corners on a collapsed edge). */
static void handedness(const pvGrid *g, long *negative, long *zero, long *zeroOffLine) {
  *negative = *zero = *zeroOffLine = 0;
  for (int k = 0; k + 1 < g->nk; k++)
    for (int j = 0; j + 1 < g->nj; j++)
      for (int i = 0; i + 1 < g->ni; i++)
        for (int c = 0; c < 8; c++) {
          int a = c & 1, b = (c >> 1) & 1, d = (c >> 2) & 1;
          const float *p0 = P(g, i + a, j + b, k + d);
          const float *pi = P(g, i + 1 - a, j + b, k + d);
          const float *pj = P(g, i + a, j + 1 - b, k + d);
          const float *pk = P(g, i + a, j + b, k + 1 - d);
          double ei[3], ej[3], ek[3], J;
          for (int x = 0; x < 3; x++) {
            ei[x] = ((double)pi[x] - p0[x]) * (a ? -1 : 1);
            ej[x] = ((double)pj[x] - p0[x]) * (b ? -1 : 1);
            ek[x] = ((double)pk[x] - p0[x]) * (d ? -1 : 1);
          }
          J = ei[0] * (ej[1] * ek[2] - ej[2] * ek[1]) - ei[1] * (ej[0] * ek[2] - ej[2] * ek[0]) +
              ei[2] * (ej[0] * ek[1] - ej[1] * ek[0]);
          if (J < 0)
            (*negative)++;
          else if (J == 0) {
            (*zero)++;
            if (!(i == 0 && j == 0 && a == 0)) (*zeroOffLine)++;
          }
        }
}

static double maxAspect(const pvGrid *g) {
  double amax = 0;
  for (int k = 0; k + 1 < g->nk; k++)
    for (int j = 0; j + 1 < g->nj; j++)
      for (int i = 0; i + 1 < g->ni; i++) {
        double lo = HUGE_VAL, hi = 0;
        for (int e = 0; e < 12; e++) {
          int dir = e / 4, u = e & 1, v = (e >> 1) & 1, o[3] = {0, 0, 0}, q[3];
          o[(dir + 1) % 3] = u;
          o[(dir + 2) % 3] = v;
          memcpy(q, o, sizeof q);
          q[dir] = 1;
          double l = dist(P(g, i + o[0], j + o[1], k + o[2]), P(g, i + q[0], j + q[1], k + q[2]));
          if (l > 0 && l < lo) lo = l;
          if (l > hi) hi = l;
        }
        if (hi / lo > amax) amax = hi / lo;
      }
  return amax;
}

static void test_dims_extents_topology(void **state) {
  pvGrid *g = NULL;
  pvSolution *s = NULL;
  (void)state;
  assert_int_equal(pvSynthBluntFin(40, 32, 32, &g, &s), PV_OK);
  assert_int_equal(g->ni, 40);
  assert_int_equal(g->nj, 32);
  assert_int_equal(g->nk, 32);
  assert_int_equal(s->ni, 40);
  assert_int_equal(s->nk, 32);
  assert_null(g->iblank);
  assert_float_equal(g->bmin[0], XMIN, 1e-4);
  assert_float_equal(g->bmax[0], XMAX, 1e-4);
  assert_float_equal(g->bmin[1], 0, 1e-6);
  assert_float_equal(g->bmax[1], YMAX, 1e-4);
  assert_float_equal(g->bmin[2], 0, 0);
  assert_float_equal(g->bmax[2], ZMAX, 1e-4);
  for (int j = 0; j < g->nj; j++)
    for (int i = 0; i < g->ni; i++) {
      assert_true(P(g, i, j, 0)[2] == 0);                       /* k=0: the plate */
      assert_float_equal(P(g, i, j, g->nk - 1)[2], ZMAX, 1e-5); /* k=max: the top */
    }
  for (int k = 0; k < g->nk; k++) {
    for (int j = 0; j < g->nj; j++) {
      const float *a = P(g, 0, j, k), *b = P(g, g->ni - 1, j, k);
      assert_true(a[1] == 0);                                /* i=0: symmetry plane */
      assert_true(a[0] <= -1 + 1e-6 && a[0] >= XMIN - 1e-4); /* ahead of the fin */
      assert_float_equal(b[0], XMAX, 1e-4);                  /* i=max: outflow */
    }
    for (int i = 0; i < g->ni; i++) {
      const float *f = P(g, i, 0, k), *o = P(g, i, g->nj - 1, k);
      /* j=0: the fin, nose circle of radius 1 then the flat side y=1 */
      if (f[0] < 0)
        assert_float_equal(hypot(f[0], f[1]), 1, 1e-5);
      else
        assert_float_equal(f[1], 1, 1e-6);
      /* j=max: the outer boundary, ellipse then y = YMAX */
      if (o[0] < 0)
        assert_float_equal(hypot(o[0] / -XMIN, o[1] / YMAX), 1, 1e-5);
      else
        assert_float_equal(o[1], YMAX, 1e-4);
    }
  }
  /* leading edge on the symmetry plane, fin reaching the outflow */
  assert_float_equal(P(g, 0, 0, 0)[0], -1, 1e-6);
  assert_float_equal(P(g, g->ni - 1, 0, 0)[0], XMAX, 1e-4);
  assert_float_equal(s->fsmach, 2.95, 1e-12);
  pvGridNix(g);
  pvSolutionNix(s);
}

static void test_clustering_and_collapsed_line(void **state) {
  pvGrid *g = NULL;
  long zero[3] = {0, 0, 0}, zeroAt0 = 0;
  double emin = HUGE_VAL, emax = 0;
  (void)state;
  assert_int_equal(pvSynthBluntFin(40, 32, 32, &g, NULL), PV_OK);
  for (int k = 0; k < g->nk; k++)
    for (int j = 0; j < g->nj; j++)
      for (int i = 0; i < g->ni; i++) {
        int nb[3][3] = {{i + 1, j, k}, {i, j + 1, k}, {i, j, k + 1}};
        for (int d = 0; d < 3; d++) {
          double l;
          if (nb[d][0] >= g->ni || nb[d][1] >= g->nj || nb[d][2] >= g->nk) continue;
          l = dist(P(g, i, j, k), P(g, nb[d][0], nb[d][1], nb[d][2]));
          if (l == 0) {
            zero[d]++;
            if (d == 1 && i == 0 && j == 0) zeroAt0++;
          } else {
            if (l < emin) emin = l;
            if (l > emax) emax = l;
          }
        }
      }
  /* the collapsed line: (0,1,k) on (0,0,k) for every k, nothing else */
  assert_int_equal(zero[0], 0);
  assert_int_equal(zero[1], g->nk);
  assert_int_equal(zeroAt0, g->nk);
  assert_int_equal(zero[2], 0);
  /* wall clustering like the real grid's: edges ~0.0014 .. ~3 */
  assert_true(emin < 0.005);
  assert_true(emax > 1 && emax < 5);
  assert_true(maxAspect(g) > 500);
  assert_true(maxAspect(g) < 1e5);
  pvGridNix(g);
}

static void test_handedness(void **state) {
  static const int dims[][3] = {{40, 32, 32}, {3, 3, 2}, {5, 4, 3}, {81, 64, 10}};
  (void)state;
  for (size_t c = 0; c < sizeof dims / sizeof dims[0]; c++) {
    pvGrid *g = NULL;
    long neg, zero, zeroOff;
    assert_int_equal(pvSynthBluntFin(dims[c][0], dims[c][1], dims[c][2], &g, NULL), PV_OK);
    handedness(g, &neg, &zero, &zeroOff);
    assert_int_equal(neg, 0);
    /* only the corners on the collapsed line: 4 per wedge cell (0,0,k) */
    assert_int_equal(zero, 4L * (g->nk - 1));
    assert_int_equal(zeroOff, 0);
    pvGridNix(g);
  }
}

static void test_mach_field(void **state) {
  pvGrid *g = NULL;
  pvSolution *s = NULL;
  pvField *m = NULL, *rho = NULL, *p = NULL;
  int before, top, shockJ = -1;
  (void)state;
  assert_int_equal(pvSynthBluntFin(40, 32, 32, &g, &s), PV_OK);
  before = pvWarnCount;
  assert_int_equal(pvFieldDerive(s, PV_FN_MACH, PV_GAMMA_DEFAULT, &m), PV_OK);
  assert_int_equal(pvFieldDerive(s, PV_FN_DENSITY, PV_GAMMA_DEFAULT, &rho), PV_OK);
  assert_int_equal(pvFieldDerive(s, PV_FN_PRESSURE, PV_GAMMA_DEFAULT, &p), PV_OK);
  assert_int_equal(pvWarnCount, before); /* no guard needed: rho, p > 0 */
  assert_true(m->vmax >= 2.9 && m->vmax <= 3.1);
  assert_float_equal(m->vmin, 0, 1e-6);
  assert_true(p->vmin > 0);
  assert_true(rho->vmin > 0);
  /* walls: speed and Mach 0 on the plate and on the fin */
  for (int k = 0; k < g->nk; k++)
    for (int j = 0; j < g->nj; j++)
      for (int i = 0; i < g->ni; i++)
        if (k == 0 || j == 0) assert_true(m->v[PV_PIDX(g, i, j, k)] == 0);
  /* boundary layer: Mach grows away from the plate */
  assert_true(m->v[PV_PIDX(g, 30, 20, 1)] < m->v[PV_PIDX(g, 30, 20, 10)]);
  /* free stream far upstream at the top */
  top = g->nk - 1;
  assert_float_equal(m->v[PV_PIDX(g, 0, g->nj - 1, top)], 2.95, 1e-3);
  assert_float_equal(rho->v[PV_PIDX(g, 0, g->nj - 1, top)], 1, 1e-4);
  /* the bow shock on the symmetry plane: Mach falls below 1 between
     x = -2.5 and x = -1.2, the density there rises above 3 */
  for (int j = g->nj - 1; j > 0; j--)
    if (m->v[PV_PIDX(g, 0, j, top)] < 1) {
      shockJ = j;
      break;
    }
  assert_true(shockJ > 0);
  assert_true(P(g, 0, shockJ, top)[0] > -2.5 && P(g, 0, shockJ, top)[0] < -1.2);
  assert_true(rho->v[PV_PIDX(g, 0, shockJ, top)] > 3);
  assert_true(m->v[PV_PIDX(g, 0, shockJ + 3, top)] > 2.5);
  /* downstream along the fin, the flow re-expands to supersonic */
  assert_true(m->v[PV_PIDX(g, g->ni - 1, 20, top)] > 1.5);
  pvFieldNix(m);
  pvFieldNix(rho);
  pvFieldNix(p);
  pvGridNix(g);
  pvSolutionNix(s);
}

static void test_deterministic_and_fast(void **state) {
  pvGrid *g1 = NULL, *g2 = NULL;
  pvSolution *s1 = NULL, *s2 = NULL;
  struct timespec t0, t1;
  size_t n;
  (void)state;
  assert_int_equal(pvSynthBluntFin(40, 32, 32, &g1, &s1), PV_OK);
  clock_gettime(CLOCK_MONOTONIC, &t0);
  assert_int_equal(pvSynthBluntFin(40, 32, 32, &g2, &s2), PV_OK);
  clock_gettime(CLOCK_MONOTONIC, &t1);
  /* reported, not asserted: speed targets live in make bench */
  printf("pvSynthBluntFin(40, 32, 32): %.3f ms\n",
         (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) * 1e-6);
  n = pvGridPoints(g1);
  assert_memory_equal(g1->xyz, g2->xyz, 3 * n * sizeof(float));
  assert_memory_equal(s1->q, s2->q, 5 * n * sizeof(float));
  for (size_t q = 0; q < 5 * n; q++) assert_true(isfinite(s1->q[q]));
  pvGridNix(g1);
  pvGridNix(g2);
  pvSolutionNix(s1);
  pvSolutionNix(s2);
}

static void test_bad_dims_refused(void **state) {
  pvGrid *g = NULL;
  pvSolution *s = NULL;
  (void)state;
  assert_int_not_equal(pvSynthBluntFin(2, 32, 32, &g, &s), PV_OK);
  assert_null(g);
  assert_null(s);
  assert_non_null(strstr(pvErrMsg(), "2 x 32 x 32"));
  assert_int_not_equal(pvSynthBluntFin(40, 2, 32, &g, &s), PV_OK);
  assert_int_not_equal(pvSynthBluntFin(40, 32, 1, &g, &s), PV_OK);
  assert_int_not_equal(pvSynthBluntFin(-40, 32, 32, &g, &s), PV_OK);
  assert_int_not_equal(pvSynthBluntFin(100000, 100000, 1000, &g, &s), PV_OK);
  assert_null(g);
}

static void test_plot3d_round_trip_of_synth(void **state) {
  char dir[] = "/tmp/pv_test_synth_XXXXXX", px[64], pq[64];
  pvGrid *g = NULL, *rg = NULL;
  pvSolution *s = NULL, *rs = NULL;
  pvPlot3dLayout L = {0};
  (void)state;
  assert_non_null(mkdtemp(dir));
  snprintf(px, sizeof px, "%s/fin.xyz", dir);
  snprintf(pq, sizeof pq, "%s/fin.q", dir);
  L.bigEndian = 1;
  assert_int_equal(pvSynthBluntFin(40, 32, 32, &g, &s), PV_OK);
  assert_int_equal(pvPlot3dWriteGrid(px, g, &L), PV_OK);
  assert_int_equal(pvPlot3dWriteSolution(pq, s, &L), PV_OK);
  assert_int_equal(pvPlot3dReadGrid(px, 0, &rg, NULL), PV_OK);
  assert_int_equal(pvPlot3dReadSolution(pq, 0, &rs, NULL), PV_OK);
  assert_memory_equal(g->xyz, rg->xyz, 3 * pvGridPoints(g) * sizeof(float));
  assert_memory_equal(s->q, rs->q, 5 * pvGridPoints(g) * sizeof(float));
  assert_float_equal(rs->fsmach, 2.95, 1e-6);
  remove(px);
  remove(pq);
  remove(dir);
  pvGridNix(g);
  pvGridNix(rg);
  pvSolutionNix(s);
  pvSolutionNix(rs);
}

static void test_cartesian(void **state) {
  const double o[3] = {1, -2, 0.5}, h[3] = {0.5, 0.25, 2};
  const double rot[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1}; /* 90 degrees about z */
  pvGrid *g;
  long neg, zero, zeroOff;
  (void)state;
  g = pvSynthCartesian(3, 4, 5, o, h, NULL);
  assert_non_null(g);
  assert_float_equal(P(g, 2, 3, 4)[0], 1 + 2 * 0.5, 1e-6);
  assert_float_equal(P(g, 2, 3, 4)[1], -2 + 3 * 0.25, 1e-6);
  assert_float_equal(P(g, 2, 3, 4)[2], 0.5 + 4 * 2, 1e-6);
  assert_float_equal(g->bmin[0], 1, 0);
  assert_float_equal(g->bmax[2], 8.5, 1e-6);
  handedness(g, &neg, &zero, &zeroOff);
  assert_int_equal(neg, 0);
  assert_int_equal(zero, 0);
  pvGridNix(g);
  g = pvSynthCartesian(3, 4, 5, o, h, rot);
  assert_non_null(g);
  /* point (1,0,0) of the lattice: origin + M (h0, 0, 0) = origin + (0, h0, 0) */
  assert_float_equal(P(g, 1, 0, 0)[0], 1, 1e-6);
  assert_float_equal(P(g, 1, 0, 0)[1], -2 + 0.5, 1e-6);
  assert_float_equal(P(g, 0, 1, 0)[0], 1 - 0.25, 1e-6);
  handedness(g, &neg, &zero, &zeroOff);
  assert_int_equal(neg, 0); /* a rotation keeps the handedness */
  pvGridNix(g);
  assert_null(pvSynthCartesian(1, 4, 5, o, h, NULL));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_dims_extents_topology),
      cmocka_unit_test(test_clustering_and_collapsed_line),
      cmocka_unit_test(test_handedness),
      cmocka_unit_test(test_mach_field),
      cmocka_unit_test(test_deterministic_and_fast),
      cmocka_unit_test(test_bad_dims_refused),
      cmocka_unit_test(test_plot3d_round_trip_of_synth),
      cmocka_unit_test(test_cartesian),
  };
  return cmocka_run_group_tests(tests, setupQuiet, NULL);
}
