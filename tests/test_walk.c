/*
** test_walk.c -- the faithful traversal on analytic grids: a uniform
** Cartesian grid given as curvilinear, then sheared and rotated (affine
** maps keep faces planar, so the walk must be exact), a non-convex C-shaped
** grid that rays leave and enter again, the item buffer against a
** brute-force first hit, compositing of a constant field against its closed
** form, and the image bitwise identical for 1, 2, 3, 7 and 16 threads.
*/
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "pvolvis.h"
#include "pvgeom.h"
#include "experiments.h"
#include "testscene.h"

/* A hand-made scene (testscene.h) of grid g with field value (NAN: each
   point's x) everywhere, walk bound 100000. */
static void sceneBuild(pvhHandScene *s, pvGrid *g, const pvView *v, double value) {
  pvField *f = NULL;
  assert_int_equal(pvFieldNew(g->ni, g->nj, g->nk, &f), PV_OK);
  assert_non_null(f);
  for (size_t p = 0; p < pvGridPoints(g); p++) f->v[p] = (float)(isnan(value) ? g->xyz[3 * p] : value);
  assert_int_equal(pvhHandSceneMake(s, g, f, v), PV_OK);
  s->sc.stepBound = 100000;
}

/* Analytic walls of a ray through an affine grid: map the ray into index
   space (xi = Minv (X - o) / h), clip to the box, count the integer planes
   crossed strictly inside, plus entry and exit. */
static int analyticWalls(const double Minv[9], const double o[3], const double h[3], const int n[3],
                         const double E[3], const double d[3], double *tin, double *tout) {
  double xe[3], xd[3], t0 = -HUGE_VAL, t1 = HUGE_VAL;
  for (int a = 0; a < 3; a++) {
    xe[a] =
        (Minv[3 * a] * (E[0] - o[0]) + Minv[3 * a + 1] * (E[1] - o[1]) + Minv[3 * a + 2] * (E[2] - o[2])) /
        h[a];
    xd[a] = (Minv[3 * a] * d[0] + Minv[3 * a + 1] * d[1] + Minv[3 * a + 2] * d[2]) / h[a];
  }
  for (int a = 0; a < 3; a++) {
    double lo = 0, hi = n[a] - 1;
    if (xd[a] == 0) {
      if (xe[a] < lo || xe[a] > hi) return 0;
      continue;
    }
    double ta = (lo - xe[a]) / xd[a], tb = (hi - xe[a]) / xd[a];
    if (ta > tb) {
      double t = ta;
      ta = tb;
      tb = t;
    }
    if (ta > t0) t0 = ta;
    if (tb < t1) t1 = tb;
  }
  if (!(t1 > t0) || t1 <= 0) return 0;
  int walls = 2;
  for (int a = 0; a < 3; a++) {
    double u0 = xe[a] + t0 * xd[a], u1 = xe[a] + t1 * xd[a];
    if (u0 > u1) {
      double t = u0;
      u0 = u1;
      u1 = t;
    }
    for (int m = 1; m < n[a] - 1; m++)
      if (m > u0 + 1e-9 && m < u1 - 1e-9) walls++;
  }
  *tin = t0;
  *tout = t1;
  return walls;
}

static void inv3(const double M[9], double R[9]) {
  double det = M[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (M[3] * M[8] - M[5] * M[6]) +
               M[2] * (M[3] * M[7] - M[4] * M[6]);
  R[0] = (M[4] * M[8] - M[5] * M[7]) / det;
  R[1] = (M[2] * M[7] - M[1] * M[8]) / det;
  R[2] = (M[1] * M[5] - M[2] * M[4]) / det;
  R[3] = (M[5] * M[6] - M[3] * M[8]) / det;
  R[4] = (M[0] * M[8] - M[2] * M[6]) / det;
  R[5] = (M[2] * M[3] - M[0] * M[5]) / det;
  R[6] = (M[3] * M[7] - M[4] * M[6]) / det;
  R[7] = (M[1] * M[6] - M[0] * M[7]) / det;
  R[8] = (M[0] * M[4] - M[1] * M[3]) / det;
}

static void checkAffine(const double M[9], const pvView *v) {
  const int n[3] = {9, 7, 6};
  const double o[3] = {0.3, -0.2, 0.1}, h[3] = {0.5, 0.7, 0.4};
  double Minv[9];
  pvhHandScene s;
  inv3(M, Minv);
  sceneBuild(&s, pvSynthCartesian(n[0], n[1], n[2], o, h, M), v, 1.0);
  long covered = 0, mismatched = 0, coverWrong = 0;
  for (int y = 0; y < v->height; y++)
    for (int x = 0; x < v->width; x++) {
      pvWalkResult ray;
      pvCrossing rec[256];
      long nrec;
      double d[3], tin = 0, tout = 0;
      pvCameraRay(&s.cam, x + 0.5, y + 0.5, d);
      int want = analyticWalls(Minv, o, h, n, s.cam.eye, d, &tin, &tout);
      pvWalkPixel(&s.sc, x, y, &ray, rec, 256, &nrec);
      if ((want > 0) != ray.covered) {
        coverWrong++;
        continue;
      }
      if (!want) continue;
      covered++;
      assert_int_equal(ray.lost, 0);
      assert_int_equal(ray.entries, 1);
      if (ray.walls != want) mismatched++;
      assert_true(fabs(rec[0].t - tin) <= 1e-4 * tin);
      assert_true(fabs(rec[nrec - 1].t - tout) <= 1e-4 * tout);
      for (long q = 1; q < nrec; q++) assert_true(rec[q].t > rec[q - 1].t);
    }
  print_message("affine grid: %ld covered, %ld wall-count mismatches, %ld coverage mismatches\n", covered,
                mismatched, coverWrong);
  assert_true(covered > v->width * v->height / 10);
  assert_int_equal(mismatched, 0);
  assert_int_equal(coverWrong, 0);
  pvhHandSceneNix(&s);
}

static void viewOf(pvView *v, double ex, double ey, double ez, double cx, double cy, double cz, int W, int H,
                   double fov) {
  pvhViewSet(v, ex, ey, ez, cx, cy, cz, 0, 0, 1, fov, W, H);
}

static void test_cartesian_exact(void **st) {
  (void)st;
  const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  pvView v;
  viewOf(&v, -6.1, -7.3, 5.2, 2.1, 2.2, 1.1, 61, 47, 35);
  checkAffine(I, &v);
  viewOf(&v, 2.05, 2.11, 14.3, 2.1, 2.2, 1.1, 40, 40, 30); /* looking down z */
  v.up[0] = 0;
  v.up[1] = 1;
  v.up[2] = 0;
  checkAffine(I, &v);
}

static void test_sheared_rotated_exact(void **st) {
  (void)st;
  /* shear then rotate about z by 0.6 rad and about x by 0.3 rad */
  double S[9] = {1, 0.35, 0.2, 0, 1, 0.25, 0, 0, 1}, R[9], M[9];
  double cz = cos(0.6), sz = sin(0.6), cx = cos(0.3), sx = sin(0.3);
  double Rz[9] = {cz, -sz, 0, sz, cz, 0, 0, 0, 1}, Rx[9] = {1, 0, 0, 0, cx, -sx, 0, sx, cx};
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) {
      R[3 * r + c] = 0;
      for (int q = 0; q < 3; q++) R[3 * r + c] += Rz[3 * r + q] * Rx[3 * q + c];
    }
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) {
      M[3 * r + c] = 0;
      for (int q = 0; q < 3; q++) M[3 * r + c] += R[3 * r + q] * S[3 * q + c];
    }
  pvView v;
  viewOf(&v, -5.3, -8.1, 6.7, 1.5, 2.5, 1.5, 57, 53, 40);
  checkAffine(M, &v);
}

/* A C-shaped (non-convex) grid: rays through the gap leave and re-enter. */
static pvGrid *cGrid(int ni, int nj, int nk) {
  pvGrid *g = NULL;
  assert_int_equal(pvGridNew(ni, nj, nk, 0, &g), PV_OK);
  for (int k = 0; k < nk; k++)
    for (int j = 0; j < nj; j++)
      for (int i = 0; i < ni; i++) {
        double th = 0.25 * M_PI + 1.5 * M_PI * i / (ni - 1), r = 1.0 + 0.6 * j / (nj - 1);
        float *p = g->xyz + 3 * PV_PIDX(g, i, j, k);
        p[0] = (float)(r * cos(th));
        p[1] = (float)(r * sin(th));
        p[2] = (float)(0.8 * k / (nk - 1));
      }
  return g;
}

static void test_nonconvex_reentry(void **st) {
  (void)st;
  pvhHandScene s;
  pvView v;
  viewOf(&v, 6.2, 0.37, 0.43, 0, 0, 0.4, 64, 32, 40); /* from +x, through the C's opening */
  sceneBuild(&s, cGrid(41, 5, 4), &v, 1.0);
  long reentered = 0, lost = 0, covered = 0;
  for (int y = 0; y < v.height; y++)
    for (int x = 0; x < v.width; x++) {
      pvWalkResult ray;
      pvWalkPixel(&s.sc, x, y, &ray, NULL, 0, NULL);
      covered += ray.covered;
      lost += ray.lost;
      if (ray.entries >= 2) reentered++;
      if (ray.covered) {
        /* every entry is an item-buffer fragment, and every one is used */
        size_t p = (size_t)y * v.width + x;
        assert_true(ray.entries <= (int)(s.ib->start[p + 1] - s.ib->start[p]));
      }
    }
  print_message("C grid: %ld covered, %ld re-entered, %ld lost\n", covered, reentered, lost);
  assert_true(covered > 0);
  assert_true(reentered > 0);
  assert_int_equal(lost, 0);
  pvhHandSceneNix(&s);
}

/* Brute force: nearest boundary face whose quad (two triangles a b c, a c d)
   the ray crosses while entering; compared with the item buffer's first. */
static int triHit(const double E[3], const double d[3], const double *A, const double *B, const double *C,
                  double *t) {
  double e1[3], e2[3], p[3], q[3], s[3];
  for (int a = 0; a < 3; a++) {
    e1[a] = B[a] - A[a];
    e2[a] = C[a] - A[a];
    s[a] = E[a] - A[a];
  }
  p[0] = d[1] * e2[2] - d[2] * e2[1];
  p[1] = d[2] * e2[0] - d[0] * e2[2];
  p[2] = d[0] * e2[1] - d[1] * e2[0];
  double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
  if (fabs(det) < 1e-14) return 0;
  double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
  q[0] = s[1] * e1[2] - s[2] * e1[1];
  q[1] = s[2] * e1[0] - s[0] * e1[2];
  q[2] = s[0] * e1[1] - s[1] * e1[0];
  double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
  if (u < 0 || v < 0 || u + v > 1) return 0;
  *t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
  return *t > 0;
}

static void test_itembuffer_bruteforce(void **st) {
  (void)st;
  pvhHandScene s;
  pvView v;
  viewOf(&v, 5.9, -3.1, 2.3, 0, 0, 0.4, 48, 40, 45);
  sceneBuild(&s, cGrid(17, 4, 3), &v, 1.0);
  const pvGrid *g = s.g;
  long agree = 0, disagree = 0;
  for (int y = 0; y < v.height; y++)
    for (int x = 0; x < v.width; x++) {
      double d[3], best = HUGE_VAL;
      long bestCell = -1;
      pvCameraRay(&s.cam, x + 0.5, y + 0.5, d);
      for (int k = 0; k < g->nk - 1; k++)
        for (int j = 0; j < g->nj - 1; j++)
          for (int i = 0; i < g->ni - 1; i++)
            for (int f = 0; f < 6; f++) {
              if (!pvFaceOnBoundary(g, i, j, k, f)) continue;
              size_t vi[4];
              double P[4][3], t;
              pvFaceVertices(g, i, j, k, f, vi);
              for (int q = 0; q < 4; q++)
                for (int a = 0; a < 3; a++) P[q][a] = g->xyz[3 * vi[q] + a];
              if ((triHit(s.cam.eye, d, P[0], P[1], P[2], &t) ||
                   triHit(s.cam.eye, d, P[0], P[2], P[3], &t)) &&
                  t < best) {
                best = t;
                bestCell = (long)PV_CIDX(g, i, j, k);
              }
            }
      size_t p = (size_t)y * v.width + x;
      long ibCell = s.ib->start[p] < s.ib->start[p + 1] ? (long)s.ib->frag[s.ib->start[p]].cell : -1;
      if (ibCell == bestCell)
        agree++;
      else
        disagree++;
    }
  print_message("item buffer vs brute force: %ld agree, %ld disagree\n", agree, disagree);
  /* only pixel centres within rounding of a silhouette edge may differ */
  assert_true(disagree <= (agree + disagree) / 500);
  pvhHandSceneNix(&s);
}

static void test_constant_field_closed_form(void **st) {
  (void)st;
  const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double o[3] = {0, 0, 0}, h[3] = {0.5, 0.5, 0.5};
  pvView v;
  pvhHandScene s;
  viewOf(&v, -3.3, -4.1, 3.9, 1.5, 1.5, 1.2, 33, 29, 35);
  sceneBuild(&s, pvSynthCartesian(7, 7, 6, o, h, I), &v, 2.0);
  const double rgb[3] = {0.9, 0.5, 0.25}, a = 0.3;
  char colour[128], opacity[64];
  snprintf(colour, sizeof colour, "0 %g %g %g, 5 %g %g %g", rgb[0], rgb[1], rgb[2], rgb[0], rgb[1], rgb[2]);
  snprintf(opacity, sizeof opacity, "0 %g, 5 %g", a, a);
  memset(&s.tf, 0, sizeof s.tf);
  assert_int_equal(pvTransferParse(&s.tf, colour, opacity, "test"), PV_OK);
  s.sc.mode.unit = 0.37;
  for (int mode = 0; mode < 2; mode++) {
    s.sc.mode.weighting = mode ? PV_WEIGHT_EQUAL : PV_WEIGHT_DISTANCE;
    long n = 0;
    for (int y = 0; y < v.height; y++)
      for (int x = 0; x < v.width; x++) {
        pvWalkResult ray;
        pvCrossing rec[256];
        long nrec;
        pvWalkPixel(&s.sc, x, y, &ray, rec, 256, &nrec);
        if (!ray.covered) continue;
        n++;
        double L = rec[nrec - 1].t - rec[0].t;
        double A = mode ? 1 - pow(1 - a, (double)ray.walls) : 1 - pow(1 - a, L / s.sc.mode.unit);
        /* alpha per crossing is computed with float exp: 1e-7 each */
        assert_true(fabs(ray.alpha - A) < 1e-7 * ray.walls);
        for (int c = 0; c < 3; c++) assert_true(fabs(ray.rgb[c] - rgb[c] * A) < 1e-7 * ray.walls);
      }
    assert_true(n > 100);
  }
  pvhHandSceneNix(&s);
}

static void test_threads_bitwise(void **st) {
  (void)st;
  pvGrid *g = NULL;
  pvSolution *sol = NULL;
  pvhHandScene s;
  pvView v;
  assert_int_equal(pvSynthBluntFin(40, 32, 32, &g, &sol), PV_OK);
  pvGridBounds(g);
  memset(&v, 0, sizeof v);
  v.fov = 30;
  v.width = 96;
  v.height = 80;
  pvViewFrame(&v, g);
  sceneBuild(&s, g, &v, NAN);
  pvFieldNix(s.f);
  assert_int_equal(pvFieldDerive(sol, PV_FN_MACH, 1.4, &s.f), PV_OK);
  s.sd.field = s.f;
  pvTransferDefault(&s.tf, s.f->vmin, s.f->vmax);
  pvImage *ref = NULL, *im = NULL;
  assert_int_equal(pvImageNew(v.width, v.height, &im), PV_OK);
  assert_int_equal(pvImageNew(v.width, v.height, &ref), PV_OK);
  pvStats st1, stn;
  assert_int_equal(pvRender(&s.sc, 1, ref, &st1), PV_OK);
  assert_true(st1.pixelsCovered > 0);
  const int counts[] = {2, 3, 7, 16};
  for (int q = 0; q < 4; q++) {
    memset(im->rgba, 0xff, (size_t)v.width * v.height * 4 * sizeof(float));
    assert_int_equal(pvRender(&s.sc, counts[q], im, &stn), PV_OK);
    assert_memory_equal(ref->rgba, im->rgba, (size_t)v.width * v.height * 4 * sizeof(float));
    assert_int_equal(stn.pixelsCovered, st1.pixelsCovered);
    assert_int_equal(stn.walls, st1.walls);
    assert_int_equal(stn.threads, counts[q]);
  }
  pvImageNix(ref);
  pvImageNix(im);
  pvSolutionNix(sol);
  pvhHandSceneNix(&s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_cartesian_exact),
      cmocka_unit_test(test_sheared_rotated_exact),
      cmocka_unit_test(test_nonconvex_reentry),
      cmocka_unit_test(test_itembuffer_bruteforce),
      cmocka_unit_test(test_constant_field_closed_form),
      cmocka_unit_test(test_threads_bitwise),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
