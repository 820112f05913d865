/*
** faceplane.c -- the face planes: every quadrilateral cell face replaced by
** one plane, as VOLVIS (and much of aeronautics) does.  The normal is the
** cross product of the face's diagonals; the offset is the mean of the
** offsets of the planes through each of the four vertices, which is the
** offset through their centroid.  The normal is computed in double and
** stored as float; the offset is then computed in double from that float
** normal and kept in double, so the stored plane passes through the face's
** centroid to double precision: a float offset n.x of a face near
** coordinates of 1e6 would be off by about 0.06 |n|, a whole cell's
** width at worst (the far-origin hard case, experiments/hardcase.c).
**
** A collapsed face (zero diagonal cross product) gets n = 0, d = 0: every
** ray parameter against it is NaN and the walk never takes it as an exit.
** Planes and face visits are computed in parallel over layers of k
** (parfor.c), each face alone: the same bytes for every thread count.
*/
#include <math.h>
#include <stdlib.h>

#include "facetopo.h"
#include "pvolvis.h"

size_t pvFaceIndex(const pvGrid *g, int i, int j, int k, int face, int *fam) {
  size_t idx[6];
  cellFaceIdx((size_t)g->ni, (size_t)g->nj, i, j, k, idx);
  *fam = face >> 1;
  return idx[face];
}

void pvFaceVertices(const pvGrid *g, int i, int j, int k, int face, size_t v[4]) {
  for (int q = 0; q < 4; q++) {
    const int c = pvFaceCorner[face][q];
    v[q] = PV_PIDX(g, i + (c & 1), j + (c >> 1 & 1), k + (c >> 2));
  }
}

typedef struct {
  const pvGrid *g;
  pvFaceVisit visit;
  void *ctx;
} faceLoop;

/* The faces of the cells of layers k in [lo, hi). */
static void visitLayers(void *ctx, size_t lo, size_t hi, size_t c) {
  const faceLoop *L = ctx;
  const pvGrid *g = L->g;
  (void)c;
  for (int k = (int)lo; k < (int)hi; k++)
    for (int j = 0; j < g->nj - 1; j++)
      for (int i = 0; i < g->ni - 1; i++)
        for (int face = 0; face < 6; face++) {
          if (face % 2 == 1 && !pvFaceOnBoundary(g, i, j, k, face)) continue;
          size_t v[4];
          int fam;
          size_t idx = pvFaceIndex(g, i, j, k, face, &fam);
          pvFaceVertices(g, i, j, k, face, v);
          L->visit(L->ctx, g, fam, idx, v);
        }
}

void pvFaceForEach(const pvGrid *g, pvFaceVisit visit, void *ctx) {
  faceLoop L = {g, visit, ctx};
  pvParallelFor(g->nk > 1 ? (size_t)g->nk - 1 : 0, 1, visitLayers, &L);
}

int pvFaceOnBoundary(const pvGrid *g, int i, int j, int k, int face) {
  switch (face) {
  case 0: return i == 0;
  case 1: return i == g->ni - 2;
  case 2: return j == 0;
  case 3: return j == g->nj - 2;
  case 4: return k == 0;
  default: return k == g->nk - 2;
  }
}

/* The plane of the quadrilateral a b c d. */
static void facePlane(const float *a, const float *b, const float *c,
                      const float *d, pvPlane *pl) {
  double n[3], off;
  pvFaceDiagNormal(a, b, c, d, n);
  pl->n[0] = (float)n[0]; pl->n[1] = (float)n[1]; pl->n[2] = (float)n[2];
  pl->spare = 0;
  off = 0;
  for (int q = 0; q < 3; q++)
    off += (double)pl->n[q] * (((double)a[q] + b[q]) + ((double)c[q] + d[q]));
  off *= 0.25;
  if (!isfinite(off) || !isfinite(pl->n[0]) || !isfinite(pl->n[1]) || !isfinite(pl->n[2])) {
    pl->n[0] = pl->n[1] = pl->n[2] = 0; off = 0;
  }
  pl->d = off;
}

void pvFaceFamilyCounts(const pvGrid *g, size_t count[3]) {
  const size_t ni = (size_t)g->ni, nj = (size_t)g->nj, nk = (size_t)g->nk;
  count[0] = ni * (nj - 1) * (nk - 1);
  count[1] = (ni - 1) * nj * (nk - 1);
  count[2] = (ni - 1) * (nj - 1) * nk;
}

typedef struct {
  const pvGrid *g;
  pvFacePlanes *fp;
} planeJob;

/* Work items [lo, hi) of pvFacePlanesNew: item w is layer k of the i-faces
   (w < nk-1), of the j-faces (then nk-1 more), or of the k-faces (nk). */
static void planeLayers(void *ctx, size_t lo, size_t hi, size_t c) {
  const planeJob *J = ctx;
  const pvGrid *g = J->g;
  const int ni = g->ni, nj = g->nj, nk = g->nk;
  (void)c;
  for (size_t w = lo; w < hi; w++) {
    int fam = w < (size_t)(nk - 1) ? 0 : w < 2 * (size_t)(nk - 1) ? 1 : 2;
    int k = (int)(w - (size_t)fam * (size_t)(nk - 1));
    pvPlane *out = J->fp->fam[fam];
    if (fam == 0) {
      /* i-faces: cell (i,j,k) face 0 with i running to ni-1 */
      for (int j = 0; j < nj - 1; j++)
        for (int i = 0; i < ni; i++) {
          size_t v[4];
          v[0] = PV_PIDX(g, i, j, k); v[1] = PV_PIDX(g, i, j + 1, k);
          v[2] = PV_PIDX(g, i, j + 1, k + 1); v[3] = PV_PIDX(g, i, j, k + 1);
          size_t idx = (size_t)i + (size_t)ni * ((size_t)j + (size_t)(nj - 1) * k);
          facePlane(g->xyz + 3 * v[0], g->xyz + 3 * v[1], g->xyz + 3 * v[2], g->xyz + 3 * v[3], &out[idx]);
        }
    } else if (fam == 1) {
      for (int j = 0; j < nj; j++)
        for (int i = 0; i < ni - 1; i++) {
          size_t v[4];
          v[0] = PV_PIDX(g, i, j, k); v[1] = PV_PIDX(g, i + 1, j, k);
          v[2] = PV_PIDX(g, i + 1, j, k + 1); v[3] = PV_PIDX(g, i, j, k + 1);
          size_t idx = (size_t)i + (size_t)(ni - 1) * ((size_t)j + (size_t)nj * k);
          facePlane(g->xyz + 3 * v[0], g->xyz + 3 * v[1], g->xyz + 3 * v[2], g->xyz + 3 * v[3], &out[idx]);
        }
    } else {
      for (int j = 0; j < nj - 1; j++)
        for (int i = 0; i < ni - 1; i++) {
          size_t v[4];
          v[0] = PV_PIDX(g, i, j, k); v[1] = PV_PIDX(g, i + 1, j, k);
          v[2] = PV_PIDX(g, i + 1, j + 1, k); v[3] = PV_PIDX(g, i, j + 1, k);
          size_t idx = (size_t)i + (size_t)(ni - 1) * ((size_t)j + (size_t)(nj - 1) * k);
          facePlane(g->xyz + 3 * v[0], g->xyz + 3 * v[1], g->xyz + 3 * v[2], g->xyz + 3 * v[3], &out[idx]);
        }
    }
  }
}

int pvFacePlanesNew(const pvGrid *g, pvFacePlanes **out) {
  pvFacePlanes *fp = pvCalloc(1, sizeof *fp, "face planes");
  const int nk = g->nk;
  if (!fp) return PV_ERESOURCE;
  fp->ni = g->ni; fp->nj = g->nj; fp->nk = nk;
  pvFaceFamilyCounts(g, fp->count);
  for (int f = 0; f < 3; f++) {
    fp->fam[f] = pvMalloc(fp->count[f], sizeof(pvPlane), "face planes");
    if (!fp->fam[f]) { pvFacePlanesNix(fp); return PV_ERESOURCE; }
  }
  /* one work item per layer k of each family: i-faces, j-faces, k-faces
     (planeLayers: the vertices and index of pvFaceVertices and
     pvFaceIndex, written out; tests/test_facetopo.c checks them) */
  planeJob job = {g, fp};
  pvParallelFor((size_t)(nk - 1) + (size_t)(nk - 1) + (size_t)nk, 1, planeLayers, &job);
  *out = fp;
  return PV_OK;
}

void pvFacePlanesNix(pvFacePlanes *fp) {
  if (!fp) return;
  for (int f = 0; f < 3; f++) free(fp->fam[f]);
  free(fp);
}
