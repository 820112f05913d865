/*
** test_setup.c -- the set-up built in parallel (parfor.c): the parallel
** loop hands out every item once, also where m_fork is refused (inside
** another m_fork); the field, its range, the face planes (float and
** double), the face model, the grid's handedness and the cell blanking of
** a grid built on 1, 2 and 3 threads compare equal byte for byte; a scene
** loaded on 1, 2 and 3 threads has the same field and planes, and no
** solution kept once its field is derived; a PLOT3D pair (float32 and
** float64, with IBLANK) read on 1, 2 and 3 threads gives the same arrays.
*/
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pvbase.h"
#include "scene.h"
#include "mproc.h"
#include "testdir.h"

static void markItems(void *ctx, size_t lo, size_t hi, size_t c) {
  unsigned char *seen = ctx;
  (void)c;
  for (size_t p = lo; p < hi; p++) seen[p]++;
}

static void markNested(void *ctx) {
  if (m_get_myid() == 0) pvParallelFor(1000, 7, markItems, ctx);
}

static void test_parallel_for_covers(void **st) {
  (void)st;
  const size_t n = 1000;
  for (int t = 1; t <= 3; t++)
    for (size_t chunk = 1; chunk <= 1024; chunk *= 4) {
      unsigned char seen[1000] = {0};
      assert_int_equal(m_set_procs(t), 0);
      pvParallelFor(n, chunk, markItems, seen);
      for (size_t p = 0; p < n; p++) assert_int_equal(seen[p], 1);
      assert_int_equal(pvParallelChunks(n, chunk), (n + chunk - 1) / chunk);
    }
  /* inside an m_fork the nested m_fork is refused: the loop runs on the
     calling thread, still every item once */
  unsigned char seen[1000] = {0};
  assert_int_equal(m_set_procs(2), 0);
  assert_int_equal(m_fork(markNested, seen), 0);
  for (size_t p = 0; p < n; p++) assert_int_equal(seen[p], 1);
}

/* Everything the set-up builds from one grid and solution. */
typedef struct {
  pvField *field;
  pvFacePlanes *planes;
  pvFacePlanesD *planesD;
  pvFaceModel *model;
  uint8_t *blank;
  int hand;
} built;

static void build(const pvGrid *g, const pvSolution *s, int threads, built *b) {
  assert_int_equal(m_set_procs(threads), 0);
  assert_int_equal(pvFieldDerive(s, PV_FN_MACH, 1.4, &b->field), PV_OK);
  assert_int_equal(pvFacePlanesNew(g, &b->planes), PV_OK);
  assert_int_equal(pvFacePlanesDNew(g, &b->planesD), PV_OK);
  assert_int_equal(pvFaceModelNew(g, PV_FACE_PLANAR_TOL, &b->model), PV_OK);
  assert_int_equal(pvCellBlankNew(g, &b->blank), PV_OK);
  assert_non_null(b->blank);
  b->hand = pvGridHand(g);
}

static void unbuild(built *b) {
  pvFieldNix(b->field);
  pvFacePlanesNix(b->planes);
  pvFacePlanesDNix(b->planesD);
  pvFaceModelNix(b->model);
  free(b->blank);
}

static void assertSame(const pvGrid *g, const built *a, const built *b) {
  const size_t n = pvGridPoints(g);
  assert_memory_equal(a->field->v, b->field->v, n * sizeof(float));
  assert_memory_equal(&a->field->vmin, &b->field->vmin, sizeof(double));
  assert_memory_equal(&a->field->vmax, &b->field->vmax, sizeof(double));
  for (int f = 0; f < 3; f++) {
    assert_int_equal(a->planes->count[f], b->planes->count[f]);
    assert_memory_equal(a->planes->fam[f], b->planes->fam[f], a->planes->count[f] * sizeof(pvPlane));
    assert_memory_equal(a->planesD->fam[f], b->planesD->fam[f], a->planesD->count[f] * sizeof(pvPlaneD));
    assert_memory_equal(a->model->tri[f], b->model->tri[f], a->model->count[f]);
    assert_int_equal(a->model->triangles[f], b->model->triangles[f]);
  }
  assert_int_equal(a->model->hand, b->model->hand);
  assert_int_equal(a->hand, b->hand);
  assert_memory_equal(a->blank, b->blank, pvGridCells(g));
}

/* A grid big enough for several chunks of every loop (the field's 65536
   points, the finiteness check's 262144 values), with blanked points. */
static void checkGrid(int twisted) {
  pvGrid *g = NULL;
  pvSolution *s = NULL;
  assert_int_equal((twisted ? pvSynthTwisted : pvSynthBluntFin)(61, 47, 53, &g, &s), PV_OK);
  if (!g->iblank) {
    g->iblank = malloc(pvGridPoints(g) * sizeof(int));
    assert_non_null(g->iblank);
  }
  for (size_t p = 0; p < pvGridPoints(g); p++) g->iblank[p] = p % 97 != 5;
  built one, many;
  build(g, s, 1, &one);
  long tri = (long)(one.model->triangles[0] + one.model->triangles[1] + one.model->triangles[2]);
  if (twisted) assert_true(tri > 0); /* the twisted duct has twisted faces to count */
  for (int t = 2; t <= 3; t++) {
    build(g, s, t, &many);
    assertSame(g, &one, &many);
    unbuild(&many);
  }
  unbuild(&one);
  pvGridNix(g);
  pvSolutionNix(s);
}

static void test_bluntfin_threads_bitwise(void **st) {
  (void)st;
  checkGrid(0);
}
static void test_twisted_threads_bitwise(void **st) {
  (void)st;
  checkGrid(1);
}

static void test_scene_threads_bitwise(void **st) {
  (void)st;
  pvhConfig c;
  pvhScene s[3];
  pvhConfigDefaults(&c);
  c.dims[0] = 61;
  c.dims[1] = 47;
  c.dims[2] = 53;
  c.view.width = 40;
  c.view.height = 32;
  c.intersect = PV_ISECT_WATERTIGHT;
  for (int t = 0; t < 3; t++) {
    c.threads = t + 1;
    assert_int_equal(pvhSceneLoad(&s[t], &c), PV_OK);
    assert_null(s[t].sol); /* dropped once the field is derived */
    assert_non_null(s[t].sc.data->model);
  }
  const size_t n = pvGridPoints(s[0].grid);
  for (int t = 1; t < 3; t++) {
    assert_memory_equal(s[0].grid->xyz, s[t].grid->xyz, 3 * n * sizeof(float));
    assert_memory_equal(s[0].field->v, s[t].field->v, n * sizeof(float));
    for (int f = 0; f < 3; f++) {
      assert_memory_equal(s[0].planes->fam[f], s[t].planes->fam[f], s[0].planes->count[f] * sizeof(pvPlane));
      assert_memory_equal(s[0].sc.data->model->tri[f], s[t].sc.data->model->tri[f],
                          s[0].sc.data->model->count[f]);
    }
  }
  for (int t = 0; t < 3; t++) pvhSceneNix(&s[t]);
}

/* Read back a written pair on t threads. */
static void readPair(int t, pvGrid **g, pvSolution **s) {
  assert_int_equal(m_set_procs(t), 0);
  assert_int_equal(pvPlot3dReadGrid(tmpPath("p.xyz"), 0, g, NULL), PV_OK);
  assert_int_equal(pvPlot3dReadSolution(tmpPath("p.q"), 0, s, NULL), PV_OK);
}

static void test_read_threads_bitwise(void **st) {
  (void)st;
  pvGrid *g0 = NULL;
  pvSolution *s0 = NULL;
  assert_int_equal(pvSynthBluntFin(61, 47, 53, &g0, &s0), PV_OK);
  if (!g0->iblank) g0->iblank = malloc(pvGridPoints(g0) * sizeof(int));
  assert_non_null(g0->iblank);
  for (size_t p = 0; p < pvGridPoints(g0); p++) g0->iblank[p] = p % 89 != 3;
  const size_t n = pvGridPoints(g0);
  for (int layout = 0; layout < 2; layout++) {
    pvPlot3dLayout L;
    memset(&L, 0, sizeof L);
    L.iblank = 1;
    L.doublePrec = layout; /* float64: the range pass and recentring too */
    L.bigEndian = layout;
    L.fortran = layout;
    assert_int_equal(pvPlot3dWriteGrid(tmpPath("p.xyz"), g0, &L), PV_OK);
    assert_int_equal(pvPlot3dWriteSolution(tmpPath("p.q"), s0, &L), PV_OK);
    pvGrid *g1, *gt;
    pvSolution *s1, *stt;
    readPair(1, &g1, &s1);
    for (int t = 2; t <= 3; t++) {
      readPair(t, &gt, &stt);
      assert_memory_equal(g1->xyz, gt->xyz, 3 * n * sizeof(float));
      assert_memory_equal(g1->iblank, gt->iblank, n * sizeof(int));
      assert_memory_equal(g1->origin, gt->origin, sizeof g1->origin);
      assert_memory_equal(g1->bmin, gt->bmin, sizeof g1->bmin);
      assert_memory_equal(s1->q, stt->q, 5 * n * sizeof(float));
      pvGridNix(gt);
      pvSolutionNix(stt);
    }
    if (!layout) assert_memory_equal(g0->xyz, g1->xyz, 3 * n * sizeof(float)); /* float32: as written */
    assert_memory_equal(s0->q, s1->q, 5 * n * sizeof(float));
    pvGridNix(g1);
    pvSolutionNix(s1);
  }
  pvGridNix(g0);
  pvSolutionNix(s0);
}

/* The field derived as the solution is read in chunks (pvPlot3dReadPairField,
   pvPlot3dReadSlabField) is the field pvFieldDerive makes of the whole solution,
   bit for bit, for every function, layout, thread count and slab; a
   non-finite value is refused with the same message either way. */
static void test_streamed_field_bitwise(void **st) {
  (void)st;
  pvGrid *g0 = NULL;
  pvSolution *s0 = NULL;
  /* more points than a few chunks, a layer not a multiple of one */
  assert_int_equal(pvSynthBluntFin(37, 29, 23, &g0, &s0), PV_OK);
  const size_t n = pvGridPoints(g0);
  s0->q[17] = -1; /* a guarded point (density <= 0) */
  for (int layout = 0; layout < 2; layout++) {
    pvPlot3dLayout L;
    memset(&L, 0, sizeof L);
    L.doublePrec = layout;
    L.bigEndian = !layout;
    L.fortran = layout;
    assert_int_equal(pvPlot3dWriteGrid(tmpPath("f.xyz"), g0, &L), PV_OK);
    assert_int_equal(pvPlot3dWriteSolution(tmpPath("f.q"), s0, &L), PV_OK);
    for (int fn = 0; fn < PV_FN_COUNT; fn++)
      for (int t = 1; t <= 3; t += 2) {
        assert_int_equal(m_set_procs(t), 0);
        pvGrid *g1, *g2;
        pvSolution *s1;
        pvField *f1, *f2;
        assert_int_equal(pvPlot3dReadPair(tmpPath("f.xyz"), tmpPath("f.q"), 0, &g1, &s1), PV_OK);
        assert_int_equal(pvFieldDerive(s1, (pvFunction)fn, 1.4, &f1), PV_OK);
        assert_int_equal(
            pvPlot3dReadPairField(tmpPath("f.xyz"), tmpPath("f.q"), 0, (pvFunction)fn, 1.4, &g2, &f2), PV_OK);
        assert_memory_equal(g1->xyz, g2->xyz, 3 * n * sizeof(float));
        assert_memory_equal(f1->v, f2->v, n * sizeof(float));
        assert_true(f1->vmin == f2->vmin && f1->vmax == f2->vmax);
        /* a slab: points k = 5..14 */
        const int dims[3] = {g0->ni, g0->nj, g0->nk};
        pvField *f3;
        assert_int_equal(pvPlot3dReadSlabField(tmpPath("f.q"), 0, 5, 14, dims, (pvFunction)fn, 1.4, &f3),
                         PV_OK);
        const size_t layer = (size_t)g0->ni * g0->nj;
        assert_int_equal(f3->nk, 10);
        assert_memory_equal(f3->v, f1->v + 5 * layer, 10 * layer * sizeof(float));
        pvFieldNix(f1);
        pvFieldNix(f2);
        pvFieldNix(f3);
        pvGridNix(g1);
        pvGridNix(g2);
        pvSolutionNix(s1);
      }
  }
  /* a non-finite value: the same refusal, the same words */
  s0->q[2 * n + 1234] = NAN;
  s0->q[4 * n + 77] = INFINITY;
  pvPlot3dLayout L;
  memset(&L, 0, sizeof L);
  assert_int_equal(pvPlot3dWriteSolution(tmpPath("f.q"), s0, &L), PV_OK);
  assert_int_equal(pvPlot3dWriteGrid(tmpPath("f.xyz"), g0, &L), PV_OK);
  for (int t = 1; t <= 2; t++) {
    assert_int_equal(m_set_procs(t), 0);
    pvGrid *g1, *g2;
    pvSolution *s1;
    pvField *f2;
    char m1[PV_ERR_MAX];
    assert_int_equal(pvPlot3dReadPair(tmpPath("f.xyz"), tmpPath("f.q"), 0, &g1, &s1), PV_EFORMAT);
    snprintf(m1, sizeof m1, "%s", pvErrMsg());
    assert_int_equal(pvPlot3dReadPairField(tmpPath("f.xyz"), tmpPath("f.q"), 0, PV_FN_MACH, 1.4, &g2, &f2),
                     PV_EFORMAT);
    assert_string_equal(m1, pvErrMsg());
    assert_non_null(strstr(m1, "2 of the solution's"));
    assert_null(g2);
    assert_null(f2);
  }
  pvGridNix(g0);
  pvSolutionNix(s0);
}

/* The scans in lanes (scan.c) against the loops in order they stand for:
   the non-finite count of arrays of every length 0..40 with infinities and
   NaNs anywhere (the tail included); the range of 1 and 3 components,
   bitwise the strict in-order scan's, zeros of both signs among the values
   (a bound of zero is the first zero's). */
static void test_scans_in_lanes(void **st) {
  (void)st;
  float v[48];
  unsigned seed = 12345;
  long zeros = 0;
  for (int trial = 0; trial < 8000; trial++) {
    const size_t n = (size_t)(trial % 41);
    const int nonneg = trial % 3 == 1, nonpos = trial % 3 == 2;
    size_t bad = 0;
    for (size_t p = 0; p < n; p++) {
      seed = seed * 1103515245u + 12345u;
      const unsigned r = seed >> 16;
      float x = (float)((int)(r % 41) - 20) / 7.0f;
      if (nonneg) x = fabsf(x);
      if (nonpos) x = -fabsf(x);
      if (r % 5 == 0) x = r % 10 == 0 ? 0.0f : -0.0f;
      if (trial & 1) x = r % 23 == 0 ? INFINITY : r % 29 == 0 ? -INFINITY : r % 31 == 0 ? NAN : x;
      v[p] = x;
      bad += !isfinite(v[p]);
    }
    assert_int_equal(pvFloatsNonFinite(v, n), bad);
    if (bad) continue;
    for (int comps = 1; comps <= 3; comps += 2) {
      const size_t m = n - n % (size_t)comps;
      float mn[3], mx[3], smn[3] = {HUGE_VALF, HUGE_VALF, HUGE_VALF},
                          smx[3] = {-HUGE_VALF, -HUGE_VALF, -HUGE_VALF};
      for (size_t p = 0; p < m; p++) {
        const int a = (int)(p % (size_t)comps);
        if (v[p] < smn[a]) smn[a] = v[p];
        if (v[p] > smx[a]) smx[a] = v[p];
      }
      for (int a = 0; a < comps; a++) zeros += (smn[a] == 0) + (smx[a] == 0);
      pvFloatsRange(v, m, comps, mn, mx);
      assert_memory_equal(mn, smn, (size_t)comps * sizeof *mn);
      assert_memory_equal(mx, smx, (size_t)comps * sizeof *mx);
    }
  }
  assert_true(zeros > 100); /* the zero bounds were exercised */
}

static int setupDir(void **state) {
  (void)state;
  return testDirMake("setup");
}

int main(void) {
  pvWarnQuiet = 1;
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_parallel_for_covers),     cmocka_unit_test(test_bluntfin_threads_bitwise),
      cmocka_unit_test(test_twisted_threads_bitwise), cmocka_unit_test(test_scene_threads_bitwise),
      cmocka_unit_test(test_read_threads_bitwise),    cmocka_unit_test(test_streamed_field_bitwise),
      cmocka_unit_test(test_scans_in_lanes),
  };
  int rc = cmocka_run_group_tests(tests, setupDir, teardownDir);
  m_kill_procs();
  return rc;
}
