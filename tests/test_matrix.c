/*
** test_matrix.c -- the walk's composition matrix: intersect {plane,
** watertight} x sampling {face, trilinear, preintegrated} x engine
** {scalar, simd, simd-float} x planes {stored, computed} x blocks {1,
** 2x2x2} on a small synthetic blunt fin and the twisted duct, rendered at
** 1 and 3 threads.  Every cell renders or is refused with the reason the
** engine table documents (renderer/walk/engine.c; expected() below is that
** rule written out again, so a change of either fails here); every image is
** the same bits at both thread counts; the SIMD engine's image is the
** scalar walk's bit for bit in the watertight modes and on the paper's
** planes with trilinear or pre-integrated sampling, and its walls, pixels
** and lost rays the scalar walk's in the paper's mode, its colour within
** PVH_FUZZ_ENGINE_TOL there; the float engine keeps the scalar walk's
** pixels, walls and lost rays and within PVH_FUZZ_FLOAT_TOL on all but
** PVH_FUZZ_FLOAT_SHARE of them; computed planes give the stored planes' image bit for bit; the
** 8 blocks give the one block's walls and pixels, the image within 1/255
** (test_multiblock's bound).
*/
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "experiments.h"
#include "scene.h"
#include "testdir.h"

#define W 48
#define H 40

static const int isects[2] = {PV_ISECT_PLANE, PV_ISECT_WATERTIGHT};
static const int samps[3] = {PV_SAMPLE_FACE, PV_SAMPLE_TRILINEAR, PV_SAMPLE_PREINT};
static const int engines[3] = {PV_ENGINE_SCALAR, PV_ENGINE_SIMD, PV_ENGINE_SIMD_FLOAT};
static const int stores[2] = {PV_PLANES_STORED, PV_PLANES_COMPUTED};

/* The documented reason an engine refuses a cell (the table's order: the
   layout, then the store, then the mode), or NULL where it renders. */
static const char *expected(int e, int isect, int samp, int store, int blocks) {
  if (e == PV_ENGINE_SCALAR) return NULL;
  /* (either store, one grid or blocks: every SIMD engine's planes hook) */
  (void)store, (void)blocks;
  if (e == PV_ENGINE_SIMD) {
    return NULL; /* the paper's planes with every sampling, and the watertight walk */
  }
  /* the watertight lanes (simdfwt.c, either store): the watertight walk,
     every sampling, and the paper's planes with trilinear or preintegrated
     sampling; the paper's mode: simdfloat.c's lanes */
  (void)isect, (void)samp;
  return pvSimdFloatSupported() ? NULL : "has no AVX2";
}

static void writeGrid(const char *name, int model) {
  pvGrid *g;
  pvSolution *s;
  pvDataset *d;
  char xyz[64], q[64];
  if (model)
    assert_int_equal(pvSynthTwisted(9, 7, 8, &g, &s), PV_OK);
  else
    assert_int_equal(pvSynthBluntFin(10, 8, 8, &g, &s), PV_OK);
  static const int one[3] = {1, 1, 1}, cut[3] = {2, 2, 2};
  for (int b = 0; b < 2; b++) {
    assert_int_equal(pvSplitGrid(g, s, b ? cut : one, &d), PV_OK);
    snprintf(xyz, sizeof xyz, "%s%d.xyz", name, b);
    snprintf(q, sizeof q, "%s%d.q", name, b);
    char px[512];
    snprintf(px, sizeof px, "%s", tmpPath(xyz));
    assert_int_equal(pvDatasetWritePlot3d(px, tmpPath(q), d, NULL), PV_OK);
    pvDatasetNix(d);
  }
  pvGridNix(g);
  pvSolutionNix(s);
}

typedef struct {
  int rc;        /* PV_OK, or the refusal's status */
  char msg[512]; /* the refusal */
  pvImage *im[2];
  pvStats st[2];
} cellOut;

static void renderCell(const char *name, int isect, int samp, int e, int store, int blocks, cellOut *o) {
  pvhConfig c;
  pvhScene s;
  pvhConfigDefaults(&c);
  c.view.width = W;
  c.view.height = H;
  snprintf(c.xyz, sizeof c.xyz, "%s",
           tmpPath(blocks > 1 ? (strcmp(name, "fin") ? "duct1.xyz" : "fin1.xyz")
                              : (strcmp(name, "fin") ? "duct0.xyz" : "fin0.xyz")));
  snprintf(c.q, sizeof c.q, "%s",
           tmpPath(blocks > 1 ? (strcmp(name, "fin") ? "duct1.q" : "fin1.q")
                              : (strcmp(name, "fin") ? "duct0.q" : "fin0.q")));
  snprintf(c.blocks, sizeof c.blocks, "%s", blocks > 1 ? "all" : "");
  snprintf(c.function, sizeof c.function, "mach");
  c.intersect = isect;
  c.sampling = samp;
  c.engine = e;
  c.planes = store;
  memset(o, 0, sizeof *o);
  o->rc = pvhSceneLoad(&s, &c);
  if (o->rc) {
    snprintf(o->msg, sizeof o->msg, "%s", pvErrMsg());
    return;
  }
  static const int threads[2] = {1, 3};
  for (int t = 0; t < 2 && !o->rc; t++) {
    assert_int_equal(pvImageNew(W, H, &o->im[t]), PV_OK);
    assert_non_null(o->im[t]);
    o->rc = pvRender(&s.sc, threads[t], o->im[t], &o->st[t]);
    if (o->rc) snprintf(o->msg, sizeof o->msg, "%s", pvErrMsg());
  }
  pvhSceneNix(&s);
}

static void cellNix(cellOut *o) {
  pvImageNix(o->im[0]);
  pvImageNix(o->im[1]);
}

static double maxDiff(const pvImage *a, const pvImage *b, long *apart, double tol) {
  double d = 0;
  *apart = 0;
  for (size_t p = 0; p < (size_t)W * H; p++) {
    int far = 0;
    for (int ch = 0; ch < 4; ch++) {
      const double x = fabs((double)a->rgba[4 * p + ch] - b->rgba[4 * p + ch]);
      d = x > d ? x : d;
      far |= !(x <= tol);
    }
    *apart += far;
  }
  return d;
}

static int sameBits(const pvImage *a, const pvImage *b) {
  return !memcmp(a->rgba, b->rgba, sizeof(float) * 4 * (size_t)W * H);
}

static void test_matrix(void **state) {
  (void)state;
  writeGrid("fin", 0);
  writeGrid("duct", 1);
  static const char *grids[2] = {"fin", "duct"};
  int rendered = 0, refused = 0, floatCells = 0;
  long floatApart = 0, floatPixels = 0;
  for (int gq = 0; gq < 2; gq++)
    for (int iq = 0; iq < 2; iq++)
      for (int sq = 0; sq < 3; sq++) {
        /* the scalar walk on stored planes, one block: the baseline */
        cellOut base;
        renderCell(grids[gq], isects[iq], samps[sq], PV_ENGINE_SCALAR, PV_PLANES_STORED, 1, &base);
        if (base.rc)
          fail_msg("%s %s %s scalar: %s", grids[gq], pvIntersectName(isects[iq]), pvSamplingName(samps[sq]),
                   base.msg);
        assert_true(base.st[0].pixelsCovered > W * H / 8);
        for (int eq = 0; eq < 3; eq++)
          for (int pq = 0; pq < 2; pq++)
            for (int bq = 0; bq < 2; bq++) {
              const int blocks = bq ? 8 : 1, e = engines[eq];
              char what[160];
              snprintf(what, sizeof what, "%s %s %s engine %s planes %s blocks %d", grids[gq],
                       pvIntersectName(isects[iq]), pvSamplingName(samps[sq]), pvEngineName(e),
                       stores[pq] == PV_PLANES_STORED ? "stored" : "computed", blocks);
              const char *why = expected(e, isects[iq], samps[sq], stores[pq], blocks);
              cellOut o;
              renderCell(grids[gq], isects[iq], samps[sq], e, stores[pq], blocks, &o);
              if (why) {
                if (o.rc != PV_ECONFIG || !strstr(o.msg, why))
                  fail_msg("%s: expected the refusal '%s', found status %d '%s'", what, why, o.rc, o.msg);
                refused++;
                cellNix(&o);
                continue;
              }
              if (o.rc) fail_msg("%s: %s", what, o.msg);
              rendered++;
              /* the engine that walked is named */
              assert_string_equal(o.st[0].engine, pvEngineName(e));
              assert_string_equal(o.st[1].engine, pvEngineName(e));
              /* the same bits at 1 and 3 threads */
              if (!sameBits(o.im[0], o.im[1]))
                fail_msg("%s: the image differs between 1 and 3 threads", what);
              long apart;
              double d;
              if (e == PV_ENGINE_SIMD_FLOAT) {
                if (o.st[0].pixelsCovered != base.st[0].pixelsCovered)
                  fail_msg("%s: covers %ld pixels, the scalar walk %ld", what, o.st[0].pixelsCovered,
                           base.st[0].pixelsCovered);
                if (o.st[0].lostRays > base.st[0].lostRays)
                  fail_msg("%s: loses %ld rays, the scalar walk %ld", what, o.st[0].lostRays,
                           base.st[0].lostRays);
                /* the scalar walk's walls and lost rays (its cells and faces) */
                if (o.st[0].walls != base.st[0].walls || o.st[0].lostRays != base.st[0].lostRays)
                  fail_msg("%s: walls %ld lost %ld, the scalar walk's %ld %ld", what, o.st[0].walls,
                           o.st[0].lostRays, base.st[0].walls, base.st[0].lostRays);
                d = maxDiff(o.im[0], base.im[0], &apart, PVH_FUZZ_FLOAT_TOL);
                floatCells++;
                floatApart += apart;
                floatPixels += o.st[0].pixelsCovered;
                print_message("%s: float engine, %ld of %ld covered pixels beyond %g (largest %g)\n", what,
                              apart, o.st[0].pixelsCovered, PVH_FUZZ_FLOAT_TOL, d);
              } else {
                /* the scalar walk's walls, pixels and lost rays (blocks: the cut's faces are
                   walls of both blocks once, as in test_multiblock) */
                if (o.st[0].walls != base.st[0].walls || o.st[0].pixelsCovered != base.st[0].pixelsCovered ||
                    o.st[0].lostRays != base.st[0].lostRays)
                  fail_msg("%s: walls %ld pixels %ld lost %ld, the scalar walk's %ld %ld %ld", what,
                           o.st[0].walls, o.st[0].pixelsCovered, o.st[0].lostRays, base.st[0].walls,
                           base.st[0].pixelsCovered, base.st[0].lostRays);
                const double tol =
                    blocks > 1 ? 1.0 / 255
                    : e == PV_ENGINE_SIMD && isects[iq] == PV_ISECT_PLANE && samps[sq] == PV_SAMPLE_FACE
                        ? PVH_FUZZ_ENGINE_TOL
                        : 0;
                d = maxDiff(o.im[0], base.im[0], &apart, tol);
                if (apart)
                  fail_msg("%s: %ld pixels beyond %g of the scalar walk's (largest %g)", what, apart, tol, d);
                if (tol == 0 && !sameBits(o.im[0], base.im[0]))
                  fail_msg("%s: not the scalar walk's bits", what);
              }
              cellNix(&o);
            }
        cellNix(&base);
      }
  print_message("matrix: %d cells rendered, %d refused with their reason; float engine: %d cells, %ld of %ld "
                "covered pixels beyond %g\n",
                rendered, refused, floatCells, floatApart, floatPixels, PVH_FUZZ_FLOAT_TOL);
  assert_int_equal(rendered + refused, 2 * 2 * 3 * 3 * 2 * 2);
  if (floatPixels) assert_true(floatApart <= (long)(PVH_FUZZ_FLOAT_SHARE * floatPixels) + 2);
}

static int setup(void **state) {
  (void)state;
  return testDirMake("matrix");
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_matrix)};
  return cmocka_run_group_tests(tests, setup, teardownDir);
}
