/*
** test_lanerays.c -- several rays a pixel ([render] rays 4 and 9) in the
** SIMD engines' lanes (lanedrive.h: each lane one of a pixel's rays, the
** pixel averaged as the scalar walk averages) against the scalar walk
** (pvWalkModesPixel), on a small synthetic blunt fin and the twisted duct,
** one grid (stored and computed planes) and 2 x 2 x 2 blocks, at 1 and 3
** threads.  Every engine and mode that walks a scene at one ray a pixel
** walks it at rays 4 and 9; its image is the same bits at both thread
** counts and differs from its one-ray image (the rays are walked); the
** double engine's pixels are the scalar walk's: bit for bit in the
** watertight modes and the paper's planes with trilinear or pre-integrated
** sampling, per pixel in double too (each pixel's averaged
** pvWalkResult on every instruction set), and in the paper's mode its
** walls, pixels and lost rays, its colour within PVH_FUZZ_ENGINE_TOL; the
** float engine keeps the scalar walk's covered pixels and lost rays and
** is within PVH_FUZZ_FLOAT_TOL on all but PVH_FUZZ_FLOAT_SHARE of them.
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
#include "pvwalk.h"
#include "scene.h"
#include "testdir.h"

#define W 48
#define H 40

static const int raysUnder[2] = {4, 9};

static void writeGrid(const char *name, int duct) {
  pvGrid *g;
  pvSolution *s;
  pvDataset *d;
  char xyz[64], q[64];
  if (duct)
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

static void loadScene(pvhScene *s, const char *name, int blocks, int store, int isect, int samp, int rays) {
  pvhConfig c;
  char f[64];
  pvhConfigDefaults(&c);
  c.view.width = W;
  c.view.height = H;
  snprintf(f, sizeof f, "%s%d.xyz", name, blocks > 1);
  snprintf(c.xyz, sizeof c.xyz, "%s", tmpPath(f));
  snprintf(f, sizeof f, "%s%d.q", name, blocks > 1);
  snprintf(c.q, sizeof c.q, "%s", tmpPath(f));
  snprintf(c.blocks, sizeof c.blocks, "%s", blocks > 1 ? "all" : "");
  snprintf(c.function, sizeof c.function, "mach");
  c.intersect = isect;
  c.sampling = samp;
  c.planes = store;
  c.rays = rays;
  if (pvhSceneLoad(s, &c)) fail_msg("%s blocks %d rays %d: %s", name, blocks, rays, pvErrMsg());
}

/* sc rendered by engine e at threads threads (rays: sc's); 0, or the
   refusal's status. */
static int renderBy(const pvContext *sc0, int e, int rays, int threads, pvImage **im, pvStats *st) {
  pvContext sc = *sc0;
  sc.mode.engine = e;
  sc.mode.rays = rays;
  sc.frame.engineFrame = NULL;
  assert_int_equal(pvImageNew(W, H, im), PV_OK);
  return pvRender(&sc, threads, *im, st);
}

static int sameBits(const pvImage *a, const pvImage *b) {
  return !memcmp(a->rgba, b->rgba, sizeof(float) * 4 * (size_t)W * H);
}

/* The largest channel difference of a and b, and the pixels with one
   beyond tol in *apart. */
static double maxDiff(const pvImage *a, const pvImage *b, double tol, long *apart) {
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

/* Each scanline of sc (rays a pixel: sc's) by the double engine on every
   instruction set against pvWalkModesPixel: every pixel's averaged result
   (counts exact; colour and opacity bit for bit where exact, else within
   tol) and its place in the row. */
static void comparePixels(const pvContext *sc, const char *what, int exact, double tol) {
  const pvSimdPath paths[3] = {PV_SIMD_AVX2, PV_SIMD_SSE, PV_SIMD_SCALAR};
  pvWalkResult *got = calloc(W, sizeof *got);
  float *row = calloc(4 * W, sizeof *row);
  assert_non_null(got);
  assert_non_null(row);
  for (int q = 0; q < 3; q++) {
    if (!pvSimdPathSupported(paths[q])) continue;
    pvSimdFrame *fr = NULL;
    assert_int_equal(pvSimdFrameNew(sc, paths[q], &fr), PV_OK);
    for (int y = 0; y < H; y++) {
      pvStats rs;
      memset(&rs, 0, sizeof rs);
      memset(got, 0xff, sizeof *got * W);
      pvSimdWalkScanline(sc, fr, y, row, &rs, got);
      assert_int_equal(rs.pixelsTotal, W);
      for (int x = 0; x < W; x++) {
        pvWalkResult a;
        pvWalkModesPixel(sc, x, y, &a);
        const pvWalkResult *b = &got[x];
        if (a.covered != b->covered || a.walls != b->walls || a.tests != b->tests ||
            a.entries != b->entries || a.lost != b->lost || a.stuck != b->stuck)
          fail_msg("%s: pixel (%d,%d) %s: walls %ld/%ld tests %ld/%ld entries %d/%d covered %d/%d lost %d/%d "
                   "stuck %d/%d (scalar walk/engine)",
                   what, x, y, pvSimdPathName(paths[q]), a.walls, b->walls, a.tests, b->tests, a.entries,
                   b->entries, a.covered, b->covered, a.lost, b->lost, a.stuck, b->stuck);
        for (int c = 0; c < 4; c++) {
          const double u = c < 3 ? a.rgb[c] : a.alpha, v = c < 3 ? b->rgb[c] : b->alpha;
          if (exact ? memcmp(&u, &v, sizeof u) != 0 : !(fabs(u - v) <= tol))
            fail_msg("%s: pixel (%d,%d) %s channel %d: %.17g, the scalar walk's %.17g", what, x, y,
                     pvSimdPathName(paths[q]), c, v, u);
          assert_true(row[4 * x + c] == (float)v);
        }
      }
    }
    pvSimdFrameNix(fr);
  }
  free(got);
  free(row);
}

typedef struct {
  int cells, pixels;
  long floatApart, floatPixels;
} tally;

/* One scene (grid, blocks, store, mode) at rays 4 and 9: each SIMD
   engine that walks it at one ray walks it at several, and is checked. */
static void checkScene(const char *name, int blocks, int store, int isect, int samp, tally *t) {
  static const int engines[2] = {PV_ENGINE_SIMD, PV_ENGINE_SIMD_FLOAT};
  const int paper = isect == PV_ISECT_PLANE && samp == PV_SAMPLE_FACE;
  for (int rq = 0; rq < 2; rq++) {
    const int rays = raysUnder[rq];
    pvhScene s;
    loadScene(&s, name, blocks, store, isect, samp, rays);
    pvImage *base = NULL, *base1 = NULL;
    pvStats bs, bs1;
    if (renderBy(&s.sc, PV_ENGINE_SCALAR, rays, 1, &base, &bs)) fail_msg("scalar: %s", pvErrMsg());
    if (renderBy(&s.sc, PV_ENGINE_SCALAR, 1, 1, &base1, &bs1)) fail_msg("scalar: %s", pvErrMsg());
    assert_true(bs.pixelsCovered > W * H / 8);
    /* (the scene's rays change the scalar walk's image) */
    assert_false(sameBits(base, base1));
    for (int eq = 0; eq < 2; eq++) {
      const int e = engines[eq];
      char what[200], why[320];
      snprintf(what, sizeof what, "%s %s %s engine %s planes %s blocks %d rays %d", name,
               pvIntersectName(isect), pvSamplingName(samp), pvEngineName(e),
               store == PV_PLANES_STORED ? "stored" : "computed", blocks, rays);
      pvContext one = s.sc;
      one.mode.engine = e;
      one.mode.rays = 1;
      const pvEngineOps *op = pvEngineOpsOf(e);
      if (!op->walks(&one, NULL, 0)) continue; /* refused at one ray a pixel: not this test's */
      pvContext many = one;
      many.mode.rays = rays;
      if (!op->walks(&many, why, sizeof why))
        fail_msg("%s: walks one ray a pixel, refuses %d: %s", what, rays, why);
      pvImage *im[2] = {NULL, NULL}, *im1 = NULL;
      pvStats st[2], st1;
      static const int threads[2] = {1, 3};
      for (int q = 0; q < 2; q++)
        if (renderBy(&s.sc, e, rays, threads[q], &im[q], &st[q])) fail_msg("%s: %s", what, pvErrMsg());
      if (renderBy(&s.sc, e, 1, 1, &im1, &st1)) fail_msg("%s, one ray: %s", what, pvErrMsg());
      t->cells++;
      assert_string_equal(st[0].engine, pvEngineName(e));
      assert_string_equal(st[1].engine, pvEngineName(e));
      if (!sameBits(im[0], im[1])) fail_msg("%s: the image differs between 1 and 3 threads", what);
      if (sameBits(im[0], im1)) fail_msg("%s: the image is the one-ray image", what);
      assert_int_equal(st[0].pixelsTotal, W * H);
      long apart;
      double d;
      if (e == PV_ENGINE_SIMD_FLOAT) {
        if (st[0].pixelsCovered != bs.pixelsCovered)
          fail_msg("%s: covers %ld pixels, the scalar walk %ld", what, st[0].pixelsCovered, bs.pixelsCovered);
        if (st[0].lostRays > bs.lostRays)
          fail_msg("%s: loses %ld rays, the scalar walk %ld", what, st[0].lostRays, bs.lostRays);
        d = maxDiff(im[0], base, PVH_FUZZ_FLOAT_TOL, &apart);
        t->floatApart += apart;
        t->floatPixels += st[0].pixelsCovered;
        if (apart > (long)(PVH_FUZZ_FLOAT_SHARE * st[0].pixelsCovered) + 2)
          fail_msg("%s: %ld of %ld covered pixels beyond %g (largest %g)", what, apart, st[0].pixelsCovered,
                   PVH_FUZZ_FLOAT_TOL, d);
        print_message("%s: %ld of %ld covered pixels beyond %g (largest %.3g), %ld rays handed off\n", what,
                      apart, st[0].pixelsCovered, PVH_FUZZ_FLOAT_TOL, d, st[0].handoffs);
      } else {
        if (st[0].walls != bs.walls || st[0].planeTests != bs.planeTests ||
            st[0].pixelsCovered != bs.pixelsCovered || st[0].lostRays != bs.lostRays ||
            st[0].stuckRays != bs.stuckRays)
          fail_msg(
              "%s: walls %ld tests %ld pixels %ld lost %ld stuck %ld, the scalar walk's %ld %ld %ld %ld %ld",
              what, st[0].walls, st[0].planeTests, st[0].pixelsCovered, st[0].lostRays, st[0].stuckRays,
              bs.walls, bs.planeTests, bs.pixelsCovered, bs.lostRays, bs.stuckRays);
        const double tol = paper ? PVH_FUZZ_ENGINE_TOL : 0;
        d = maxDiff(im[0], base, tol, &apart);
        if (apart)
          fail_msg("%s: %ld pixels beyond %g of the scalar walk's (largest %g)", what, apart, tol, d);
        if (!paper && !sameBits(im[0], base)) fail_msg("%s: not the scalar walk's bits", what);
        comparePixels(&many, what, !paper, PVH_FUZZ_ENGINE_TOL);
        t->pixels += W * H;
        print_message("%s: walls %ld, the scalar walk's%s\n", what, st[0].walls,
                      paper ? ", colour within the engine tolerance" : " bits");
      }
      for (int q = 0; q < 2; q++) pvImageNix(im[q]);
      pvImageNix(im1);
    }
    pvImageNix(base);
    pvImageNix(base1);
    pvhSceneNix(&s);
  }
}

static void runGrid(const char *name) {
  static const int modes[6][2] = {
      {PV_ISECT_PLANE, PV_SAMPLE_FACE},           {PV_ISECT_PLANE, PV_SAMPLE_TRILINEAR},
      {PV_ISECT_PLANE, PV_SAMPLE_PREINT},         {PV_ISECT_WATERTIGHT, PV_SAMPLE_FACE},
      {PV_ISECT_WATERTIGHT, PV_SAMPLE_TRILINEAR}, {PV_ISECT_WATERTIGHT, PV_SAMPLE_PREINT}};
  tally t = {0, 0, 0, 0};
  for (int m = 0; m < 6; m++) {
    checkScene(name, 1, PV_PLANES_STORED, modes[m][0], modes[m][1], &t);
    checkScene(name, 1, PV_PLANES_COMPUTED, modes[m][0], modes[m][1], &t);
    checkScene(name, 8, PV_PLANES_STORED, modes[m][0], modes[m][1], &t);
  }
  print_message("%s: %d engine cells at rays 4 and 9; the double engine's %d pixels the scalar walk's; float "
                "engine %ld of %ld covered pixels beyond %g\n",
                name, t.cells, t.pixels, t.floatApart, t.floatPixels, PVH_FUZZ_FLOAT_TOL);
  /* simd: 6 modes x 3 layouts (the paper's planes with every sampling,
     the watertight walk's 3 samplings); simd-float: the same 6 modes (the
     paper's planes' trilinear and pre-integrated sampling in its
     watertight lanes) x 3 layouts, where it has AVX2; x 2 (rays 4, 9) */
  assert_int_equal(t.cells, 2 * (18 + (pvSimdFloatSupported() ? 18 : 0)));
}

static void test_bluntfin(void **state) {
  (void)state;
  runGrid("fin");
}

static void test_duct(void **state) {
  (void)state;
  runGrid("duct");
}

static int setup(void **state) {
  (void)state;
  if (testDirMake("lanerays")) return -1;
  writeGrid("fin", 0);
  writeGrid("duct", 1);
  return 0;
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_bluntfin), cmocka_unit_test(test_duct)};
  return cmocka_run_group_tests(tests, setup, teardownDir);
}
