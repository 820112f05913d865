/*
** itembuf.c -- the item buffer: the grid's boundary faces drawn, in
** software, into a per-pixel list of the cells where each pixel's ray enters
** the grid, every fragment kept and sorted by ray parameter (so a ray finds
** where it enters the non-convex domain again); drawn serially (draw) or in
** parallel in bands of rows, bitwise alike.  What is drawn, the sample
** points and the watertight test: docs/DESIGN.md, "renderer/geom/itembuf.c".
*/
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "mproc.h"
#include "pvolvis.h"
#include "watertight.h"
#include "pvgeom.h"

/* One drawable boundary face. */
typedef struct {
  double sx[4], sy[4]; /* projected vertices */
  double nin[3];       /* inward normal (cross of diagonals, oriented) */
  pvPlane pl;          /* the walk's face plane */
  const float *P[4];   /* the vertices (watertight test) */
  int8_t outSign;      /* the face normal's outward sign for its cell */
  uint8_t tri;         /* the face model: 1 = two triangles */
  uint32_t cell;
  uint8_t face;
  int8_t hand;    /* the cell's handedness (pvFrag.hand) */
  uint16_t block; /* its block (multi-block scenes) */
} bface;

/* The faces of one block to draw: its grid, face planes, face model
   (watertight walks) and, in a multi-block scene, its links (the faces
   shared with another block are not drawn). */
typedef struct {
  const pvGrid *g;
  const pvFacePlanes *fp;
  const pvFaceModel *fm;
  const pvMbBlock *mbb;
  const pvMultiBlock *mb;
  int kOff;  /* a slab of a grid (data-parallel walk): its first point's k */
  int sides; /* the k-sides drawn: 0x10 low, 0x20 high (0x30: both, a whole grid) */
  /* with emit: each face handed to emit as it is made, none kept (the
     data-parallel fragments: no array of a slab's faces in memory) */
  void (*emit)(void *ctx, const bface *bf);
  void *ctx;
} ibSource;

static int edgeTopLeft(double dx, double dy) { return dy < 0 || (dy == 0 && dx > 0); }

/* Is (px,py) inside the triangle p0 p1 p2 under the top-left rule? */
static int triInside(double x0, double y0, double x1, double y1, double x2, double y2, double px, double py) {
  double area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
  if (area == 0 || !isfinite(area)) return 0;
  if (area < 0) {
    double t;
    t = x1;
    x1 = x2;
    x2 = t;
    t = y1;
    y1 = y2;
    y2 = t;
  }
  double xs[3] = {x0, x1, x2}, ys[3] = {y0, y1, y2};
  for (int e = 0; e < 3; e++) {
    double ax = xs[e], ay = ys[e], bx = xs[(e + 1) % 3], by = ys[(e + 1) % 3];
    double E = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
    if (E < 0) return 0;
    if (E == 0 && !edgeTopLeft(bx - ax, by - ay)) return 0;
  }
  return 1;
}

/* Does the ray of pixel centre (px,py) draw face bf, and with what t? */
static int fragOf(const bface *bf, const pvCamera *cam, double px, double py, double *t) {
  int in = triInside(bf->sx[0], bf->sy[0], bf->sx[1], bf->sy[1], bf->sx[2], bf->sy[2], px, py) ||
           triInside(bf->sx[0], bf->sy[0], bf->sx[2], bf->sy[2], bf->sx[3], bf->sy[3], px, py);
  if (!in) return 0;
  double dir[3];
  pvCameraRay(cam, px, py, dir);
  double dn = bf->nin[0] * dir[0] + bf->nin[1] * dir[1] + bf->nin[2] * dir[2];
  if (!(dn > 0)) return 0; /* leaving, grazing or degenerate */
  double nd = (double)bf->pl.n[0] * dir[0] + (double)bf->pl.n[1] * dir[1] + (double)bf->pl.n[2] * dir[2];
  double no = (double)bf->pl.n[0] * cam->eye[0] + (double)bf->pl.n[1] * cam->eye[1] +
              (double)bf->pl.n[2] * cam->eye[2];
  *t = (bf->pl.d - no) / nd;
  return isfinite(*t) && *t > 0;
}

/* The same for the watertight walk (fm != NULL): the ray of (px,py)
   enters the grid through the face's triangles by the walk's own test, t
   by the face's model (watertight.h); a face folded across the ray is
   entered through each of its two triangles (t[0] <= t[1]).  Returns the
   entries, 0 to 2. */
static int fragOfWtRay(const bface *bf, const pvCamera *cam, const double dir[3], const pvWtRay *rp,
                       double t[2]) {
  const pvWtRay r = *rp;
  float xy[4][2];
  double z[4];
  int sig[2], m, hit = 0;
  for (int q = 0; q < 4; q++) pvWtProject(&r, bf->P[q], xy[q], &z[q]);
  if (!(m = pvWtFaceHits(xy[0], xy[1], xy[2], xy[3], sig))) return 0;
  for (int q = 0; q < 2; q++) {
    if (!(m >> q & 1) || !(bf->outSign * pvWtDirSign(&r, sig[q]) < 0)) continue;
    const double za = z[0], zb = z[1 + q], zc = z[2 + q];
    const double lo = fmin(za, fmin(zb, zc)), hi = fmax(za, fmax(zb, zc));
    double tq = pvWtFaceT(bf->tri, &bf->pl, cam->eye, dir, bf->P[0], bf->P[1], bf->P[2], bf->P[3], q);
    tq = pvWtSettle(tq, lo, hi, lo);
    if (!(isfinite(tq) && tq > 0)) continue;
    t[hit++] = tq;
  }
  if (hit == 2 && t[1] < t[0]) {
    double u = t[0];
    t[0] = t[1];
    t[1] = u;
  }
  return hit;
}

/* fragOfWtRay for the ray of (px, py). */
static int fragOfWt(const bface *bf, const pvCamera *cam, double px, double py, double t[2]) {
  double dir[3];
  pvWtRay r;
  pvCameraRay(cam, px, py, dir);
  pvWtRaySet(&r, cam->eye, dir);
  return fragOfWtRay(bf, cam, dir, &r, t);
}

static int fragCmp(const void *pa, const void *pb) {
  const pvFrag *a = pa, *b = pb;
  if (a->t != b->t) return a->t < b->t ? -1 : 1;
  if (a->cell != b->cell) return a->cell < b->cell ? -1 : 1;
  if (a->face != b->face) return (int)a->face - (int)b->face;
  return (int)a->block - (int)b->block;
}

/* A face some of whose points are behind the eye (depth[q] <= 0): bf's sx,
   sy made the corners of the box of the projections of its part before
   the eye, that is of its points there and of the points of its edges and
   diagonals just before the eye's plane (at a depth of 1e-12 of the
   edge's; beyond the image, where faceBox clamps).  0 if none is finite. */
static int boxBeforeEye(const pvCamera *cam, double P[4][3], const double depth[4], bface *bf) {
  static const int ends[6][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}, {1, 3}};
  double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
  for (int q = 0; q < 4; q++)
    if (depth[q] > 0) {
      x0 = fmin(x0, bf->sx[q]);
      x1 = fmax(x1, bf->sx[q]);
      y0 = fmin(y0, bf->sy[q]);
      y1 = fmax(y1, bf->sy[q]);
    }
  for (int e = 0; e < 6; e++) {
    const int a = ends[e][0], b = ends[e][1];
    if ((depth[a] > 0) == (depth[b] > 0)) continue;
    const int f = depth[a] > 0 ? a : b, r = f == a ? b : a;
    const double eps = PV_ITEMBUF_EYE_CUT * (depth[f] - depth[r]);
    const double u = (depth[f] - eps) / (depth[f] - depth[r]);
    double X[3], sx, sy, z;
    for (int c = 0; c < 3; c++) X[c] = P[f][c] + u * (P[r][c] - P[f][c]);
    pvCameraProject(cam, X, &sx, &sy, &z);
    if (!(z > 0 && isfinite(sx) && isfinite(sy))) continue;
    x0 = fmin(x0, sx);
    x1 = fmax(x1, sx);
    y0 = fmin(y0, sy);
    y1 = fmax(y1, sy);
  }
  if (!(x0 <= x1 && y0 <= y1)) return 0;
  bf->sx[0] = bf->sx[3] = x0;
  bf->sx[1] = bf->sx[2] = x1;
  bf->sy[0] = bf->sy[1] = y0;
  bf->sy[2] = bf->sy[3] = y1;
  return 1;
}

/* Face `face` of cell (i,j,k) of source src projected into *bf; 0 if it
   is not drawn (behind the eye, not finite, or degenerate for the paper's
   rule). */
static int faceOf(const ibSource *src, int blk, const pvCamera *cam, int i, int j, int k, int face, bface *bf,
                  long *skipped) {
  const pvGrid *g = src->g;
  const pvFacePlanes *fp = src->fp;
  const pvFaceModel *fm = src->fm;
  size_t v[4];
  double P[4][3], cc[3], fc[3] = {0, 0, 0};
  int bad = 0, behind = 0, fam;
  double depth[4];
  pvFaceVertices(g, i, j, k, face, v);
  for (int q = 0; q < 4; q++) {
    for (int a = 0; a < 3; a++) {
      P[q][a] = g->xyz[3 * v[q] + a];
      fc[a] += 0.25 * P[q][a];
    }
    if (!isfinite(P[q][0] + P[q][1] + P[q][2])) bad = 1;
    pvCameraProject(cam, P[q], &bf->sx[q], &bf->sy[q], &depth[q]);
    if (!(depth[q] > 0)) behind++;
  }
  /* the paper's rule draws only faces wholly before the eye; the
     watertight walk's, every face some of which is (an eye near the
     boundary): its box is that of the part before the eye */
  if (bad || behind == 4 || (behind && (!fm || !boxBeforeEye(cam, P, depth, bf)))) {
    (*skipped)++;
    return 0;
  }
  /* cell centroid, for the inward orientation */
  pvCellCentroid(g, i, j, k, cc);
  double nn[3];
  pvFaceDiagNormal(g->xyz + 3 * v[0], g->xyz + 3 * v[1], g->xyz + 3 * v[2], g->xyz + 3 * v[3], nn);
  double s = nn[0] * (cc[0] - fc[0]) + nn[1] * (cc[1] - fc[1]) + nn[2] * (cc[2] - fc[2]);
  /* the paper's rule: the inward side is the cell centroid's (a
     degenerate face or cell is not drawn); the watertight walk's:
     the grid's handedness (facemodel.c), which a strongly twisted
     cell's centroid need not show */
  if (!fm && (s == 0 || !isfinite(s))) return 0;
  for (int a = 0; a < 3; a++) bf->nin[a] = s > 0 ? nn[a] : -nn[a];
  /* inward = -(outward sign of the face in a right-handed cell) x
     hand x nn, the outward signs being - + + - - + for faces 0..5 */
  bf->hand = (int8_t)(fm ? fm->hand : (face == 0 || face == 3 || face == 4) == (s > 0) ? 1 : -1);
  {
    size_t idx = pvFaceIndex(g, i, j, k, face, &fam);
    pvFacePlaneGet(fp, fam, idx, &bf->pl);
    bf->tri = fm ? fm->tri[fam][idx] : 0;
    bf->outSign = (int8_t)(pvFaceSideOut[face] * bf->hand);
    for (int q = 0; q < 4; q++) bf->P[q] = g->xyz + 3 * v[q];
  }
  bf->cell = (uint32_t)(PV_CIDX(g, i, j, k) + (size_t)src->kOff * (g->ni - 1) * (g->nj - 1));
  bf->face = (uint8_t)face;
  bf->block = (uint16_t)blk;
  return 1;
}

/* One face made (faceOf) into *out, or handed to src->emit: 1 if kept. */
static int collectOne(const ibSource *src, int blk, const pvCamera *cam, int i, int j, int k, int face,
                      bface *out, long *skipped) {
  if (!src->emit) return faceOf(src, blk, cam, i, j, k, face, out, skipped);
  bface one;
  if (faceOf(src, blk, cam, i, j, k, face, &one, skipped)) src->emit(src->ctx, &one);
  return 0;
}

/* Boundary cell (i,j,k)'s face `face` made (collectOne) unless another
   block's unblanked cell shares it (walked across) or its cell is
   blanked: 1 if kept. */
static int boundaryOne(const ibSource *src, int blk, const pvCamera *cam, int i, int j, int k, int face,
                       bface *out, long *skipped) {
  const pvGrid *g = src->g;
  const uint8_t *blank = src->mbb ? src->mbb->cellBlank : NULL;
  if (src->mbb) {
    /* shared with another block's unblanked cell: walked across */
    const pvLink *ln = pvMultiBlockLink(src->mbb, i, j, k, face);
    const uint8_t *ob = ln->block >= 0 ? src->mb->blk[ln->block].cellBlank : NULL;
    if (ln->block >= 0 && !(ob && ob[ln->cell])) return 0;
  }
  if (blank && blank[PV_CIDX(g, i, j, k)]) return 0;
  return collectOne(src, blk, cam, i, j, k, face, out, skipped);
}

/* The boundary cells of the sides drawn, in the serial order (side, then
   k, j, i): side f's first index in that order (start[f], start[6] all). */
static void boundaryStarts(const ibSource *src, size_t start[7]) {
  start[0] = 0;
  for (int face = 0; face < 6; face++) {
    int lo[3], hi[3];
    pvBoundaryCells(src->g, face, lo, hi);
    const int drawn = !(face >= 4 && !(src->sides & (0x10 << (face - 4))));
    start[face + 1] =
        start[face] +
        (drawn ? (size_t)(hi[0] - lo[0]) * (size_t)(hi[1] - lo[1]) * (size_t)(hi[2] - lo[2]) : 0);
  }
}

/* The set-up's parallel loop over the boundary cells: chunk c of
   IB_COLLECT_CHUNK cells writes its kept faces from out + its first
   cell's index on (never past the next chunk's first), with its count
   and its skipped faces; boundaryFaces closes the gaps in order. */
#define IB_COLLECT_CHUNK 2048
typedef struct {
  const ibSource *src;
  int blk;
  const pvCamera *cam;
  bface *out;
  size_t start[7];
  long *kept, *skipped; /* per chunk */
} collectJob;

static void collectChunk(void *ctx, size_t lo, size_t hi, size_t ch) {
  const collectJob *C = ctx;
  int face = 0;
  long n = 0, sk = 0;
  while (C->start[face + 1] <= lo) face++;
  int blo[3], bhi[3];
  pvBoundaryCells(C->src->g, face, blo, bhi);
  for (size_t q = lo; q < hi; q++) {
    while (q >= C->start[face + 1]) pvBoundaryCells(C->src->g, ++face, blo, bhi);
    const size_t r = q - C->start[face], ni = (size_t)(bhi[0] - blo[0]), nj = (size_t)(bhi[1] - blo[1]);
    const int i = blo[0] + (int)(r % ni), j = blo[1] + (int)(r / ni % nj), k = blo[2] + (int)(r / ni / nj);
    n += boundaryOne(C->src, C->blk, C->cam, i, j, k, face, C->out + lo + n, &sk);
  }
  C->kept[ch] = n;
  C->skipped[ch] = sk;
}

/* The boundary faces (boundaryOne over the sides drawn) into out, in the
   serial order, made on the set-up's threads; -1 where out of memory. */
static long boundaryFaces(const ibSource *src, int blk, const pvCamera *cam, bface *out, long *skipped) {
  collectJob C = {src, blk, cam, out, {0}, NULL, NULL};
  boundaryStarts(src, C.start);
  const size_t nc = pvParallelChunks(C.start[6], IB_COLLECT_CHUNK);
  C.kept = pvCalloc(nc ? nc : 1, sizeof *C.kept, "item buffer faces");
  C.skipped = pvCalloc(nc ? nc : 1, sizeof *C.skipped, "item buffer faces");
  if (!C.kept || !C.skipped) {
    free(C.kept);
    free(C.skipped);
    return -1;
  }
  pvParallelFor(C.start[6], IB_COLLECT_CHUNK, collectChunk, &C);
  long n = 0;
  for (size_t c = 0; c < nc; c++) {
    const size_t at = c * IB_COLLECT_CHUNK;
    if ((size_t)n != at && C.kept[c]) memmove(out + n, out + at, (size_t)C.kept[c] * sizeof *out);
    n += C.kept[c];
    *skipped += C.skipped[c];
  }
  free(C.kept);
  free(C.skipped);
  return n;
}

/* Collect the boundary faces, projected (of a slab: its k-sides only
   where they are the grid's, src->sides): in a multi-block scene those not
   shared with another block, and, where a block has IBLANK, the faces of
   its unblanked cells only, with the faces between its blanked and
   unblanked cells (a hole's surface, entered into the unblanked cell).
   Kept faces go into out on the set-up's threads (boundaryFaces), faces
   handed to src->emit one by one on this one; -1 where out of memory. */
static long collectFaces(const ibSource *src, int blk, const pvCamera *cam, bface *out, long *skipped) {
  const pvGrid *g = src->g;
  const uint8_t *blank = src->mbb ? src->mbb->cellBlank : NULL;
  const int ci = g->ni - 1, cj = g->nj - 1, ck = g->nk - 1;
  long n = 0;
  if (!src->emit) {
    if ((n = boundaryFaces(src, blk, cam, out, skipped)) < 0) return -1;
  } else
    for (int face = 0; face < 6; face++) {
      if (face >= 4 && !(src->sides & (0x10 << (face - 4)))) continue;
      int lo[3], hi[3];
      pvBoundaryCells(g, face, lo, hi);
      for (int k = lo[2]; k < hi[2]; k++)
        for (int j = lo[1]; j < hi[1]; j++)
          for (int i = lo[0]; i < hi[0]; i++)
            n += boundaryOne(src, blk, cam, i, j, k, face, out + n, skipped);
    }
  if (blank)
    for (int k = 0; k < ck; k++)
      for (int j = 0; j < cj; j++)
        for (int i = 0; i < ci; i++) {
          if (blank[PV_CIDX(g, i, j, k)]) continue;
          for (int face = 0; face < 6; face++) {
            int at[3] = {i, j, k};
            const int nc[3] = {ci, cj, ck}, ax = face >> 1;
            at[ax] += face & 1 ? 1 : -1;
            if (at[ax] < 0 || at[ax] >= nc[ax] || !blank[PV_CIDX(g, at[0], at[1], at[2])]) continue;
            n += collectOne(src, blk, cam, i, j, k, face, out + n, skipped);
          }
        }
  return n;
}

/* The most faces the sources can give (IBLANK holes' faces included). */
static long maxFacesOf(const ibSource *src, int nsrc) {
  long maxFaces = 0;
  for (int b = 0; b < nsrc; b++) {
    const pvGrid *g = src[b].g;
    const long ci = g->ni - 1, cj = g->nj - 1, ck = g->nk - 1;
    maxFaces += 2L * (cj * ck + ci * ck + ci * cj);
    if (src[b].mbb && src[b].mbb->cellBlank) maxFaces += 6L * ci * cj * ck; /* hole faces */
  }
  return maxFaces ? maxFaces : 1;
}

/* The pixels of the W x H image whose sample point can lie in face b's
   projected box: columns x0..x1, rows y0..y1; 0 if none. */
static int faceBox(const bface *b, int wt, int n, int W, int H, int *x0, int *x1, int *y0, int *y1) {
  double minx = b->sx[0], maxx = minx, miny = b->sy[0], maxy = miny;
  for (int q = 1; q < 4; q++) {
    if (b->sx[q] < minx) minx = b->sx[q];
    if (b->sx[q] > maxx) maxx = b->sx[q];
    if (b->sy[q] < miny) miny = b->sy[q];
    if (b->sy[q] > maxy) maxy = b->sy[q];
  }
  if (maxx < 0 || maxy < 0 || minx > W || miny > H) return 0;
  /* the pixels whose sample point can lie in the face's box: the
     centre (n = 1), or anywhere in the pixel */
  double fx0, fx1, fy0, fy1;
  if (wt) {
    /* the exact test decides: every pixel the projection's rounding
       could put inside */
    fx0 = floor(minx) - 1;
    fx1 = floor(maxx) + 1;
    fy0 = floor(miny) - 1;
    fy1 = floor(maxy) + 1;
  } else if (n == 1) {
    fx0 = ceil(minx - 0.5);
    fx1 = floor(maxx - 0.5);
    fy0 = ceil(miny - 0.5);
    fy1 = floor(maxy - 0.5);
  } else {
    fx0 = floor(minx);
    fx1 = floor(maxx);
    fy0 = floor(miny);
    fy1 = floor(maxy);
  }
  /* clamped to the image before the conversion (a face beside the
     eye's plane projects far beyond any int) */
  if (!(fx0 >= 0)) fx0 = 0;
  if (!(fy0 >= 0)) fy0 = 0;
  if (!(fx1 <= W - 1)) fx1 = W - 1;
  if (!(fy1 <= H - 1)) fy1 = H - 1;
  *x0 = (int)fx0;
  *x1 = (int)fx1;
  *y0 = (int)fy0;
  *y1 = (int)fy1;
  return *x0 <= *x1 && *y0 <= *y1;
}

/* A fragment as it is sent between ranks, or kept between the passes of
   a parallel drawing: its pixel and itself. */
typedef struct {
  uint32_t pixel;
  pvFrag fr;
} pixFrag;

/* The fragments a band's faces gave in pass 0, in the order drawn. */
typedef struct {
  pixFrag *f;
  size_t n, cap;
  int failed; /* no memory: the drawing fails */
} fragList;

/* The rays of a band's pixels (rows y0 .. y0 + rows - 1, each of W
   pixels) in ray space, made once for all the band's faces: what
   fragOfWt makes for each face (made for every pixel of the band: fewer
   instructions than making each on its first use). */
typedef struct {
  int y0, rows, W;
  double (*dir)[3];
  pvWtRay *ray;
} bandRays;

static int bandRaysMake(bandRays *br, const pvCamera *cam, int n, int s, int y0, int y1, int W) {
  const size_t np = (size_t)(y1 - y0 + 1) * W;
  if (np > (size_t)br->rows * br->W) {
    free(br->dir);
    free(br->ray);
    br->dir = malloc(np * sizeof *br->dir);
    br->ray = malloc(np * sizeof *br->ray);
    if (!br->dir || !br->ray) {
      br->rows = 0;
      return 0;
    }
  }
  br->y0 = y0;
  br->rows = y1 - y0 + 1;
  br->W = W;
  for (int y = y0; y <= y1; y++)
    for (int x = 0; x < W; x++) {
      const size_t q = (size_t)(y - y0) * W + x;
      double px, py;
      pvSamplePoint(x, y, s, n, &px, &py);
      pvCameraRay(cam, px, py, br->dir[q]);
      pvWtRaySet(&br->ray[q], cam->eye, br->dir[q]);
    }
  return 1;
}

/* Draw face b over columns x0..x1 of rows y0..y1: pass 0 counts each
   pixel's fragments in ib->start (and with keep, appends each to it),
   pass 1 stores them at cursor; br (or NULL): the watertight test's rays
   of those rows, made beforehand. */
static void drawFace(const bface *b, int wt, const pvCamera *cam, int n, int s, pvItemBuffer *ib,
                     uint32_t *cursor, int pass, int x0, int x1, int y0, int y1, fragList *keep,
                     const bandRays *br) {
  const int W = ib->width;
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++) {
      double t[2] = {0, 0}, px, py;
      int nt;
      if (wt && br) {
        const size_t q = (size_t)(y - br->y0) * br->W + x;
        nt = fragOfWtRay(b, cam, br->dir[q], &br->ray[q], t);
      } else {
        pvSamplePoint(x, y, s, n, &px, &py);
        nt = wt ? fragOfWt(b, cam, px, py, t) : fragOf(b, cam, px, py, t);
      }
      if (!nt) continue;
      size_t p = (size_t)y * W + x;
      for (int e = 0; e < nt; e++) {
        pvFrag fr;
        memset(&fr, 0, sizeof fr);
        fr.t = t[e];
        fr.cell = b->cell;
        fr.face = b->face;
        fr.hand = b->hand;
        fr.block = b->block;
        if (pass == 1) {
          ib->frag[cursor[p]++] = fr;
          continue;
        }
        ib->start[p]++;
        if (!keep) continue;
        if (keep->n == keep->cap) {
          const size_t cap = keep->cap ? 2 * keep->cap : 256;
          pixFrag *grown = realloc(keep->f, cap * sizeof *grown);
          if (!grown) {
            keep->failed = 1;
            return;
          }
          keep->f = grown;
          keep->cap = cap;
        }
        keep->f[keep->n].pixel = (uint32_t)p;
        keep->f[keep->n++].fr = fr;
      }
    }
}

/* Sort pixel p's fragments and drop repeats of one face at one t (a folded
   quad drawn twice), in place; returns how many are kept. */
static uint32_t sortPixel(pvItemBuffer *ib, size_t p) {
  const uint32_t b0 = ib->start[p], e = ib->start[p + 1];
  uint32_t w = b0;
  qsort(ib->frag + b0, e - b0, sizeof(pvFrag), fragCmp);
  for (uint32_t q = b0; q < e; q++) {
    const pvFrag *fr = &ib->frag[q];
    int dup = 0;
    for (uint32_t r = b0; r < w; r++)
      if (ib->frag[r].cell == fr->cell && ib->frag[r].face == fr->face && ib->frag[r].t == fr->t &&
          ib->frag[r].block == fr->block)
        dup = 1;
    if (!dup) ib->frag[w++] = *fr;
  }
  return w - b0;
}

/* Pass 0's counts in ib->start made offsets (ib->start[npix] the total),
   and room for that many fragments. */
static int fragOffsets(pvItemBuffer *ib, size_t npix) {
  size_t total = 0;
  for (size_t p = 0; p < npix; p++) {
    uint32_t c = ib->start[p];
    ib->start[p] = (uint32_t)total;
    total += c;
  }
  ib->start[npix] = (uint32_t)total;
  if (total >= 0xffffffffu) return pvErrSet(PV_ERESOURCE, "item buffer: %zu fragments, too many", total);
  ib->nfrag = total;
  ib->frag = pvMalloc(total ? total : 1, sizeof(pvFrag), "item buffer fragments");
  return ib->frag ? PV_OK : PV_ERESOURCE;
}

/* Close the gaps sortPixel left: pixel p keeps its first kept[p]
   fragments, moved down to follow the pixel before. */
static void closeGaps(pvItemBuffer *ib, const uint32_t *kept, size_t npix) {
  size_t w = 0;
  for (size_t p = 0; p < npix; p++) {
    const uint32_t b0 = ib->start[p], k = kept[p];
    ib->start[p] = (uint32_t)w;
    memmove(ib->frag + w, ib->frag + b0, (size_t)k * sizeof(pvFrag));
    w += k;
  }
  ib->start[npix] = (uint32_t)w;
  ib->nfrag = w;
}

/* A new item buffer of W x H pixels with no fragments yet (its counts
   zeroed), or NULL (out of memory, said). */
static pvItemBuffer *ibNew(int W, int H, long skipped) {
  pvItemBuffer *ib = pvCalloc(1, sizeof *ib, "item buffer");
  if (!ib) return NULL;
  ib->width = W;
  ib->height = H;
  ib->skippedFaces = skipped;
  if (!(ib->start = pvCalloc((size_t)W * H + 1, sizeof(uint32_t), "item buffer"))) {
    pvItemBufferNix(ib);
    return NULL;
  }
  return ib;
}

/* Once each pixel's fragments are counted: their offsets, and a cursor at
   each pixel's first slot (to be freed), or NULL with *rc set. */
static uint32_t *ibCursor(pvItemBuffer *ib, size_t npix, int *rc) {
  uint32_t *cursor;
  if ((*rc = fragOffsets(ib, npix))) return NULL;
  *rc = PV_ERESOURCE;
  if (!(cursor = pvMalloc(npix ? npix : 1, sizeof(uint32_t), "item buffer"))) return NULL;
  memcpy(cursor, ib->start, npix * sizeof(uint32_t));
  return cursor;
}

/* The end of a build: on rc = PV_OK each pixel's fragments sorted, the
   repeats of one face at one t dropped (a folded quad drawn twice) and
   ib handed out; otherwise ib freed.  The cursor is freed; rc returned. */
static int ibDone(pvItemBuffer *ib, uint32_t *cursor, size_t npix, int rc, pvItemBuffer **out) {
  if (rc == PV_OK) {
    for (size_t p = 0; p < npix; p++) cursor[p] = sortPixel(ib, p);
    closeGaps(ib, cursor, npix);
    *out = ib;
  } else
    pvItemBufferNix(ib);
  free(cursor);
  return rc;
}

/* The item buffer of stratum s of n x n (n = 1: the pixel centres) from
   the nb collected faces bf (wt: drawn by the watertight test), on this
   thread: the reference the parallel drawing (pvItemBufferDraw) equals. */
static int draw(const bface *bf, long nb, long skipped, int wt, const pvCamera *cam, int n, int s,
                pvItemBuffer **out) {
  const int W = cam->width, H = cam->height;
  const size_t npix = (size_t)W * H;
  uint32_t *cursor = NULL;
  int rc = PV_ERESOURCE;
  pvItemBuffer *ib = ibNew(W, H, skipped);
  if (!ib) return PV_ERESOURCE;

  /* two passes over the faces: count, then fill */
  for (int pass = 0; pass < 2; pass++) {
    if (pass == 1) {
      if (!(cursor = ibCursor(ib, npix, &rc))) goto fail;
    }
    for (long f = 0; f < nb; f++) {
      int x0, x1, y0, y1;
      if (faceBox(&bf[f], wt, n, W, H, &x0, &x1, &y0, &y1))
        drawFace(&bf[f], wt, cam, n, s, ib, cursor, pass, x0, x1, y0, y1, NULL, NULL);
    }
  }
  return ibDone(ib, cursor, npix, PV_OK, out);
fail:
  return ibDone(ib, cursor, npix, rc, out);
}

/* The item buffer of the sources' boundary faces. */
static int build(const ibSource *src, int nsrc, const pvCamera *cam, int n, int s, pvItemBuffer **out) {
  long nb = 0, skipped = 0;
  bface *bf;
  int rc;
  for (int b = 0; b < nsrc; b++)
    if (pvGridCells(src[b].g) >= 0xffffffffu)
      return pvErrSet(PV_ERESOURCE, "grid has %zu cells: the item buffer holds at most 2^32-1",
                      pvGridCells(src[b].g));
  if (!(bf = pvMalloc((size_t)maxFacesOf(src, nsrc), sizeof *bf, "item buffer faces"))) return PV_ERESOURCE;
  for (int b = 0; b < nsrc; b++) {
    const long nf = collectFaces(&src[b], b, cam, bf + nb, &skipped);
    if (nf < 0) {
      free(bf);
      return PV_ERESOURCE;
    }
    nb += nf;
  }
  rc = draw(bf, nb, skipped, src[0].fm != NULL, cam, n, s, out);
  free(bf);
  return rc;
}

size_t pvItemFragBytes(void) { return sizeof(pixFrag); }

/* The fragments of faces as they are made (pvItemFragsOfSlab). */
typedef struct {
  const pvCamera *cam;
  int n, s, wt;
  pixFrag *out;
  size_t m, cap;
  int failed;
} fragSink;

static void emitFrags(void *ctx, const bface *b) {
  fragSink *F = ctx;
  const int W = F->cam->width, H = F->cam->height;
  int x0, x1, y0, y1;
  if (F->failed || !faceBox(b, F->wt, F->n, W, H, &x0, &x1, &y0, &y1)) return;
  /* drawFace's pixels and fragments, each kept with its pixel */
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++) {
      double t[2] = {0, 0}, px, py;
      pvSamplePoint(x, y, F->s, F->n, &px, &py);
      const int nt = F->wt ? fragOfWt(b, F->cam, px, py, t) : fragOf(b, F->cam, px, py, t);
      for (int e = 0; e < nt; e++) {
        if (F->m == F->cap) {
          pixFrag *grown = realloc(F->out, 2 * F->cap * sizeof *F->out);
          if (!grown) {
            F->failed = 1;
            return;
          }
          F->out = grown;
          F->cap *= 2;
        }
        pixFrag *r = &F->out[F->m++];
        memset(r, 0, sizeof *r);
        r->pixel = (uint32_t)((size_t)y * W + x);
        r->fr.t = t[e];
        r->fr.cell = b->cell;
        r->fr.face = b->face;
        r->fr.hand = b->hand;
        r->fr.block = b->block;
      }
    }
}

int pvItemFragsOfSlab(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam,
                      const pvSlab *slab, int n, int s, void **frags, long *nfrags, long *skipped) {
  fragSink F = {cam, n, s, fm != NULL, NULL, 0, 1024, 0};
  const ibSource src = {g,
                        fp,
                        fm,
                        NULL,
                        NULL,
                        slab->k0,
                        (slab->k0 == 0 ? 0x10 : 0) | (slab->k1 == slab->nk - 1 ? 0x20 : 0),
                        emitFrags,
                        &F};
  *frags = NULL;
  *nfrags = 0;
  *skipped = 0;
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  if (!(F.out = pvMalloc(F.cap, sizeof *F.out, "item buffer fragments"))) return PV_ERESOURCE;
  (void)collectFaces(&src, 0, cam, NULL, skipped);
  if (F.failed) {
    free(F.out);
    return pvErrSet(PV_ERESOURCE, "item buffer fragments: cannot allocate %zu", 2 * F.cap);
  }
  *frags = F.out;
  *nfrags = (long)F.m;
  return PV_OK;
}

int pvItemBufferOfFrags(const void *frags, long nfrags, long skipped, size_t cells, const pvCamera *cam,
                        pvItemBuffer **out) {
  const int W = cam->width, H = cam->height;
  const size_t npix = (size_t)W * H;
  const pixFrag *pf = frags;
  uint32_t *cursor = NULL;
  int rc = PV_ERESOURCE;
  if (cells >= 0xffffffffu)
    return pvErrSet(PV_ERESOURCE, "grid has %zu cells: the item buffer holds at most 2^32-1", cells);
  pvItemBuffer *ib = ibNew(W, H, skipped);
  if (!ib) return PV_ERESOURCE;
  /* draw's two passes over the fragments instead of the faces, then its
     sort and de-duplication: the same item buffer whatever their order */
  for (long q = 0; q < nfrags; q++) {
    if (pf[q].pixel >= npix) {
      rc =
          pvErrSet(PV_EINTERNAL, "item buffer: a fragment of pixel %u in an image of %zu", pf[q].pixel, npix);
      goto fail;
    }
    ib->start[pf[q].pixel]++;
  }
  if (!(cursor = ibCursor(ib, npix, &rc))) goto fail;
  for (long q = 0; q < nfrags; q++) ib->frag[cursor[pf[q].pixel]++] = pf[q].fr;
  return ibDone(ib, cursor, npix, PV_OK, out);
fail:
  return ibDone(ib, cursor, npix, rc, out);
}

/* ------------------------------------------------ drawn in parallel */

/* The shared state of a parallel drawing: the faces binned by bands of
   PV_ITEMBUF_BAND_ROWS rows (each band's faces in the serial order), the
   item buffer being filled.  A band's pixels are written only by the
   thread that drew the band, so nothing is locked. */
typedef struct {
  const bface *bf;
  const pvFaceModel *fm;
  const pvCamera *cam;
  int n, s, nbands;
  int (*box)[4];   /* per face: x0 x1 y0 y1 */
  long *bandStart; /* nbands + 1 offsets into bandFace */
  long *bandFace;
  pvItemBuffer *ib;
  uint32_t *cursor; /* pass 1: each pixel's next slot, then its kept count */
  fragList *kept;   /* per band: pass 0's fragments, which pass 1 stores */
  long dups;        /* fragments dropped as repeats (m_lock) */
} drawJob;

/* One thread's share of a pass: bands dealt by m_next; pass 0 draws the
   band's faces, counting each pixel's fragments and keeping them in the
   order drawn, pass 1 stores those (no face drawn twice), sorts and
   de-duplicates each pixel's fragments. */
static void drawBands(drawJob *job, void *passp) {
  const int pass = (int)(intptr_t)passp, W = job->ib->width, H = job->ib->height;
  long dups = 0;
  unsigned b;
  bandRays br = {0, 0, 0, NULL, NULL};
  while ((b = m_next()) < (unsigned)job->nbands) {
    const int r0 = (int)b * PV_ITEMBUF_BAND_ROWS,
              r1 = r0 + PV_ITEMBUF_BAND_ROWS - 1 < H - 1 ? r0 + PV_ITEMBUF_BAND_ROWS - 1 : H - 1;
    fragList *kl = &job->kept[b];
    if (pass == 0) {
      /* the watertight test's rays of the band's pixels, where it has faces */
      const int rays = job->fm && job->bandStart[b + 1] > job->bandStart[b];
      if (rays && !bandRaysMake(&br, job->cam, job->n, job->s, r0, r1, W)) {
        kl->failed = 1;
        continue;
      }
      for (long q = job->bandStart[b]; q < job->bandStart[b + 1] && !kl->failed; q++) {
        const long f = job->bandFace[q];
        const int *bx = job->box[f];
        drawFace(&job->bf[f], job->fm != NULL, job->cam, job->n, job->s, job->ib, job->cursor, 0, bx[0],
                 bx[1], bx[2] > r0 ? bx[2] : r0, bx[3] < r1 ? bx[3] : r1, kl, rays ? &br : NULL);
      }
    } else
      for (size_t q = 0; q < kl->n; q++) job->ib->frag[job->cursor[kl->f[q].pixel]++] = kl->f[q].fr;
    if (pass == 1)
      for (size_t p = (size_t)r0 * W; p < (size_t)(r1 + 1) * W; p++) {
        job->cursor[p] = sortPixel(job->ib, p);
        dups += (long)(job->ib->start[p + 1] - job->ib->start[p]) - (long)job->cursor[p];
      }
  }
  free(br.dir);
  free(br.ray);
  if (dups) {
    m_lock();
    job->dups += dups;
    m_unlock();
  }
}

static void keptNix(fragList *kept, int nbands) {
  if (!kept) return;
  for (int b = 0; b < nbands; b++) free(kept[b].f);
  free(kept);
}

static int forkPass(drawJob *job, int threads, int pass) {
  if (m_set_procs(threads) || m_fork(drawBands, job, (void *)(intptr_t)pass)) return PV_ERESOURCE;
  return PV_OK;
}

int pvItemBufferDraw(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam,
                     int n, int s, int threads, pvItemBuffer **out) {
  int W = cam->width, H = cam->height;
  const ibSource src = {g, fp, fm, NULL, NULL, 0, 0x30, NULL, NULL};
  long maxFaces = maxFacesOf(&src, 1);
  drawJob job;
  long nb, skipped = 0;
  int rc = PV_ERESOURCE;
  const size_t npix = (size_t)W * H;

  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  if (threads < 1 || threads > PV_MAX_PROCS)
    return pvErrSet(PV_EARG, "item buffer: threads %d: expected 1 to %d", threads, PV_MAX_PROCS);
  if (pvGridCells(g) >= 0xffffffffu)
    return pvErrSet(PV_ERESOURCE, "grid has %zu cells: the item buffer holds at most 2^32-1", pvGridCells(g));
  memset(&job, 0, sizeof job);
  job.fm = fm;
  job.cam = cam;
  job.n = n;
  job.s = s;
  job.nbands = (H + PV_ITEMBUF_BAND_ROWS - 1) / PV_ITEMBUF_BAND_ROWS;
  bface *bf = pvMalloc((size_t)maxFaces, sizeof *bf, "item buffer faces");
  job.box = pvMalloc((size_t)maxFaces, sizeof *job.box, "item buffer faces");
  job.bandStart = pvCalloc((size_t)job.nbands + 1, sizeof *job.bandStart, "item buffer bands");
  job.ib = pvCalloc(1, sizeof *job.ib, "item buffer");
  job.kept = pvCalloc((size_t)job.nbands, sizeof *job.kept, "item buffer bands");
  if (!bf || !job.box || !job.bandStart || !job.ib || !job.kept) goto fail;
  job.bf = bf;
  job.ib->width = W;
  job.ib->height = H;
  job.ib->start = pvCalloc(npix + 1, sizeof(uint32_t), "item buffer");
  job.cursor = pvMalloc(npix ? npix : 1, sizeof(uint32_t), "item buffer");
  if (!job.ib->start || !job.cursor) goto fail;
  /* the faces made on the draw's threads (where no m_fork runs already) */
  (void)m_set_procs(threads);
  if ((nb = collectFaces(&src, 0, cam, bf, &skipped)) < 0) goto fail;
  job.ib->skippedFaces = skipped;

  /* every face's pixel box, and the faces of each band in face order */
  for (long f = 0; f < nb; f++) {
    int *bx = job.box[f];
    if (!faceBox(&bf[f], fm != NULL, n, W, H, &bx[0], &bx[1], &bx[2], &bx[3])) {
      bx[2] = 1;
      bx[3] = 0;
      continue;
    }
    for (int b = bx[2] / PV_ITEMBUF_BAND_ROWS; b <= bx[3] / PV_ITEMBUF_BAND_ROWS; b++) job.bandStart[b + 1]++;
  }
  for (int b = 0; b < job.nbands; b++) job.bandStart[b + 1] += job.bandStart[b];
  job.bandFace = pvMalloc(job.bandStart[job.nbands] ? (size_t)job.bandStart[job.nbands] : 1,
                          sizeof *job.bandFace, "item buffer bands");
  if (!job.bandFace) goto fail;
  {
    long *fill = pvMalloc((size_t)job.nbands, sizeof *fill, "item buffer bands");
    if (!fill) goto fail;
    memcpy(fill, job.bandStart, (size_t)job.nbands * sizeof *fill);
    for (long f = 0; f < nb; f++)
      for (int b = job.box[f][2] / PV_ITEMBUF_BAND_ROWS;
           job.box[f][2] <= job.box[f][3] && b <= job.box[f][3] / PV_ITEMBUF_BAND_ROWS; b++)
        job.bandFace[fill[b]++] = f;
    free(fill);
  }

  /* count, offsets, store and sort: the serial drawing's fragments, pixel
     by pixel, in its order */
  if ((rc = forkPass(&job, threads, 0))) goto fail;
  for (int b = 0; b < job.nbands; b++)
    if (job.kept[b].failed) {
      rc = pvErrSet(PV_ERESOURCE, "item buffer: no memory for band %d's fragments", b);
      goto fail;
    }
  if ((rc = fragOffsets(job.ib, npix))) goto fail;
  memcpy(job.cursor, job.ib->start, npix * sizeof(uint32_t));
  if ((rc = forkPass(&job, threads, 1))) goto fail;
  if (job.dups) closeGaps(job.ib, job.cursor, npix); /* the gaps the repeats left */
  keptNix(job.kept, job.nbands);
  free(bf);
  free(job.box);
  free(job.bandStart);
  free(job.bandFace);
  free(job.cursor);
  *out = job.ib;
  return PV_OK;
fail:
  keptNix(job.kept, job.nbands);
  free(bf);
  free(job.box);
  free(job.bandStart);
  free(job.bandFace);
  free(job.cursor);
  pvItemBufferNix(job.ib);
  return rc;
}

int pvItemBufferNew(const pvGrid *g, const pvFacePlanes *fp, const pvCamera *cam, pvItemBuffer **out) {
  const ibSource src = {g, fp, NULL, NULL, NULL, 0, 0x30, NULL, NULL};
  return build(&src, 1, cam, 1, 0, out);
}

int pvItemBufferBuild(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam,
                      int n, int s, pvItemBuffer **out) {
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  const ibSource src = {g, fp, fm, NULL, NULL, 0, 0x30, NULL, NULL};
  return build(&src, 1, cam, n, s, out);
}

int pvItemBufferBuildBlocks(const pvMultiBlock *mb, int watertight, const pvCamera *cam, int n, int s,
                            pvItemBuffer **out) {
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  ibSource *src = pvMalloc((size_t)mb->nb, sizeof *src, "item buffer blocks");
  if (!src) return PV_ERESOURCE;
  for (int b = 0; b < mb->nb; b++) {
    const pvMbBlock *B = &mb->blk[b];
    src[b].g = B->grid;
    src[b].fp = B->planes;
    src[b].fm = watertight ? B->model : NULL;
    src[b].mbb = B;
    src[b].mb = mb;
    src[b].kOff = 0;
    src[b].sides = 0x30;
    src[b].emit = NULL;
    src[b].ctx = NULL;
    if (watertight && !B->model) {
      free(src);
      return pvErrSet(PV_EINTERNAL, "item buffer: block %s has no face model for the watertight walk",
                      B->name);
    }
  }
  int rc = build(src, mb->nb, cam, n, s, out);
  free(src);
  return rc;
}

int pvItemBufferNewStratum(const pvGrid *g, const pvFacePlanes *fp, const pvCamera *cam, int n, int s,
                           pvItemBuffer **out) {
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  const ibSource src = {g, fp, NULL, NULL, NULL, 0, 0x30, NULL, NULL};
  return build(&src, 1, cam, n, s, out);
}

void pvItemBufferNix(pvItemBuffer *ib) {
  if (!ib) return;
  free(ib->start);
  free(ib->frag);
  free(ib);
}
