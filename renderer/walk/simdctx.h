/*
** simdctx.h -- the double SIMD engine's frame and the context its lanes
** read (simdwalk.c's scanline, simdwtslab.c's data-parallel slab), and
** the lane type's parameters of its lanecore.h instances: private to the
** two.
*/
#ifndef PV_SIMDCTX_H
#define PV_SIMDCTX_H

#include <stddef.h>
#include <stdint.h>

#include "laneblock.h"
#include "planestore.h"
#include "pvolvis.h"
#include "pvprivate.h"
#include "watertight.h"

struct pvSimdFrame {
  double *fam[3];            /* per face: n0, n1, n2 (the float normal), d - n.eye */
  float *xyzv;               /* per point: x, y, z, the field's value */
  double *reg;               /* per transfer region r (pvTransfer.mSeg): cx rgb,
                       slope ax, sig sigSlope 0 0 */
  long long bin[PV_TF_BINS]; /* pvTransfer.mBin */
  uint8_t *planar;           /* watertight: per cell, 1 if its six faces are planes */
  size_t count[3];
  pvSimdPath path;
  /* a multi-block scene: every block's planes, points and planar cells in
     the stores above one after another (laneblock.h), and its blanked
     cells (NULL: none) */
  pvLaneBlocks lb;
  uint8_t *blank;
};

/* What every lane of one scanline reads. */
typedef struct {
  const pvContext *sc;
  const double *fam[3]; /* the frame's planes (rel), or none: the planes' hook (simdPlane) */
  pvLanePlaneCells *pc; /* the hook's computed planes (the scanline's), or NULL */
  int rel;
  const float *xyz, *fv;
  const float *pts;  /* the frame's points and values (x y z value), or NULL */
  const double *reg; /* the frame's transfer regions, or NULL */
  const long long *bin;
  const double *mx; /* the transfer function's region bounds (pvTransfer.mx) */
  double mLo, mScale;
  const uint8_t *blank;
  const uint8_t *planar;    /* the frame's planar cells, or NULL */
  const pvLaneBlocks *lb;   /* a multi-block scene: the frame's blocks */
  const pvFaceModel *model; /* watertight: the face model */
  int samp;                 /* the watertight step's (lanewt.h) sampling */
  int paperExit;            /* 1: its exit the paper's planes (intersect = plane) */
  int faceExit;             /* its exit plane-double's or patch's (that intersect; 0: neither) */
  pvCrossing *rec;          /* the watertight step: cap crossings per pixel, or NULL */
  long cap, *nrec;
  /* pre-integrated: per point r of the table, rows 2r (colour, sigma) and
     2r + 1 (their slopes to the next point; 0 for the last) */
  double pre[16 * PV_TF_MAXPOINTS];
  double e[3], invUnit;
  int equal, width, y, x0, x1; /* pixels [x0, x1) of scanline y */
  long long ci, cj, ck, fni, fnj, dJ, dK, stepBound;
  long long dC[3], dP[3], dFi[3], dFj[3], dFk[3];
  long long offs[6][4];
  int32_t offs32[4][8]; /* offs by vertex, face 0's in entries 6, 7 */
  float *row;
  pvStats *st;
  pvWalkResult *rays;
  int side;          /* side x side rays a pixel (pvLaneSide) */
  const double *dir; /* the Scalar lanes' one ray's direction (pvSimdScalarRay), or NULL */
  int slabK0,
      slabCk; /* a data-parallel slab (simdwtslab.c): the whole grid's k of its layer 0, its cell layers */
} simdCtx;

/* Where the lanes' cells get their face planes (the planes' hook): face f's
   plane (fi its index in its family) of the cell whose first point is p0,
   from the store of its grid (on a multi-block scene its block's): the
   stored plane, or computed from the cell's corners by the store's own
   rule (laneblock.h's pvLanePlane: the same bits as the stored plane). */
static inline void simdPlane(const simdCtx *C, int f, size_t fi, size_t p0, pvPlane *out) {
  pvLanePlane(C->sc->data->planes, C->lb, C->pc, f, fi, p0, out);
}

/* the lanes (lanecore.h): double, the paper's and the watertight walk */
#define LC_T                        double
#define LC_IT                       long long
#define LC_F32                      0
#define LC_FMA                      0
#define LC_CTX                      simdCtx
#define LC_ISCALE                   1
#define LC_PLANE(C, f, fi, p0, out) simdPlane(C, f, fi, p0, out)
#define LC_WT                       1

/* The context of sc's frame fr (NULL: none; its planes then computed by
   the hook) but the scanline's part (PV_LANE_LINE, which the caller sets
   after it): C zeroed first, pc the planes' hook's cells where the lanes
   read no frame planes.  Returns 1 where the watertight step (lanewt.h)
   walks sc's mode, 0 where the paper's step (lanepaper.h) does. */
int pvSimdCtxSet(simdCtx *C, const pvContext *sc, const pvSimdFrame *fr, pvLanePlaneCells *pc);

#endif
