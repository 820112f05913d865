/*
** walkmodes.h -- the accuracy modes' walker (walkmodes.c): one ray being
** walked, the cell it is in, and the entry, exit and compositing steps that
** the item buffer's walk (walkmodes.c), the exact patch walk's steps
** (walkpatch.c) and the path walk (walkpath.c) share.  Private to
** libpvolvis; the modes are described in docs/DESIGN.md.
*/
#ifndef WALKMODES_H
#define WALKMODES_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pvolvis.h"
#include "pvprivate.h"
#include "segments.h"
#include "walkinline.h"
#include "watertight.h"
#include "pvgeom.h"

/* One ray being walked, and its compositing. */
typedef struct {
  const pvContext *sc;
  const pvGrid *g;
  const float *fv;
  const pvTransfer *tf;
  const uint8_t *blank;
  const pvFacePlanes *planes; /* the grid's (the block's, multi-block) */
  const pvFacePlanesD *planesD;
  const pvFaceModel *model;
  const pvMultiBlock *mb; /* NULL, or the scene's blocks */
  int blk;                /* the block walked */
  pvWalkResult *ray;
  double E[3], D[3];
  pvRayFrame rf;
  pvWtRay wr;      /* watertight: the ray in ray space */
  float cxy[8][2]; /* watertight: the cell's corners in ray space, */
  double cz[8];    /* ... their z, */
  int8_t sd[8][8]; /* ... the sides of the ray from its edges (memo) */
  int wtShift;     /* the face stepped across into this cell, or -1 */
  int wtReturned;  /* 1: this cell was entered by a return (wtExit) */
  int wtCells[3];  /* watertight: the grid's cells along i, j, k (a slab's
                       walk: the whole grid's in k), */
  int wtKOff;      /* ... the whole grid's k of the walker's cell layer 0 */
  int inKeyState;  /* watertight: the entry's order at the vertex the walk
                       is at (wtEntryKey): 2 not yet known, 1 inKey, 0 none */
  double inKey[2];
  pvWtStill *still; /* the exits taken at no advance in t (wtExit) */
  pvWtStill still0; /* ... this walker's own */
  int cvalid;       /* the corners of cxy known (a bit each) */
  int onRay;        /* ... those of them at (0, 0): on the ray (a bit each) */
  /* the last crossing's face, for its slack (pvWtSlack) when the next
     cell needs it (inSlack < 0: not yet computed) */
  pvPlane inPl; /* (a copy: the cell's planes may be computed) */
  int inHas, inTri;
  const float *inV[3];
  double inLo, inHi, inSlack;
  size_t corner[8]; /* watertight: point offsets of a cell's corners */
  pvCellPlanes cp;  /* watertight: the planes of the cell wtExit is in */
  double T, invUnit, step;
  int equal, hand;
  size_t sj, sk;
  double pe[3]; /* trilinear: where the ray entered the current cell */
  float lastValue;
  const pvPreint *pi; /* pre-integrated: the table, */
  pvPreintEnd front;  /* the value where the ray entered the current cell, */
  double depth;       /* the ray's optical depth so far */
  long *kWalls;       /* a slab's walk: walls counted by the whole grid's k of
                         their cell (NULL: not counted) */
  pvSegRecord *seg;   /* NULL, or where the segments are recorded (segments.c) */
} walker;

/* The cell being walked. */
typedef struct {
  int i, j, k;
  size_t cell, p0;
  int blank;
} wcell;

PV_INLINE void cellAt(const walker *w, wcell *c, int i, int j, int k) {
  c->i = i;
  c->j = j;
  c->k = k;
  c->cell = PV_CIDX(w->g, i, j, k);
  c->p0 = PV_PIDX(w->g, i, j, k);
  c->blank = w->blank && w->blank[c->cell];
}

PV_INLINE void faceCorners(const walker *w, const wcell *c, int f, const float *P[4], float val[4]) {
  size_t o[4];
  faceOffsets(f, w->sj, w->sk, o);
  for (int q = 0; q < 4; q++) {
    P[q] = w->g->xyz + 3 * (c->p0 + o[q]);
    val[q] = w->fv[c->p0 + o[q]];
  }
}

/* The double planes of cell (i,j,k), indexed as cellPlanes. */
PV_INLINE void cellPlanesD(const pvFacePlanesD *fp, int i, int j, int k, const pvPlaneD *pl[6]) {
  size_t idx[6];
  cellFaceIdx((size_t)fp->ni, (size_t)fp->nj, i, j, k, idx);
  for (int f = 0; f < 6; f++) pl[f] = fp->fam[f >> 1] + idx[f];
}

PV_INLINE void compositeD(const pvTransfer *tf, pvWalkResult *ray, double *T, double v, double w) {
  double rgb[3], sigma;
  if (!(w > 0)) return;
  pvTransferLookup(tf, v, rgb, &sigma);
  if (!(sigma > 0)) return;
  const double ta = *T * -expm1(-sigma * w);
  ray->rgb[0] += ta * rgb[0];
  ray->rgb[1] += ta * rgb[1];
  ray->rgb[2] += ta * rgb[2];
  *T -= ta;
}

PV_INLINE void add(walker *w, double v, double wt, const int fexp) {
  if (fexp)
    composite(w->tf, w->ray, &w->T, v, wt);
  else
    compositeD(w->tf, w->ray, &w->T, v, wt);
}

/* Trilinear samples of the segment [t0, t1] of cell c, from parametric
   coordinates p0 to p1 (the guesses). */
static inline void segment(walker *w, const wcell *c, double t0, double t1, const double p0[3],
                           const double p1[3], const int fexp) {
  double L = t1 - t0;
  if (!(L > 0)) return;
  double ns = ceil(L / w->step);
  long n = ns < 1 ? 1 : ns > (double)PV_STEP_MAX_PER_CELL ? PV_STEP_MAX_PER_CELL : (long)ns;
  pvCellMap m;
  pvCellMapSet(&m, w->g, w->fv, c->i, c->j, c->k);
  const double h = L / n, wt = w->equal ? 1.0 / n : h * w->invUnit;
  for (long s = 0; s < n; s++) {
    const double f = (s + 0.5) / n, t = t0 + (s + 0.5) * h;
    double X[3], rst[3];
    for (int a = 0; a < 3; a++) {
      X[a] = w->E[a] + t * w->D[a];
      rst[a] = p0[a] + f * (p1[a] - p0[a]);
    }
    pvCellMapInvert(&m, X, rst);
    double v = pvCellMapValue(&m, rst);
    w->lastValue = (float)v;
    add(w, v, wt, fexp);
  }
}

/* The pre-integrated segment of length wt from the front end to be,
   composited (pvprivate.h's pvPreintAdd). */
PV_INLINE void addSegment(walker *w, const pvPreintEnd *be, double wt) {
  pvPreintAdd(w->pi, &w->front, be, wt, w->ray->rgb, &w->T, &w->depth);
}

/* The field's bilinear value at (u,v) on face f of c. */
PV_INLINE double faceSample(const walker *w, const wcell *c, int f, double u, double v) {
  const float *P[4];
  float f4[4];
  faceCorners(w, c, f, P, f4);
  return blend4(f4, u, v);
}

/* Crossing number *nr (if it is below cap): face f of c at t, value val. */
PV_INLINE void record(const walker *w, const wcell *c, int f, double t, float val, pvCrossing *rec, long cap,
                      long *nr) {
  pvCrossingPut(rec, cap, nr, t, c->cell, f, w->blk, val);
}

/* A crossing entering the grid through face fe of c at t, (u,v) on it. */
PV_INLINE void onEntry(walker *w, const wcell *c, int fe, double t, double u, double v, pvCrossing *rec,
                       long cap, long *nr, const int samp, const int fexp) {
  w->ray->walls++;
  float val = 0;
  if (samp == PV_SAMPLE_FACE) {
    const double x = faceSample(w, c, fe, u, v);
    val = (float)x;
    if (w->equal && !c->blank) add(w, x, 1.0, fexp);
  } else if (samp == PV_SAMPLE_PREINT) {
    const double x = faceSample(w, c, fe, u, v);
    pvPreintEndSet(w->pi, x, &w->front);
    if (w->seg) pvSegRecordPut(w->seg, x, 0); /* no segment ends here */
    val = (float)x;
  } else {
    faceParam(fe, u, v, w->pe);
  }
  record(w, c, fe, t, val, rec, cap, nr);
}

/* A crossing leaving c through face bf at t (the previous crossing at
   tPrev), (u,v) on it. */
PV_INLINE void onExit(walker *w, const wcell *c, int bf, double tPrev, double t, double u, double v,
                      pvCrossing *rec, long cap, long *nr, const int samp, const int fexp) {
  w->ray->walls++;
  float val;
  if (samp == PV_SAMPLE_FACE) {
    const double x = faceSample(w, c, bf, u, v);
    val = (float)x;
    if (!c->blank) add(w, x, w->equal ? 1.0 : (t - tPrev) * w->invUnit, fexp);
  } else if (samp == PV_SAMPLE_PREINT) {
    const double x = faceSample(w, c, bf, u, v);
    pvPreintEnd be;
    val = (float)x;
    pvPreintEndSet(w->pi, x, &be);
    const double wt = w->equal ? 1.0 : (t - tPrev) * w->invUnit;
    if (!c->blank) addSegment(w, &be, wt);
    if (w->seg) pvSegRecordPut(w->seg, x, c->blank ? 0 : wt);
    w->front = be; /* the neighbour's entry: the same point of the same face */
  } else {
    double px[3];
    faceParam(bf, u, v, px);
    if (!c->blank) segment(w, c, tPrev, t, w->pe, px, fexp);
    val = w->lastValue;
    faceParam(bf ^ 1, u, v, w->pe); /* the neighbour's entry */
  }
  record(w, c, bf, t, val, rec, cap, nr);
}

/* (u,v) of the point at t on face f of c, by the inverse bilinear map in
   the plane of the axes other than ax. */
PV_INLINE void uvAt(const walker *w, const wcell *c, int f, int ax, double t, double *u, double *v) {
  const float *P[4];
  float f4[4];
  double X[3] = {w->E[0] + t * w->D[0], w->E[1] + t * w->D[1], w->E[2] + t * w->D[2]};
  faceCorners(w, c, f, P, f4);
  quadUV(P[0], P[1], P[2], P[3], ax, X, u, v);
}

/* walkpatch.c: the exact bilinear patch's entry and exit */
int pvWalkPatchEntry(walker *w, wcell *c, int fe, double tGuess, int after, double *t, double *u, double *v);
int pvWalkPatchExit(walker *w, const wcell *c, const double so[6], double tPrev, double *best, double *bu,
                    double *bv);
/* walkpath.c: the path of the external source (Embree), sampled as samp says */
void pvWalkPath(walker *w, pvCrossing *rec, long cap, long *nrec, int samp);

#endif
