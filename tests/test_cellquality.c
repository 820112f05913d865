/*
** test_cellquality.c -- the grid check (renderer/geom/cellquality.c) and the
** rays through bad cells: every valid grid of the suite and of configs/
** reports no bad cell; the folded box reports the cells whose corner
** Jacobian is at or below 0, counted here independently; a collapsed layer
** its cells of no volume; the counts the same for every thread count;
** every engine counts the same rays through bad cells and counts them as
** lost; validate's split at bad cells adds up.  Details: docs/GUIDE.md,
** "Bad cells".
*/
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "cli.h"
#include "mproc.h"
#include "pvgeom.h"
#include "pvolvis.h"
#include "pvref.h"

/* The test's own count of folded cells: a cell is folded where, at one of
   its corners whose three edges (along +i, +j, +k) all have length, the
   determinant of those edges has the sign opposite to most cells' (or is
   0).  Written from the definition, apart from cellquality.c. */
static long foldedByCorners(const pvGrid *g) {
  long pos = 0, neg = 0, folded[2] = {0, 0};
  for (int k = 0; k < g->nk - 1; k++)
    for (int j = 0; j < g->nj - 1; j++)
      for (int i = 0; i < g->ni - 1; i++) {
        double lo = HUGE_VAL, hi = -HUGE_VAL, sum = 0;
        for (int c = 0; c < 8; c++) {
          const int ci = i + (c & 1), cj = j + ((c >> 1) & 1), ck = k + (c >> 2);
          const int nb[3][3] = {{c & 1 ? ci - 1 : ci + 1, cj, ck},
                                {ci, (c >> 1) & 1 ? cj - 1 : cj + 1, ck},
                                {ci, cj, c >> 2 ? ck - 1 : ck + 1}};
          const float *p = g->xyz + 3 * PV_PIDX(g, ci, cj, ck);
          double e[3][3];
          int ok = 1;
          for (int d = 0; d < 3; d++) {
            const float *q = g->xyz + 3 * PV_PIDX(g, nb[d][0], nb[d][1], nb[d][2]);
            const double s = ((c >> d) & 1) ? -1 : 1; /* along +d */
            double l = 0;
            for (int a = 0; a < 3; a++) {
              e[d][a] = s * ((double)q[a] - p[a]);
              l += e[d][a] * e[d][a];
            }
            if (l == 0) ok = 0;
          }
          if (!ok) continue;
          const double J = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                           e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                           e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
          if (J < lo) lo = J;
          if (J > hi) hi = J;
          sum += J;
        }
        if (sum > 0) pos++;
        if (sum < 0) neg++;
        if (lo <= 0) folded[0]++;
        if (hi >= 0) folded[1]++;
      }
  return neg > pos ? folded[1] : folded[0];
}

/* Faces the check's pass made triangles, over every grid checkGrid saw. */
static size_t modelTriangles;
/* Faces warped past PV_CQ_WARP over the same grids: the model's pass
   tests a face's warp only where its planarity test does not clear it,
   and its counts are the check's alone (checkModel). */
static long modelWarped;

/* The check with the face model in its pass (pvCellQualityCheckModel, what
   a watertight scene of one block runs): the same counts as the check
   alone, and the model pvFaceModelNewHand's and pvFaceModelNew's byte for
   byte (its own pass over the cells, its hand the check's). */
static void checkModel(const pvGrid *g, const uint8_t *blank, const pvCellQuality *q) {
  pvCellQuality qm;
  pvFaceModel *fm = NULL, *ref = NULL, *voted = NULL;
  assert_int_equal(pvCellQualityCheckModel(g, blank, 0, PV_FACE_PLANAR_TOL, &qm, &fm), PV_OK);
  assert_non_null(fm);
  qm.check_s = q->check_s;
  assert_memory_equal(&qm, q, sizeof qm);
  assert_int_equal(pvFaceModelNewHand(g, PV_FACE_PLANAR_TOL, q->hand, &ref), PV_OK);
  assert_int_equal(pvFaceModelNew(g, PV_FACE_PLANAR_TOL, &voted), PV_OK);
  assert_int_equal(fm->hand, ref->hand);
  assert_int_equal(fm->hand, voted->hand);
  assert_true(fm->tol == ref->tol);
  for (int f = 0; f < 3; f++) {
    assert_int_equal(fm->count[f], ref->count[f]);
    assert_int_equal(fm->triangles[f], ref->triangles[f]);
    assert_int_equal(fm->triangles[f], voted->triangles[f]);
    assert_memory_equal(fm->tri[f], ref->tri[f], ref->count[f] ? ref->count[f] : 1);
    assert_memory_equal(fm->tri[f], voted->tri[f], ref->count[f] ? ref->count[f] : 1);
    modelTriangles += fm->triangles[f];
  }
  modelWarped += qm.warped;
  assert_int_equal(fm->votes[0], 0);
  assert_int_equal(fm->votes[1], 0);
  pvFaceModelNix(fm);
  pvFaceModelNix(ref);
  pvFaceModelNix(voted);
}

static void checkGrid(const pvGrid *g, pvCellQuality *q) {
  uint8_t *blank = NULL;
  assert_int_equal(pvCellBlankNew(g, &blank), PV_OK);
  assert_true(!blank == !g->iblank);
  assert_int_equal(pvCellQualityCheck(g, blank, 0, q, NULL), PV_OK);
  checkModel(g, blank, q);
  /* the set-up's counts (four cells in lanes) are the metrics' classes
     (one cell at a time) */
  pvCellMetric *m = malloc((pvGridCells(g) ? pvGridCells(g) : 1) * sizeof *m);
  pvCellQuality q2;
  assert_non_null(m);
  assert_int_equal(pvCellQualityCheck(g, blank, 0, &q2, m), PV_OK);
  long n[4] = {0, 0, 0, 0};
  for (size_t c = 0; c < pvGridCells(g); c++) {
    if (m[c].flags & PV_CQ_BLANKED) continue;
    n[0] += (m[c].flags & PV_CQ_FOLDED) != 0;
    n[1] += (m[c].flags & PV_CQ_DEGENERATE) != 0;
    n[2] += (m[c].flags & PV_CQ_COLLAPSED) != 0;
    n[3] += (m[c].flags & PV_CQ_STRETCHED) != 0;
  }
  assert_int_equal(n[0], q->folded);
  assert_int_equal(n[1], q->degenerate);
  assert_int_equal(n[2], q->collapsed);
  assert_int_equal(n[3], q->stretched);
  free(m);
  free(blank);
  /* its handedness is pvGridHand's (the face model takes it from here) */
  assert_int_equal(q->hand, pvGridHand(g));
}

/* The folded box reports the cells its corners fold, counted here; the
   same twist below the fold reports none; a sharper fold, more. */
static void test_folded_box(void **st) {
  (void)st;
  const double folds[3] = {1.5, 3.0, 4.0};
  long got[3];
  for (int f = 0; f < 3; f++) {
    pvGrid *g;
    pvSolution *s;
    pvCellQuality q;
    assert_int_equal(pvSynthFolded(12, 12, 12, folds[f], &g, &s), PV_OK);
    checkGrid(g, &q);
    const long want = foldedByCorners(g);
    print_message(
        "fold %.1f: check %ld bad (%ld folded, %ld degenerate), counted here %ld, first (%d,%d,%d)\n",
        folds[f], q.bad, q.folded, q.degenerate, want, q.first[1], q.first[2], q.first[3]);
    assert_int_equal(q.cells, 11 * 11 * 11);
    assert_int_equal(q.folded, want);
    assert_int_equal(q.bad, want);
    assert_int_equal(q.degenerate, 0);
    got[f] = q.bad;
    if (q.bad) {
      /* the first bad cell is one: its metrics say so */
      pvCellMetric *m = malloc(pvGridCells(g) * sizeof *m);
      pvCellQuality q2;
      assert_non_null(m);
      assert_int_equal(pvCellQualityCheck(g, NULL, 0, &q2, m), PV_OK);
      assert_int_equal(q2.bad, q.bad);
      const pvCellMetric *c = &m[PV_CIDX(g, q.first[1], q.first[2], q.first[3])];
      assert_true(c->flags & PV_CQ_FOLDED);
      assert_true(c->sj <= 0);
      long flagged = 0;
      for (size_t x = 0; x < pvGridCells(g); x++) flagged += (m[x].flags & PV_CQ_BAD) != 0;
      assert_int_equal(flagged, q.bad);
      free(m);
    }
    pvGridNix(g);
    pvSolutionNix(s);
  }
  assert_int_equal(got[0], 0);
  assert_true(got[1] > 0);
  assert_true(got[2] > got[1]);
}

/* A collapsed layer: its cells have no volume (degenerate), none folded. */
static void test_collapsed_layer(void **st) {
  (void)st;
  const double h[3] = {1, 1, 0.5};
  pvGrid *g = pvSynthCartesian(10, 8, 16, NULL, h, NULL);
  pvCellQuality q;
  assert_non_null(g);
  checkGrid(g, &q);
  assert_int_equal(q.bad, 0);
  for (int j = 0; j < 8; j++)
    for (int i = 0; i < 10; i++)
      memcpy(g->xyz + 3 * PV_PIDX(g, i, j, 4), g->xyz + 3 * PV_PIDX(g, i, j, 3), 3 * sizeof(float));
  checkGrid(g, &q);
  assert_int_equal(q.degenerate, 9 * 7);
  assert_int_equal(q.bad, 9 * 7);
  assert_int_equal(q.folded, 0);
  assert_int_equal(q.first[3], 3);
  /* blanking the layer leaves nothing bad */
  pvGrid *gb = NULL;
  assert_int_equal(pvGridNew(10, 8, 16, 1, &gb), PV_OK);
  assert_non_null(gb);
  memcpy(gb->xyz, g->xyz, 3 * pvGridPoints(g) * sizeof(float));
  for (size_t p = 0; p < pvGridPoints(gb); p++) gb->iblank[p] = 1;
  for (int j = 0; j < 8; j++)
    for (int i = 0; i < 10; i++) gb->iblank[PV_PIDX(gb, i, j, 3)] = gb->iblank[PV_PIDX(gb, i, j, 4)] = 0;
  checkGrid(gb, &q);
  assert_int_equal(q.bad, 0);
  assert_true(q.blanked >= 9 * 7);
  pvGridNix(gb);
  pvGridNix(g);
}

/* Every valid grid of the suite: the synthetic ones and every hard case
   but those built with bad cells (named) or bad coordinates. */
static void test_valid_grids(void **st) {
  (void)st;
  static const int dims[3][3] = {{40, 32, 32}, {20, 16, 16}, {17, 13, 16}};
  for (int d = 0; d < 3; d++)
    for (int model = 0; model < 3; model++) {
      pvGrid *g;
      pvSolution *s;
      pvCellQuality q;
      int (*mk)(int, int, int, pvGrid **, pvSolution **) = model == 0   ? pvSynthBluntFin
                                                           : model == 1 ? pvSynthTwisted
                                                                        : pvSynthSpiral;
      assert_int_equal(mk(dims[d][0], dims[d][1], dims[d][2], &g, &s), PV_OK);
      checkGrid(g, &q);
      print_message("synthetic model %d %dx%dx%d: %ld cells, %ld bad, %ld with a collapsed edge\n", model,
                    dims[d][0], dims[d][1], dims[d][2], q.cells, q.bad, q.collapsed);
      assert_int_equal(q.bad, 0);
      if (model == 0) assert_true(q.collapsed > 0); /* its collapsed line: wedges, not bad */
      pvGridNix(g);
      pvSolutionNix(s);
    }
  for (int c = 0; c < pvhHardCaseCount(); c++) {
    const pvhHardCase *hc = pvhHardCaseGet(c);
    pvGrid *g;
    pvField *f;
    pvView v;
    pvCellQuality q;
    assert_int_equal(pvhHardCaseBuild(c, &g, &f, &v), PV_OK);
    checkGrid(g, &q);
    print_message("hard case %-17s %ld bad (expected %ld)\n", hc->name, q.bad, hc->expectBad);
    if (hc->expectBad >= 0) assert_int_equal(q.bad, hc->expectBad);
    if (!strcmp(hc->name, "nan-coords")) assert_true(q.degenerate > 0);
    pvGridNix(g);
    pvFieldNix(f);
  }
  /* boxes whose points are moved by up to 0.1, 0.3 and 0.45 of a cell, at
     the origin and 3000 cells from it: faces warped past PV_CQ_WARP, and
     the model pass (which tests a face's warp only where its planarity
     test does not clear it) counts them as the check alone does */
  for (int shift = 0; shift < 2; shift++)
    for (int a = 0; a < 3; a++) {
      const double h[3] = {1, 1, 1}, amp[3] = {0.1, 0.3, 0.45};
      pvGrid *g = pvSynthCartesian(14, 9, 11, NULL, h, NULL);
      pvCellQuality q;
      assert_non_null(g);
      unsigned seed = 99u + (unsigned)a;
      for (size_t p = 0; p < 3 * pvGridPoints(g); p++) {
        seed = seed * 1103515245u + 12345u;
        g->xyz[p] +=
            (float)(amp[a] * (((seed >> 8) % 2001) / 1000.0 - 1.0)) + (shift && p % 3 == 0 ? 3000.0f : 0.0f);
      }
      checkGrid(g, &q);
      print_message("jittered box %.2f%s: %ld of %ld faces warped, %ld bad\n", amp[a], shift ? " far" : "",
                    q.warped, q.faces, q.bad);
      pvGridNix(g);
    }
  /* the twisted and spiral grids' faces are not all planar: the models
     compared above have triangles */
  print_message("faces made triangles in the check's pass: %zu; warped faces: %ld\n", modelTriangles,
                modelWarped);
  assert_true(modelTriangles > 0);
  assert_true(modelWarped > 0);
}

/* Every config of configs/ (the real blunt fin where it is found, else its
   synthetic fallback): no bad cell. */
static void test_configs(void **st) {
  (void)st;
  static const char *const cfg[] = {"configs/table1.ini",    "configs/table2.ini",
                                    "configs/table3.ini",    "configs/tiny.ini",
                                    "configs/twisted.ini",   "configs/accuracy_synthetic.ini",
                                    "configs/mpi_table1.ini"};
  if (access("configs/table1.ini", R_OK) != 0) { skip(); /* not run from the repository's root */ }
  for (size_t q = 0; q < sizeof cfg / sizeof cfg[0]; q++) {
    pvhConfig c;
    pvhScene s;
    pvhConfigDefaults(&c);
    const int rl = pvhConfigLoad(&c, cfg[q]);
    if (rl) print_message("%s: %s\n", cfg[q], pvErrMsg());
    assert_int_equal(rl, PV_OK);
    c.view.width = c.view.height = 32;
    c.threads = 2;
    const int rs = pvhSceneLoad(&s, &c);
    if (rs) print_message("%s: %s\n", cfg[q], pvErrMsg());
    assert_int_equal(rs, PV_OK);
    print_message("%s (%s): %ld cells, %ld bad\n", cfg[q], s.source, s.cq.cells, s.cq.bad);
    assert_true(s.cq.cells > 0);
    assert_int_equal(s.cq.bad, 0);
    assert_null(s.sc.data->bad);
    if (c.intersect == PV_ISECT_WATERTIGHT) {
      /* the model the walk reads came from the check's pass: a separate
         pass's, byte for byte */
      pvFaceModel *ref = NULL;
      assert_non_null(s.sc.data->model);
      assert_int_equal(pvFaceModelNewHand(s.grid, PV_FACE_PLANAR_TOL, s.cq.hand, &ref), PV_OK);
      assert_int_equal(s.sc.data->model->hand, ref->hand);
      for (int f = 0; f < 3; f++) {
        assert_int_equal(s.sc.data->model->triangles[f], ref->triangles[f]);
        assert_memory_equal(s.sc.data->model->tri[f], ref->tri[f], ref->count[f] ? ref->count[f] : 1);
      }
      pvFaceModelNix(ref);
    }
    pvhSceneNix(&s);
  }
  /* the real blunt fin itself, where it is */
  const char *xyz = "/work/shared/data/bluntfin/bluntfinxyz.bin";
  if (access(xyz, R_OK) == 0) {
    pvGrid *g;
    pvCellQuality q;
    assert_int_equal(pvPlot3dReadGrid(xyz, 0, &g, NULL), PV_OK);
    checkGrid(g, &q);
    print_message("%s: %ld cells, %ld bad, %ld with a collapsed edge\n", xyz, q.cells, q.bad, q.collapsed);
    assert_int_equal(q.bad, 0);
    pvGridNix(g);
  }
}

/* The counts are the same on 1, 2 and 3 threads. */
static void test_threads(void **st) {
  (void)st;
  pvGrid *g;
  pvSolution *s;
  pvCellQuality q[3];
  assert_int_equal(pvSynthFolded(30, 24, 20, 3.5, &g, &s), PV_OK);
  for (int t = 0; t < 3; t++) {
    assert_int_equal(m_set_procs(t + 1), 0);
    checkGrid(g, &q[t]);
  }
  (void)m_set_procs(1);
  assert_true(q[0].bad > 0);
  for (int t = 1; t < 3; t++) {
    assert_int_equal(q[t].bad, q[0].bad);
    assert_int_equal(q[t].folded, q[0].folded);
    assert_int_equal(q[t].warped, q[0].warped);
    assert_int_equal(q[t].faces, q[0].faces);
    assert_memory_equal(q[t].first, q[0].first, sizeof q[0].first);
  }
  pvGridNix(g);
  pvSolutionNix(s);
}

/* A scene of the folded box (fold 0: the plain box) as pvhSceneLoad wires
   it, from files written to dir. */
static void loadFolded(pvhScene *s, double fold, const char *dir, int intersect, int engine) {
  pvGrid *g;
  pvSolution *sol;
  pvhConfig c;
  char xyz[256], q[256];
  snprintf(xyz, sizeof xyz, "%s/fold.xyz", dir);
  snprintf(q, sizeof q, "%s/fold.q", dir);
  assert_int_equal(pvSynthFolded(12, 12, 12, fold, &g, &sol), PV_OK);
  assert_int_equal(pvPlot3dWriteGrid(xyz, g, NULL), PV_OK);
  assert_int_equal(pvPlot3dWriteSolution(q, sol, NULL), PV_OK);
  pvGridNix(g);
  pvSolutionNix(sol);
  pvhConfigDefaults(&c);
  snprintf(c.xyz, sizeof c.xyz, "%s", xyz);
  snprintf(c.q, sizeof c.q, "%s", q);
  c.view.width = c.view.height = 96;
  c.threads = 1;
  c.intersect = intersect;
  c.sampling = intersect == PV_ISECT_PLANE ? PV_SAMPLE_FACE : PV_SAMPLE_PREINT;
  c.engine = engine;
  assert_int_equal(pvhSceneLoad(s, &c), PV_OK);
}

/* Every engine, mode and thread count counts the same rays through bad
   cells, and counts them as lost; the plain box counts none. */
static void test_engines(void **st) {
  (void)st;
  char dir[] = "/tmp/pv_test_cq_XXXXXX";
  assert_non_null(mkdtemp(dir));
  long through = -1;
  for (int mode = 0; mode < 2; mode++)
    for (int e = 0; e < 3; e++) {
      pvhScene s;
      loadFolded(&s, 3.0, dir, mode ? PV_ISECT_WATERTIGHT : PV_ISECT_PLANE, e);
      assert_non_null(s.sc.data->bad);
      char why[256];
      if (!pvEngineOpsOf(e)->walks(&s.sc, why, sizeof why)) {
        /* an engine the table refuses for this mode (engine.c): its refusal
           is the render's, tested there; the engines that walk it count */
        print_message("mode %d engine %s: refused (%s)\n", mode, pvEngineName(e), why);
        pvImage *im = NULL;
        assert_int_equal(pvImageNew(s.cam.width, s.cam.height, &im), PV_OK);
        pvStats stt;
        assert_non_null(im);
        assert_int_equal(pvhSceneFrame(&s, 1, im, &stt), PV_ECONFIG);
        pvImageNix(im);
        pvhSceneNix(&s);
        continue;
      }
      for (int t = 1; t <= 3; t += 2) {
        pvImage *im = NULL;
        assert_int_equal(pvImageNew(s.cam.width, s.cam.height, &im), PV_OK);
        pvStats stt;
        assert_non_null(im);
        assert_int_equal(pvhSceneFrame(&s, t, im, &stt), PV_OK);
        print_message(
            "mode %d engine %s threads %d: covered %ld, through bad cells %ld, lost %ld (walk %ld)\n", mode,
            pvEngineName(e), t, stt.pixelsCovered, stt.raysThroughBadCells, stt.lostRays, stt.walkLostRays);
        if (through < 0) through = stt.raysThroughBadCells;
        assert_int_equal(stt.raysThroughBadCells, through);
        assert_true(stt.lostRays >= stt.raysThroughBadCells);
        assert_true(stt.lostRays >= stt.walkLostRays);
        assert_true(stt.lostRays <= stt.raysThroughBadCells + stt.walkLostRays);
        pvImageNix(im);
      }
      if (mode && e == PV_ENGINE_SCALAR) {
        /* the default mode's recording render (segments.c, pvolvis serve's
           transfer-function edits): the same rays */
        pvImage *im = NULL;
        assert_int_equal(pvImageNew(s.cam.width, s.cam.height, &im), PV_OK);
        pvStats stt;
        pvSegments *sg = NULL;
        assert_non_null(im);
        assert_int_equal(pvSegmentsRender(&s.sc, 2, (size_t)1 << 30, im, &stt, &sg), PV_OK);
        print_message("recorded segments: through bad cells %ld, lost %ld\n", stt.raysThroughBadCells,
                      stt.lostRays);
        assert_int_equal(stt.raysThroughBadCells, through);
        assert_true(stt.lostRays >= stt.raysThroughBadCells);
        pvSegmentsNix(sg);
        pvImageNix(im);
      }
      pvhSceneNix(&s);
    }
  assert_true(through > 0);
  {
    pvhScene s;
    pvImage *im;
    pvStats stt;
    loadFolded(&s, 0.0, dir, PV_ISECT_WATERTIGHT, PV_ENGINE_SCALAR);
    assert_null(s.sc.data->bad);
    assert_int_equal(pvImageNew(s.cam.width, s.cam.height, &im), PV_OK);
    assert_int_equal(pvhSceneFrame(&s, 1, im, &stt), PV_OK);
    assert_int_equal(stt.raysThroughBadCells, 0);
    assert_int_equal(stt.lostRays, 0);
    pvImageNix(im);
    pvhSceneNix(&s);
  }
  char path[300];
  snprintf(path, sizeof path, "%s/fold.xyz", dir);
  unlink(path);
  snprintf(path, sizeof path, "%s/fold.q", dir);
  unlink(path);
  rmdir(dir);
}

/* validate's split at bad cells: the two parts add up to the covered
   rays, the mismatches to all, and the rays that avoid the bad cells (and
   their halo) agree with Embree. */
static void test_validate_split(void **st) {
  (void)st;
  char dir[] = "/tmp/pv_test_cqv_XXXXXX";
  assert_non_null(mkdtemp(dir));
  pvhScene s;
  pvrFaceBVH *ref;
  pvrReport rep;
  loadFolded(&s, 3.0, dir, PV_ISECT_WATERTIGHT, PV_ENGINE_SCALAR);
  assert_int_equal(pvrFaceBVHNew(s.grid, PVR_DIAG_AC, &ref), PV_OK);
  assert_int_equal(pvrValidate(&s.sc, ref, 2, &rep, NULL, NULL, NULL), PV_OK);
  print_message(
      "validate: covered %ld, agreement %.6f; through bad cells %ld (%ld mismatching), avoiding %ld "
      "(%ld mismatching, %ld lost), agreement there %.6f\n",
      rep.rays_covered, rep.agreement, rep.rays_bad, rep.mismatch_bad, rep.rays_good, rep.mismatch_good,
      rep.lost_good, rep.agreement_good);
  assert_int_equal(rep.bad_cells, s.cq.bad);
  assert_int_equal(rep.rays_bad + rep.rays_good, rep.rays_covered);
  assert_int_equal(rep.mismatch_bad + rep.mismatch_good,
                   rep.rays_covered - rep.rays_matching - rep.rays_tied);
  assert_true(rep.rays_bad > 0 && rep.rays_good > 0);
  assert_true(rep.agreement < PVR_AGREEMENT);       /* the whole image does not validate ... */
  assert_true(rep.agreement_good >= PVR_AGREEMENT); /* ... the rays avoiding bad cells do */
  assert_int_equal(rep.lost_good, 0);
  assert_true(pvrReportPasses(&rep));
  pvrFaceBVHNix(ref);
  pvhSceneNix(&s);
  char path[300];
  snprintf(path, sizeof path, "%s/fold.xyz", dir);
  unlink(path);
  snprintf(path, sizeof path, "%s/fold.q", dir);
  unlink(path);
  rmdir(dir);
}

int main(void) {
  pvWarnQuiet = 1;
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_folded_box),     cmocka_unit_test(test_collapsed_layer),
      cmocka_unit_test(test_valid_grids),    cmocka_unit_test(test_configs),
      cmocka_unit_test(test_threads),        cmocka_unit_test(test_engines),
      cmocka_unit_test(test_validate_split),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
