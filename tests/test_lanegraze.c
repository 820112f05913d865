/*
** test_lanegraze.c -- the class of grazing rays on boundary faces against
** the lane walks' fast path (lanewt.h's planar exit, which takes an exit
** beyond the entry t by any amount, where the scalar watertight exit,
** walkmodes.c's wtExit, hands an exit within 2^-40 of the entry through
** a boundary face to its along-the-edge rule, wtAlongEdge).  Small boxes,
** planar (plain, sheared, mirrored, both) where the fast path runs,
** twisted where it does not, and with a collapsed layer (planar cells of no
** thickness), with rays along boundary edges, through
** boundary vertices, entering at a boundary edge and grazing boundary
** faces at tiny angles: the double SIMD engine (every instruction set)
** must give the scalar walk's crossings and pixels bit for bit, the float
** engine the same cells, faces and crossing count and no ray lost the
** scalar walk keeps (its t and pixels are reported: on twisted grids its
** float t is apart by more than test_simdfwt.c's tolerance), and the fuzz
** properties (harness/experiments/fuzzcase.c: no ray lost that Embree
** keeps inside the grid) hold.
*/
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "experiments.h"
#include "pvolvis.h"
#include "simdframes.h"

#define CAP 1024

typedef struct {
  long cases, built, planar, rays, crossings, tiny, tinyRays, floatRays, slow;
  double floatMaxT, floatMaxPix; /* the float engine's largest |dt| / max(1, t) and pixel difference */
} tally;

/* Every pixel of case fc: the double engine bit for bit, the float engine's
   cells, faces and crossing count, against pvWalkPixelRecord. */
static void compareCase(const pvhFuzzCase *fc, const char *what, tally *ty) {
  const pvContext *sc = &fc->s.sc;
  const int W = fc->s.cam.width, H = fc->s.cam.height;
  static pvCrossing rr[CAP], fr1[CAP];
  pvCrossing *gr = malloc(sizeof *gr * CAP * (size_t)W);
  pvWalkResult *got = calloc((size_t)W, sizeof *got);
  long *gn = calloc((size_t)W, sizeof *gn);
  float *row = calloc((size_t)4 * W, sizeof *row);
  assert_non_null(gr);
  assert_non_null(got);
  assert_non_null(gn);
  assert_non_null(row);
  pvSimdFrame *fr[3];
  simdFramesNew(sc, fr);
  pvFwtFrame *ff = NULL;
  if (pvFwtWhyNot(sc) == NULL) assert_int_equal(pvFwtFrameNew(sc, PV_FWT_AUTO, &ff), PV_OK);
  for (int y = 0; y < H; y++)
    for (int q = 0; q < 3; q++) {
      if (!fr[q]) continue;
      pvStats rs;
      memset(&rs, 0, sizeof rs);
      memset(got, 0xff, sizeof *got * W);
      pvSimdWalkScanlineRecord(sc, fr[q], y, row, &rs, got, gr, CAP, gn);
      ty->slow += rs.laneScalar;
      for (int x = 0; x < W; x++) {
        pvWalkResult a;
        long n;
        pvWalkPixelRecord(sc, x, y, &a, rr, CAP, &n);
        const pvWalkResult *b = &got[x];
        if (a.covered != b->covered || a.walls != b->walls || a.tests != b->tests ||
            a.entries != b->entries || a.lost != b->lost || a.stuck != b->stuck || n != gn[x])
          fail_msg("%s: pixel (%d,%d) path %d: walls %ld/%ld entries %ld/%ld lost %d/%d stuck %d/%d "
                   "crossings %ld/%ld (scalar walk/double engine)",
                   what, x, y, q, a.walls, b->walls, a.entries, b->entries, a.lost, b->lost, a.stuck,
                   b->stuck, n, gn[x]);
        for (long c = 0; c < n && c < CAP; c++) {
          const pvCrossing *u = &rr[c], *v = &gr[(size_t)x * CAP + c];
          if (memcmp(&u->t, &v->t, sizeof u->t) || u->cell != v->cell || u->face != v->face ||
              memcmp(&u->value, &v->value, sizeof u->value))
            fail_msg("%s: pixel (%d,%d) path %d crossing %ld: t %.17g/%.17g cell %u/%u face %d/%d value "
                     "%.9g/%.9g (scalar walk/double engine)",
                     what, x, y, q, c, u->t, v->t, u->cell, v->cell, u->face, v->face, u->value, v->value);
        }
        assert_memory_equal(a.rgb, b->rgb, sizeof a.rgb);
        assert_memory_equal(&a.alpha, &b->alpha, sizeof a.alpha);
        if (q) continue;
        ty->rays++;
        ty->crossings += n;
        /* crossings within 2^-40 of the one before: where the scalar walk's
           along-the-edge rule may act */
        long tiny = 0;
        for (long c = 1; c < n && c < CAP; c++)
          if (rr[c].t > rr[c - 1].t && rr[c].t <= rr[c - 1].t + 0x1p-40 * fabs(rr[c - 1].t)) tiny++;
        ty->tiny += tiny;
        ty->tinyRays += tiny > 0;
        if (!ff) continue;
        /* the float engine: the same cells and faces, t within rounding */
        pvWalkResult f;
        long m;
        pvFwtPixelRecord(sc, ff, x, y, &f, fr1, CAP, &m);
        ty->floatRays++;
        if (a.covered != f.covered || (f.lost && !a.lost) || n != m)
          fail_msg("%s: pixel (%d,%d): covered %d/%d lost %d/%d crossings %ld/%ld (scalar walk/float engine)",
                   what, x, y, a.covered, f.covered, a.lost, f.lost, n, m);
        for (long c = 0; c < n && c < CAP; c++) {
          const pvCrossing *u = &rr[c], *v = &fr1[c];
          const double dt = fabs(u->t - v->t) / fmax(1.0, fabs(u->t));
          if (dt > ty->floatMaxT) ty->floatMaxT = dt;
          if (u->cell != v->cell || u->face != v->face)
            fail_msg("%s: pixel (%d,%d) crossing %ld: t %.9g/%.9g cell %u/%u face %d/%d (scalar walk/float "
                     "engine)",
                     what, x, y, c, u->t, v->t, u->cell, v->cell, u->face, v->face);
        }
        for (int c = 0; c < 4; c++) {
          const double p = c < 3 ? a.rgb[c] : a.alpha, d = fabs(p - (c < 3 ? f.rgb[c] : f.alpha));
          if (d > ty->floatMaxPix) ty->floatMaxPix = d;
        }
      }
    }
  simdFramesNix(fr);
  pvFwtFrameNix(ff);
  free(gr);
  free(got);
  free(gn);
  free(row);
}

/* One case: built by pvhFuzzCaseBuild's bytes d (watertight,
   pre-integrated), compared, then judged by the fuzz properties. */
static void runCase(const uint8_t *d, size_t n, const char *what, int planar, tally *ty) {
  pvhFuzzCase fc;
  static long seen;
  if (getenv("PV_SANITIZER") && seen++ % 7) return; /* under a sanitizer: every seventh */
  ty->cases++;
  if (pvhFuzzCaseBuild(d, n, PV_ISECT_WATERTIGHT, PV_SAMPLE_PREINT, &fc) != PV_OK) return;
  ty->built++;
  ty->planar += planar;
  compareCase(&fc, what, ty);
  pvhFuzzResult r;
  assert_int_equal(pvhFuzzCaseCheck(&fc, 1, &r), PV_OK);
  const char *v = pvhFuzzCaseViolation(&fc, &r, 1);
  if (v) fail_msg("%s: %s (%s; lost vs Embree %ld)", what, v, fc.what, r.lostRef);
  pvhFuzzCaseNix(&fc);
}

/* The grids: a box (dims, sides), then perturbations: none, a shear, a
   mirror, a shear and a mirror (planar cells: the fast path's), a twist
   (curved faces: the scalar exit's), a layer collapsed onto the next
   (cells of no thickness; not counted planar). */
enum { G_PLAIN, G_SHEAR, G_MIRROR, G_SHEAR_MIRROR, G_TWIST, G_COLLAPSE, G_COUNT };
static const char *const gridNames[G_COUNT] = {"plain",   "sheared",  "mirrored", "sheared-mirrored",
                                               "twisted", "collapsed"};

static int gridBytes(uint8_t *d, const int dims[3], const uint8_t sides[3], int kind, int axis, int amount) {
  int n = 0;
  const uint8_t head[] = {
      0,        0,        0,       (uint8_t)(dims[0] - 2), (uint8_t)(dims[1] - 2), (uint8_t)(dims[2] - 2), 0,
      sides[0], sides[1], sides[2]};
  memcpy(d, head, sizeof head);
  n = sizeof head;
  const int ops = kind == G_PLAIN ? 0 : kind == G_SHEAR_MIRROR ? 2 : 1;
  d[n++] = (uint8_t)ops;
  if (kind == G_SHEAR || kind == G_SHEAR_MIRROR) {
    const uint8_t op[] = {1, (uint8_t)axis, (uint8_t)amount, 0, 0, 0, (uint8_t)(40 + 60 * amount % 176)};
    memcpy(d + n, op, sizeof op);
    n += sizeof op;
  }
  if (kind == G_MIRROR || kind == G_SHEAR_MIRROR) {
    const uint8_t op[] = {9, (uint8_t)((axis + amount) % 3), 0, 0, 0, 0};
    memcpy(d + n, op, sizeof op);
    n += sizeof op;
  }
  if (kind == G_COLLAPSE) {
    const uint8_t op[] = {6, (uint8_t)axis, 0, 0, 0, 0};
    memcpy(d + n, op, sizeof op);
    n += sizeof op;
  }
  if (kind == G_TWIST) {
    const uint8_t op[] = {0, (uint8_t)axis, 0, 0, 0, 0, (uint8_t)(amount ? 122 : 134)}; /* +-4 degrees */
    memcpy(d + n, op, sizeof op);
    n += sizeof op;
  }
  return n;
}

static const int dimsOf[3][3] = {{2, 3, 3}, {4, 4, 3}, {3, 2, 4}};
static const uint8_t sidesOf[2][3] = {{100, 140, 180}, {9, 142, 250}};

/* The through-vertices view (fuzzcase.c's V_VERTEX: the middle pixel's
   ray from an eye beyond grid point p2 through grid point p1, the fixed
   size and framing bytes, then the byte of the eye's distance) appended to
   a case's bytes d[0, n); returns the new length. */
static int throughPoints(uint8_t *d, int n, const int p1[3], const int p2[3], uint8_t distance) {
  const uint8_t view[] = {4,
                          0,
                          2,
                          2,
                          37,
                          201,
                          90,
                          (uint8_t)p1[0],
                          (uint8_t)p1[1],
                          (uint8_t)p1[2],
                          (uint8_t)p2[0],
                          (uint8_t)p2[1],
                          (uint8_t)p2[2],
                          distance};
  memcpy(d + n, view, sizeof view);
  return n + (int)sizeof view;
}

/* Rays along boundary edges (the along-line view from each boundary line's
   first point) and through boundary vertices (the through-vertices view:
   p2 a corner of the box, p1 a grid point on the boundary). */
static void test_edges_and_vertices(void **state) {
  (void)state;
  tally ty = {0};
  for (int g = 0; g < 3; g++)
    for (int si = 0; si < 2; si++)
      for (int k = 0; k < G_COUNT; k++)
        for (int am = 0; am < 2; am++) {
          const int axis = (g + am) % 3, *dims = dimsOf[g];
          /* along the boundary lines of each axis */
          for (int ax = 0; ax < 3; ax++)
            for (int c = 0; c < 4; c++) {
              const int o1 = (ax + 1) % 3, o2 = (ax + 2) % 3;
              int at[3] = {0, 0, 0};
              at[o1] = c & 1 ? dims[o1] - 1 : 0;
              at[o2] = c & 2 ? dims[o2] - 1 : 0;
              uint8_t d[96];
              int n = gridBytes(d, dims, sidesOf[si], k, axis, am);
              const uint8_t view[] = {5,
                                      0,
                                      2,
                                      2,
                                      37,
                                      201,
                                      90,
                                      (uint8_t)at[0],
                                      (uint8_t)at[1],
                                      (uint8_t)at[2],
                                      (uint8_t)ax,
                                      (uint8_t)(30 + 170 * am)};
              memcpy(d + n, view, sizeof view);
              n += sizeof view;
              char what[160];
              snprintf(what, sizeof what, "along %s dims %d sides %d shear %d: axis %d at %d %d %d",
                       gridNames[k], g, si, am, ax, at[0], at[1], at[2]);
              runCase(d, (size_t)n, what, k != G_TWIST && k != G_COLLAPSE, &ty);
            }
          /* through a corner and a boundary point */
          for (int c2 = 0; c2 < 8; c2++)
            for (int q = 0; q < 8; q++) {
              int p1[3], p2[3];
              for (int x = 0; x < 3; x++) {
                p2[x] = c2 >> x & 1 ? dims[x] - 1 : 0;
                p1[x] = q >> x & 1 ? dims[x] - 1 - p2[x] : p2[x] ? p2[x] - 1 : 1;
              }
              uint8_t d[96];
              const int n = throughPoints(d, gridBytes(d, dims, sidesOf[si], k, axis, am), p1, p2,
                                          (uint8_t)(20 + 200 * am));
              char what[160];
              snprintf(what, sizeof what, "vertices %s dims %d sides %d shear %d: %d %d %d to %d %d %d",
                       gridNames[k], g, si, am, p1[0], p1[1], p1[2], p2[0], p2[1], p2[2]);
              runCase(d, (size_t)n, what, k != G_TWIST && k != G_COLLAPSE, &ty);
            }
        }
  print_message(
      "edges and vertices: %ld cases, %ld built (%ld planar), %ld rays, %ld crossings, %ld crossings "
      "within 2^-40 of the one before (%ld rays), %ld float-engine rays (max |dt|/t %.3g, "
      "max pixel difference %.3g), %ld lane steps by the scalar exit: every crossing and pixel the "
      "scalar walk's bits\n",
      ty.cases, ty.built, ty.planar, ty.rays, ty.crossings, ty.tiny, ty.tinyRays, ty.floatRays, ty.floatMaxT,
      ty.floatMaxPix, ty.slow);
  assert_true(ty.built > ty.cases * 9 / 10);
}

/* Rays entering at a boundary edge (through two grid points whose line
   meets a boundary edge at its middle: from p2 = (1, 1, 1) to (3, 3, 2)
   and its turns and mirrors, on 4 x 4 x 4 boxes) and rays grazing a
   boundary face (the grazing view: the eye in the plane of a boundary
   face, moved off it by a tiny amount, 1e-7 of the box or less, looking
   along the face at one of its points). */
static void test_edge_entry_and_grazing(void **state) {
  (void)state;
  tally ty = {0};
  static const int four[3] = {4, 4, 4};
  for (int si = 0; si < 2; si++)
    for (int k = 0; k < G_COUNT; k++)
      for (int am = 0; am < 2; am++) {
        const int axis = am;
        /* entering at a boundary edge's middle */
        for (int perm = 0; perm < 3; perm++)
          for (int flip = 0; flip < 8; flip++) {
            const int a[3] = {1, 1, 1}, b[3] = {3, 3, 2};
            int p1[3], p2[3];
            for (int x = 0; x < 3; x++) {
              const int y = (x + perm) % 3;
              p2[y] = flip >> x & 1 ? 3 - a[x] : a[x];
              p1[y] = flip >> x & 1 ? 3 - b[x] : b[x];
            }
            uint8_t d[96];
            const int n = throughPoints(d, gridBytes(d, four, sidesOf[si], k, axis, am), p1, p2,
                                        (uint8_t)(40 + 100 * am));
            char what[160];
            snprintf(what, sizeof what, "edge entry %s sides %d shear %d: %d %d %d to %d %d %d", gridNames[k],
                     si, am, p2[0], p2[1], p2[2], p1[0], p1[1], p1[2]);
            runCase(d, (size_t)n, what, k != G_TWIST && k != G_COLLAPSE, &ty);
          }
        /* grazing boundary faces */
        static const uint8_t offs[6] = {0, 96, 127, 128, 160, 255};
        for (int g = 0; g < 3; g++)
          for (int ax = 0; ax < 3; ax++)
            for (int side = 0; side < 2; side++)
              for (int o = 0; o < 6; o++) {
                const int *dims = dimsOf[g], e = (ax + 1 + (o & 1)) % 3;
                uint8_t d[96];
                int n = gridBytes(d, dims, sidesOf[si], k, axis, am);
                const uint8_t view[] = {3,
                                        (uint8_t)(o * 40),
                                        2,
                                        2,
                                        37,
                                        201,
                                        90,
                                        1,
                                        1,
                                        1,
                                        (uint8_t)ax,
                                        (uint8_t)e,
                                        (uint8_t)side,
                                        (uint8_t)(60 * o),
                                        offs[o]};
                memcpy(d + n, view, sizeof view);
                n += sizeof view;
                char what[160];
                snprintf(what, sizeof what, "grazing %s dims %d sides %d shear %d: face %d%c along %d off %d",
                         gridNames[k], g, si, am, ax, side ? '+' : '-', e, offs[o]);
                runCase(d, (size_t)n, what, k != G_TWIST && k != G_COLLAPSE, &ty);
              }
      }
  print_message(
      "edge entry and grazing: %ld cases, %ld built (%ld planar), %ld rays, %ld crossings, %ld "
      "crossings within 2^-40 of the one before (%ld rays), %ld float-engine rays (max |dt|/t "
      "%.3g, max pixel difference %.3g), %ld lane steps by the scalar exit: every crossing and pixel "
      "the scalar walk's bits\n",
      ty.cases, ty.built, ty.planar, ty.rays, ty.crossings, ty.tiny, ty.tinyRays, ty.floatRays, ty.floatMaxT,
      ty.floatMaxPix, ty.slow);
  assert_true(ty.built > ty.cases * 9 / 10);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_edges_and_vertices),
      cmocka_unit_test(test_edge_entry_and_grazing),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
