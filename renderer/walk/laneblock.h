/*
** laneblock.h -- a multi-block scene as the SIMD lanes walk it: every
** block's cells, points and face planes one after another in the frame's
** stores (one index space), and per block where its part starts and its
** shape (the index changes of a step, which a lane carries for the block
** it is in).  A lane's cell, point and plane indices are indices into the
** whole store, so the vector loads of one block's walk read every block;
** the block a lane is in is the one whose cells hold its cell index
** (pvLaneBlockOf).  The lanes' hand-over at a block's linked face
** (lanedrive.h, LC_MB) is what reads the rest.  Each block's face planes
** come from that block's own store, stored or computed (pvLanePlane, the
** engines' planes hook): a frame keeps planes relative to the eye only
** where every block's are stored (pvLaneBlocks.computed 0).
*/
#ifndef LANEBLOCK_H
#define LANEBLOCK_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "facetopo.h"
#include "planestore.h"
#include "pvolvis.h"
#include "pvprivate.h"

/* The shape a lane carries (LC_LANES' gd, as lanes keep indices: the
   changes times LC_ISCALE): the block's cells along i, j, k, and the
   changes of the cell, first point and plane indices of families i, j, k
   on a step of +1 along j and along k (along i every change is 1;
   facetopo.h's pvAxisDeltas); and where the block's points start, and
   which block it is. */
enum {
  PV_LB_CI,
  PV_LB_CJ,
  PV_LB_CK,
  PV_LB_DC1,
  PV_LB_DC2,
  PV_LB_DP1,
  PV_LB_DP2,
  PV_LB_DFI1,
  PV_LB_DFI2,
  PV_LB_DFJ1,
  PV_LB_DFJ2,
  PV_LB_DFK1,
  PV_LB_DFK2,
  PV_LB_POINT, /* (read lane by lane: the block's first point, its index) */
  PV_LB_BLOCK,
  PV_LB_N
};

/* One block: the first cell, point and plane (per family) of its part of
   the stores, its pieces and link (the scene's pvMbBlock), its shape. */
typedef struct {
  long long cell, point, plane[3];
  long long cells;
  const pvMbBlock *mb;
  long long gd[PV_LB_N]; /* unscaled */
} pvLaneBlock;

/* The blocks of the frame's stores, and their count (computed: how many
   of them have the computed store); code[c][f]: corner c of face f as a
   cell's corner number q (pvCornerOffset: q & 1 + (q >> 1 & 1) sj + (q >>
   2) sk), 6 and 7 face 0's (a lane with no exit). */
typedef struct {
  int nb, computed;
  pvLaneBlock *blk;
  int32_t code[4][8];
} pvLaneBlocks;

/* The block whose cells hold store cell index cell. */
static inline int pvLaneBlockOf(const pvLaneBlocks *lb, long long cell) {
  int b = lb->nb - 1;
  while (b > 0 && cell < lb->blk[b].cell) b--;
  return b;
}

/* The block whose points hold store point index p. */
static inline int pvLaneBlockOfPoint(const pvLaneBlocks *lb, long long p) {
  int b = lb->nb - 1;
  while (b > 0 && p < lb->blk[b].point) b--;
  return b;
}

/* lb's blocks for the scene's blocks mb, one after another in the stores
   (each block's cells, points and plane families from the totals before
   it on), with their shapes and the corner numbers; the totals in *np,
   *nc, npl.  PV_OK, or PV_ERESOURCE (lb->blk NULL). */
static inline int pvLaneBlocksSet(pvLaneBlocks *lb, const pvMultiBlock *mb, const char *what, size_t *np,
                                  size_t *nc, size_t npl[3]) {
  *np = *nc = npl[0] = npl[1] = npl[2] = 0;
  if (!(lb->blk = pvCalloc((size_t)mb->nb, sizeof *lb->blk, what))) return PV_ERESOURCE;
  lb->nb = mb->nb;
  for (int f = 0; f < 8; f++) {
    size_t o[4];
    faceOffsets(f < 6 ? f : 0, 2, 4, o); /* (sj 2, sk 4: the corner's number) */
    for (int c = 0; c < 4; c++) lb->code[c][f] = (int32_t)o[c];
  }
  for (int b = 0; b < mb->nb; b++) {
    const pvMbBlock *B = &mb->blk[b];
    const pvGrid *g = B->grid;
    pvLaneBlock *L = &lb->blk[b];
    L->mb = B;
    lb->computed += B->planes->computed != 0;
    L->cell = (long long)*nc;
    L->point = (long long)*np;
    for (int f = 0; f < 3; f++) {
      L->plane[f] = (long long)npl[f];
      npl[f] += B->planes->count[f];
    }
    L->cells = (long long)pvGridCells(g);
    ptrdiff_t dC[3], dP[3], dF[3][3];
    pvAxisDeltas(g->ni, g->nj, (ptrdiff_t)B->planes->ni, (ptrdiff_t)B->planes->nj, dC, dP, dF);
    const long long gd[PV_LB_N] = {g->ni - 1, g->nj - 1, g->nk - 1, dC[1],    dC[2],
                                   dP[1],     dP[2],     dF[1][0],  dF[2][0], dF[1][1],
                                   dF[2][1],  dF[1][2],  dF[2][2],  L->point, b};
    memcpy(L->gd, gd, sizeof gd);
    *np += pvGridPoints(g);
    *nc += pvGridCells(g);
  }
  return PV_OK;
}

/* The computed planes the planes' hook made last, per scanline: the six
   planes of up to PV_LANE_PCELLS cells (cellPlanesCompute's: the eight
   corners read once, each face by the store's rule), found by the cell's
   first point in the frame's stores (key: that index + 1; 0 empty), so a
   lane's six plane tests of one step make its cell's planes once. */
#define PV_LANE_PCELLS 32
typedef struct {
  size_t key[PV_LANE_PCELLS];
  pvPlane pl[PV_LANE_PCELLS][6];
} pvLanePlaneCells;

/* The plane pvLanePlane did not find in pc (or found no pc for): from the
   store of the block that holds the cell (lb; one grid, lb NULL: fp),
   stored, or computed by that store's rule (planestore.h: the stored
   plane's bits), the cell's six into pc's slot h where pc is given.  Out
   of line: the lanes' code keeps one copy of the rule, not one per plane
   test. */
static __attribute__((noinline, unused)) void pvLanePlaneMake(const pvFacePlanes *fp, const pvLaneBlocks *lb,
                                                              pvLanePlaneCells *pc, size_t h, int f,
                                                              size_t fi, size_t p0, pvPlane *out) {
  const size_t key = p0 + 1;
  if (lb) {
    const pvLaneBlock *lk = &lb->blk[pvLaneBlockOfPoint(lb, (long long)p0)];
    fp = lk->mb->planes;
    fi -= (size_t)lk->plane[f >> 1];
    p0 -= (size_t)lk->point;
  }
  if (!fp->computed || !pc) {
    pvFacePlaneAt(fp, f, fi, p0, out);
    return;
  }
  cellPlanesCompute(fp->grid, p0, -1, pc->pl[h]);
  pc->key[h] = key;
  *out = pc->pl[h][f];
}

/* The planes' hook of the lanes (LC_PLANE): face f's plane (fi its index
   in the stores' family f >> 1) of the cell whose first point is p0, both
   indices into the frame's stores: pc's (NULL: none) where it holds that
   cell, else pvLanePlaneMake's. */
static inline void pvLanePlane(const pvFacePlanes *fp, const pvLaneBlocks *lb, pvLanePlaneCells *pc, int f,
                               size_t fi, size_t p0, pvPlane *out) {
  const size_t h = (size_t)(((uint64_t)(p0 + 1) * 0x9E3779B97F4A7C15ull) >> 59); /* (32 slots) */
  if (pc && pc->key[h] == p0 + 1) {
    *out = pc->pl[h][f];
    return;
  }
  pvLanePlaneMake(fp, lb, pc, h, f, fi, p0, out);
}

#endif
