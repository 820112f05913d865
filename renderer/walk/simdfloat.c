/*
** simdfloat.c -- the paper's walk (walk.c; plane, face) in 8 float lanes
** (engine = simd-float): one AVX2 register of 8 rays, each lane refilled from
** the scanline's next pixel.  Per frame, in double and then rounded once: the
** face planes' offsets and the points relative to the eye (d - n.e), so float
** keeps its 24 bits for the cell at hand wherever the grid lies; on the
** computed store (of one grid or of any block) the frame keeps no planes and
** the lanes make each plane where they reach its cell, by the store's rule in
** double and then relative to the eye rounded once as the frame does (the
** planes' hook, sfPlane: the stored planes' image bit for bit).  Per step in
** float: plane tests, exit point, face value, transfer lookup, exponential and
** compositing; FMA where the processor has it (chosen at run time).  Not the
** scalar walk's bits: docs/DESIGN.md, "renderer/walk/simdfloat.c".  The walk
** is lanecore.h's (lanepaper.h) in 8 float lanes.
*/
#include <math.h>
#include <stdio.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "laneblock.h"
#include "pvgeom.h"
#include "pvolvis.h"
#include "pvprivate.h"
#include "walkinline.h"

struct pvSimdFloatFrame {
  float *fam[3]; /* per face plane: n0 n1 n2 (its float normal), d - n.eye;
                    NULL where a grid's planes are computed */
  float *pts;    /* per point: x y z relative to the eye, the field's value */
  float *reg;    /* per transfer region: cx rgb | slopes ax | sig sigSlope 0 0 */
  int32_t bin[PV_TF_BINS];
  float mx[2 * PV_TF_MAXPOINTS];
  int fma;         /* the FMA instantiation */
  pvFwtFrame *fwt; /* the default mode's engine (simdfwt.c), or NULL */
  /* a multi-block scene: every block's planes and points in fam and pts
     one after another (laneblock.h), its blanked cells (NULL: none) */
  pvLaneBlocks lb;
  uint8_t *blank;
};

/* What every lane of one scanline reads. */
typedef struct {
  const pvContext *sc;
  const pvSimdFloatFrame *fr;
  int rel;              /* 1: the frame's planes, 0: the planes' hook (sfPlane) */
  const float *fam[3];  /* the frame's planes */
  pvLanePlaneCells *pc; /* the hook's computed planes (the scanline's), or NULL */
  const float *pts;     /* the frame's points relative to the eye, and values */
  const float *xyz, *fv;
  const float *reg; /* the frame's transfer regions */
  const int32_t *bin;
  const float *mx;
  const uint8_t *blank;
  const pvLaneBlocks *lb; /* a multi-block scene: the frame's blocks */
  double e[3];
  float invUnit, mLo, mScale;
  int equal, width, y, x0, x1; /* pixels [x0, x1) of scanline y */
  int32_t ci, cj, ck, fni, fnj, dJ, dK, stepBound;
  /* the change across face f (entry f; 6, 7: none) of the cell index, and
     times 4 (as the lanes keep them) of the first point's and each plane
     family's base */
  int32_t dTab[5][8];
  int32_t offs32[4][8]; /* vertex c of face f at p0 + offs32[c][f] (times 4); 6, 7: face 0's */
  PV_LANE_OUT;
} sfCtx;

/* Face f's plane fi of the cell whose first point is p0 (the planes'
   hook): from its grid's store (its block's on a multi-block scene),
   stored or computed (laneblock.h's pvLanePlane); lanecore.h's facePlane
   makes it relative to the eye as the frame would (pvPlaneEyeRow). */
static inline void sfPlane(const sfCtx *C, int f, size_t fi, size_t p0, pvPlane *out) {
  pvLanePlane(C->sc->data->planes, C->lb, C->pc, f, fi, p0, out);
}

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define PV_SF_HAVE 1

/* the lanes (lanecore.h): 8 floats in one AVX2 register, the paper's walk */
#define LC_T                        float
#define LC_IT                       int32_t
#define LC_F32                      1
#define LC_W                        8
#define LC_AVX2                     1
#define LC_CTX                      sfCtx
#define LC_ISCALE                   4
#define LC_PLANE(C, f, fi, p0, out) sfPlane(C, f, fi, p0, out)
#define LC_WT                       0

#define LC_FMA    0
#define LC_TARGET __attribute__((target("avx2")))
#define LC_NAME   FAvx2
#include "lanecore.h"
#undef LC_NAME
#define LC_MB   1 /* (the multi-block lanes: laneblock.h) */
#define LC_NAME FAvx2Mb
#include "lanecore.h"
#undef LC_MB
#undef LC_FMA
#undef LC_NAME
#undef LC_TARGET

#define LC_FMA    1
#define LC_TARGET __attribute__((target("avx2,fma")))
#define LC_NAME   FFma
#include "lanecore.h"
#undef LC_NAME
#define LC_MB   1
#define LC_NAME FFmaMb
#include "lanecore.h"
#undef LC_MB
#undef LC_FMA
#undef LC_NAME
#undef LC_TARGET
#endif

int pvSimdFloatSupported(void) {
#ifdef PV_SF_HAVE
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return 0;
#endif
}

static int haveFma(void) {
#ifdef PV_SF_HAVE
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return 0;
#endif
}

int pvSimdFloatFmaFor(const pvContext *sc) { return sc->mode.simdPath == PV_SIMD_AVX2 ? 0 : haveFma(); }

int pvSimdFloatWalks(const pvContext *sc) {
  if (!pvModePaper(sc)) return pvFwtWalks(sc); /* the default mode: simdfwt.c */
  if (!pvSimdFloatSupported()) return 0;
  if (sc->mode.simdPath != PV_SIMD_AUTO && sc->mode.simdPath != PV_SIMD_AVX2) return 0;
  if (sc->tf->nm < 1) return 0;
  /* 32-bit lane indices: points, cells and planes (every block's) below
     2^31 / 4 */
  const size_t lim = (size_t)INT32_MAX / 4;
  const pvMultiBlock *mb = sc->data->mb;
  size_t np = 0, nc = 0, npl[3] = {0, 0, 0};
  for (int b = 0; b < (mb ? mb->nb : 1); b++) {
    const pvGrid *g = mb ? mb->blk[b].grid : sc->data->grid;
    const pvFacePlanes *fp = mb ? mb->blk[b].planes : sc->data->planes;
    np += pvGridPoints(g);
    nc += pvGridCells(g);
    for (int f = 0; f < 3; f++) npl[f] += fp->count[f];
  }
  if (np >= lim || nc >= lim) return 0;
  for (int f = 0; f < 3; f++)
    if (npl[f] >= lim) return 0;
  return 1;
}

/* One grid's planes (relative to the eye, rounded once; none where the
   frame keeps none) and points (relative to the eye) with values into fam
   and pts from plane q0[f] and point p0 on. */
static void sfGridRows(const pvContext *sc, const pvGrid *g, const pvField *fd, const pvFacePlanes *fp,
                       pvSimdFloatFrame *fr, const long long q0[3], long long p0) {
  for (int f = 0; f < 3 && fr->fam[0]; f++)
    for (size_t q = 0; q < fp->count[f]; q++) { /* the offset relative to the eye rounded once */
      double o[4];
      pvPlaneEyeRow(fp->fam[f] + q, sc->frame.cam->eye, o);
      for (int a = 0; a < 4; a++) fr->fam[f][4 * ((size_t)q0[f] + q) + a] = (float)o[a];
    }
  const double *e = sc->frame.cam->eye;
  float *r = fr->pts + 4 * (size_t)p0;
  for (size_t q = 0; q < pvGridPoints(g); q++) {
    for (int a = 0; a < 3; a++) r[4 * q + a] = (float)((double)g->xyz[3 * q + a] - e[a]);
    r[4 * q + 3] = fd->v[q];
  }
}

/* The planes (where every grid's are stored) and points of every block of
   sc (one grid: sc's), one after another, and a multi-block scene's blocks
   (laneblock.h) and blanked cells. */
static int sfFrameRows(const pvContext *sc, pvSimdFloatFrame *fr) {
  const pvMultiBlock *mb = sc->data->mb;
  const int nb = mb ? mb->nb : 1;
  size_t np, nc, npl[3];
  int blanks = 0;
  if (mb) {
    if (pvLaneBlocksSet(&fr->lb, mb, "float engine blocks", &np, &nc, npl)) return PV_ERESOURCE;
    for (int b = 0; b < nb; b++) blanks |= mb->blk[b].cellBlank != NULL;
  } else {
    np = pvGridPoints(sc->data->grid);
    nc = pvGridCells(sc->data->grid);
    for (int f = 0; f < 3; f++) npl[f] = sc->data->planes->count[f];
  }
  const int stored = mb ? !fr->lb.computed : !sc->data->planes->computed;
  for (int f = 0; f < 3 && stored; f++)
    if (!(fr->fam[f] = pvMalloc(npl[f] ? 4 * npl[f] : 4, sizeof(float), "float engine planes")))
      return PV_ERESOURCE;
  if (!(fr->pts = pvMalloc(4 * (np ? np : 1), sizeof(float), "float engine points"))) return PV_ERESOURCE;
  if (blanks && !(fr->blank = pvCalloc(nc ? nc : 1, 1, "float engine blanked cells"))) return PV_ERESOURCE;
  for (int b = 0; b < nb; b++) {
    const long long zero[3] = {0, 0, 0};
    if (!mb) {
      sfGridRows(sc, sc->data->grid, sc->data->field, sc->data->planes, fr, zero, 0);
      continue;
    }
    const pvLaneBlock *L = &fr->lb.blk[b];
    sfGridRows(sc, L->mb->grid, L->mb->field, L->mb->planes, fr, L->plane, L->point);
    if (L->mb->cellBlank) memcpy(fr->blank + L->cell, L->mb->cellBlank, (size_t)L->cells);
  }
  return PV_OK;
}

int pvSimdFloatFrameNew(const pvContext *sc, int fma, pvSimdFloatFrame **out) {
  *out = NULL;
  if (!pvSimdFloatWalks(sc))
    return pvErrSet(
        PV_ECONFIG,
        "the float engine (engine = simd-float) walks the paper's mode of one grid or several blocks on an "
        "AVX2 processor, below 2^29 points in all, and the default mode (watertight, "
        "preintegrated): found another mode, grid or processor%s%s",
        pvModePaper(sc) ? "" : ": ", pvModePaper(sc) ? "" : pvFwtWhyNot(sc));
  pvSimdFloatFrame *fr = pvCalloc(1, sizeof *fr, "float engine frame");
  if (!fr) return PV_ERESOURCE;
  if (!pvModePaper(sc)) { /* the default mode: simdfwt.c's frame */
    const int rc = pvFwtFrameNew(sc,
                                 sc->mode.simdPath == PV_SIMD_AVX512 ? PV_FWT_AVX512
                                 : sc->mode.simdPath == PV_SIMD_AVX2 ? PV_FWT_AVX2
                                                                     : PV_FWT_AUTO,
                                 &fr->fwt);
    if (rc)
      free(fr);
    else
      *out = fr;
    return rc;
  }
  fr->fma = fma < 0 ? haveFma() : fma && haveFma();
  const int rc = sfFrameRows(sc, fr);
  if (rc) {
    pvSimdFloatFrameNix(fr);
    return rc;
  }
  const pvTransfer *tf = sc->tf;
  if (!(fr->reg = pvCalloc(12 * ((size_t)(tf->nm > 0 ? tf->nm : 0) + 1), sizeof(float),
                           "float engine transfer table"))) {
    pvSimdFloatFrameNix(fr);
    return PV_ERESOURCE;
  }
  for (int r = 0; r <= tf->nm; r++) {
    float *o = fr->reg + 12 * r;
    const int inner = r > 0 && r < tf->nm; /* outer regions: constant (slopes 0) */
    o[0] = inner ? (float)tf->mSeg[r].cx : 0;
    for (int a = 0; a < 3; a++) {
      o[1 + a] = (float)tf->mSeg[r].rgb[a];
      o[4 + a] = inner ? (float)tf->mSeg[r].slope[a] : 0;
    }
    o[7] = inner ? (float)tf->mSeg[r].ax : 0;
    o[8] = (float)tf->mSeg[r].sig;
    o[9] = inner ? (float)tf->mSeg[r].sigSlope : 0;
  }
  for (int b = 0; b < PV_TF_BINS; b++) fr->bin[b] = tf->mBin[b];
  for (int r = 0; r < 2 * PV_TF_MAXPOINTS; r++) fr->mx[r] = (float)tf->mx[r];
  *out = fr;
  return PV_OK;
}

void pvSimdFloatFrameNix(pvSimdFloatFrame *fr) {
  if (!fr) return;
  pvFwtFrameNix(fr->fwt);
  for (int f = 0; f < 3; f++) free(fr->fam[f]);
  free(fr->pts);
  free(fr->reg);
  free(fr->blank);
  free(fr->lb.blk);
  free(fr);
}

int pvSimdFloatFrameFma(const pvSimdFloatFrame *fr) { return fr->fma; }

const char *pvSimdFloatFrameIsa(const pvSimdFloatFrame *fr) {
  if (fr->fwt) return pvFwtIsaName(pvFwtFrameIsa(fr->fwt));
  return fr->fma ? "avx2+fma" : "avx2";
}

/* Pixels [x0, x1) of scanline y by the float engine. */
static void walkSpan(const pvContext *sc, const pvSimdFloatFrame *fr, int y, int x0, int x1, float *row,
                     pvStats *st, pvWalkResult *rays, pvCrossing *rec, long cap, long *nrec) {
  sfCtx C;
  memset(&C, 0, sizeof C);
  C.fr = fr;
  C.rel = fr->fam[0] != NULL; /* (none: a grid's planes computed) */
  pvLanePlaneCells pc;        /* (the planes' hook's, where the lanes read no frame planes) */
  if (!C.rel) {
    memset(pc.key, 0, sizeof pc.key);
    C.pc = &pc;
  }
  for (int f = 0; f < 3; f++) C.fam[f] = fr->fam[f];
  C.pts = fr->pts;
  C.reg = fr->reg;
  C.bin = fr->bin;
  C.mx = fr->mx;
  PV_LANE_GRID32(C, sc, 4);
  const int mb = sc->data->mb != NULL;
  if (mb) C.blank = fr->blank; /* (every block's, one after another) */
  C.lb = mb ? &fr->lb : NULL;
  PV_LANE_LINE(C, sc, y, x0, x1, row, st, rays, rec, cap, nrec);
  C.mLo = (float)sc->tf->mLo;
  C.mScale = (float)sc->tf->mScale;
#ifdef PV_SF_HAVE
  if (fr->fma)
    (mb ? scanFFmaMb : scanFFma)(&C);
  else
    (mb ? scanFAvx2Mb : scanFAvx2)(&C);
#else
  (void)C;
#endif
}

void pvSimdFloatWalkScanline(const pvContext *sc, const pvSimdFloatFrame *fr, int y, float *row, pvStats *st,
                             pvWalkResult *rays) {
  pvSimdFloatFrame *own = NULL;
  if (!fr) { /* a caller without a frame: this line's own (the same bits) */
    if (pvSimdFloatFrameNew(sc, sc->mode.simdPath == PV_SIMD_AVX2 ? 0 : -1, &own)) {
      pvWarn("float engine: %s; scanline %d left black", pvErrMsg(), y);
      memset(row, 0, sizeof(float) * 4 * sc->frame.cam->width);
      st->pixelsTotal += sc->frame.cam->width;
      return;
    }
    fr = own;
  }
  if (fr->fwt)
    pvFwtScanline(sc, fr->fwt, y, row, st, rays);
  else
    walkSpan(sc, fr, y, 0, sc->frame.cam->width, row, st, rays, NULL, 0, NULL);
  pvSimdFloatFrameNix(own);
}

void pvSimdFloatWalkPixelRecord(const pvContext *sc, const pvSimdFloatFrame *fr, int x, int y,
                                pvWalkResult *ray, pvCrossing *rec, long cap, long *nrec) {
  if (fr->fwt) {
    pvFwtPixelRecord(sc, fr->fwt, x, y, ray, rec, cap, nrec);
    return;
  }
  PV_LANE_PIXEL(walkSpan, sc, fr, x, y, ray, rec, cap, nrec);
}
