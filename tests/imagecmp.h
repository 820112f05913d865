/*
** imagecmp.h -- the tests' image comparisons: two images' bits, their
** largest channel difference, and a scene's image the same bits at every
** thread count and without a frame (pvRender against pvRenderScanline).
** Header-only, for the cmocka tests.
*/
#ifndef IMAGECMP_H
#define IMAGECMP_H

#include <math.h>
#include <string.h>

#include "pvolvis.h"

/* 1 if a and b (of one size) hold the same bits. */
static inline int sameBits(const pvImage *a, const pvImage *b) {
  return !memcmp(a->rgba, b->rgba, sizeof(float) * 4 * (size_t)a->width * a->height);
}

/* The largest channel difference of a and b (of one size), and the pixels
   with one beyond tol (or not a number) in *apart. */
static inline double maxDiff(const pvImage *a, const pvImage *b, double tol, long *apart) {
  double d = 0;
  *apart = 0;
  for (size_t p = 0; p < (size_t)a->width * a->height; p++) {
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

/* *a and *b new images of sc's size; sc by engine at 1 thread into *a
   (*sa), its lane slots counted and busy, then at 2 and 3 threads into *b
   (*sb the last), each the same bits and walls as *a and, with covered,
   the same pixels covered. */
static inline void threadsAlike(pvContext *sc, int engine, int covered, pvImage **a, pvImage **b, pvStats *sa,
                                pvStats *sb) {
  const int W = sc->frame.cam->width, H = sc->frame.cam->height;
  *a = *b = NULL;
  assert_int_equal(pvImageNew(W, H, b), PV_OK);
  assert_int_equal(pvImageNew(W, H, a), PV_OK);
  assert_non_null(*a);
  assert_non_null(*b);
  sc->mode.engine = engine;
  assert_int_equal(pvRender(sc, 1, *a, sa), PV_OK);
  assert_true(sa->laneSlots > 0 && sa->laneBusy > 0 && sa->laneBusy <= sa->laneSlots);
  for (int t = 2; t <= 3; t++) {
    memset((*b)->rgba, 0xff, sizeof(float) * 4 * W * H);
    assert_int_equal(pvRender(sc, t, *b, sb), PV_OK);
    assert_memory_equal((*a)->rgba, (*b)->rgba, sizeof(float) * 4 * W * H);
    assert_int_equal(sa->walls, sb->walls);
    if (covered) assert_int_equal(sa->pixelsCovered, sb->pixelsCovered);
  }
}

/* sc's scanlines by pvRenderScanline (no frame) into b: a's bits, and
   sa's walls. */
static inline void scanlinesAlike(const pvContext *sc, const pvImage *a, pvImage *b, const pvStats *sa) {
  const int W = sc->frame.cam->width, H = sc->frame.cam->height;
  pvStats sl;
  memset(&sl, 0, sizeof sl);
  for (int y = 0; y < H; y++) pvRenderScanline(sc, y, b->rgba + (size_t)4 * W * y, &sl);
  assert_memory_equal(a->rgba, b->rgba, sizeof(float) * 4 * W * H);
  assert_int_equal(sl.walls, sa->walls);
}

#endif
