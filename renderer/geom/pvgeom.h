/*
** pvgeom.h -- the private header of renderer/geom/: what the library's own
** files (and the unit tests) call that programs outside the library do
** not.  The public API is pvolvis.h; this header adds to it.
*/
#ifndef PVGEOM_H
#define PVGEOM_H

#include <math.h>

#include "pvolvis.h"

/* ----------------------------------------------------------- faceplane.c */
/* Cell faces: 0 = -i, 1 = +i, 2 = -j, 3 = +j, 4 = -k, 5 = +k. */
/* The number of faces in each family (i-, j-, k-faces) of grid g. */
void pvFaceFamilyCounts(const pvGrid *g, size_t count[3]);
/* AUTO resolved for grid g: STORED or COMPUTED (others as given). */
pvPlaneStore pvPlaneStorePick(const pvGrid *g, pvPlaneStore store);
/* "stored", "computed" or "auto"; and back (-1: none of them). */
const char *pvPlaneStoreName(pvPlaneStore store);
/* The face plane of face idx of family fam (indexed as above), read or
   computed. */
void pvFacePlaneGet(const pvFacePlanes *fp, int fam, size_t idx, pvPlane *out);
/* Family (0,1,2) and index within it of face `face` of cell (i,j,k). */
size_t pvFaceIndex(const pvGrid *g, int i, int j, int k, int face, int *fam);
/* 1 if face `face` of cell (i,j,k) lies on the grid's index boundary. */
int pvFaceOnBoundary(const pvGrid *g, int i, int j, int k, int face);
/* The cells with a face `face` on the grid's index boundary: i, j, k from
   lo to hi - 1 (one layer along the side's index direction). */
void pvBoundaryCells(const pvGrid *g, int face, int lo[3], int hi[3]);
/* The centroid of cell (i,j,k): the mean of its eight corners (summed i
   fastest, then j, then k). */
void pvCellCentroid(const pvGrid *g, int i, int j, int k, double c[3]);
void pvFaceForEach(const pvGrid *g, pvFaceVisit visit, void *ctx);

/* ----------------------------------------------------------- facemodel.c */
/* Largest vertex distance from the face plane over the longer diagonal
   (HUGE_VAL for a collapsed or non-finite face). */
double pvFaceNonPlanarity(const float *a, const float *b, const float *c, const float *d);

/* Whether the face with corners a b c d (widened to double, in the face's
   order) is surely planar within tol, cheaply: with n = (c-a) x (d-b), n.a
   = n.c and n.b = n.d, so every vertex lies n.(a-b)/2 from the plane
   through the centroid, and pvFaceNonPlanarity is |n.(a-b)| / (2 |n|
   size) in exact arithmetic.  That is compared squared, without square
   roots or divisions, by a margin (tolm2 = (tol (1 - 1e-6))^2: 1e-6 of
   tol) far beyond both computations' rounding, for a face within 1e4 of
   its size from the origin (pvFaceNonPlanarity's centroid rounds with the
   coordinates).  0 means "not sure" (near tol, non-planar, collapsed,
   non-finite, far out): pvFaceModelDecide then decides, so the model is
   the same bits as a face-by-face pvFaceNonPlanarity <= tol.  The grid
   check's four-cell lanes (cellquality.c) compute the same numbers. */
static inline int pvFaceSurelyPlanar(const double *a, const double *b, const double *c, const double *d,
                                     double tolm2) {
  const double e10 = c[0] - a[0], e11 = c[1] - a[1], e12 = c[2] - a[2];
  const double e20 = d[0] - b[0], e21 = d[1] - b[1], e22 = d[2] - b[2];
  const double n0 = e11 * e22 - e12 * e21, n1 = e12 * e20 - e10 * e22, n2 = e10 * e21 - e11 * e20;
  const double nn = n0 * n0 + n1 * n1 + n2 * n2;
  const double l1 = e10 * e10 + e11 * e11 + e12 * e12, l2 = e20 * e20 + e21 * e21 + e22 * e22;
  const double L2 = l1 > l2 ? l1 : l2;
  const double s = n0 * (a[0] - b[0]) + n1 * (a[1] - b[1]) + n2 * (a[2] - b[2]);
  const double far = fabs(a[0]) + fabs(a[1]) + fabs(a[2]);
  const double rhs = 4 * tolm2 * nn * L2;
  return rhs > 1e-250 && rhs < HUGE_VAL && far * far <= 1e8 * L2 && s * s <= rhs;
}
/* The margin'd square of tol that pvFaceSurelyPlanar takes. */
static inline double pvFaceSurelyTol2(double tol) {
  const double tolm = tol * (1 - 1e-6);
  return tolm * tolm;
}
/* An empty face model of grid g (every face planar: tri all 0, its pages
   untouched), tolerance tol, handedness hand. */
int pvFaceModelAlloc(const pvGrid *g, double tol, int hand, pvFaceModel **out);
/* Face f (0..5; idx its index in its family) of the cell whose first point
   is p0, which pvFaceSurelyPlanar did not pass: modelled as two triangles
   if pvFaceNonPlanarity is not within fm->tol (tri set; returns 1), else
   left planar (0).  fm->triangles is the caller's to count. */
int pvFaceModelDecide(pvFaceModel *fm, const pvGrid *g, size_t p0, int f, size_t idx);

/* ---------------------------------------------------------- cellquality.c */
/* pvCellQualityCheck (no metrics) that builds, in the same pass over the
   cells, the face model of tolerance tol in the handedness it finds
   (pvFaceModelNewHand(g, tol, q->hand)'s model, the same bits, every cell
   blanked or not); *model NULL on failure. */
int pvCellQualityCheckModel(const pvGrid *g, const uint8_t *blank, int block, double tol, pvCellQuality *q,
                            pvFaceModel **model);

/* -------------------------------------------------------------- camera.c */
/* Project a point: continuous image coordinates and depth along f. */
void pvCameraProject(const pvCamera *cam, const double p[3], double *px, double *py, double *depth);

/* ------------------------------------------------------------- itembuf.c */
int pvItemBufferNew(const pvGrid *g, const pvFacePlanes *fp, const pvCamera *cam, pvItemBuffer **out);
/* The item buffer of stratum s of n x n: each pixel's fragments for the
   ray through its sample point pvSamplePoint(x, y, s, n) instead of its
   centre (n = 1: exactly pvItemBufferNew). */
int pvItemBufferNewStratum(const pvGrid *g, const pvFacePlanes *fp, const pvCamera *cam, int n, int s,
                           pvItemBuffer **out);
/* The same item buffer drawn by `threads` threads (m_fork over bands of
   rows; not from inside an m_fork): every pixel's fragments bitwise those
   of pvItemBufferBuild, for every thread count. */
int pvItemBufferDraw(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam,
                     int n, int s, int threads, pvItemBuffer **out);
/* The reference item buffer (pvItemBufferBuild's arguments): every face's
   box drawn by the exact test at every pixel, no pixel narrowed and no
   face culled, on this thread.  pvItemBufferBuild and pvItemBufferDraw
   give the same item buffer bitwise (test_itembuf); this one is for the
   tests that show it. */
int pvItemBufferReference(const pvGrid *g, const pvFacePlanes *fp, const pvFaceModel *fm, const pvCamera *cam,
                          int n, int s, pvItemBuffer **out);

/* --------------------------------------------------------------- patch.c */
void pvRayFrameSet(pvRayFrame *rf, const double E[3], const double D[3]);
/* Intersections of the ray with the bilinear patch
   P(u,v) = (1-u)(1-v) a + u(1-v) b + uv c + (1-u)v d: the roots with u and
   v within PV_PATCH_UV_TOL of [0,1], sorted by t.  Returns 0, 1 or 2. */
int pvPatchIntersect(const pvRayFrame *rf, const float *a, const float *b, const float *c, const float *d,
                     pvPatchHit hit[2]);

/* ------------------------------------------------------------- cellmap.c */
void pvCellMapSet(pvCellMap *m, const pvGrid *g, const float *fv, int i, int j, int k);
/* Parametric coordinates rst of point X in the cell by Newton's method
   from the guess rst (PV_NEWTON_ITERS at most); returns the iterations, or
   -1 if the Jacobian was singular.  rst is clamped to [0,1]. */
int pvCellMapInvert(const pvCellMap *m, const double X[3], double rst[3]);
/* The data's trilinear blend at rst. */
double pvCellMapValue(const pvCellMap *m, const double rst[3]);

/* ------------------------------------------------------------ stratify.c */
/* The sample point of stratum s (0 .. n*n-1, row-major) of pixel (x,y):
   (x + (s % n + jx) / n, y + (s / n + jy) / n), the jitter jx, jy in
   [0,1) a hash of (x, y, s, n); n = 1 gives the centre (x+0.5, y+0.5). */
void pvSamplePoint(int x, int y, int s, int n, double *px, double *py);

/* ---------------------------------------------------------- multiblock.c */
/* Whether blocks a and b overlap: a centroid of a cell of one, next to
   the surface of its unblanked cells, lies inside the other's unblanked
   cells (ray parity against that surface, by the watertight test).
   Returns 1 and the cell found, or 0. */
int pvMultiBlockOverlap(const pvMultiBlock *mb, int a, int b, size_t *cell);
/* The link of face `face` of cell (i,j,k) of block B (a boundary face). */
const pvLink *pvMultiBlockLink(const pvMbBlock *B, int i, int j, int k, int face);

/* Moved from pvolvis.h: called inside the library only. */

/* ----------------------------------------------------------- facemodel.c */
/* The same with the grid's handedness given (pvGridHand(g)'s value, as the
   grid check finds it: pvCellQuality.hand), so it is not computed again. */
int pvFaceModelNewHand(const pvGrid *g, double tol, int hand, pvFaceModel **out);

/* ---------------------------------------------------------- multiblock.c */
/* The multi-block scene of nb blocks (pieces kept by the caller; names
   for messages): every boundary face matched with the one of another
   block made of the same four points (bitwise), the blocks' origins
   checked equal.  PV_EFORMAT if two blocks overlap (overset grids): the
   message names them. */
int pvMultiBlockNew(int nb, const pvGrid *const *g, const pvField *const *f, const pvFacePlanes *const *fp,
                    const uint8_t *const *blank, const char *const *names, pvMultiBlock **out);

/* --------------------------------------------------------- cellquality.c */
/* The warning line of a check with bad cells (nothing if none); what
   names the grid. */
void pvCellQualityWarn(const pvCellQuality *q, const char *what);

#endif
