/*
** test_multiblock.c -- multi-block scenes: the blunt fin cut into abutting
** blocks walks the single block's crossings and renders its image, in every
** format and mode; a gap is crossed by re-entry, an overlap refused unless
** IBLANK blanks it.  Details: docs/DESIGN.md, "tests/test_multiblock.c".
*/
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pvgeom.h"
#include "pvwalk.h"
#include "scene.h"
#include "testdir.h"

#define W 64
#define H 52

static int setupDir(void **state) {
  (void)state;
  return testDirMake("multiblock");
}

static pvGrid *G;
static pvSolution *S;

/* The grid the tests cut: the real blunt fin, or the synthetic one. */
static void loadFin(void) {
  if (G) return;
  const char *xyz = "../shared/data/bluntfin/bluntfinxyz.bin", *q = "../shared/data/bluntfin/bluntfinq.bin";
  FILE *fp = fopen(xyz, "rb");
  if (fp) {
    fclose(fp);
    assert_int_equal(pvPlot3dReadPair(xyz, q, 0, &G, &S), PV_OK);
    print_message("the real blunt fin, %d x %d x %d\n", G->ni, G->nj, G->nk);
  } else {
    assert_int_equal(pvSynthBluntFin(24, 20, 18, &G, &S), PV_OK);
    print_message("real blunt fin absent: the synthetic one, 24 x 20 x 18\n");
  }
}

static void config(pvhConfig *c, const char *xyz, const char *q, const char *blocks, int isect, int samp) {
  pvhConfigDefaults(c);
  c->view.width = W;
  c->view.height = H;
  snprintf(c->xyz, sizeof c->xyz, "%s", xyz);
  snprintf(c->q, sizeof c->q, "%s", q);
  snprintf(c->blocks, sizeof c->blocks, "%s", blocks);
  snprintf(c->function, sizeof c->function, "mach");
  c->intersect = isect;
  c->sampling = samp;
}

static void writeOne(void) {
  pvDataset *d = NULL;
  assert_int_equal(pvDatasetNew(1, &d), PV_OK);
  assert_non_null(d);
  d->block[0].grid = G;
  assert_int_equal(pvDatasetAddSolution(d, 0, S), PV_OK);
  assert_int_equal(pvDatasetWritePlot3d(tmpPath("one.xyz"), tmpPath("one.q"), d, NULL), PV_OK);
  d->block[0].grid = NULL;
  pvDatasetNix(d);
}

static int cutAt(int c, int q, int p) { return (int)((long)c * p / q); }

/* The cell of the whole grid that cell `cell` of block b of the cut is. */
static uint32_t globalCell(const int parts[3], int b, uint32_t cell, const pvhScene *ms) {
  const int cells[3] = {G->ni - 1, G->nj - 1, G->nk - 1};
  const int p[3] = {b % parts[0], b / parts[0] % parts[1], b / (parts[0] * parts[1])};
  int i, j, k;
  pvGridCellIJK(ms->sc.data->mb->blk[b].grid, cell, &i, &j, &k);
  i += cutAt(cells[0], parts[0], p[0]);
  j += cutAt(cells[1], parts[1], p[1]);
  k += cutAt(cells[2], parts[2], p[2]);
  return (uint32_t)PV_CIDX(G, i, j, k);
}

/* Every pixel's crossings of the two scenes agree (t bitwise, face, cell
   mapped back to the whole grid); then the images and counts. */
static void compareScenes(const pvhScene *one, const pvhScene *ms, const int parts[3], const char *what) {
  enum { CAP = 4096 };
  pvCrossing *ra = malloc(CAP * sizeof *ra), *rb = malloc(CAP * sizeof *rb);
  long covered = 0, walls = 0;
  assert_non_null(ra);
  assert_non_null(rb);
  for (int y = 0; y < H; y++)
    for (int x = 0; x < W; x++) {
      pvWalkResult a, b;
      long na, nb;
      pvWalkPixelRecord(&one->sc, x, y, &a, ra, CAP, &na);
      pvWalkPixelRecord(&ms->sc, x, y, &b, rb, CAP, &nb);
      if (a.covered != b.covered || a.walls != b.walls || na != nb || a.lost != b.lost)
        fail_msg("%s: pixel %d,%d: covered %d/%d walls %ld/%ld crossings %ld/%ld lost %d/%d", what, x, y,
                 a.covered, b.covered, a.walls, b.walls, na, nb, a.lost, b.lost);
      for (long r = 0; r < na; r++)
        if (ra[r].t != rb[r].t || ra[r].face != rb[r].face ||
            ra[r].cell != globalCell(parts, rb[r].block, rb[r].cell, ms))
          fail_msg("%s: pixel %d,%d crossing %ld: t %.17g/%.17g face %d/%d cell %u/%u", what, x, y, r,
                   ra[r].t, rb[r].t, ra[r].face, rb[r].face, ra[r].cell,
                   globalCell(parts, rb[r].block, rb[r].cell, ms));
      covered += a.covered;
      walls += a.walls;
    }
  free(ra);
  free(rb);
  assert_true(covered > W * H / 10);
  pvImage *ia = NULL, *ib = NULL;
  assert_int_equal(pvImageNew(W, H, &ib), PV_OK);
  assert_int_equal(pvImageNew(W, H, &ia), PV_OK);
  pvStats sa, sb;
  assert_int_equal(pvRender(&one->sc, 2, ia, &sa), PV_OK);
  assert_int_equal(pvRender(&ms->sc, 2, ib, &sb), PV_OK);
  assert_int_equal(sa.pixelsCovered, sb.pixelsCovered);
  assert_int_equal(sa.walls, sb.walls);
  assert_int_equal(sa.lostRays, sb.lostRays);
  double dmax = 0;
  for (size_t p = 0; p < 4 * (size_t)W * H; p++) dmax = fmax(dmax, fabs((double)ia->rgba[p] - ib->rgba[p]));
  if (dmax > 1.0 / 255) fail_msg("%s: images differ by %g, more than 1/255", what, dmax);
  print_message("%s: %ld pixels covered, %.3f walls per ray, %ld lost: every crossing the same; image "
                "difference %g%s\n",
                what, covered, (double)walls / covered, sb.lostRays, dmax, dmax == 0 ? " (bitwise)" : "");
  pvImageNix(ia);
  pvImageNix(ib);
}

/* Colour or opacity of one pixel from the SIMD engine's paper's mode
   against the scalar walk's (test_simdwalk.c's pixelTol: float exp there,
   the engine's own exponential here). */
static double pixelTol(long walls) { return (double)(walls + 1) * 0x1p-22; }

/* The SIMD engine (engine = simd) on multi-block scene ms against the
   scalar walk, on every instruction set it runs here: every pixel's
   counts the scalar walk's, in the watertight walk every crossing (t,
   cell, face, block, value) and the pixel bit for bit, in the paper's mode
   the pixel within pixelTol; then pvRender with the engine at 1 and 3
   threads: the scalar engine's image (watertight: bitwise) and walls.
   Returns the rays handed over from one block to another (crossings in
   two blocks or more from one entry), which a wrong hand-over would walk
   otherwise. */
static long simdAgrees(const pvhScene *ms, const char *what) {
  enum { CAP = 4096 };
  pvContext *sc = (pvContext *)&ms->sc;
  const int wt = sc->mode.intersect == PV_ISECT_WATERTIGHT;
  pvWalkResult *got = calloc(W, sizeof *got);
  pvCrossing *rr = malloc(CAP * sizeof *rr), *gr = malloc((size_t)W * CAP * sizeof *gr);
  long *gn = calloc(W, sizeof *gn), handed = 0, steps = 0, walls = 0;
  float *row = calloc(4 * W, sizeof *row);
  assert_non_null(got);
  assert_non_null(rr);
  assert_non_null(gr);
  assert_non_null(gn);
  assert_non_null(row);
  assert_true(pvSimdWalks(sc));
  const pvSimdPath paths[3] = {PV_SIMD_AVX2, PV_SIMD_SSE, PV_SIMD_SCALAR};
  for (int q = 0; q < 3; q++) {
    if (!pvSimdPathSupported(paths[q])) continue;
    pvSimdFrame *fr = NULL;
    assert_int_equal(pvSimdFrameNew(sc, paths[q], &fr), PV_OK);
    for (int y = 0; y < H; y++) {
      pvStats rs;
      memset(&rs, 0, sizeof rs);
      memset(got, 0xff, sizeof *got * W);
      pvSimdWalkScanlineRecord(sc, fr, y, row, &rs, got, gr, CAP, gn);
      for (int x = 0; x < W; x++) {
        pvWalkResult a;
        long n;
        const pvWalkResult *b = &got[x];
        pvWalkPixelRecord(sc, x, y, &a, rr, CAP, &n);
        if (a.covered != b->covered || a.walls != b->walls || a.tests != b->tests ||
            a.entries != b->entries || a.lost != b->lost || a.stuck != b->stuck || (wt && n != gn[x]))
          fail_msg("%s: pixel (%d,%d) path %s: walls %ld/%ld tests %ld/%ld entries %ld/%ld lost %d/%d stuck "
                   "%d/%d crossings %ld/%ld (scalar walk/engine)",
                   what, x, y, pvSimdPathName(paths[q]), a.walls, b->walls, a.tests, b->tests, a.entries,
                   b->entries, a.lost, b->lost, a.stuck, b->stuck, n, wt ? gn[x] : n);
        for (long c = 0; wt && c < n && c < CAP; c++) {
          const pvCrossing *u = &rr[c], *v = &gr[(size_t)x * CAP + c];
          if (memcmp(&u->t, &v->t, sizeof u->t) || u->cell != v->cell || u->face != v->face ||
              u->block != v->block || memcmp(&u->value, &v->value, sizeof u->value))
            fail_msg(
                "%s: pixel (%d,%d) path %s crossing %ld: t %.17g/%.17g block:cell %d:%u/%d:%u face %d/%d "
                "value %.9g/%.9g",
                what, x, y, pvSimdPathName(paths[q]), c, u->t, v->t, u->block, u->cell, v->block, v->cell,
                u->face, v->face, u->value, v->value);
        }
        for (int c = 0; c < 4; c++) {
          const double va = c < 3 ? a.rgb[c] : a.alpha, vb = c < 3 ? b->rgb[c] : b->alpha;
          if (wt ? memcmp(&va, &vb, sizeof va) != 0 : fabs(va - vb) > pixelTol(a.walls))
            fail_msg("%s: pixel (%d,%d) path %s channel %d: engine %.17g, scalar walk %.17g", what, x, y,
                     pvSimdPathName(paths[q]), c, vb, va);
        }
        if (q == 0) {
          int blocks = 0;
          for (long c = 1; c < n && c < CAP; c++) blocks |= rr[c].block != rr[0].block;
          handed += a.entries == 1 && blocks;
          walls += a.walls;
        }
      }
      if (q == 0) steps += rs.laneBusy;
    }
    pvSimdFrameNix(fr);
  }
  /* the frame's image by pvRender: the engine named, every thread count */
  pvImage *ia = NULL, *ib = NULL;
  pvStats sa, sb;
  assert_int_equal(pvImageNew(W, H, &ia), PV_OK);
  assert_int_equal(pvImageNew(W, H, &ib), PV_OK);
  const int engine = sc->mode.engine;
  sc->mode.engine = PV_ENGINE_SCALAR;
  assert_int_equal(pvRender(sc, 2, ia, &sa), PV_OK);
  sc->mode.engine = PV_ENGINE_SIMD;
  double dmax = 0;
  for (int t = 1; t <= 3; t += 2) {
    memset(ib->rgba, 0xff, sizeof(float) * 4 * W * H);
    assert_int_equal(pvRender(sc, t, ib, &sb), PV_OK);
    assert_string_equal(sb.engine, "simd");
    assert_true(sb.laneBusy > 0);
    assert_int_equal(sb.walls, sa.walls);
    assert_int_equal(sb.pixelsCovered, sa.pixelsCovered);
    assert_int_equal(sb.lostRays, sa.lostRays);
    for (size_t p = 0; p < 4 * (size_t)W * H; p++) dmax = fmax(dmax, fabs((double)ia->rgba[p] - ib->rgba[p]));
    if (wt) assert_memory_equal(ia->rgba, ib->rgba, sizeof(float) * 4 * W * H);
  }
  sc->mode.engine = engine;
  print_message("%s, engine = simd: %ld lane steps, %ld walls, every pixel's counts%s the scalar walk's; %ld "
                "rays handed over between blocks; pvRender at 1 and 3 threads: image difference %g\n",
                what, steps, walls, wt ? ", crossings and bits" : "", handed, dmax);
  pvImageNix(ia);
  pvImageNix(ib);
  free(got);
  free(rr);
  free(gr);
  free(gn);
  free(row);
  return handed;
}

/* The float engine (engine = simd-float) in the paper's mode (simdfloat.c)
   or the default mode (simdfwt.c) on the cut ms and on the one block: the
   same image bits, walls, lost rays, covered pixels and rays handed to the
   scalar walk at 1 and 3 threads (its lanes handed over at the cut's faces
   walk the one block's cells in the same float arithmetic; without the
   hand-over a lane re-enters from the item buffer at the next block's
   entry face, and the walls or bits differ). */
static void floatAgrees(const pvhScene *one, const pvhScene *ms, const char *what) {
  pvContext *a = (pvContext *)&one->sc, *b = (pvContext *)&ms->sc;
  if (!pvSimdFloatSupported()) {
    print_message("%s: no AVX2, the float engine not run\n", what);
    return;
  }
  pvImage *ia = NULL, *ib = NULL;
  pvStats sa, sb;
  assert_int_equal(pvImageNew(W, H, &ia), PV_OK);
  assert_int_equal(pvImageNew(W, H, &ib), PV_OK);
  const int ea = a->mode.engine, eb = b->mode.engine;
  a->mode.engine = b->mode.engine = PV_ENGINE_SIMD_FLOAT;
  for (int t = 1; t <= 3; t += 2) {
    assert_int_equal(pvRender(a, t, ia, &sa), PV_OK);
    memset(ib->rgba, 0xff, sizeof(float) * 4 * W * H);
    if (pvRender(b, t, ib, &sb)) fail_msg("%s: engine = simd-float: %s", what, pvErrMsg());
    assert_string_equal(sb.engine, "simd-float");
    assert_int_equal(sb.walls, sa.walls);
    assert_int_equal(sb.pixelsCovered, sa.pixelsCovered);
    assert_int_equal(sb.lostRays, sa.lostRays);
    assert_int_equal(sb.handoffs, sa.handoffs);
    if (memcmp(ia->rgba, ib->rgba, sizeof(float) * 4 * W * H))
      fail_msg("%s: engine = simd-float at %d threads: the blocks' image differs from the one block's", what,
               t);
  }
  a->mode.engine = ea;
  b->mode.engine = eb;
  print_message("%s, engine = simd-float (%s): the one block's image bits, %ld walls, %ld lost, %ld handed "
                "to the scalar walk at 1 and 3 threads\n",
                what, sb.isa, sb.walls, sb.lostRays, sb.handoffs);
  pvImageNix(ia);
  pvImageNix(ib);
}

/* 2, 3 and 8 blocks, cut across each index direction and all three. */
static void test_split_same_crossings(void **state) {
  static const int cuts[][3] = {{2, 1, 1}, {1, 2, 1}, {1, 1, 2}, {3, 1, 1}, {1, 3, 1}, {1, 1, 3}, {2, 2, 2}};
  static const int modes[2][2] = {{PV_ISECT_PLANE, PV_SAMPLE_FACE}, {PV_ISECT_WATERTIGHT, PV_SAMPLE_PREINT}};
  (void)state;
  loadFin();
  writeOne();
  for (size_t q = 0; q < sizeof cuts / sizeof cuts[0]; q++) {
    pvDataset *d;
    assert_int_equal(pvSplitGrid(G, S, cuts[q], &d), PV_OK);
    assert_int_equal(pvDatasetWritePlot3d(tmpPath("cut.xyz"), tmpPath("cut.q"), d, NULL), PV_OK);
    pvDatasetNix(d);
    for (int m = 0; m < 2; m++) {
      pvhConfig c1, c2;
      pvhScene one, ms;
      char what[128];
      config(&c1, tmpPath("one.xyz"), tmpPath("one.q"), "", modes[m][0], modes[m][1]);
      config(&c2, tmpPath("cut.xyz"), tmpPath("cut.q"), "all", modes[m][0], modes[m][1]);
      if (pvhSceneLoad(&one, &c1)) fail_msg("single block: %s", pvErrMsg());
      if (pvhSceneLoad(&ms, &c2))
        fail_msg("%dx%dx%d blocks: %s", cuts[q][0], cuts[q][1], cuts[q][2], pvErrMsg());
      assert_non_null(ms.sc.data->mb);
      /* the faces of the cut planes, each shared by two blocks once */
      long expect = 0;
      const long ci = G->ni - 1, cj = G->nj - 1, ck = G->nk - 1;
      expect += (cuts[q][0] - 1) * cj * ck + (cuts[q][1] - 1) * ci * ck + (cuts[q][2] - 1) * ci * cj;
      assert_int_equal(ms.sc.data->mb->shared, expect);
      snprintf(what, sizeof what, "%dx%dx%d blocks, %s/%s", cuts[q][0], cuts[q][1], cuts[q][2],
               pvIntersectName(modes[m][0]), pvSamplingName(modes[m][1]));
      compareScenes(&one, &ms, cuts[q], what);
      /* the SIMD engine hands the rays over where the scalar walk does */
      assert_true(simdAgrees(&ms, what) > 0);
      floatAgrees(&one, &ms, what);
      pvhSceneNix(&one);
      pvhSceneNix(&ms);
    }
  }
}

static pvImage *renderConfig(const pvhConfig *c) {
  pvhScene sc;
  pvStats st;
  if (pvhSceneLoad(&sc, c)) fail_msg("%s: %s", c->file[0] ? c->file : c->xyz, pvErrMsg());
  pvImage *im = NULL;
  assert_int_equal(pvImageNew(W, H, &im), PV_OK);
  assert_non_null(im);
  assert_int_equal(pvRender(&sc.sc, 2, im, &st), PV_OK);
  assert_true(st.pixelsCovered > 0);
  pvhSceneNix(&sc);
  return im;
}

/* The 8 blocks as a multi-grid PLOT3D pair, one CGNS base and a .vtm:
   the same image bitwise, and an image for every thread count. */
static void test_formats_same_image(void **state) {
  const int parts[3] = {2, 2, 2};
  pvDataset *d;
  pvhConfig c;
  (void)state;
  loadFin();
  assert_int_equal(pvSplitGrid(G, S, parts, &d), PV_OK);
  assert_int_equal(pvDatasetWritePlot3d(tmpPath("b8.xyz"), tmpPath("b8.q"), d, NULL), PV_OK);
  assert_int_equal(pvDatasetWrite(tmpPath("b8.cgns"), PV_FMT_CGNS, d), PV_OK);
  assert_int_equal(pvDatasetWrite(tmpPath("b8.vtm"), PV_FMT_VTM, d), PV_OK);
  pvDatasetNix(d);
  config(&c, tmpPath("b8.xyz"), tmpPath("b8.q"), "all", PV_ISECT_WATERTIGHT, PV_SAMPLE_PREINT);
  pvImage *ref = renderConfig(&c);
  c.xyz[0] = c.q[0] = 0;
  for (int f = 0; f < 2; f++) {
    snprintf(c.file, sizeof c.file, "%s", tmpPath(f ? "b8.vtm" : "b8.cgns"));
    pvImage *im = renderConfig(&c);
    if (memcmp(im->rgba, ref->rgba, 4 * sizeof(float) * W * H))
      fail_msg("%s: image differs from the PLOT3D pair's", c.file);
    pvImageNix(im);
  }
  {
    pvhScene sc;
    pvStats st;
    pvImage *im = NULL;
    assert_int_equal(pvImageNew(W, H, &im), PV_OK);
    if (pvhSceneLoad(&sc, &c)) fail_msg("%s", pvErrMsg());
    for (int t = 1; t <= 3; t++) {
      assert_int_equal(pvRender(&sc.sc, t, im, &st), PV_OK);
      assert_memory_equal(im->rgba, ref->rgba, 4 * sizeof(float) * W * H);
    }
    pvhSceneNix(&sc);
    pvImageNix(im);
  }
  pvImageNix(ref);
}

/* Blocks 0 and 2 of a cut in three along i: the ray that leaves block 0
   crosses the gap and enters block 2 by the item buffer's next fragment. */
static void test_gap_reentry(void **state) {
  const int parts[3] = {3, 1, 1};
  pvDataset *d;
  pvhConfig c;
  pvhScene sc;
  int twice = 0;
  (void)state;
  loadFin();
  assert_int_equal(pvSplitGrid(G, S, parts, &d), PV_OK);
  assert_int_equal(pvDatasetWritePlot3d(tmpPath("gap.xyz"), tmpPath("gap.q"), d, NULL), PV_OK);
  pvDatasetNix(d);
  for (int m = 0; m < 2; m++) {
    config(&c, tmpPath("gap.xyz"), tmpPath("gap.q"), "0,2", m ? PV_ISECT_WATERTIGHT : PV_ISECT_PLANE,
           m ? PV_SAMPLE_PREINT : PV_SAMPLE_FACE);
    if (pvhSceneLoad(&sc, &c)) fail_msg("%s", pvErrMsg());
    assert_int_equal(sc.sc.data->mb->shared, 0);
    /* no face linked: the SIMD engine's rays leave at the gap and re-enter */
    assert_int_equal(
        simdAgrees(&sc, m ? "blocks 0 and 2 across a gap, watertight" : "blocks 0 and 2 across a gap, plane"),
        0);
    for (int y = 0; y < H; y++)
      for (int x = 0; x < W; x++) {
        pvWalkResult r;
        pvCrossing rec[2048];
        long n;
        pvWalkPixelRecord(&sc.sc, x, y, &r, rec, 2048, &n);
        assert_int_equal(r.lost, 0);
        int b0 = 0, b2 = 0;
        for (long q = 0; q < n; q++) {
          b0 |= rec[q].block == 0;
          b2 |= rec[q].block == 1;
        }
        if (b0 && b2) {
          twice++;
          assert_true(r.entries >= 2);
        }
      }
    pvhSceneNix(&sc);
  }
  assert_true(twice > 0);
  print_message("%d rays walk both blocks across the gap\n", twice);
}

/* A block inside another is refused, naming both; blanking the region it
   fills in the outer block (IBLANK) removes the overlap, and the pair
   renders the whole grid's image: rays leave the outer block at its hole,
   walk the inner block and re-enter the outer one at the hole's far side. */
static void test_overset_refused(void **state) {
  pvDataset *d = NULL;
  assert_int_equal(pvDatasetNew(2, &d), PV_OK);
  pvPlot3dLayout lay;
  pvhConfig c;
  pvhScene sc;
  const int lo[3] = {G->ni / 4, G->nj / 4, G->nk / 4}, hi[3] = {G->ni / 2, G->nj / 2, G->nk / 2};
  (void)state;
  loadFin();
  assert_non_null(d);
  for (int b = 0; b < 2; b++) {
    pvGrid *g = NULL;
    assert_int_equal(b == 0 ? pvGridNew(G->ni, G->nj, G->nk, 1, &g)
                            : pvGridNew(hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1, 1, &g),
                     PV_OK);
    pvSolution *s = NULL;
    assert_int_equal(pvSolutionNew(g->ni, g->nj, g->nk, &s), PV_OK);
    assert_non_null(g);
    assert_non_null(s);
    const size_t n = pvGridPoints(G), m = pvGridPoints(g);
    for (int k = 0; k < g->nk; k++)
      for (int j = 0; j < g->nj; j++)
        for (int i = 0; i < g->ni; i++) {
          const int o = b == 0 ? 0 : 1;
          const size_t src = PV_PIDX(G, i + o * lo[0], j + o * lo[1], k + o * lo[2]),
                       dst = PV_PIDX(g, i, j, k);
          memcpy(g->xyz + 3 * dst, G->xyz + 3 * src, 3 * sizeof(float));
          g->iblank[dst] = 1;
          for (int v = 0; v < 5; v++) s->q[(size_t)v * m + dst] = S->q[(size_t)v * n + src];
        }
    pvGridBounds(g);
    snprintf(d->block[b].name, sizeof d->block[b].name, b ? "inner" : "outer");
    d->block[b].grid = g;
    assert_int_equal(pvDatasetAddSolution(d, b, s), PV_OK);
    pvSolutionNix(s);
  }
  memset(&lay, 0, sizeof lay);
  lay.multiGrid = 1;
  lay.iblank = 1;
  assert_int_equal(pvDatasetWritePlot3d(tmpPath("over.xyz"), tmpPath("over.q"), d, &lay), PV_OK);
  config(&c, tmpPath("over.xyz"), tmpPath("over.q"), "all", PV_ISECT_WATERTIGHT, PV_SAMPLE_PREINT);
  assert_int_equal(pvhSceneLoad(&sc, &c), PV_EFORMAT);
  print_message("refused: %s\n", pvErrMsg());
  assert_non_null(strstr(pvErrMsg(), "blocks 0 and 1 overlap"));
  assert_non_null(strstr(pvErrMsg(), "overset"));
  /* the outer block's points inside the inner one's extent blanked: its
     blanked cells are the inner block's, a hole the inner block fills */
  pvGrid *g = d->block[0].grid;
  for (int k = lo[2] + 1; k < hi[2]; k++)
    for (int j = lo[1] + 1; j < hi[1]; j++)
      for (int i = lo[0] + 1; i < hi[0]; i++) g->iblank[PV_PIDX(g, i, j, k)] = 0;
  assert_int_equal(pvDatasetWritePlot3d(tmpPath("over.xyz"), tmpPath("over.q"), d, &lay), PV_OK);
  for (int m = 0; m < 2; m++) {
    pvhConfig c1;
    const int isect = m ? PV_ISECT_WATERTIGHT : PV_ISECT_PLANE, samp = m ? PV_SAMPLE_PREINT : PV_SAMPLE_FACE;
    config(&c, tmpPath("over.xyz"), tmpPath("over.q"), "all", isect, samp);
    if (pvhSceneLoad(&sc, &c)) fail_msg("blanked overlap refused: %s", pvErrMsg());
    assert_non_null(sc.sc.data->mb);
    assert_non_null(sc.sc.data->mb->blk[0].cellBlank);
    /* rays cross the hole in the inner block and come back out */
    int inner = 0;
    for (int y = 0; y < H; y++)
      for (int x = 0; x < W; x++) {
        pvWalkResult r;
        pvCrossing rec[2048];
        long n;
        int b1 = 0, after = 0;
        pvWalkPixelRecord(&sc.sc, x, y, &r, rec, 2048, &n);
        assert_int_equal(r.lost, 0);
        for (long q = 0; q < n; q++) {
          if (rec[q].block == 1)
            b1 = 1;
          else if (b1)
            after = 1;
        }
        inner += b1 && after;
      }
    assert_true(inner > 0);
    /* the SIMD engine: a step into the outer block's hole ends the walk
       there as the scalar walk's does (no link into it) */
    simdAgrees(&sc, m ? "blanked hole and inner block, watertight" : "blanked hole and inner block, plane");
    /* the image is the whole grid's, within 1/255 */
    writeOne();
    config(&c1, tmpPath("one.xyz"), tmpPath("one.q"), "", isect, samp);
    pvImage *ia = renderConfig(&c1), *ib = NULL;
    assert_int_equal(pvImageNew(W, H, &ib), PV_OK);
    pvStats st;
    assert_int_equal(pvRender(&sc.sc, 2, ib, &st), PV_OK);
    double dmax = 0;
    for (size_t p = 0; p < 4 * (size_t)W * H; p++) dmax = fmax(dmax, fabs((double)ia->rgba[p] - ib->rgba[p]));
    print_message(
        "outer block with a blanked hole and the inner block filling it, %s: %d rays walk through the inner "
        "block and on; image difference from the whole grid %g\n",
        pvIntersectName(isect), inner, dmax);
    assert_true(dmax <= 1.0 / 255);
    pvImageNix(ia);
    pvImageNix(ib);
    pvhSceneNix(&sc);
  }
  pvDatasetNix(d);
}

/* The other modes that walk several blocks (plane-double, trilinear
   sampling, four rays per pixel): the 8 blocks' image is the single
   block's, bitwise. */
static void test_other_modes(void **state) {
  static const int modes[][3] = {{PV_ISECT_PLANE_DOUBLE, PV_SAMPLE_FACE, 1},
                                 {PV_ISECT_WATERTIGHT, PV_SAMPLE_TRILINEAR, 1},
                                 {PV_ISECT_PLANE, PV_SAMPLE_TRILINEAR, 1},
                                 {PV_ISECT_WATERTIGHT, PV_SAMPLE_PREINT, 4}};
  (void)state;
  writeOne();
  for (size_t q = 0; q < sizeof modes / sizeof modes[0]; q++) {
    pvhConfig c1, c2;
    config(&c1, tmpPath("one.xyz"), tmpPath("one.q"), "", modes[q][0], modes[q][1]);
    config(&c2, tmpPath("b8.xyz"), tmpPath("b8.q"), "all", modes[q][0], modes[q][1]);
    c1.rays = c2.rays = modes[q][2];
    if (modes[q][2] == 1 && modes[q][0] == PV_ISECT_WATERTIGHT) { /* the SIMD engine's trilinear hand-over */
      pvhScene ms;
      if (pvhSceneLoad(&ms, &c2)) fail_msg("%s", pvErrMsg());
      assert_true(simdAgrees(&ms, "2x2x2 blocks, watertight/trilinear") > 0);
      for (int f = 0; f < 2; f++) { /* and face sampling, both weightings */
        ms.sc.mode.sampling = PV_SAMPLE_FACE;
        ms.sc.mode.weighting = f ? PV_WEIGHT_EQUAL : PV_WEIGHT_DISTANCE;
        assert_true(simdAgrees(&ms, f ? "2x2x2 blocks, watertight/face, equal"
                                      : "2x2x2 blocks, watertight/face") > 0);
      }
      pvhSceneNix(&ms);
    }
    pvImage *a = renderConfig(&c1), *b = renderConfig(&c2);
    if (memcmp(a->rgba, b->rgba, 4 * sizeof(float) * W * H))
      fail_msg("%s/%s, %d rays: the 8 blocks' image differs from the single block's",
               pvIntersectName(modes[q][0]), pvSamplingName(modes[q][1]), modes[q][2]);
    pvImageNix(a);
    pvImageNix(b);
  }
}

static void test_patch_refused(void **state) {
  pvhConfig c;
  pvhScene sc;
  (void)state;
  config(&c, tmpPath("b8.xyz"), tmpPath("b8.q"), "all", PV_ISECT_PATCH, PV_SAMPLE_FACE);
  assert_int_equal(pvhSceneLoad(&sc, &c), PV_ECONFIG);
  assert_non_null(strstr(pvErrMsg(), "multi-block"));
}

/* Two 3 x 3 x 3 blocks abutting at x = 2 (block 1's shared plane moved
   `nudge` float steps in +x) and a file's 1-to-1 records between them:
   the links of block 0's i-max side (its 4 faces) after
   pvMultiBlockNewConn. */
static pvMultiBlock *connBlocks(int nudge, int nconn, const pvConn1to1 *conn, pvGrid *g[2], pvField *f[2],
                                pvFacePlanes *fp[2]) {
  pvMultiBlock *mb = NULL;
  for (int b = 0; b < 2; b++) {
    assert_int_equal(pvGridNew(3, 3, 3, 0, &g[b]), PV_OK);
    assert_int_equal(pvFieldNew(3, 3, 3, &f[b]), PV_OK);
    assert_non_null(g[b]);
    assert_non_null(f[b]);
    for (int k = 0; k < 3; k++)
      for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++) {
          const size_t p = PV_PIDX(g[b], i, j, k);
          float x = (float)(2 * b + i);
          if (b == 1 && i == 0)
            for (int q = 0; q < nudge; q++) x = nextafterf(x, 10.0f);
          g[b]->xyz[3 * p] = x;
          g[b]->xyz[3 * p + 1] = (float)j;
          g[b]->xyz[3 * p + 2] = (float)k;
          f[b]->v[p] = 1;
        }
    pvGridBounds(g[b]);
    pvFieldRange(f[b]);
    assert_int_equal(pvFacePlanesMake(g[b], PV_PLANES_AUTO, &fp[b]), PV_OK);
  }
  assert_int_equal(pvMultiBlockNewConn(2, (const pvGrid *const *)g, (const pvField *const *)f,
                                       (const pvFacePlanes *const *)fp, NULL, NULL, nconn, conn, "test", &mb),
                   PV_OK);
  return mb;
}

static void connFree(pvMultiBlock *mb, pvGrid *g[2], pvField *f[2], pvFacePlanes *fp[2]) {
  pvMultiBlockNix(mb);
  for (int b = 0; b < 2; b++) {
    pvGridNix(g[b]);
    pvFieldNix(f[b]);
    pvFacePlanesNix(fp[b]);
  }
}

/* The file's connectivity where the points match nothing (a gap of one
   float), checked where they match (kept), and a record that is no face
   (ignored). */
static void test_conn1to1(void **state) {
  const pvConn1to1 same = {"a-b", 0, 1, {3, 1, 1, 3, 3, 3}, {1, 1, 1, 1, 3, 3}, {1, 2, 3}};
  const pvConn1to1 flipped = {"a-b", 0, 1, {3, 1, 1, 3, 3, 3}, {1, 3, 1, 1, 1, 3}, {1, -2, 3}};
  const pvConn1to1 interior = {"a-b", 0, 1, {2, 1, 1, 2, 3, 3}, {1, 1, 1, 1, 3, 3}, {1, 2, 3}};
  pvGrid *g[2];
  pvField *f[2];
  pvFacePlanes *fp[2];
  pvMultiBlock *mb;
  int quiet = pvWarnQuiet;
  (void)state;
  pvWarnQuiet = 1;
  /* points alone: 4 shared faces; one float apart: none */
  mb = connBlocks(0, 0, NULL, g, f, fp);
  assert_int_equal(mb->shared, 4);
  connFree(mb, g, f, fp);
  mb = connBlocks(1, 0, NULL, g, f, fp);
  assert_int_equal(mb->shared, 0);
  connFree(mb, g, f, fp);
  /* one float apart with the record: the 4 faces joined as it says, each
     to the cell across (same j, k) */
  for (int c = 0; c < 2; c++) {
    mb = connBlocks(1, 1, c ? &flipped : &same, g, f, fp);
    assert_int_equal(mb->shared, 4);
    for (int k = 0; k < 2; k++)
      for (int j = 0; j < 2; j++) {
        const pvLink *l = pvMultiBlockLink(&mb->blk[0], 1, j, k, 1);
        const int jd = c ? 1 - j : j;
        assert_int_equal(l->block, 1);
        assert_int_equal(l->face, 0);
        assert_int_equal(l->cell, PV_CIDX(g[1], 0, jd, k));
        const pvLink *r = pvMultiBlockLink(&mb->blk[1], 0, jd, k, 0);
        assert_int_equal(r->block, 0);
        assert_int_equal(r->cell, PV_CIDX(g[0], 1, j, k));
      }
    connFree(mb, g, f, fp);
  }
  /* the points match and the record pairs j reversed: the points kept */
  mb = connBlocks(0, 1, &flipped, g, f, fp);
  assert_int_equal(mb->shared, 4);
  for (int k = 0; k < 2; k++)
    for (int j = 0; j < 2; j++)
      assert_int_equal(pvMultiBlockLink(&mb->blk[0], 1, j, k, 1)->cell, PV_CIDX(g[1], 0, j, k));
  connFree(mb, g, f, fp);
  /* a record naming an interior plane: ignored */
  mb = connBlocks(1, 1, &interior, g, f, fp);
  assert_int_equal(mb->shared, 0);
  connFree(mb, g, f, fp);
  pvWarnQuiet = quiet;
}

static int teardownAll(void **state) {
  pvGridNix(G);
  pvSolutionNix(S);
  return teardownDir(state);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_split_same_crossings),
      cmocka_unit_test(test_formats_same_image),
      cmocka_unit_test(test_gap_reentry),
      cmocka_unit_test(test_overset_refused),
      cmocka_unit_test(test_other_modes),
      cmocka_unit_test(test_patch_refused),
      cmocka_unit_test(test_conn1to1),
  };
  return cmocka_run_group_tests(tests, setupDir, teardownAll);
}
