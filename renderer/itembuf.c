/*
** itembuf.c -- the item buffer: the grid's boundary faces drawn, in
** software, into a per-pixel list of the cells where each pixel's ray
** enters the grid.  The paper drew the boundary quadrilaterals into the
** workstation's Z-buffer with i, j, k as red, green, blue and read back the
** nearest; we keep every entering fragment, sorted by ray parameter, so a
** ray that leaves the non-convex blunt-fin domain finds where it enters
** again further on (and a ray crossing a periodic seam re-enters at once).
**
** Each boundary quadrilateral a b c d is projected with the camera model and
** drawn as the triangles a b c and a c d with the top-left fill rule, so a
** pixel centre on an edge shared by two faces is drawn by exactly one.
** A fragment is kept when the ray enters the grid there (the face's inward
** normal points along the ray); its ray parameter is taken on the face plane
** that the walk uses, so the walk starts exactly on its entry plane.
**
** Several rays per pixel (walkmodes.c): the item buffer of stratum s holds,
** for each pixel, the fragments of the ray through that pixel's sample
** point of stratum s (stratify.c) instead of its centre; one is built per
** stratum, by the same drawing with the sample point in place of the
** centre.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pvolvis.h"
#include "watertight.h"

/* One drawable boundary face. */
typedef struct {
  double sx[4], sy[4];   /* projected vertices */
  double nin[3];         /* inward normal (cross of diagonals, oriented) */
  pvPlane pl;            /* the walk's face plane */
  const float *P[4];     /* the vertices (watertight test) */
  int8_t outSign;        /* the face normal's outward sign for its cell */
  uint8_t tri;           /* the face model: 1 = two triangles */
  uint32_t cell;
  uint8_t face;
  int8_t hand;           /* the cell's handedness (pvFrag.hand) */
} bface;

static int edgeTopLeft(double dx, double dy) { return dy < 0 || (dy == 0 && dx > 0); }

/* Is (px,py) inside the triangle p0 p1 p2 under the top-left rule? */
static int triInside(double x0, double y0, double x1, double y1, double x2, double y2,
                     double px, double py) {
  double area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
  if (area == 0 || !isfinite(area)) return 0;
  if (area < 0) { double t; t = x1; x1 = x2; x2 = t; t = y1; y1 = y2; y2 = t; }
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
  double no = (double)bf->pl.n[0] * cam->eye[0] + (double)bf->pl.n[1] * cam->eye[1] + (double)bf->pl.n[2] * cam->eye[2];
  *t = (bf->pl.d - no) / nd;
  return isfinite(*t) && *t > 0;
}

/* The same for the watertight walk (fm != NULL): the ray of (px,py)
   enters the grid through the face's triangles by the walk's own test, t
   by the face's model (watertight.h); a face folded across the ray is
   entered through each of its two triangles (t[0] <= t[1]).  Returns the
   entries, 0 to 2. */
static int fragOfWt(const bface *bf, const pvCamera *cam, double px, double py, double t[2]) {
  double dir[3];
  pvWtRay r;
  float xy[4][2];
  double z[4];
  int sig[2], m, hit = 0;
  pvCameraRay(cam, px, py, dir);
  pvWtRaySet(&r, cam->eye, dir);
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
  if (hit == 2 && t[1] < t[0]) { double u = t[0]; t[0] = t[1]; t[1] = u; }
  return hit;
}

static int fragCmp(const void *pa, const void *pb) {
  const pvFrag *a = pa, *b = pb;
  if (a->t != b->t) return a->t < b->t ? -1 : 1;
  if (a->cell != b->cell) return a->cell < b->cell ? -1 : 1;
  return (int)a->face - (int)b->face;
}

/* Collect the boundary faces, projected: of the whole grid g (kOff 0,
   sides 0x30), or of a slab of it, g holding its points from k = kOff on,
   with its low and high k-sides (0x10, 0x20) only where they are the
   grid's. */
static long collectFaces(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam,
                         int kOff, int sides, bface *out, long *skipped) {
  int ci = g->ni - 1, cj = g->nj - 1, ck = g->nk - 1;
  long n = 0;
  *skipped = 0;
  for (int face = 0; face < 6; face++) {
    int a0 = face / 2; /* the index direction fixed on this side */
    if (face >= 4 && !(sides & (0x10 << (face - 4)))) continue;
    int lo[3] = {0, 0, 0}, hi[3] = {ci, cj, ck};
    if (face % 2 == 0) hi[a0] = 1; else lo[a0] = hi[a0] - 1;
    for (int k = lo[2]; k < hi[2]; k++)
      for (int j = lo[1]; j < hi[1]; j++)
        for (int i = lo[0]; i < hi[0]; i++) {
          bface *bf = &out[n];
          size_t v[4];
          double P[4][3], cc[3] = {0, 0, 0}, fc[3] = {0, 0, 0};
          int bad = 0, fam;
          pvFaceVertices(g, i, j, k, face, v);
          for (int q = 0; q < 4; q++) {
            double depth;
            for (int a = 0; a < 3; a++) { P[q][a] = g->xyz[3 * v[q] + a]; fc[a] += 0.25 * P[q][a]; }
            if (!isfinite(P[q][0] + P[q][1] + P[q][2])) bad = 1;
            pvCameraProject(cam, P[q], &bf->sx[q], &bf->sy[q], &depth);
            if (!(depth > 0)) bad = 1;
          }
          if (bad) { (*skipped)++; continue; }
          /* cell centroid, for the inward orientation */
          for (int dk = 0; dk < 2; dk++)
            for (int dj = 0; dj < 2; dj++)
              for (int di = 0; di < 2; di++)
                for (int a = 0; a < 3; a++)
                  cc[a] += 0.125 * g->xyz[3 * PV_PIDX(g, i + di, j + dj, k + dk) + a];
          double nn[3];
          pvFaceDiagNormal(g->xyz + 3 * v[0], g->xyz + 3 * v[1], g->xyz + 3 * v[2], g->xyz + 3 * v[3], nn);
          double s = nn[0] * (cc[0] - fc[0]) + nn[1] * (cc[1] - fc[1]) + nn[2] * (cc[2] - fc[2]);
          /* the paper's rule: the inward side is the cell centroid's (a
             degenerate face or cell is not drawn); the watertight walk's:
             the grid's handedness (facemodel.c), which a strongly twisted
             cell's centroid need not show */
          if (!fm && (s == 0 || !isfinite(s))) continue;
          for (int a = 0; a < 3; a++) bf->nin[a] = s > 0 ? nn[a] : -nn[a];
          /* inward = -(outward sign of the face in a right-handed cell) x
             hand x nn, the outward signs being - + + - - + for faces 0..5 */
          bf->hand = (int8_t)(fm ? fm->hand : (face == 0 || face == 3 || face == 4) == (s > 0) ? 1 : -1);
          {
            size_t idx = pvFaceIndex(g, i, j, k, face, &fam);
            bf->pl = fp->fam[fam][idx];
            bf->tri = fm ? fm->tri[fam][idx] : 0;
            bf->outSign = (int8_t)(pvFaceSideOut[face] * bf->hand);
            for (int q = 0; q < 4; q++) bf->P[q] = g->xyz + 3 * v[q];
          }
          bf->cell = (uint32_t)(PV_CIDX(g, i, j, k) + (size_t)kOff * ci * cj);
          bf->face = (uint8_t)face;
          n++;
        }
  }
  return n;
}

/* The item buffer of stratum s of n x n (n = 1: the pixel centres) from
   the nb collected faces bf. */
static int draw(const bface *bf, long nb, long skipped, const pvFaceModel *fm, const pvCamera *cam, int n, int s,
                pvItemBuffer **out) {
  int W = cam->width, H = cam->height;
  pvItemBuffer *ib = NULL;
  int rc = PV_ERESOURCE;

  ib = pvCalloc(1, sizeof *ib, "item buffer");
  if (!ib) goto fail;
  ib->width = W; ib->height = H;
  ib->start = pvCalloc((size_t)W * H + 1, sizeof(uint32_t), "item buffer");
  if (!ib->start) goto fail;
  ib->skippedFaces = skipped;

  /* two passes over the faces: count, then fill */
  for (int pass = 0; pass < 2; pass++) {
    uint32_t *cursor = NULL;
    if (pass == 1) {
      size_t total = 0;
      for (size_t p = 0; p < (size_t)W * H; p++) { uint32_t c = ib->start[p]; ib->start[p] = (uint32_t)total; total += c; }
      ib->start[(size_t)W * H] = (uint32_t)total;
      if (total >= 0xffffffffu) { rc = pvErrSet(PV_ERESOURCE, "item buffer: %zu fragments, too many", total); goto fail; }
      ib->nfrag = total;
      ib->frag = pvMalloc(total ? total : 1, sizeof(pvFrag), "item buffer fragments");
      cursor = pvMalloc((size_t)W * H, sizeof(uint32_t), "item buffer");
      if (!ib->frag || !cursor) { free(cursor); goto fail; }
      memcpy(cursor, ib->start, (size_t)W * H * sizeof(uint32_t));
    }
    for (long f = 0; f < nb; f++) {
      const bface *b = &bf[f];
      double minx = b->sx[0], maxx = minx, miny = b->sy[0], maxy = miny;
      for (int q = 1; q < 4; q++) {
        if (b->sx[q] < minx) minx = b->sx[q];
        if (b->sx[q] > maxx) maxx = b->sx[q];
        if (b->sy[q] < miny) miny = b->sy[q];
        if (b->sy[q] > maxy) maxy = b->sy[q];
      }
      if (maxx < 0 || maxy < 0 || minx > W || miny > H) continue;
      /* the pixels whose sample point can lie in the face's box: the
         centre (n = 1), or anywhere in the pixel */
      double fx0, fx1, fy0, fy1;
      if (fm) {
        /* the exact test decides: every pixel the projection's rounding
           could put inside */
        fx0 = floor(minx) - 1; fx1 = floor(maxx) + 1;
        fy0 = floor(miny) - 1; fy1 = floor(maxy) + 1;
      } else if (n == 1) {
        fx0 = ceil(minx - 0.5); fx1 = floor(maxx - 0.5);
        fy0 = ceil(miny - 0.5); fy1 = floor(maxy - 0.5);
      } else {
        fx0 = floor(minx); fx1 = floor(maxx);
        fy0 = floor(miny); fy1 = floor(maxy);
      }
      /* clamped to the image before the conversion (a face beside the
         eye's plane projects far beyond any int) */
      if (!(fx0 >= 0)) fx0 = 0;
      if (!(fy0 >= 0)) fy0 = 0;
      if (!(fx1 <= W - 1)) fx1 = W - 1;
      if (!(fy1 <= H - 1)) fy1 = H - 1;
      const int x0 = (int)fx0, x1 = (int)fx1, y0 = (int)fy0, y1 = (int)fy1;
      for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
          double t[2] = {0, 0}, px, py;
          pvSamplePoint(x, y, s, n, &px, &py);
          const int nt = fm ? fragOfWt(b, cam, px, py, t) : fragOf(b, cam, px, py, t);
          if (!nt) continue;
          size_t p = (size_t)y * W + x;
          if (pass == 0) ib->start[p] += (uint32_t)nt;
          else
            for (int e = 0; e < nt; e++) {
              pvFrag *fr = &ib->frag[cursor[p]++];
              fr->t = t[e]; fr->cell = b->cell; fr->face = b->face; fr->hand = b->hand;
            }
        }
    }
    if (pass == 1) free(cursor);
  }
  /* sort each pixel's fragments; drop repeats of one face at one t (a folded
     quad drawn twice) */
  {
    size_t w = 0;
    for (size_t p = 0; p < (size_t)W * H; p++) {
      uint32_t b0 = ib->start[p], e = ib->start[p + 1];
      qsort(ib->frag + b0, e - b0, sizeof(pvFrag), fragCmp);
      ib->start[p] = (uint32_t)w;
      for (uint32_t q = b0; q < e; q++) {
        const pvFrag *fr = &ib->frag[q];
        int dup = 0;
        for (size_t r = ib->start[p]; r < w; r++)
          if (ib->frag[r].cell == fr->cell && ib->frag[r].face == fr->face && ib->frag[r].t == fr->t) dup = 1;
        if (!dup) ib->frag[w++] = *fr;
      }
    }
    ib->start[(size_t)W * H] = (uint32_t)w;
    ib->nfrag = w;
  }
  *out = ib;
  return PV_OK;
fail:
  pvItemBufferNix(ib);
  return rc;
}

static long maxFacesOf(const pvGrid *g) {
  long ci = g->ni - 1, cj = g->nj - 1, ck = g->nk - 1;
  return 2L * (cj * ck + ci * ck + ci * cj);
}

static int build(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam, int n, int s,
                 pvItemBuffer **out) {
  long nb, skipped;
  bface *bf;
  int rc;
  if (pvGridCells(g) >= 0xffffffffu)
    return pvErrSet(PV_ERESOURCE, "grid has %zu cells: the item buffer holds at most 2^32-1", pvGridCells(g));
  if (!(bf = pvMalloc((size_t)maxFacesOf(g), sizeof *bf, "item buffer faces"))) return PV_ERESOURCE;
  nb = collectFaces(g, fp, fm, cam, 0, 0x30, bf, &skipped);
  rc = draw(bf, nb, skipped, fm, cam, n, s, out);
  free(bf);
  return rc;
}

size_t pvItemFaceBytes(void) { return sizeof(bface); }

int pvItemFacesOfSlab(const pvGrid *g, const pvFacePlanes *fp, const pvCamera *cam, const pvSlab *slab, void **faces,
                      long *nfaces, long *skipped) {
  bface *bf;
  *faces = NULL;
  *nfaces = 0;
  if (!(bf = pvMalloc((size_t)maxFacesOf(g), sizeof *bf, "item buffer faces"))) return PV_ERESOURCE;
  *nfaces = collectFaces(g, fp, NULL, cam, slab->k0, (slab->k0 == 0 ? 0x10 : 0) | (slab->k1 == slab->nk - 1 ? 0x20 : 0),
                         bf, skipped);
  /* the vertices are the watertight test's, which this item buffer does
     not draw with; not pointers another process could follow */
  for (long f = 0; f < *nfaces; f++) memset(bf[f].P, 0, sizeof bf[f].P);
  *faces = bf;
  return PV_OK;
}

int pvItemBufferOfFaces(const void *faces, long nfaces, long skipped, size_t cells, const pvCamera *cam,
                        pvItemBuffer **out) {
  if (cells >= 0xffffffffu)
    return pvErrSet(PV_ERESOURCE, "grid has %zu cells: the item buffer holds at most 2^32-1", cells);
  return draw(faces, nfaces, skipped, NULL, cam, 1, 0, out);
}

int pvItemBufferNew(const pvGrid *g, const pvFacePlanes *fp, const pvCamera *cam, pvItemBuffer **out) {
  return build(g, fp, NULL, cam, 1, 0, out);
}

int pvItemBufferBuild(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam, int n,
                      int s, pvItemBuffer **out) {
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  return build(g, fp, fm, cam, n, s, out);
}

int pvItemBufferNewStratum(const pvGrid *g, const pvFacePlanes *fp, const pvCamera *cam, int n, int s,
                           pvItemBuffer **out) {
  if (n < 1 || s < 0 || s >= n * n)
    return pvErrSet(PV_EINTERNAL, "item buffer: stratum %d of %d x %d does not exist", s, n, n);
  return build(g, fp, NULL, cam, n, s, out);
}

void pvItemBufferNix(pvItemBuffer *ib) {
  if (!ib) return;
  free(ib->start);
  free(ib->frag);
  free(ib);
}
