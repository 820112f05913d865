/*
** test_simdfloat.c -- the float engine (engine = simd-float, simdfloat.c)
** against the scalar walk (pvWalkPixel), crossing by crossing: the same
** pixels covered; the rays whose cell sequence (cells and faces crossed)
** differs counted and bounded; t and value of every crossing of the others
** within float's rounding; every pixel's colour within a stated tolerance;
** pixels covered and walls per ray of configs/table1-3 within 0.01%; the
** colour RMSE against the scalar walk's image on the accuracy scenes
** below 1e-4 (so against any reference it changes by less); the
** one-pixel record walk the scanline's bits; pvRender's image the same for
** 1, 2 and 3 threads and by pvRenderScanline without a frame.  Scenes: the
** Table 1-3 views (the NASA blunt fin when ../shared/data/bluntfin is
** there, else the synthetic fin), the synthetic fin under both
** weightings, the twisted duct, a mirrored grid, non-finite points and
** every hard case (far from the origin among them).
*/
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "experiments.h"
#include "scene.h"
#include "pvolvis.h"
#include "pvgeom.h"
#include "imagecmp.h"
#include "testscene.h"

/* A pixel of a ray whose cell sequence is the scalar walk's: each
   crossing's value and weight in float (relative error about 2^-24 of the
   face's values and of t), the compositing in float: about walls 2^-20. */
#define SAME_TOL(walls) (1e-5 + (double)(walls)*0x1p-20)
/* A pixel of a ray whose cell sequence differs (a crossing near an edge
   or a vertex that the near-tie rule does not catch): the colour of the
   few cells walked otherwise. */
#define DIFF_TOL 0.05
/* The rays whose cell sequence may differ, of the covered ones. */
#define SEQ_SHARE 1e-3

static int small(void) { return getenv("PV_SANITIZER") != NULL; }

typedef struct {
  long covered, seqDiff, wallsDiff, lostMore, lostFewer, crossings;
  long bad; /* covered rays through bad cells (sc->bad): neither walk vouches for them, not compared */
  double maxSame, maxDiff, maxDt, maxDv;
} cmpStats;

/* Every pixel of sc by the float engine (fma: 0 or 1) against pvWalkPixel. */
static void compareOne(const pvContext *sc, int fma, const char *what, cmpStats *S) {
  const int W = sc->frame.cam->width, H = sc->frame.cam->height;
  const long cap = 1 << 14;
  pvCrossing *ra = malloc(sizeof *ra * cap), *rb = malloc(sizeof *rb * cap);
  pvWalkResult *got = calloc((size_t)W, sizeof *got);
  float *row = calloc((size_t)4 * W, sizeof *row);
  assert_non_null(ra);
  assert_non_null(rb);
  assert_non_null(got);
  assert_non_null(row);
  pvSimdFloatFrame *fr = NULL;
  uint8_t *badRays = NULL;
  assert_int_equal(pvSimdFloatFrameNew(sc, fma, &fr), PV_OK);
  if (sc->data->bad) assert_int_equal(pvBadRaysNew(sc->data->bad, sc->frame.cam, 1, &badRays), PV_OK);
  memset(S, 0, sizeof *S);
  const double vr =
      sc->data->field->vmax - sc->data->field->vmin > 0 ? sc->data->field->vmax - sc->data->field->vmin : 1;
  for (int y = 0; y < H; y++) {
    pvStats rs;
    memset(&rs, 0, sizeof rs);
    pvSimdFloatWalkScanline(sc, fr, y, row, &rs, got);
    assert_int_equal(rs.pixelsTotal, W);
    for (int x = 0; x < W; x++) {
      pvWalkResult a, b;
      long na = 0, nb = 0;
      pvWalkPixel(sc, x, y, &a, ra, cap, &na);
      pvSimdFloatWalkPixelRecord(sc, fr, x, y, &b, rb, cap, &nb);
      /* the one-pixel walk is the scanline's, bit for bit */
      assert_memory_equal(&b, &got[x], sizeof b);
      for (int c = 0; c < 4; c++) assert_true(row[4 * x + c] == (float)(c < 3 ? b.rgb[c] : b.alpha));
      assert_int_equal(a.covered, b.covered);
      if (!a.covered) continue;
      assert_true(a.walls <= cap && b.walls <= cap);
      assert_int_equal(nb, b.walls);
      if (badRays && badRays[(size_t)y * W + x]) {
        S->bad++;
        continue;
      }
      S->covered++;
      S->lostMore += b.lost > a.lost;
      S->lostFewer += b.lost < a.lost;
      S->wallsDiff += a.walls != b.walls;
      int same = na == nb && a.lost == b.lost && a.stuck == b.stuck;
      for (long q = 0; same && q < na; q++) same = ra[q].cell == rb[q].cell && ra[q].face == rb[q].face;
      double d = 0;
      for (int c = 0; c < 4; c++) {
        const double e = fabs((c < 3 ? a.rgb[c] : a.alpha) - (c < 3 ? b.rgb[c] : b.alpha));
        assert_true(e == e);
        if (e > d) d = e;
      }
      if (same) {
        for (long q = 0; q < na; q++) {
          const double dt = fabs(ra[q].t - rb[q].t) / (fabs(ra[q].t) + 1e-30);
          const double dv = fabs((double)ra[q].value - rb[q].value) / vr;
          if (dt > S->maxDt) S->maxDt = dt;
          if (dv > S->maxDv) {
            S->maxDv = dv;
            if (getenv("PV_SF_VERBOSE"))
              print_message("  worst value: pixel (%d,%d) crossing %ld of %ld: cell %u face %d t %.9g / %.9g "
                            "value %.9g / %.9g\n",
                            x, y, q, na, ra[q].cell, ra[q].face, ra[q].t, rb[q].t, ra[q].value, rb[q].value);
          }
        }
        S->crossings += na;
        if (d > S->maxSame) S->maxSame = d;
        if (d > SAME_TOL(a.walls))
          fail_msg(
              "%s: pixel (%d,%d), the scalar walk's cells: colour apart by %.3g (tolerance %.3g, %ld walls)",
              what, x, y, d, SAME_TOL(a.walls), a.walls);
      } else {
        S->seqDiff++;
        if (d > S->maxDiff) S->maxDiff = d;
        if (d > DIFF_TOL)
          fail_msg("%s: pixel (%d,%d), its cells not the scalar walk's: colour apart by %.3g", what, x, y, d);
      }
    }
  }
  print_message(
      "%s%s: %d x %d, %ld covered; cell sequence differs on %ld rays, walls on %ld, lost +%ld -%ld; "
      "same cells: %ld crossings, t apart %.2g (relative), value %.2g (of the range), colour %.2g; others' "
      "colour %.2g\n",
      what, fma ? " (fma)" : "", W, H, S->covered, S->seqDiff, S->wallsDiff, S->lostMore, S->lostFewer,
      S->crossings, S->maxDt, S->maxDv, S->maxSame, S->maxDiff);
  pvSimdFloatFrameNix(fr);
  free(badRays);
  free(ra);
  free(rb);
  free(got);
  free(row);
}

/* Both instantiations where the processor has them; the cell sequence
   differs on at most maxShare of the covered rays (and at least one
   allowed), each crossing's value on the others within maxDv of the
   field's range (a t apart by float's rounding moves the point on the
   face: small cells far from the eye, twisted faces, where the inverse
   map is ill-conditioned, move it most); returns the no-FMA walk's
   counts. */
static cmpStats compareScene(const pvContext *sc, const char *what, double maxShare, long maxLostMore,
                             double maxDv) {
  cmpStats S, first;
  memset(&first, 0, sizeof first);
  for (int fma = 0; fma < 2; fma++) {
    compareOne(sc, fma, what, &S);
    if (!fma) first = S;
    assert_true(S.covered > 0);
    assert_true(S.seqDiff <= (long)(maxShare * S.covered) + 1);
    assert_true(S.lostMore <= maxLostMore);
    assert_true(S.maxDt < 1e-5);
    assert_true(S.maxDv <= maxDv);
  }
  return first;
}

/* pvRender with the float engine: the same image for 1, 2 and 3 threads,
   the same as pvRenderScanline's lines without a frame; pixels covered
   the scalar walk's, walls within maxRel. */
static void threadsBitwise(pvContext *sc, double maxRel) {
  const int H = sc->frame.cam->height;
  pvImage *a, *b;
  pvStats sa, sb;
  threadsAlike(sc, PV_ENGINE_SIMD_FLOAT, 1, &a, &b, &sa, &sb);
  if (!small() || H <= 64) scanlinesAlike(sc, a, b, &sa);
  sc->mode.engine = PV_ENGINE_SCALAR;
  assert_int_equal(pvRender(sc, 2, b, &sb), PV_OK);
  assert_int_equal(sb.pixelsCovered, sa.pixelsCovered);
  const double rel = fabs((double)sa.walls - sb.walls) / (double)sb.walls;
  print_message("  pvRender: walls %ld against the scalar walk's %ld (%.2g apart), lost %ld against %ld\n",
                sa.walls, sb.walls, rel, sa.lostRays, sb.lostRays);
  assert_true(rel <= maxRel);
  pvImageNix(a);
  pvImageNix(b);
}

static void paperMode(pvhConfig *c, int w, int h) {
  c->intersect = PV_ISECT_PLANE;
  c->sampling = PV_SAMPLE_FACE;
  c->view.width = w;
  c->view.height = h;
}

/* configs/tableN.ini's view at w x h. */
static void tableView(int n, int w, double maxShare) {
  pvhConfig c;
  pvhScene s;
  char path[64], what[64];
  pvhConfigDefaults(&c);
  pvWarnQuiet = 1;
  snprintf(path, sizeof path, "configs/table%d.ini", n);
  assert_int_equal(pvhConfigLoad(&c, path), PV_OK);
  paperMode(&c, w, w);
  assert_int_equal(pvhSceneLoad(&s, &c), PV_OK);
  snprintf(what, sizeof what, "table%d view (%s)", n, s.synthetic ? "synthetic fin" : "NASA blunt fin");
  compareScene(&s.sc, what, maxShare, 0, 2e-3);
  threadsBitwise(&s.sc, 1e-4);
  pvhSceneNix(&s);
}

static void test_table_views(void **st) {
  (void)st;
  if (!pvSimdFloatSupported()) {
    print_message("no AVX2: the float engine is not built to run here\n");
    skip();
  }
  for (int n = 1; n <= 3; n++) tableView(n, small() ? 40 : 167, SEQ_SHARE);
}

/* Pixels covered and walls per ray of configs/table1-3 as configured
   (501 x 501): within 0.01% of the scalar walk's. */
static void test_tables_pinned(void **st) {
  (void)st;
  if (!pvSimdFloatSupported() || small()) skip();
  for (int n = 1; n <= 3; n++) {
    pvhConfig c;
    pvhScene s;
    char path[64];
    pvStats a, b;
    pvhConfigDefaults(&c);
    pvWarnQuiet = 1;
    snprintf(path, sizeof path, "configs/table%d.ini", n);
    assert_int_equal(pvhConfigLoad(&c, path), PV_OK);
    assert_int_equal(c.engine, PV_ENGINE_SCALAR); /* the paper's configs time the paper's walk */
    assert_int_equal(pvhSceneLoad(&s, &c), PV_OK);
    pvImage *im = NULL;
    assert_int_equal(pvImageNew(s.sc.frame.cam->width, s.sc.frame.cam->height, &im), PV_OK);
    assert_non_null(im);
    assert_int_equal(pvRender(&s.sc, 2, im, &a), PV_OK);
    s.sc.mode.engine = PV_ENGINE_SIMD_FLOAT;
    assert_int_equal(pvRender(&s.sc, 2, im, &b), PV_OK);
    print_message("table%d: covered %ld / %ld, walls per ray %.6f / %.6f (scalar / float), lost %ld / %ld\n",
                  n, a.pixelsCovered, b.pixelsCovered, a.wallsPerRay, b.wallsPerRay, a.lostRays, b.lostRays);
    assert_true(fabs((double)a.pixelsCovered - b.pixelsCovered) <= 1e-4 * a.pixelsCovered);
    assert_true(fabs(a.wallsPerRay - b.wallsPerRay) <= 1e-4 * a.wallsPerRay);
    pvImageNix(im);
    pvhSceneNix(&s);
  }
}

/* The accuracy scenes (pvolvis accuracy's: configs/table1.ini,
   accuracy_synthetic.ini, twisted.ini) in the paper's mode at its 167 x
   167, both weightings: the colour RMSE between the float engine's image
   and the scalar walk's.  By the triangle inequality the colour RMSE
   against any reference changes by at most that: below 1e-4. */
static void test_accuracy_scenes(void **st) {
  (void)st;
  if (!pvSimdFloatSupported()) skip();
  const char *cfg[3] = {"configs/table1.ini", "configs/accuracy_synthetic.ini", "configs/twisted.ini"};
  for (int q = 0; q < 3; q++)
    for (int wt = 0; wt < 2; wt++) {
      pvhConfig c;
      pvhScene s;
      pvStats sa, sb;
      pvhImgErr e;
      pvhConfigDefaults(&c);
      pvWarnQuiet = 1;
      assert_int_equal(pvhConfigLoad(&c, cfg[q]), PV_OK);
      paperMode(&c, small() ? 48 : 167, small() ? 48 : 167);
      c.weighting = wt ? PV_WEIGHT_EQUAL : PV_WEIGHT_DISTANCE;
      assert_int_equal(pvhSceneLoad(&s, &c), PV_OK);
      pvImage *a = NULL, *b = NULL;
      assert_int_equal(pvImageNew(s.sc.frame.cam->width, s.sc.frame.cam->height, &a), PV_OK);
      assert_int_equal(pvImageNew(s.sc.frame.cam->width, s.sc.frame.cam->height, &b), PV_OK);
      assert_non_null(a);
      assert_non_null(b);
      s.sc.mode.engine = PV_ENGINE_SCALAR;
      assert_int_equal(pvRender(&s.sc, 2, a, &sa), PV_OK);
      s.sc.mode.engine = PV_ENGINE_SIMD_FLOAT;
      assert_int_equal(pvRender(&s.sc, 2, b, &sb), PV_OK);
      pvhImageError(b, a, &e);
      print_message(
          "%s, %s weighting: colour RMSE float - scalar %.3g (largest %.3g), opacity %.3g; walls %ld / %ld\n",
          cfg[q], wt ? "equal" : "distance", e.rmse_rgb, e.max_rgb, e.rmse_alpha, sb.walls, sa.walls);
      assert_true(e.rmse_rgb < 1e-4);
      assert_true(e.rmse_alpha < 1e-4);
      pvImageNix(a);
      pvImageNix(b);
      pvhSceneNix(&s);
    }
}

static void test_synthetic_fin_weightings(void **st) {
  (void)st;
  if (!pvSimdFloatSupported()) skip();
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
    compareScene(&s.sc, wt ? "synthetic fin, equal weighting" : "synthetic fin, distance weighting",
                 SEQ_SHARE, 0, 1e-3);
    threadsBitwise(&s.sc, 1e-3);
    pvhSceneNix(&s);
  }
}

static void test_twisted_duct(void **st) {
  (void)st;
  if (!pvSimdFloatSupported()) skip();
  pvhConfig c;
  pvhScene s;
  pvWarnQuiet = 1;
  pvhTestTwistedConfig(&c); /* the twisted duct: the paper's planes lose rays there (re-entries) */
  paperMode(&c, small() ? 40 : 96, small() ? 32 : 80);
  assert_int_equal(pvhSceneLoad(&s, &c), PV_OK);
  compareScene(&s.sc, "twisted duct", SEQ_SHARE, 0, 1);
  threadsBitwise(&s.sc, 1e-2);
  pvhSceneNix(&s);
}

/* A hand-made scene (testscene.h): the opacity unit a twentieth of the
   grid's diagonal (1 where it is not finite), the walk bound 2^16. */
static void handSceneMake(pvhHandScene *h, pvGrid *g, pvField *f, const pvView *v) {
  assert_int_equal(pvhHandSceneMake(h, g, f, v), PV_OK);
  double d = 0;
  for (int a = 0; a < 3; a++) d += (g->bmax[a] - g->bmin[a]) * (g->bmax[a] - g->bmin[a]);
  h->sc.mode.unit = d > 0 && isfinite(d) ? 0.05 * sqrt(d) : 1;
  h->sc.stepBound = 1 << 16;
}

/* A left-handed, sheared grid (the outward signs flip with the entry's
   handedness). */
static void test_mirrored_grid(void **st) {
  (void)st;
  if (!pvSimdFloatSupported()) skip();
  const int n = 7, W = small() ? 40 : 80, H = small() ? 32 : 64;
  pvGrid *g;
  pvField *f;
  pvView v;
  assert_int_equal(pvhTestMirroredGrid(n, W, H, &g, &f, &v), PV_OK);
  pvhHandScene h;
  handSceneMake(&h, g, f, &v);
  compareScene(&h.sc, "mirrored, sheared grid", SEQ_SHARE, 0, 1e-4);
  threadsBitwise(&h.sc, 1e-3);
  pvhHandSceneNix(&h);
}

/* Non-finite points: faces without a plane, rays the paper's walk loses. */
static void test_nonfinite_points(void **st) {
  (void)st;
  if (!pvSimdFloatSupported()) skip();
  const int n = 8, W = small() ? 40 : 80, H = small() ? 32 : 64;
  pvGrid *g;
  pvField *f;
  pvView v;
  assert_int_equal(pvhTestNonfiniteGrid(n, W, H, &g, &f, &v), PV_OK);
  pvhHandScene h;
  handSceneMake(&h, g, f, &v);
  h.sc.mode.unit = 2;
  compareScene(&h.sc, "non-finite points", SEQ_SHARE, 0, 1e-4);
  threadsBitwise(&h.sc, 1e-3);
  pvhHandSceneNix(&h);
}

/* Every hard case in the paper's mode (ties at vertices, edges and in
   face planes, which the near-tie rule sends to the scalar walk's double
   exit): the rays whose cells differ within SEQ_SHARE of all, none lost
   that the scalar walk keeps. */
static void test_hard_cases(void **st) {
  (void)st;
  if (!pvSimdFloatSupported()) skip();
  long seq = 0, cov = 0, more = 0;
  for (int q = 0; q < pvhHardCaseCount(); q++) {
    pvGrid *g;
    pvField *f;
    pvView v;
    pvhHandScene h;
    const pvhHardCase *hc = pvhHardCaseGet(q);
    assert_int_equal(pvhHardCaseBuild(q, &g, &f, &v), PV_OK);
    if (small()) {
      v.width = v.width > 48 ? 48 : v.width;
      v.height = v.height > 48 ? 48 : v.height;
    }
    handSceneMake(&h, g, f, &v);
    if (!pvSimdFloatWalks(&h.sc)) {
      pvhHandSceneNix(&h);
      continue;
    }
    /* a case built with bad cells (cellquality.c; not nan-coords, compared
       whole as before): the rays through them are ones neither walk
       vouches for, left out of the comparison */
    pvCellQuality cq;
    pvBadCells bc;
    memset(&bc, 0, sizeof bc);
    assert_int_equal(pvCellQualityCheck(g, h.sc.data->cellBlank, 0, &cq, NULL), PV_OK);
    if (cq.bad && hc->goodAgree > 0) {
      assert_int_equal(pvBadCellsAdd(&bc, g, h.sc.data->cellBlank, cq.hand), PV_OK);
      h.sd.bad = &bc;
    }
    cmpStats S;
    compareOne(&h.sc, 0, hc->name, &S);
    if (h.sc.data->bad)
      print_message("  %s: %ld bad cells, %ld covered rays through them not compared\n", hc->name, cq.bad,
                    S.bad);
    pvBadCellsFree(&bc);
    seq += S.seqDiff;
    cov += S.covered;
    more += S.lostMore;
    assert_true(S.lostMore <= 2 + S.covered / 1000);
    pvhHandSceneNix(&h);
  }
  print_message("hard cases: %ld covered rays, cell sequence differs on %ld, %ld more lost\n", cov, seq,
                more);
  assert_true(seq <= (long)(SEQ_SHARE * cov) + 1);
  assert_int_equal(more, 0);
}

static void test_config_and_flags(void **st) {
  (void)st;
  pvhConfig c;
  pvhConfigDefaults(&c);
  assert_int_equal(c.engine, PV_ENGINE_AUTO);
  const char *names[1] = {"render.engine"};
  const char *good[1] = {"simd-float"}, *bad[1] = {"float8"};
  assert_int_equal(pvhConfigApply(&c, 1, names, good, "test", 0), PV_OK);
  assert_int_equal(c.engine, PV_ENGINE_SIMD_FLOAT);
  assert_int_equal(pvhConfigApply(&c, 1, names, bad, "test", 0), PV_ECONFIG);
  assert_non_null(strstr(pvErrMsg(), "simd-float"));
  assert_non_null(strstr(pvErrMsg(), "float8"));
  char a0[] = "--engine", a1[] = "float8";
  char *argv[2] = {a0, a1};
  pvhArgs a;
  pvhConfigDefaults(&c);
  assert_int_equal(pvhArgsParse(&a, 2, argv, pvhSceneFlags, 0, "render"), PV_OK);
  assert_int_equal(pvhConfigFromArgs(&c, &a), PV_EUSAGE);
  assert_non_null(strstr(pvErrMsg(), "--engine"));
  assert_non_null(strstr(pvErrMsg(), "simd-float"));
  assert_non_null(strstr(pvErrMsg(), "float8"));
  assert_int_equal(pvEngineParse("simd-float"), PV_ENGINE_SIMD_FLOAT);
  assert_string_equal(pvEngineName(PV_ENGINE_SIMD_FLOAT), "simd-float");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_table_views),      cmocka_unit_test(test_tables_pinned),
      cmocka_unit_test(test_accuracy_scenes),  cmocka_unit_test(test_synthetic_fin_weightings),
      cmocka_unit_test(test_twisted_duct),     cmocka_unit_test(test_mirrored_grid),
      cmocka_unit_test(test_nonfinite_points), cmocka_unit_test(test_hard_cases),
      cmocka_unit_test(test_config_and_flags),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
