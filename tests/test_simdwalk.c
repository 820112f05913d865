/*
** test_simdwalk.c -- the SIMD walk engine (simdwalk.c) against the scalar
** walk (pvWalkPixel), pixel by pixel, bit for bit but for the exponential's
** rounding, on every instruction set and thread count.  The scenes and what
** is compared: docs/DESIGN.md, "tests/test_simdwalk.c".
*/
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "scene.h"
#include "pvolvis.h"
#include "pvgeom.h"
#include "imagecmp.h"
#include "testscene.h"

/* Colour or opacity of one pixel from the engine against the scalar
   walk: the scalar walk rounds each crossing's exp(-sigma w) to float
   (relative error 2^-24), the engine's is good to 1e-16; a difference in
   a crossing's alpha of e changes every later term by at most e, so a
   pixel differs by at most about (walls + 1) 2^-23 (twice for safety). */
static double pixelTol(long walls) { return (double)(walls + 1) * 0x1p-22; }

static int small(void) { return getenv("PV_SANITIZER") != NULL; }

/* Every scanline of s by every path against pvWalkPixel. */
static void compareScene(const pvContext *sc, const char *what) {
  const int W = sc->frame.cam->width, H = sc->frame.cam->height;
  pvWalkResult *ref = calloc((size_t)W, sizeof *ref), *got = calloc((size_t)W, sizeof *got),
               *first = calloc((size_t)W, sizeof *first);
  float *row = calloc((size_t)4 * W, sizeof *row);
  assert_non_null(ref);
  assert_non_null(got);
  assert_non_null(first);
  assert_non_null(row);
  const pvSimdPath paths[4] = {PV_SIMD_AVX2, PV_SIMD_SSE, PV_SIMD_SCALAR, PV_SIMD_AUTO};
  pvSimdFrame *fr[4] = {NULL, NULL, NULL, NULL};
  int npaths = 0;
  for (int q = 0; q < 3; q++)
    if (pvSimdPathSupported(paths[q])) {
      assert_int_equal(pvSimdFrameNew(sc, paths[q], &fr[q]), PV_OK);
      assert_int_equal(pvSimdFramePath(fr[q]), paths[q]);
      npaths++;
    } else
      assert_int_equal(pvSimdFrameNew(sc, paths[q], &fr[q]), PV_ECONFIG);
  long covered = 0, walls = 0, lost = 0, stuck = 0, reentered = 0, worstWalls = 0;
  double worst = 0;
  pvStats st;
  memset(&st, 0, sizeof st);
  for (int y = 0; y < H; y++) {
    for (int x = 0; x < W; x++) pvWalkPixel(sc, x, y, &ref[x], NULL, 0, NULL);
    int firstDone = 0;
    for (int q = 0; q < 4; q++) {
      if (q < 3 && !fr[q]) continue;
      pvStats rs;
      memset(&rs, 0, sizeof rs);
      memset(got, 0xff, sizeof *got * W);
      /* q = 3: no frame (pvRenderScanline's callers without one) */
      pvSimdWalkScanline(sc, q < 3 ? fr[q] : NULL, y, row, &rs, got);
      long rw = 0;
      for (int x = 0; x < W; x++) {
        const pvWalkResult *a = &ref[x], *b = &got[x];
        assert_int_equal(a->covered, b->covered);
        assert_int_equal(a->walls, b->walls);
        assert_int_equal(a->tests, b->tests);
        assert_int_equal(a->lost, b->lost);
        assert_int_equal(a->stuck, b->stuck);
        assert_int_equal(a->entries, b->entries);
        for (int c = 0; c < 4; c++) {
          const double va = c < 3 ? a->rgb[c] : a->alpha, vb = c < 3 ? b->rgb[c] : b->alpha;
          const double d = fabs(va - vb);
          if (d > pixelTol(a->walls))
            fail_msg("%s: pixel (%d,%d) channel %d: engine %.9g, scalar walk %.9g (%ld walls)", what, x, y, c,
                     vb, va, a->walls);
          if (d > worst) {
            worst = d;
            worstWalls = a->walls;
          }
          assert_true(row[4 * x + c] == (float)vb);
        }
        rw += b->walls;
      }
      assert_int_equal(rs.pixelsTotal, W);
      assert_int_equal(rs.walls, rw);
      assert_true(rs.laneBusy <= rs.laneSlots);
      if (!firstDone) {
        memcpy(first, got, sizeof *got * W);
        firstDone = 1;
      } else
        for (int x = 0; x < W; x++) {
          assert_memory_equal(first[x].rgb, got[x].rgb, sizeof got[x].rgb);
          assert_memory_equal(&first[x].alpha, &got[x].alpha, sizeof got[x].alpha);
        }
    }
    for (int x = 0; x < W; x++) {
      covered += ref[x].covered;
      walls += ref[x].walls;
      lost += ref[x].lost;
      stuck += ref[x].stuck;
      reentered += ref[x].entries > 1;
    }
  }
  print_message(
      "%s: %d x %d, %d paths + no frame: %ld covered, %ld walls, %ld lost, %ld stuck, %ld re-entered; "
      "largest colour difference %.3g (a ray of %ld walls)\n",
      what, W, H, npaths, covered, walls, lost, stuck, reentered, worst, worstWalls);
  assert_true(covered > 0);
  for (int q = 0; q < 3; q++) pvSimdFrameNix(fr[q]);
  free(ref);
  free(got);
  free(first);
  free(row);
}

/* pvRender with the engine: the same image for 1, 2 and 3 threads, and
   the same as the scanlines of the engine without a frame. */
static void threadsBitwise(pvContext *sc) {
  pvImage *a, *b;
  pvStats sa, sb;
  threadsAlike(sc, PV_ENGINE_SIMD, 1, &a, &b, &sa, &sb);
  scanlinesAlike(sc, a, b, &sa);
  /* and the scalar engine's counters are the engine's */
  sc->mode.engine = PV_ENGINE_SCALAR;
  assert_int_equal(pvRender(sc, 2, b, &sb), PV_OK);
  assert_int_equal(sb.walls, sa.walls);
  assert_int_equal(sb.pixelsCovered, sa.pixelsCovered);
  assert_int_equal(sb.lostRays, sa.lostRays);
  /* (the scalar engine walks the lane core's one lane: every slot busy) */
  assert_true(sb.laneSlots > 0 && sb.laneBusy == sb.laneSlots);
  pvImageNix(a);
  pvImageNix(b);
}

static void paperMode(pvhConfig *c, int w, int h) {
  c->intersect = PV_ISECT_PLANE;
  c->sampling = PV_SAMPLE_FACE;
  c->view.width = w;
  c->view.height = h;
}

static void test_table1_view(void **st) {
  (void)st;
  pvhConfig c;
  pvhScene s;
  pvWarnQuiet = 1;
  assert_int_equal(pvhTestTableConfig(&c, 1), PV_OK);
  paperMode(&c, small() ? 48 : 167, small() ? 48 : 167);
  assert_int_equal(pvhSceneLoad(&s, &c), PV_OK);
  print_message("table1 view: %s\n",
                s.synthetic ? "the synthetic fin (no ../shared/data/bluntfin)" : "the NASA blunt fin");
  compareScene(&s.sc, "table1 view");
  threadsBitwise(&s.sc);
  pvhSceneNix(&s);
}

static void test_synthetic_fin_weightings(void **st) {
  (void)st;
  for (int wt = 0; wt < 2; wt++) {
    pvhConfig c;
    pvhScene s;
    pvhConfigDefaults(&c);
    pvWarnQuiet = 1;
    c.dims[0] = 24;
    c.dims[1] = 20;
    c.dims[2] = 18;
    c.weighting = wt ? PV_WEIGHT_EQUAL : PV_WEIGHT_DISTANCE;
    paperMode(&c, small() ? 40 : 96, small() ? 32 : 80);
    assert_int_equal(pvhSceneLoad(&s, &c), PV_OK);
    compareScene(&s.sc, wt ? "synthetic fin, equal weighting" : "synthetic fin, distance weighting");
    pvhSceneNix(&s);
  }
}

/* A hand-made scene (testscene.h): opacity unit 2, walk bound 4096. */
static void handSceneMake(pvhHandScene *h, pvGrid *g, pvField *f, const pvView *v) {
  assert_int_equal(pvhHandSceneMake(h, g, f, v), PV_OK);
  h->sc.mode.unit = 2;
  h->sc.stepBound = 4096;
}

/* A Cartesian grid with four inner points not finite: the faces that
   touch them get no plane (faceplane.c), so a ray in a cell whose other
   faces all face away finds no exit (lost rays, resumed at the next
   entry). */
static void test_nonfinite_points_lost(void **st) {
  (void)st;
  const int n = 8, W = small() ? 40 : 80, H = small() ? 32 : 64;
  pvGrid *g;
  pvField *f;
  pvView v;
  assert_int_equal(pvhTestNonfiniteGrid(n, W, H, &g, &f, &v), PV_OK);
  pvhHandScene h;
  handSceneMake(&h, g, f, &v);
  compareScene(&h.sc, "non-finite points");
  pvStats sa;
  pvImage *im = NULL;
  assert_int_equal(pvImageNew(W, H, &im), PV_OK);
  h.sc.mode.engine = PV_ENGINE_SIMD;
  assert_int_equal(pvRender(&h.sc, 1, im, &sa), PV_OK);
  print_message("non-finite points: %ld lost rays\n", sa.lostRays);
  assert_true(sa.lostRays > 0); /* the scene exercises the lost path */
  pvImageNix(im);
  threadsBitwise(&h.sc);
  pvhHandSceneNix(&h);
}

/* A left-handed grid (a Cartesian grid mirrored in x, then sheared): the
   outward sign of every face plane flips with the handedness the item
   buffer gives each entry.  The engine once kept the right-handed signs
   there (its sign-bit mask was +0.0), losing or misplacing exits on every
   mirrored grid; the walk fuzzer found it. */
static void test_mirrored_grid(void **st) {
  (void)st;
  const int n = 7, W = small() ? 40 : 80, H = small() ? 32 : 64;
  pvGrid *g;
  pvField *f;
  pvView v;
  assert_int_equal(pvhTestMirroredGrid(n, W, H, &g, &f, &v), PV_OK);
  pvhHandScene h;
  handSceneMake(&h, g, f, &v);
  long left = 0;
  for (size_t q = 0; q < h.ib->nfrag; q++) left += h.ib->frag[q].hand < 0;
  assert_true(left > 0); /* the entries are left-handed */
  compareScene(&h.sc, "mirrored, sheared grid");
  threadsBitwise(&h.sc);
  pvhHandSceneNix(&h);
}

static void test_twisted_reentry(void **st) {
  (void)st;
  pvhConfig c;
  pvhScene s;
  pvWarnQuiet = 1;
  pvhTestTwistedConfig(&c); /* the twisted duct: the paper's planes lose rays there */
  paperMode(&c, small() ? 40 : 96, small() ? 32 : 80);
  assert_int_equal(pvhSceneLoad(&s, &c), PV_OK);
  compareScene(&s.sc, "twisted duct");
  threadsBitwise(&s.sc);
  pvhSceneNix(&s);
}

static void test_stuck_rays(void **st) {
  (void)st;
  pvhConfig c;
  pvhScene s;
  pvhConfigDefaults(&c);
  pvWarnQuiet = 1;
  c.dims[0] = 20;
  c.dims[1] = 16;
  c.dims[2] = 12;
  paperMode(&c, 48, 40);
  assert_int_equal(pvhSceneLoad(&s, &c), PV_OK);
  s.sc.stepBound = 9; /* most rays cross more cells than that */
  compareScene(&s.sc, "walk bound 9");
  pvStats sa;
  pvImage *im = NULL;
  assert_int_equal(pvImageNew(48, 40, &im), PV_OK);
  s.sc.mode.engine = PV_ENGINE_SIMD;
  assert_int_equal(pvRender(&s.sc, 1, im, &sa), PV_OK);
  assert_true(sa.stuckRays > 0);
  pvImageNix(im);
  pvhSceneNix(&s);
}

static void test_config_and_flags(void **st) {
  (void)st;
  pvhConfig c;
  pvhConfigDefaults(&c);
  assert_int_equal(c.engine,
                   PV_ENGINE_AUTO); /* the default: the fastest engine with the scalar walk's bits */
  const char *names[2] = {"render.engine", "render.simd"};
  const char *good[2] = {"simd", "sse"}, *bad[2] = {"vector", "neon"};
  assert_int_equal(pvhConfigApply(&c, 2, names, good, "test", 0), PV_OK);
  assert_int_equal(c.engine, PV_ENGINE_SIMD);
  assert_int_equal(c.simdPath, PV_SIMD_SSE);
  assert_int_equal(pvhConfigApply(&c, 1, names, bad, "test", 0), PV_ECONFIG);
  assert_non_null(strstr(pvErrMsg(), "engine"));
  assert_int_equal(pvhConfigApply(&c, 1, names + 1, bad + 1, "test", 0), PV_ECONFIG);
  assert_non_null(strstr(pvErrMsg(), "neon"));
  /* the flags: a bad value names the flag and what it found */
  {
    char a0[] = "--engine", a1[] = "vector", a2[] = "--simd", a3[] = "neon";
    char *argv[2] = {a0, a1}, *argv2[2] = {a2, a3};
    pvhArgs a;
    pvhConfigDefaults(&c);
    assert_int_equal(pvhArgsParse(&a, 2, argv, pvhSceneFlags, 0, "render"), PV_OK);
    assert_int_equal(pvhConfigFromArgs(&c, &a), PV_EUSAGE);
    assert_non_null(strstr(pvErrMsg(), "--engine"));
    assert_non_null(strstr(pvErrMsg(), "vector"));
    assert_int_equal(pvhArgsParse(&a, 2, argv2, pvhSceneFlags, 0, "render"), PV_OK);
    assert_int_equal(pvhConfigFromArgs(&c, &a), PV_EUSAGE);
    assert_non_null(strstr(pvErrMsg(), "--simd"));
  }
  assert_int_equal(pvEngineParse("simd"), PV_ENGINE_SIMD);
  assert_int_equal(pvSimdPathParse("avx2"), PV_SIMD_AVX2);
  assert_int_equal(pvSimdPathParse("neon"), -1);
  /* avx512: the float engine's default mode only; the double engine refuses it */
  assert_int_equal(pvSimdPathParse("avx512"), PV_SIMD_AVX512);
  assert_true(pvSimdPathSupported(PV_SIMD_SCALAR));
  assert_int_not_equal(pvSimdPathChoose(PV_SIMD_AUTO), PV_SIMD_AUTO);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_table1_view),           cmocka_unit_test(test_synthetic_fin_weightings),
      cmocka_unit_test(test_mirrored_grid),         cmocka_unit_test(test_twisted_reentry),
      cmocka_unit_test(test_nonfinite_points_lost), cmocka_unit_test(test_stuck_rays),
      cmocka_unit_test(test_config_and_flags),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
