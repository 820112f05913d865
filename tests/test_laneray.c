/*
** test_laneray.c -- one ray by the lane core's one-lane instance
** (simdwalk.c's pvSimdScalarRay, the ray entry the hand-offs and the hard
** cases, fuzz and model walk) is the old scalar walk's ray bit for bit
** (walkmodes.c's pvWalkModesRay, walk.c's pvWalkPixel in the paper's mode
** at the centre ray): its result (covered, walls, tests, lost, stuck,
** entries, colour and opacity bits) and every crossing recorded (t,
** cell, face, block, value), the count of crossings beyond a small cap
** too, ray by ray: every stratum's ray of every pixel (its item buffer
** sc->frame.ibs[s]) on a synthetic blunt fin and twisted duct, one grid
** and 2 x 2 x 2 blocks, in every mode pvSimdWalks takes (the paper's
** mode; watertight and the paper's planes with face, trilinear and
** pre-integrated sampling), and every centre ray of the hard cases with
** a far origin (far-origin, far-bumped: points and eye near 1e6).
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
#include "pvprivate.h"
#include "scene.h"
#include "testdir.h"

#define W   40
#define H   32
#define CAP 1024

/* The synthetic grid (model 0 blunt fin, 1 twisted duct) as PLOT3D files
   NAME0 (one block) and NAME1 (cut 2 x 2 x 2). */
static void writeGrid(const char *name, int model) {
  pvGrid *g;
  pvSolution *s;
  pvDataset *d;
  char xyz[64], q[64], px[512];
  if (model)
    assert_int_equal(pvSynthTwisted(9, 7, 8, &g, &s), PV_OK);
  else
    assert_int_equal(pvSynthBluntFin(10, 8, 8, &g, &s), PV_OK);
  static const int one[3] = {1, 1, 1}, cut[3] = {2, 2, 2};
  for (int b = 0; b < 2; b++) {
    assert_int_equal(pvSplitGrid(g, s, b ? cut : one, &d), PV_OK);
    snprintf(xyz, sizeof xyz, "%s%d.xyz", name, b);
    snprintf(q, sizeof q, "%s%d.q", name, b);
    snprintf(px, sizeof px, "%s", tmpPath(xyz));
    assert_int_equal(pvDatasetWritePlot3d(px, tmpPath(q), d, NULL), PV_OK);
    pvDatasetNix(d);
  }
  pvGridNix(g);
  pvSolutionNix(s);
}

/* The modes pvSimdWalks takes. */
static const int modes[6][2] = {
    {PV_ISECT_PLANE, PV_SAMPLE_FACE},           {PV_ISECT_WATERTIGHT, PV_SAMPLE_FACE},
    {PV_ISECT_WATERTIGHT, PV_SAMPLE_TRILINEAR}, {PV_ISECT_WATERTIGHT, PV_SAMPLE_PREINT},
    {PV_ISECT_PLANE, PV_SAMPLE_TRILINEAR},      {PV_ISECT_PLANE, PV_SAMPLE_PREINT}};

/* a and b the same walk, bit for bit */
static int sameResult(const pvWalkResult *a, const pvWalkResult *b) {
  return a->covered == b->covered && a->walls == b->walls && a->tests == b->tests && a->lost == b->lost &&
         a->stuck == b->stuck && a->entries == b->entries && !memcmp(a->rgb, b->rgb, sizeof a->rgb) &&
         !memcmp(&a->alpha, &b->alpha, sizeof a->alpha);
}

static int sameCrossing(const pvCrossing *a, const pvCrossing *b) {
  return !memcmp(&a->t, &b->t, sizeof a->t) && a->cell == b->cell && a->face == b->face &&
         a->block == b->block && !memcmp(&a->value, &b->value, sizeof a->value);
}

/* The old walk's ray: pvWalkPixel in the paper's mode at the centre ray
   (the hard cases', fuzz's and model's call there), else pvWalkModesRay. */
static void oldRay(const pvContext *sc, const pvItemBuffer *ib, size_t p, int centre, const double dir[3],
                   pvWalkResult *r, pvCrossing *rec, long cap, long *nrec) {
  if (centre && pvContextFaithful(sc))
    pvWalkPixel(sc, (int)(p % (size_t)ib->width), (int)(p / (size_t)ib->width), r, rec, cap, nrec);
  else
    pvWalkModesRay(sc, ib, p, sc->frame.cam->eye, dir, r, rec, cap, nrec);
}

/* Every ray of sc (n x n a pixel, each stratum's item buffer) by
   pvSimdScalarRay against the old walk's, with records (cap CAP and 3)
   and without; fr the lanes' frame (NULL: none given).  Returns the
   crossings compared. */
static long sameRays(const pvContext *sc, const pvSimdFrame *fr, const char *what) {
  const int n = sc->mode.rays > 1 ? pvRaysSide(sc->mode.rays) : 1;
  const pvCamera *cam = sc->frame.cam;
  pvCrossing *ra = calloc(CAP, sizeof *ra), *rb = calloc(CAP, sizeof *rb);
  assert_non_null(ra);
  assert_non_null(rb);
  long crossings = 0, covered = 0;
  for (int s = 0; s < n * n; s++) {
    const pvItemBuffer *ib = n == 1 ? sc->frame.ib : sc->frame.ibs[s];
    for (int y = 0; y < cam->height; y++)
      for (int x = 0; x < cam->width; x++) {
        const size_t p = (size_t)y * ib->width + x;
        double dir[3];
        pvLaneRay(sc, x, y, s, n, dir);
        static const long caps[2] = {CAP, 3};
        for (int c = 0; c < 2; c++) {
          pvWalkResult a, b;
          long na = -1, nb = -2;
          memset(ra, 0, CAP * sizeof *ra);
          memset(rb, 0xff, CAP * sizeof *rb);
          memset(&b, 0xff, sizeof b);
          oldRay(sc, ib, p, n == 1, dir, &a, ra, caps[c], &na);
          pvSimdScalarRay(sc, fr, ib, p, cam->eye, dir, &b, rb, caps[c], &nb);
          if (!sameResult(&a, &b) || na != nb)
            fail_msg(
                "%s: pixel (%d,%d) ray %d cap %ld: not the old walk's ray (walls %ld %ld, tests %ld %ld, "
                "entries %d %d, crossings %ld %ld, red %.17g %.17g, alpha %.17g %.17g)",
                what, x, y, s, caps[c], b.walls, a.walls, b.tests, a.tests, b.entries, a.entries, nb, na,
                b.rgb[0], a.rgb[0], b.alpha, a.alpha);
          for (long q = 0; q < (na < caps[c] ? na : caps[c]); q++)
            if (!sameCrossing(&ra[q], &rb[q]))
              fail_msg(
                  "%s: pixel (%d,%d) ray %d crossing %ld: t %.17g %.17g cell %u %u face %d %d block %d %d "
                  "value %.9g %.9g",
                  what, x, y, s, q, rb[q].t, ra[q].t, rb[q].cell, ra[q].cell, rb[q].face, ra[q].face,
                  rb[q].block, ra[q].block, rb[q].value, ra[q].value);
          /* (nothing written past the cap) */
          for (long q = caps[c]; q < CAP && c == 1; q++)
            if (rb[q].cell != 0xffffffffu) fail_msg("%s: pixel (%d,%d): a crossing past the cap", what, x, y);
          if (c == 0) {
            crossings += na;
            covered += a.covered;
          }
        }
        /* (no records: the same result, *nrec 0) */
        pvWalkResult a, b;
        long nb = -1;
        oldRay(sc, ib, p, n == 1, dir, &a, NULL, 0, NULL);
        pvSimdScalarRay(sc, fr, ib, p, cam->eye, dir, &b, NULL, 0, &nb);
        if (!sameResult(&a, &b) || nb != 0)
          fail_msg("%s: pixel (%d,%d) ray %d, no records: not the old walk's ray", what, x, y, s);
      }
  }
  free(ra);
  free(rb);
  if (!(covered > (long)n * n * cam->width * cam->height / 10))
    fail_msg("%s: only %ld rays covered", what, covered);
  return crossings;
}

static void checkScene(const char *name, int blocks, int isect, int samp, int rays) {
  pvhConfig c;
  pvhScene s;
  char f[64], what[160];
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
  c.rays = rays;
  c.engine = PV_ENGINE_SCALAR;
  assert_int_equal(pvhSceneLoad(&s, &c), PV_OK);
  snprintf(what, sizeof what, "%s blocks %d %s %s rays %d", name, blocks, pvIntersectName(isect),
           pvSamplingName(samp), rays);
  assert_true(pvSimdWalks(&s.sc));
  long crossings = sameRays(&s.sc, NULL, what);
  if (blocks > 1) { /* the frame given, as the engine's own */
    pvSimdFrame *fr = NULL;
    assert_int_equal(pvSimdFrameNew(&s.sc, PV_SIMD_SCALAR, &fr), PV_OK);
    assert_int_equal(sameRays(&s.sc, fr, what), crossings);
    pvSimdFrameNix(fr);
  }
  print_message("%s: every ray the old walk's, %ld crossings\n", what, crossings);
  pvhSceneNix(&s);
}

static void test_synthetic_rays(void **state) {
  (void)state;
  static const char *grids[2] = {"fin", "duct"};
  for (int g = 0; g < 2; g++)
    for (int b = 0; b < 2; b++)
      for (int m = 0; m < 6; m++) checkScene(grids[g], b ? 8 : 1, modes[m][0], modes[m][1], 1);
}

static void test_strata_rays(void **state) {
  (void)state;
  static const char *grids[2] = {"fin", "duct"};
  for (int g = 0; g < 2; g++)
    for (int b = 0; b < 2; b++)
      for (int m = 0; m < 6; m++) checkScene(grids[g], b ? 8 : 1, modes[m][0], modes[m][1], 4);
}

/* The far-origin hard cases, every mode, as hardcaserun.c sets them up. */
static void test_far_origin_rays(void **state) {
  (void)state;
  int done = 0;
  for (int q = 0; q < pvhHardCaseCount(); q++) {
    const pvhHardCase *hc = pvhHardCaseGet(q);
    if (strncmp(hc->name, "far-", 4) != 0) continue;
    pvGrid *g = NULL;
    pvField *f = NULL;
    pvView v, local;
    pvFacePlanes *fp = NULL;
    pvFaceModel *fm = NULL;
    pvItemBuffer *ib = NULL;
    pvCamera cam;
    pvTransfer tf;
    pvPreint pi;
    pvContext sc;
    pvSceneData sd;
    assert_int_equal(pvhHardCaseBuild(q, &g, &f, &v), PV_OK);
    assert_int_equal(pvFacePlanesNew(g, &fp), PV_OK);
    assert_int_equal(pvFaceModelNew(g, PV_FACE_PLANAR_TOL, &fm), PV_OK);
    pvViewToGrid(&v, g, &local);
    assert_int_equal(pvCameraSet(&cam, &local), PV_OK);
    assert_int_equal(pvItemBufferBuild(g, fp, fm, &cam, 1, 0, &ib), PV_OK);
    assert_int_equal(pvhHardCaseTransfer(&tf), PV_OK);
    pvPreintBuild(&pi, &tf);
    pvhHardCaseContext(&sc, &sd, g, f, fp, ib, &cam, &tf, NULL, fm);
    sc.preint = &pi;
    for (int m = 0; m < 6; m++) {
      char what[160];
      sc.mode.intersect = (pvIntersect)modes[m][0];
      sc.mode.sampling = (pvSampling)modes[m][1];
      assert_true(pvSimdWalks(&sc));
      snprintf(what, sizeof what, "hard case %s %s %s", hc->name, pvIntersectName(sc.mode.intersect),
               pvSamplingName(sc.mode.sampling));
      const long crossings = sameRays(&sc, NULL, what);
      print_message("%s (eye %.6g %.6g %.6g): every ray the old walk's, %ld crossings\n", what, v.eye[0],
                    v.eye[1], v.eye[2], crossings);
    }
    pvItemBufferNix(ib);
    pvFaceModelNix(fm);
    pvFacePlanesNix(fp);
    pvFieldNix(f);
    pvGridNix(g);
    done++;
  }
  assert_true(done >= 2);
}

static int setup(void **state) {
  (void)state;
  if (testDirMake("laneray")) return -1;
  writeGrid("fin", 0);
  writeGrid("duct", 1);
  return 0;
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_synthetic_rays),
                                     cmocka_unit_test(test_strata_rays),
                                     cmocka_unit_test(test_far_origin_rays)};
  return cmocka_run_group_tests(tests, setup, teardownDir);
}
