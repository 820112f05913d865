/*
** test_itembuf.c -- the item buffer drawn in parallel (pvItemBufferDraw)
** and kept across frames (frame.c): on 1, 2 and 3 threads every pixel's
** fragment list is bitwise the serial drawing's (pvItemBufferBuild), on the
** blunt fin (the real one when ../shared holds it, else the synthetic
** grid) with the paper's rule, for the pixel centres and a stratum, and on
** the twisted duct with the watertight walk's face model; a frame reuses
** the item buffer of the frame before it when the view is unchanged, says
** so, and gives the image pvRender gives with the serial item buffer; and
** the drawing (narrowed to the pixels near each face's projection, faces
** that look away from every ray of their box culled, each face drawn
** once) is bitwise the reference's (every pixel of every face's box by the
** exact test, pvItemBufferReference) on the blunt fin and the twisted
** duct, by both rules, from grazing, close, wide and near-eye views.
*/
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "scene.h"
#include "pvgeom.h"

/* a and b hold the same fragments, pixel by pixel, in the same order. */
static void sameItemBuffer(const pvItemBuffer *a, const pvItemBuffer *b) {
  const size_t np = (size_t)a->width * a->height;
  assert_int_equal(a->width, b->width);
  assert_int_equal(a->height, b->height);
  assert_int_equal(a->nfrag, b->nfrag);
  assert_int_equal(a->skippedFaces, b->skippedFaces);
  assert_memory_equal(a->start, b->start, (np + 1) * sizeof *a->start);
  for (size_t q = 0; q < a->nfrag; q++) {
    assert_memory_equal(&a->frag[q].t, &b->frag[q].t, sizeof a->frag[q].t);
    assert_int_equal(a->frag[q].cell, b->frag[q].cell);
    assert_int_equal(a->frag[q].face, b->frag[q].face);
    assert_int_equal(a->frag[q].hand, b->frag[q].hand);
  }
}

/* Pixels whose ray enters more than once (re-entry lists). */
static long multiEntries(const pvItemBuffer *ib) {
  long n = 0;
  for (size_t p = 0; p < (size_t)ib->width * ib->height; p++) n += ib->start[p + 1] - ib->start[p] > 1;
  return n;
}

/* Stratum s of n x n of the scene's view: drawn on 1, 2, 3 threads, each
   compared with the serial drawing. */
static void drawnAsSerial(const pvhScene *s, const pvFaceModel *fm, int n, int st) {
  pvItemBuffer *ref, *par;
  assert_int_equal(pvItemBufferBuild(s->grid, s->planes, fm, &s->cam, n, st, &ref), PV_OK);
  assert_true(ref->nfrag > 0);
  for (int t = 1; t <= 3; t++) {
    assert_int_equal(pvItemBufferDraw(s->grid, s->planes, fm, &s->cam, n, st, t, &par), PV_OK);
    sameItemBuffer(ref, par);
    pvItemBufferNix(par);
  }
  pvItemBufferNix(ref);
}

static void loadBluntFin(pvhScene *s, int intersect, int rays) {
  pvhConfig c;
  pvWarnQuiet = 1;
  pvhConfigDefaults(&c);
  assert_int_equal(pvhConfigLoad(&c, "configs/table1.ini"), PV_OK);
  c.view.width = 161; /* not a whole number of bands */
  c.view.height = 153;
  c.intersect = intersect;
  c.rays = rays;
  c.threads = 2;
  if (pvhSceneLoad(s, &c)) fail_msg("scene: %s", pvErrMsg());
}

static void test_bluntfin_paper_rule(void **st) {
  (void)st;
  pvhScene s;
  loadBluntFin(&s, PV_ISECT_PLANE, 1);
  drawnAsSerial(&s, NULL, 1, 0);
  drawnAsSerial(&s, NULL, 2, 3);
  /* the scene's own (drawn on 2 threads at load) is the serial one too */
  pvItemBuffer *ref;
  assert_int_equal(pvItemBufferBuild(s.grid, s.planes, NULL, &s.cam, 1, 0, &ref), PV_OK);
  sameItemBuffer(ref, s.ib);
  if (!s.synthetic) assert_true(multiEntries(ref) > 0); /* the fin's re-entries */
  pvItemBufferNix(ref);
  pvhSceneNix(&s);
}

static void test_bluntfin_watertight(void **st) {
  (void)st;
  pvhScene s;
  loadBluntFin(&s, PV_ISECT_WATERTIGHT, 1);
  assert_non_null(s.sc.data->model);
  drawnAsSerial(&s, s.sc.data->model, 1, 0);
  pvhSceneNix(&s);
}

/* The twisted duct of 14 x 12 x 16 points, watertight, at 97 x 83 on
   `threads` threads, with its face model. */
static void loadTwisted(pvhScene *s, int threads) {
  pvhConfig c;
  pvhConfigDefaults(&c);
  c.model = 1;
  c.dims[0] = 14;
  c.dims[1] = 12;
  c.dims[2] = 16;
  c.view.width = 97;
  c.view.height = 83;
  c.intersect = PV_ISECT_WATERTIGHT;
  c.threads = threads;
  pvWarnQuiet = 1;
  assert_int_equal(pvhSceneLoad(s, &c), PV_OK);
  assert_non_null(s->sc.data->model);
}

static void test_twisted_watertight(void **st) {
  (void)st;
  pvhScene s;
  loadTwisted(&s, 3);
  drawnAsSerial(&s, s.sc.data->model, 1, 0);
  drawnAsSerial(&s, s.sc.data->model, 2, 1);
  pvhSceneNix(&s);
}

/* Frames of one view: the first uses the item buffer drawn for the view,
   the next reuse it (and say so); a new view draws a new one; the image
   is the one pvRender gives with the serial item buffer. */
static void test_frames_cache(void **st) {
  (void)st;
  pvhScene s;
  pvStats a, b;
  loadBluntFin(&s, PV_ISECT_PLANE, 1);
  const int W = s.cam.width, H = s.cam.height;
  const size_t bytes = sizeof(float) * 4 * (size_t)W * H;
  pvImage *ref = NULL, *im = NULL;
  assert_int_equal(pvImageNew(W, H, &im), PV_OK);
  assert_int_equal(pvImageNew(W, H, &ref), PV_OK);
  pvItemBuffer *serial;
  assert_non_null(ref);
  assert_non_null(im);
  assert_int_equal(pvItemBufferBuild(s.grid, s.planes, NULL, &s.cam, 1, 0, &serial), PV_OK);
  {
    pvContext sc = s.sc;
    sc.frame.ib = serial;
    assert_int_equal(pvRender(&sc, 1, ref, &a), PV_OK);
  }
  assert_int_equal(pvhSceneFrame(&s, 2, im, &b), PV_OK);
  assert_int_equal(b.itembufCached, 0);
  assert_memory_equal(ref->rgba, im->rgba, bytes);
  assert_int_equal(a.walls, b.walls);
  const pvItemBuffer *first = s.sc.frame.ib;
  for (int t = 1; t <= 3; t++) {
    memset(im->rgba, 0xff, bytes);
    assert_int_equal(pvhSceneFrame(&s, t, im, &b), PV_OK);
    assert_int_equal(b.itembufCached, 1);
    assert_ptr_equal(s.sc.frame.ib, first);
    assert_memory_equal(ref->rgba, im->rgba, bytes);
  }
  /* emptied: the next frame draws it again, on 3 threads, to the same image */
  pvhSceneFlushItemBuffers(&s);
  memset(im->rgba, 0xff, bytes);
  assert_int_equal(pvhSceneFrame(&s, 3, im, &b), PV_OK);
  assert_int_equal(b.itembufCached, 0);
  sameItemBuffer(serial, s.sc.frame.ib);
  assert_memory_equal(ref->rgba, im->rgba, bytes);
  /* a new view: not the old item buffer */
  pvView v = s.view;
  v.fov *= 0.8;
  assert_int_equal(pvhSceneSetView(&s, &v), PV_OK);
  assert_int_equal(pvhSceneFrame(&s, 2, im, &b), PV_OK);
  assert_int_equal(b.itembufCached, 0);
  assert_int_equal(pvhSceneFrame(&s, 2, im, &b), PV_OK);
  assert_int_equal(b.itembufCached, 1);
  /* and back: the cache holds both views' (two slots), so the first
     view's frame reuses its item buffer, to the first image */
  pvView v1 = s.view;
  v1.fov = v.fov / 0.8;
  assert_int_equal(pvhSceneSetView(&s, &v1), PV_OK);
  memset(im->rgba, 0xff, bytes);
  assert_int_equal(pvhSceneFrame(&s, 2, im, &b), PV_OK);
  assert_int_equal(b.itembufCached, 1);
  assert_memory_equal(ref->rgba, im->rgba, bytes);
  pvItemBufferNix(serial);
  pvImageNix(ref);
  pvImageNix(im);
  pvhSceneNix(&s);
}

/* Several rays per pixel: the strata's item buffers are kept too. */
static void test_frames_cache_strata(void **st) {
  (void)st;
  pvhConfig c;
  pvhScene s;
  pvStats a, b;
  pvhConfigDefaults(&c);
  c.dims[0] = 20;
  c.dims[1] = 16;
  c.dims[2] = 12;
  c.view.width = 48;
  c.view.height = 40;
  c.rays = 4;
  c.sampling = PV_SAMPLE_TRILINEAR;
  c.intersect = PV_ISECT_WATERTIGHT;
  pvWarnQuiet = 1;
  assert_int_equal(pvhSceneLoad(&s, &c), PV_OK);
  pvImage *ref = NULL, *im = NULL;
  assert_int_equal(pvImageNew(48, 40, &im), PV_OK);
  assert_int_equal(pvImageNew(48, 40, &ref), PV_OK);
  assert_int_equal(pvRender(&s.sc, 1, ref, &a), PV_OK); /* with the load's item buffers */
  assert_int_equal(pvhSceneFrame(&s, 2, im, &b), PV_OK);
  assert_int_equal(b.itembufCached, 0);
  assert_memory_equal(ref->rgba, im->rgba, sizeof(float) * 4 * 48 * 40);
  assert_int_equal(pvhSceneFrame(&s, 3, im, &b), PV_OK);
  assert_int_equal(b.itembufCached, 1);
  assert_memory_equal(ref->rgba, im->rgba, sizeof(float) * 4 * 48 * 40);
  pvhSceneFlushItemBuffers(&s);
  assert_int_equal(pvhSceneFrame(&s, 2, im, &b), PV_OK);
  assert_int_equal(b.itembufCached, 0);
  assert_memory_equal(ref->rgba, im->rgba, sizeof(float) * 4 * 48 * 40);
  assert_int_equal(a.walls, b.walls);
  pvImageNix(ref);
  pvImageNix(im);
  pvhSceneNix(&s);
}

/* The item buffer of camera cam, stratum st of n x n, as the reference
   draws it (every pixel of every face's box by the exact test, no face
   culled: pvItemBufferReference) and as the drawing does (narrowed,
   culled, once per face: pvItemBufferBuild, pvItemBufferDraw on 1 and 2
   threads): bitwise the same.  Returns the reference's fragments. */
static size_t asReference(const pvhScene *s, const pvFaceModel *fm, const pvCamera *cam, int n, int st) {
  pvItemBuffer *ref, *ib;
  assert_int_equal(pvItemBufferReference(s->grid, s->planes, fm, cam, n, st, &ref), PV_OK);
  assert_int_equal(pvItemBufferBuild(s->grid, s->planes, fm, cam, n, st, &ib), PV_OK);
  sameItemBuffer(ref, ib);
  pvItemBufferNix(ib);
  for (int t = 1; t <= 2; t++) {
    assert_int_equal(pvItemBufferDraw(s->grid, s->planes, fm, cam, n, st, t, &ib), PV_OK);
    sameItemBuffer(ref, ib);
    pvItemBufferNix(ib);
  }
  const size_t nf = ref->nfrag;
  pvItemBufferNix(ref);
  return nf;
}

/* Views of grid g that stress the narrowing and the facing cull, each
   drawn by both rules (the paper's and the watertight model's) and
   compared with the reference: the scene's own view and a stratum of
   it; grazing views, the eye in the plane of each side of the grid's box
   looking along it (faces edge-on to the rays, their triangles too thin
   to orient); the eye just outside the grid looking in with a
   wide field (faces behind and beside the eye); a close corner view at 150 degrees. */
static void viewsAsReference(const pvhScene *s, int W, int H) {
  const pvGrid *g = s->grid;
  const pvFaceModel *fm = s->sc.data->model;
  double c[3], d = 0;
  for (int a = 0; a < 3; a++) {
    c[a] = 0.5 * (g->bmin[a] + g->bmax[a]);
    d += (g->bmax[a] - g->bmin[a]) * (g->bmax[a] - g->bmin[a]);
  }
  d = sqrt(d);
  pvView v[8];
  int nv = 0;
  v[nv] = s->view;
  v[nv].width = W;
  v[nv++].height = H;
  for (int a = 0; a < 3; a++) {
    /* in the plane of the low side of axis a, looking along axis a+1 */
    const int b = (a + 1) % 3;
    pvView *w = &v[nv++];
    memset(w, 0, sizeof *w);
    for (int q = 0; q < 3; q++) w->eye[q] = w->center[q] = c[q];
    w->eye[a] = w->center[a] = g->bmin[a];
    w->eye[b] = c[b] - 2 * d;
    w->up[a] = 1;
    w->fov = 40;
    w->width = W;
    w->height = H;
  }
  {
    pvView *w = &v[nv++];
    memset(w, 0, sizeof *w);
    /* a hair outside the k = 0 side, at its middle, looking in across
       the grid: the faces round the eye partly behind it */
    const size_t ij = (size_t)g->nj / 2 * g->ni + g->ni / 2, p0 = ij, p1 = ij + (size_t)g->ni * g->nj,
                 p2 = ij + (size_t)(g->nk - 1) * g->ni * g->nj;
    for (int q = 0; q < 3; q++) {
      w->eye[q] = g->xyz[3 * p0 + q] + 0.05 * (g->xyz[3 * p0 + q] - g->xyz[3 * p1 + q]);
      w->center[q] = g->xyz[3 * p2 + q];
    }
    int up = 0;
    for (int q = 1; q < 3; q++)
      if (fabs(w->center[q] - w->eye[q]) < fabs(w->center[up] - w->eye[up])) up = q;
    w->up[up] = 1;
    w->fov = 120;
    w->width = W;
    w->height = H;
  }
  {
    pvView *w = &v[nv++];
    memset(w, 0, sizeof *w);
    for (int q = 0; q < 3; q++) {
      w->eye[q] = g->bmin[q] - 0.02 * d;
      w->center[q] = c[q];
    }
    w->up[2] = 1;
    w->fov = 150;
    w->width = W;
    w->height = H;
  }
  for (int q = 0; q < nv; q++) {
    pvCamera cam;
    assert_int_equal(pvCameraSet(&cam, &v[q]), PV_OK);
    size_t paper = asReference(s, NULL, &cam, 1, 0);
    size_t wt = asReference(s, fm, &cam, 1, 0);
    /* every view sees the grid */
    assert_true(wt > 0);
    if (q == 0) {
      assert_true(paper > 0);
      asReference(s, NULL, &cam, 2, 3);
      asReference(s, fm, &cam, 2, 1);
    }
  }
}

static void test_bluntfin_as_reference(void **st) {
  (void)st;
  pvhScene s;
  loadBluntFin(&s, PV_ISECT_WATERTIGHT, 1);
  assert_non_null(s.sc.data->model);
  viewsAsReference(&s, 129, 101);
  pvhSceneNix(&s);
}

static void test_twisted_as_reference(void **st) {
  (void)st;
  pvhScene s;
  loadTwisted(&s, 2);
  viewsAsReference(&s, 97, 83);
  pvhSceneNix(&s);
}

static void test_draw_refuses(void **st) {
  (void)st;
  pvhScene s;
  pvItemBuffer *ib = NULL;
  loadBluntFin(&s, PV_ISECT_PLANE, 1);
  assert_int_equal(pvItemBufferDraw(s.grid, s.planes, NULL, &s.cam, 1, 0, 0, &ib), PV_EUSAGE);
  assert_int_equal(pvItemBufferDraw(s.grid, s.planes, NULL, &s.cam, 2, 4, 2, &ib), PV_EINTERNAL);
  assert_null(ib);
  pvhSceneNix(&s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_bluntfin_paper_rule),   cmocka_unit_test(test_bluntfin_watertight),
      cmocka_unit_test(test_twisted_watertight),    cmocka_unit_test(test_frames_cache),
      cmocka_unit_test(test_frames_cache_strata),   cmocka_unit_test(test_draw_refuses),
      cmocka_unit_test(test_bluntfin_as_reference), cmocka_unit_test(test_twisted_as_reference),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
