/*
** lanedrive.h -- what every lane walk of lanecore.h shares, written once:
** a lane made idle, its pixel written, a pixel's walk started, its entry
** at the next item-buffer fragment, a crossing recorded, the step bound,
** the step into the neighbour cell, the refill and the scanline driver.
** Included by each walk (lanepaper.h, lanewt.h) with LC_LT and LC_BT (its
** lanes' and bookkeeping's types, each opening with LC_LANES and LC_BOOK),
** LC_P(name) (its functions' names) and the hooks LC_START (a new ray's
** walk state), LC_FLUSH (every lane's pending crossing composited),
** LC_RAY (pixel x's ray s's direction), and on a multi-block scene (LC_MB)
** LC_HANDOVER (what the walk changes when a lane is handed over to a
** linked block's cell: its handedness and walk state); the walk defines
** LC_P(idle, finish, enter, step), and with LC_EVENTS its own
** LC_P(event, unentered) (what a stopped ray or a ray with no entry does:
** a hand-over, for one).  LC_LT, LC_BT, LC_P, LC_START, LC_FLUSH and
** LC_HANDOVER are undefined at its end.
** A lane walks one ray: with several rays a pixel (C->side x side, the
** mode's rays; pvLaneSide), one of its pixel's, the next lane the next
** ray of that pixel (its stratum's item buffer, sc->frame.ibs[s]), each
** ray's result kept and every pixel of the line averaged at its end in
** the rays' order, as the scalar walk averages (pvRayAdd, pvRaysMean).
*/

#ifndef PV_LANEDRIVE_ONCE
#define PV_LANEDRIVE_ONCE
/* The scanline driver's next ray: pixel x's ray s of n2 (side x side),
   and with several rays a pixel their results, n2 a pixel from the
   line's first (NULL with one: each pixel written when its ray ends). */
typedef struct {
  int x, s, n2;
  pvWalkResult *sub;
} pvLaneNext;
#endif

LC_FN void LC_P(idle)(LC_LT *L, LC_BT *B, int l);
LC_FN void LC_P(finish)(const LC_CTX *C, LC_LT *L, LC_BT *B, int l);
LC_FN int LC_P(enter)(const LC_CTX *C, LC_LT *L, LC_BT *B, int l);
LC_FN void LC_P(step)(const LC_CTX *C, LC_LT *L, LC_BT *B, vi active, vi *why, long *slowN, const int rel);

#ifndef LC_REL /* whether the lanes read the frame's planes (relative to the eye) */
#define LC_REL(C) ((C)->rel)
#define LC_REL_OWN
#endif
#ifndef LC_FRAGCELL /* an item-buffer fragment's cell as the lanes index it (simdwtslab.c: a slab's) */
#define LC_FRAGCELL(C, fr) ((fr)->cell)
#define LC_FRAGCELL_OWN
#endif
#ifndef LC_PLANEIDX /* 0: the walk reads no plane indices (bi, bj, bk) */
#define LC_PLANEIDX 1
#define LC_PLANEIDX_OWN
#endif

/* Lane l made idle: a valid cell so its loads stay in the arrays. */
LC_FN void LC_P(laneIdle)(LC_LT *L, LC_BT *B, int l) {
  B[l].x = -1;
  L->cell[l] = L->p0[l] = L->bi[l] = L->bj[l] = L->bk[l] = 0;
  L->ii[l] = L->jj[l] = L->kk[l] = 0;
  L->fe[l] = 0;
  L->hs[l] = 0;
  L->dx[l] = 1;
  L->dy[l] = L->dz[l] = 0;
  L->tP[l] = 0;
  L->T[l] = 1;
}

/* Lane l's ray's result into *r. */
LC_FN void LC_P(laneResult)(const LC_LT *L, const LC_BT *B, int l, pvWalkResult *r) {
  memset(r, 0, sizeof *r);
  r->covered = 1;
  r->walls = L->walls[l];
  r->tests = L->tests[l];
  r->lost = B[l].lost;
  r->stuck = B[l].stuck;
  r->entries = B[l].entries;
  r->rgb[0] = L->cr[l];
  r->rgb[1] = L->cg[l];
  r->rgb[2] = L->cb[l];
  r->alpha = (LC_T)(1 - L->T[l]);
}

/* Lane l's pixel written, and its counters; or with several rays a pixel
   its ray's result kept. */
LC_FN void LC_P(laneFinish)(const LC_CTX *C, LC_LT *L, LC_BT *B, int l) {
  if (B[l].sub) {
    LC_P(laneResult)(L, B, l, B[l].sub);
    return;
  }
  const int x = B[l].x;
  float *px = C->row + 4 * (x - C->x0);
  px[0] = (float)L->cr[l];
  px[1] = (float)L->cg[l];
  px[2] = (float)L->cb[l];
  px[3] = (float)(1 - L->T[l]);
  C->st->pixelsTotal++;
  C->st->pixelsCovered++;
  C->st->walls += L->walls[l];
  C->st->planeTests += L->tests[l];
  pvStatsLost(C->st, B[l].lost, C->sc->frame.badRays && C->sc->frame.badRays[(size_t)C->y * C->width + x]);
  C->st->stuckRays += B[l].stuck;
  if (C->nrec) C->nrec[x - C->x0] = B[l].nr;
  if (C->rays) LC_P(laneResult)(L, B, l, &C->rays[x - C->x0]);
}

/* Lane l's ray walked elsewhere (the float lanes' hand-off to the scalar
   walk) with result ray and nr crossings recorded: its pixel written with
   its counters, or with several rays a pixel the ray's result kept. */
LC_FN void LC_P(laneKeep)(const LC_CTX *C, const LC_BT *B, int l, const pvWalkResult *ray, long nr) {
  if (B[l].sub) {
    *B[l].sub = *ray;
    return;
  }
  const int x = B[l].x;
  const pvContext *sc = C->sc;
  pvPixelOut(ray, C->row + 4 * (x - C->x0), C->st,
             sc->frame.badRays && sc->frame.badRays[(size_t)C->y * C->width + x]);
  if (C->nrec) C->nrec[x - C->x0] = nr;
  if (C->rays) C->rays[x - C->x0] = *ray;
}

/* One crossing recorded (pvCrossing) for lane l's pixel (cell as the
   lanes keep it: on a multi-block scene its block's cell and the block). */
LC_FN void LC_P(record)(const LC_CTX *C, LC_BT *B, int l, double t, long long cell, int face, double v) {
  if (!C->rec) return;
  int blk = 0;
#if LC_MB
  blk = pvLaneBlockOf(C->lb, cell);
  cell -= C->lb->blk[blk].cell;
#endif
  pvCrossingPut(C->rec + (size_t)(B[l].x - C->x0) * C->cap, C->cap, &B[l].nr, t, (size_t)cell, face, blk,
                (float)v);
}

/* Lane l put in cell `cell` of block b (0 on one grid), entered through
   face fe: its cell, first point and plane bases as the lanes keep them,
   (i, j, k), the entry face, and on a multi-block scene its block's shape.
   Returns that grid, its field in *fv, the cell's first point (in the
   grid) in *p0 and its six plane indices (in the grid's families) in
   idx (0 with LC_PLANEIDX 0: the walk reads none). */
LC_FN const pvGrid *LC_P(laneCell)(const LC_CTX *C, LC_LT *L, int l, int b, size_t cell, int fe,
                                   const float **fv, size_t *p0, size_t idx[6], const pvFacePlanes **pl) {
  long long bc = 0, bp = 0, bpl[3] = {0, 0, 0};
  const pvGrid *g = C->sc->data->grid;
  size_t fni = (size_t)C->fni, fnj = (size_t)C->fnj;
  *fv = C->fv;
  *pl = C->sc->data->planes;
#if LC_MB
  const pvLaneBlock *lk = &C->lb->blk[b];
  g = lk->mb->grid;
  *fv = lk->mb->field->v;
  *pl = lk->mb->planes;
  fni = (size_t)lk->mb->planes->ni;
  fnj = (size_t)lk->mb->planes->nj;
  bc = lk->cell;
  bp = lk->point;
  for (int f = 0; f < 3; f++) bpl[f] = lk->plane[f];
  /* (the point and plane steps as the lanes keep indices) */
  for (int q = 0; q < PV_LB_N; q++)
    L->gd[q][l] = (LC_IT)(lk->gd[q] * (q >= PV_LB_DP1 && q <= PV_LB_DFK2 ? LC_ISCALE : 1));
#else
  (void)b;
#endif
  int i, j, k;
  pvGridCellIJK(g, cell, &i, &j, &k);
  *p0 = PV_PIDX(g, i, j, k);
  L->cell[l] = (LC_IT)(bc + (long long)cell);
  L->p0[l] = (LC_IT)(LC_ISCALE * (bp + (long long)*p0));
#if LC_PLANEIDX
  cellFaceIdx(fni, fnj, i, j, k, idx);
  L->bi[l] = (LC_IT)(LC_ISCALE * (bpl[0] + (long long)idx[0]));
  L->bj[l] = (LC_IT)(LC_ISCALE * (bpl[1] + (long long)idx[2]));
  L->bk[l] = (LC_IT)(LC_ISCALE * (bpl[2] + (long long)idx[4]));
#else
  (void)fni, (void)fnj, (void)bpl;
  for (int f = 0; f < 6; f++) idx[f] = 0;
#endif
  L->ii[l] = i;
  L->jj[l] = j;
  L->kk[l] = k;
  L->fe[l] = fe;
  return g;
}

/* Lane l enters the grid at its next fragment at or beyond tDone, in
   scalar code: its cell, first point, plane bases, (i, j, k), entry face
   and handedness set, the entry and its wall counted, tP the entry's t; X
   the entry point (on the double ray), *v the value there, *pe the entry
   face's plane (X NULL: the walk takes the value itself).  Returns the
   fragment, or NULL if there is none (or if the walk's LC_NEAR finds one
   too near the re-entry bound for its precision). */
LC_FN const pvFrag *LC_P(laneEnter)(const LC_CTX *C, LC_LT *L, LC_BT *B, int l, double X[3], double *v,
                                    pvPlane *pe) {
  const pvItemBuffer *ib = B[l].ib;
  for (; B[l].q < B[l].qe; B[l].q++) {
    const pvFrag *fr = &ib->frag[B[l].q];
#ifdef LC_NEAR
    if (LC_NEAR(B, l, fr->t, B[l].tDone)) return NULL;
#endif
    if (pvReentryBehind(fr->t, B[l].tDone)) continue;
    const int fe = fr->face;
    size_t idx[6], p0;
    const float *fv;
    const pvFacePlanes *fp;
    const pvGrid *g = LC_P(laneCell)(C, L, l, fr->block, LC_FRAGCELL(C, fr), fe, &fv, &p0, idx, &fp);
    L->hs[l] = fr->hand < 0 ? LC_SIGN : 0;
    B[l].entries++;
    const double t = fr->t, *d = B[l].dir;
    if (X) {
      X[0] = C->e[0] + t * d[0];
      X[1] = C->e[1] + t * d[1];
      X[2] = C->e[2] + t * d[2];
#if LC_MB /* (the block's store, stored or computed) */
      pvFacePlaneAt(fp, fe, idx[fe], p0, pe);
#else
      LC_PLANE(C, fe, idx[fe], p0, pe);
#endif
      *v = faceValue(g, fv, p0, fe, pe->n, X);
    }
    (void)fp, (void)g;
    L->walls[l]++;
    L->tP[l] = (LC_T)t;
    B[l].q++;
    return fr;
  }
  return NULL;
}

/* The start of a cell step: the lanes at the step bound in *stuck, every
   lane's step counted, its six faces' plane indices in fidx; returns the
   lanes that step. */
LC_FN vi LC_P(stepStart)(const LC_CTX *C, LC_LT *L, vi active, vi *stuck, vi fidx[6]) {
  *stuck = active & (L->steps + 1 > C->stepBound);
  L->steps += active & 1;
  fidx[0] = L->bi;
  fidx[1] = L->bi + LC_ISCALE;
  fidx[2] = L->bj;
#if LC_MB
  fidx[3] = L->bj + L->gd[PV_LB_DFJ1];
  fidx[4] = L->bk;
  fidx[5] = L->bk + L->gd[PV_LB_DFK2];
#else
  fidx[3] = L->bj + LC_ISCALE * C->dJ;
  fidx[4] = L->bk;
  fidx[5] = L->bk + LC_ISCALE * C->dK;
#endif
  return active & ~*stuck;
}

/* The lanes in run go across face bf into the neighbour cell, or out of
   the grid: returns those that leave.  Cell, first point and plane bases
   change by walk.c's dCell, dPt, dPl (+ across faces 1 3 5, - across
   0 2 4): 8 lanes of 32 bits from the table by face (dTab, the scaled
   changes); else with byIJK on AVX2 made from (i, j, k) again (all below
   2^32: 32-bit products); else by the face's masks. */
LC_FN vi LC_P(cross)(const LC_CTX *C, LC_LT *L, vi run, vi bf, const int byIJK) {
  const vi m0 = bf == 0, m1 = bf == 1, m2 = bf == 2, m3 = bf == 3, m4 = bf == 4, m5 = bf == 5;
#if LC_MB
  /* each lane by its block's shape; a lane that leaves its block keeps
     the face it left by in fe, flagged 8 (handover reads it), and a lane
     that steps into a blanked cell leaves too: in a multi-block scene
     that cell is outside the block (walk.c) */
  (void)byIJK;
  const vi *gd = L->gd;
  const vi leave =
      run & ((m0 & (L->ii == 0)) | (m1 & (L->ii == gd[PV_LB_CI] - 1)) | (m2 & (L->jj == 0)) |
             (m3 & (L->jj == gd[PV_LB_CJ] - 1)) | (m4 & (L->kk == 0)) | (m5 & (L->kk == gd[PV_LB_CK] - 1)));
  const vi mv = run & ~leave, one = LC_ALLI(1), onei = LC_ALLI(LC_ISCALE);
  L->ii += (m0 - m1) & mv;
  L->jj += (m2 - m3) & mv;
  L->kk += (m4 - m5) & mv;
  L->fe = LCF(seli)(mv, bf ^ 1, LCF(seli)(leave, bf | 8, L->fe));
#define LC_D(d0, d1, d2) ((m1 & (d0)) - (m0 & (d0)) + (m3 & (d1)) - (m2 & (d1)) + (m5 & (d2)) - (m4 & (d2)))
  L->cell += mv & LC_D(one, gd[PV_LB_DC1], gd[PV_LB_DC2]);
  L->p0 += mv & LC_D(onei, gd[PV_LB_DP1], gd[PV_LB_DP2]);
  L->bi += mv & LC_D(onei, gd[PV_LB_DFI1], gd[PV_LB_DFI2]);
  L->bj += mv & LC_D(onei, gd[PV_LB_DFJ1], gd[PV_LB_DFJ2]);
  L->bk += mv & LC_D(onei, gd[PV_LB_DFK1], gd[PV_LB_DFK2]);
#undef LC_D
  vi into = LC_ALLI(0);
  if (C->blank && LCF(any)(mv))
    for (int l = 0; l < LC_W; l++)
      if (mv[l] && C->blank[L->cell[l]]) into[l] = -1;
  return leave | into;
#else
  const vi leave = run & ((m0 & (L->ii == 0)) | (m1 & (L->ii == C->ci - 1)) | (m2 & (L->jj == 0)) |
                          (m3 & (L->jj == C->cj - 1)) | (m4 & (L->kk == 0)) | (m5 & (L->kk == C->ck - 1)));
  const vi mv = run & ~leave;
  L->ii += (m0 - m1) & mv;
  L->jj += (m2 - m3) & mv;
  L->kk += (m4 - m5) & mv;
  L->fe = LCF(seli)(mv, bf ^ 1, L->fe);
#ifdef LC_LEAVEFACE /* a walk that reads the face a lane left by (simdfwtslab.c: a slab's face) */
  L->fe = LCF(seli)(leave, bf | 8, L->fe);
#endif
  (void)byIJK;
#if LC_AVX2 && LC_F32
#define LC_D(q)                                                                                              \
  (mv & (vi)_mm256_permutevar8x32_epi32(_mm256_loadu_si256((const __m256i *)C->dTab[q]), (__m256i)(bf & 7)))
  L->cell += LC_D(0);
  L->p0 += LC_D(1);
#if LC_PLANEIDX
  L->bi += LC_D(2);
  L->bj += LC_D(3);
  L->bk += LC_D(4);
#endif
#undef LC_D
  return leave;
#else
#if LC_AVX2
#define LC_MUL(a, b)                                                                                         \
  ({                                                                                                         \
    LCF(u) A_ = {.l = (a)}, R_;                                                                              \
    const __m256i B_ = _mm256_set1_epi64x(b);                                                                \
    LC_EACH { R_.i[h] = _mm256_mul_epu32(A_.i[h], B_); }                                                     \
    R_.l;                                                                                                    \
  })
  if (byIJK) {
    const vi i = L->ii, j = L->jj, k = L->kk;
    L->cell = i + LC_MUL(j, C->dC[1]) + LC_MUL(k, C->dC[2]);
    L->p0 = i + LC_MUL(j, C->dP[1]) + LC_MUL(k, C->dP[2]);
    L->bi = i + LC_MUL(j, C->dFi[1]) + LC_MUL(k, C->dFi[2]);
    L->bj = i + LC_MUL(j, C->dFj[1]) + LC_MUL(k, C->dFj[2]);
    L->bk = i + LC_MUL(j, C->dFk[1]) + LC_MUL(k, C->dFk[2]);
    return leave;
  }
#undef LC_MUL
#endif
#define LC_D(D)                                                                                              \
  ((m1 & (D)[0]) - (m0 & (D)[0]) + (m3 & (D)[1]) - (m2 & (D)[1]) + (m5 & (D)[2]) - (m4 & (D)[2]))
  L->cell += mv & LC_D(C->dC);
  L->p0 += mv & LC_D(C->dP);
  L->bi += mv & LC_D(C->dFi);
  L->bj += mv & LC_D(C->dFj);
  L->bk += mv & LC_D(C->dFk);
#undef LC_D
  return leave;
#endif
#endif
}

#if LC_MB
/* Lane l left its block (cross): if through a face the scene links to a
   cell of another block that is not blanked, it goes on in that cell,
   entered through the linked face at the same t and point (one wall,
   counted at the exit; walk.c's and walkmodes.c's hand-over), the walk's
   own part by LC_HANDOVER: 1.  Else (a face on the domain's boundary, or
   a step into a blanked cell): 0. */
LC_FN int LC_P(handover)(const LC_CTX *C, LC_LT *L, LC_BT *B, int l) {
  if (!(L->fe[l] & 8)) return 0;
  const int f = (int)(L->fe[l] & 7);
  const pvLaneBlocks *lb = C->lb;
  const pvLaneBlock *from = &lb->blk[L->gd[PV_LB_BLOCK][l]];
  const pvLink *ln = pvMultiBlockLink(from->mb, (int)L->ii[l], (int)L->jj[l], (int)L->kk[l], f);
  if (ln->block < 0) return 0;
  const pvMbBlock *to = lb->blk[ln->block].mb;
  if (to->cellBlank && to->cellBlank[ln->cell]) return 0;
  size_t idx[6], p0;
  const float *fv;
  const pvFacePlanes *fp;
  LC_P(laneCell)(C, L, l, ln->block, ln->cell, ln->face, &fv, &p0, idx, &fp);
  LC_HANDOVER(C, L, B, l, ln, f);
  return 1;
}
#endif

/* Lane l's walk of the scanline's next ray that enters the grid, from
   *nx on, started: 0 at the line's end.  One ray a pixel: the pixels it
   does not cover are written at once (their pvWalkResult and crossing
   count zeroed); several: each ray from its stratum's item buffer, a ray
   that does not enter the grid kept as zero. */
LC_FN int LC_P(laneStart)(const LC_CTX *C, LC_LT *L, LC_BT *B, int l, pvLaneNext *nx) {
  const pvContext *sc = C->sc;
  while (nx->x < C->x1) {
    const int x = nx->x, s = nx->s;
    const pvItemBuffer *ib = nx->sub ? sc->frame.ibs[s] : sc->frame.ib;
    const size_t p = (size_t)C->y * ib->width + x;
    pvWalkResult *sub = NULL;
    if (nx->sub) {
      sub = nx->sub + (size_t)(x - C->x0) * nx->n2 + s;
      if (++nx->s == nx->n2) {
        nx->s = 0;
        nx->x++;
      }
      if (ib->start[p] == ib->start[p + 1]) {
        memset(sub, 0, sizeof *sub);
        continue;
      }
    } else {
      nx->x++;
      float *px = C->row + 4 * (x - C->x0);
      px[0] = px[1] = px[2] = px[3] = 0;
      if (C->nrec) C->nrec[x - C->x0] = 0;
      if (ib->start[p] == ib->start[p + 1]) {
        C->st->pixelsTotal++;
        if (C->rays) memset(&C->rays[x - C->x0], 0, sizeof C->rays[0]);
        continue;
      }
    }
    double *dir = B[l].dir;
    LC_RAY(C, x, s, dir);
    B[l].x = x;
    B[l].s = s;
    B[l].ib = ib;
    B[l].sub = sub;
    B[l].q = ib->start[p];
    B[l].qe = ib->start[p + 1];
    B[l].tDone = -HUGE_VAL;
    B[l].lost = B[l].stuck = B[l].entries = 0;
    B[l].nr = 0;
    L->dx[l] = (LC_T)dir[0];
    L->dy[l] = (LC_T)dir[1];
    L->dz[l] = (LC_T)dir[2];
    L->T[l] = 1;
    L->cr[l] = L->cg[l] = L->cb[l] = 0;
    L->walls[l] = L->tests[l] = L->steps[l] = 0;
    return 1;
  }
  return 0;
}

#ifndef LC_EVENTS
/* Lane l's ray stopped (why: 1 at the step bound, 2 lost, 3 left the
   grid): 1 if it enters the grid again further on, else 0, its pixel
   written. */
LC_FN int LC_P(event)(const LC_CTX *C, LC_LT *L, LC_BT *B, int l, LC_IT why) {
  if (why == 1) {
    B[l].stuck = 1;
    B[l].lost = 1;
  } else {
    if (why == 2) B[l].lost = 1;
#if LC_MB
    if (why == 3 && LC_P(handover)(C, L, B, l)) return 1;
#endif
    B[l].tDone = L->tP[l];
    if (LC_P(enter)(C, L, B, l) == 1) return 1;
  }
  LC_P(finish)(C, L, B, l);
  return 0;
}

/* Lane l's new ray found no entry to walk (cannot happen on the first
   fragment, kept for safety): its pixel written. */
LC_FN void LC_P(unentered)(const LC_CTX *C, LC_LT *L, LC_BT *B, int l) { LC_P(finish)(C, L, B, l); }
#endif

/* Give lane l the scanline's next ray with a walk to do, or make it
   idle. */
LC_FN void LC_P(refill)(const LC_CTX *C, LC_LT *L, LC_BT *B, int l, pvLaneNext *nx) {
  while (LC_P(laneStart)(C, L, B, l, nx)) {
    LC_START(C, L, B, l, B[l].dir);
    if (LC_P(enter)(C, L, B, l) == 1) return;
    LC_P(unentered)(C, L, B, l);
  }
  LC_P(idle)(L, B, l);
}

#ifndef LC_NOSCAN /* (a walk with a driver of its own: simdfwtslab.c) */
/* With several rays a pixel, the line's pixels written at its end: each
   its rays' results added in their order and averaged (pvRayAdd,
   pvRaysMean: pvWalkModesPixel's arithmetic), with its counters. */
LC_FN void LC_P(pixels)(const LC_CTX *C, const pvLaneNext *nx) {
  const uint8_t *bad = C->sc->frame.badRays ? C->sc->frame.badRays + (size_t)C->y * C->width : NULL;
  for (int x = C->x0; x < C->x1; x++) {
    const pvWalkResult *r = nx->sub + (size_t)(x - C->x0) * nx->n2;
    pvWalkResult ray;
    memset(&ray, 0, sizeof ray);
    for (int s = 0; s < nx->n2; s++) pvRayAdd(&ray, &r[s]);
    pvRaysMean(&ray, nx->n2);
    pvPixelOut(&ray, C->row + 4 * (x - C->x0), C->st, bad && bad[x]);
    if (C->rays) C->rays[x - C->x0] = ray;
  }
}

/* The scanline: LC_W lanes, each refilled from the next ray when its ray
   ends (the next pixel's, or the next of its pixel's several). */
static LC_TARGET void LC_P(scan)(const LC_CTX *C) {
  LC_LT L;
  LC_BT B[LC_W];
  pvLaneNext nx = {C->x0, 0, C->side * C->side, NULL};
  if (nx.n2 > 1 && C->x1 > C->x0 &&
      !(nx.sub = pvMalloc((size_t)(C->x1 - C->x0) * (size_t)nx.n2, sizeof *nx.sub, "the lanes' rays"))) {
    pvWarn("SIMD engine: out of memory for scanline %d's %d rays a pixel; left black", C->y, nx.n2);
    memset(C->row, 0, sizeof(float) * 4 * (size_t)(C->x1 - C->x0));
    C->st->pixelsTotal += C->x1 - C->x0;
    return;
  }
  memset(&L, 0, sizeof L);
  memset(B, 0, sizeof B);
  for (int l = 0; l < LC_W; l++) LC_P(refill)(C, &L, B, l, &nx);
  vi active = (vi){0};
  int n = 0;
  long slots = 0, busy = 0, slow = 0;
  for (int l = 0; l < LC_W; l++) {
    active[l] = B[l].x >= 0 ? -1 : 0;
    n += B[l].x >= 0;
  }
  while (n) {
    slots += LC_W;
    busy += n;
    vi why;
    if (LC_REL(C))
      LC_P(step)(C, &L, B, active, &why, &slow, 1); /* two copies: no test of rel inside */
    else
      LC_P(step)(C, &L, B, active, &why, &slow, 0);
    if (!LCF(any)(why)) continue;
    LC_FLUSH(C, &L);
    for (int l = 0; l < LC_W; l++) {
      if (!why[l] || LC_P(event)(C, &L, B, l, why[l])) continue;
      LC_P(refill)(C, &L, B, l, &nx);
      if (B[l].x < 0) {
        active[l] = 0;
        n--;
      }
    }
  }
  C->st->laneSlots += slots;
  C->st->laneBusy += busy;
  C->st->laneScalar += slow;
  if (nx.sub) {
    LC_P(pixels)(C, &nx);
    free(nx.sub);
  }
}
#endif
#ifdef LC_REL_OWN
#undef LC_REL
#undef LC_REL_OWN
#endif
#ifdef LC_FRAGCELL_OWN
#undef LC_FRAGCELL
#undef LC_FRAGCELL_OWN
#endif
#ifdef LC_PLANEIDX_OWN
#undef LC_PLANEIDX
#undef LC_PLANEIDX_OWN
#endif
/* the walk's hooks, for the next walk */
#undef LC_LT
#undef LC_BT
#undef LC_P
#undef LC_START
#undef LC_FLUSH
#undef LC_HANDOVER
