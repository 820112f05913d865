/*
** laneslab.h -- the driver of the watertight lanes on a data-parallel
** slab: the float engine's (simdfwtslab.c) and the double engine's
** (simdwtslab.c), included after each lanecore.h instance of those files
** (LC_NAME, LC_TARGET still defined; the instance built with LC_NOSCAN and
** LC_LEAVEFACE).  Its lanes are refilled not from a scanline's pixels but
** from a batch of rays carried between slabs (pvFwtRay, pvSimdSlabRay): a
** lane is put where its ray was (in a cell, or at an item-buffer entry)
** with the lanes' state it had, walked by lanewt.h's step, and handed back
** where the ray goes into another slab's cell, where it ends, or (float)
** where the float walk does not settle it.  Not a header of its own: no
** include guard.
*/

#define SL(x)         SL_CAT(x, LC_NAME)
#define SL_GOES_ON    (-3) /* slabEvent: the ray goes on in its lane */
#define SL_CAT(a, b)  SL_CAT2(a, b)
#define SL_CAT2(a, b) a##b
#if LC_F32
#define SL_RAY pvFwtRay
#else
#define SL_RAY pvSimdSlabRay
#endif

#if LC_F32

/* Lane l given ray r, which is in this slab: the walk state the lanes
   would have kept (wlaneStart's and wstart's, then the ray's own), and
   its cell: the one it went into, or its entry at fragment r->q (lanedrive.h's
   laneEnter and lanewt.h's wenter for that fragment: the rank that
   looked it up did the re-entry tests). */
static inline LC_TARGET void SL(slabEnterAt)(const LC_CTX *C, const pvSlab *slab, SL(wlanes) * L,
                                             SL(wbook) * B, int l, uint32_t q) {
  const pvFrag *fr = &C->sc->frame.ib->frag[q];
  size_t idx[6], p0;
  const float *fv;
  const pvFacePlanes *fp;
  SL(wlaneCell)
  (C, L, l, 0, fr->cell - (size_t)slab->k0 * (size_t)C->ci * (size_t)C->cj, fr->face, &fv, &p0, idx, &fp);
  L->hs[l] = fr->hand < 0 ? (int32_t)INT32_MIN : 0;
  B[l].entries++;
  L->walls[l]++;
  L->tP[l] = (float)fr->t;
  B[l].q = q + 1;
  L->fresh[l] = -1;
  B[l].tIn = B[l].tSeg[1] = fr->t; /* (lanewt.h's wenter) */
}

static inline LC_TARGET void SL(slabLoad)(const LC_CTX *C, const pvSlab *slab, SL(wlanes) * L, SL(wbook) * B,
                                          int l, const pvFwtRay *r) {
  double *dir = B[l].dir;
  pvCameraRay(C->sc->frame.cam, r->x + 0.5, r->y + 0.5, dir);
  B[l].x = r->x;
  B[l].q = r->q;
  B[l].qe = r->qe;
  B[l].tDone = r->tDone;
  B[l].lost = B[l].stuck = 0;
  B[l].entries = r->entries;
  B[l].nr = 0;
  L->dx[l] = (float)dir[0];
  L->dy[l] = (float)dir[1];
  L->dz[l] = (float)dir[2];
  L->T[l] = r->T;
  L->cr[l] = r->cr;
  L->cg[l] = r->cg;
  L->cb[l] = r->cb;
  L->walls[l] = r->walls;
  L->tests[l] = r->tests;
  L->steps[l] = r->steps;
  SL(wstart)(C, L, B, l, dir);
  L->depth[l] = r->depth;
  L->fV[l] = r->fV;
  L->fR[l] = r->fR;
  L->fG[l] = r->fG;
  L->fB[l] = r->fB;
  L->fS[l] = r->fS;
  L->fC[l] = r->fC;
  B[l].lastValue = r->lastValue;
  B[l].tSeg[0] = r->tSeg[0];
  B[l].tSeg[1] = r->tSeg[1];
  for (int a = 0; a < 3; a++) B[l].pe[a] = r->pe[a];
  if (!r->inCell) {
    SL(slabEnterAt)(C, slab, L, B, l, r->q);
    return;
  }
  size_t idx[6], p0;
  const float *fv;
  const pvFacePlanes *fp;
  const size_t cell =
      (size_t)r->i + (size_t)C->ci * ((size_t)r->j + (size_t)C->cj * (size_t)(r->k - slab->k0));
  SL(wlaneCell)(C, L, l, 0, cell, r->fe, &fv, &p0, idx, &fp);
  L->hs[l] = r->hs;
  L->fresh[l] = r->fresh;
  L->tP[l] = r->tP;
  B[l].tIn = r->tIn;
}

/* Lane l's state into its ray r (where it goes on: in the whole grid's
   cell (i, j, k) through fe, or at entry q). */
static inline LC_TARGET void SL(slabSave)(const SL(wlanes) * L, const SL(wbook) * B, int l, pvFwtRay *r,
                                          int inCell, int i, int j, int k, int fe) {
  r->q = B[l].q;
  r->qe = B[l].qe;
  r->tDone = B[l].tDone;
  r->tIn = B[l].tIn;
  r->entries = B[l].entries;
  r->inCell = inCell;
  r->i = i;
  r->j = j;
  r->k = k;
  r->fe = fe;
  r->hs = L->hs[l];
  r->fresh = L->fresh[l];
  r->steps = L->steps[l];
  r->walls = L->walls[l];
  r->tests = L->tests[l];
  r->fC = L->fC[l];
  r->tP = L->tP[l];
  r->T = L->T[l];
  r->cr = L->cr[l];
  r->cg = L->cg[l];
  r->cb = L->cb[l];
  r->depth = L->depth[l];
  r->fV = L->fV[l];
  r->fR = L->fR[l];
  r->fG = L->fG[l];
  r->fB = L->fB[l];
  r->fS = L->fS[l];
  r->alpha = 1 - L->T[l]; /* (lanedrive.h's laneFinish: in float) */
  r->lastValue = B[l].lastValue;
  r->tSeg[0] = B[l].tSeg[0];
  r->tSeg[1] = B[l].tSeg[1];
  for (int a = 0; a < 3; a++) r->pe[a] = B[l].pe[a];
}

/* Lane l's ray stopped (why: 1 at the step bound, 2 not settled in float,
   3 out of its cells): lanewt.h's wevent, but where the ray goes into a
   cell of another slab (across a k face the slab shares, or at an entry
   there) its state is handed back.  Returns SL_GOES_ON if it goes on in
   this lane (an entry in this slab), else its result (pvFwtSlabWalk's
   res). */
static inline LC_TARGET int SL(slabEvent)(const LC_CTX *C, const pvSlab *slab, SL(wlanes) * L, SL(wbook) * B,
                                          int l, int32_t why, pvFwtRay *r) {
  if (why != 3) return -2; /* the one-grid engine hands it off (whandoff) */
  const int f = (int)(L->fe[l] & 7), kk = (int)L->kk[l];
  /* across a face of the slab that is inside the grid: into the next
     slab's cell, as cross() would have stepped it in one grid */
  if (f == 4 && kk == 0 && slab->k0 > 0) {
    SL(slabSave)(L, B, l, r, 1, (int)L->ii[l], (int)L->jj[l], slab->k0 - 1, 5);
    return slab->k0 - 1;
  }
  if (f == 5 && kk == C->ck - 1 && slab->k1 < slab->nk - 1) {
    SL(slabSave)(L, B, l, r, 1, (int)L->ii[l], (int)L->jj[l], slab->k1, 4);
    return slab->k1;
  }
  /* out of the grid: its next entry (laneEnter's tests: one too near the
     re-entry bound for float hands the ray off, LC_NEAR) */
  const pvItemBuffer *ib = C->sc->frame.ib;
  B[l].tDone = L->tP[l];
  const double tDone = B[l].tDone;
  for (; B[l].q < B[l].qe; B[l].q++) {
    const pvFrag *fr = &ib->frag[B[l].q];
    if (isfinite(tDone) && fabs(fr->t - tDone) <= 0x1p-18 * fabs(tDone)) return -2;
    if (pvReentryBehind(fr->t, tDone)) continue;
    const int kg = (int)(fr->cell / ((size_t)C->ci * (size_t)C->cj));
    if (kg >= slab->k0 && kg < slab->k1) {
      SL(slabEnterAt)(C, slab, L, B, l, B[l].q);
      return SL_GOES_ON;
    }
    SL(slabSave)(L, B, l, r, 0, 0, 0, 0, 0);
    return kg;
  }
  SL(slabSave)(L, B, l, r, 0, 0, 0, 0, 0);
  return -1;
}

/* Lane l given ray r: 1 (it walks on in the lane). */
static inline LC_TARGET int SL(slabGive)(const LC_CTX *C, const pvSlab *slab, SL(wlanes) * L, SL(wbook) * B,
                                         int l, SL_RAY *r) {
  SL(slabLoad)(C, slab, L, B, l, r);
  return 1;
}
#else
/* The double lanes.  The whole grid's point index of this slab's first
   point (its points k0..k1), and of the planes of family a's first face. */
static inline size_t SL(slabPoints)(const LC_CTX *C, const pvSlab *slab) {
  return (size_t)slab->k0 * (size_t)(C->ci + 1) * (size_t)(C->cj + 1);
}
static inline size_t SL(slabPlanes)(const LC_CTX *C, const pvSlab *slab, int a) {
  const long long dk = a == 0 ? C->dFi[2] : a == 1 ? C->dFj[2] : C->dFk[2]; /* (pvAxisDeltas' dF[2][a]) */
  return (size_t)slab->k0 * (size_t)dk;
}

/* Lane l's ray r's walk state put back in the lanes (the ray along its
   pixel's direction: the same bits; wstart's, then the ray's own); its
   cell the one it went into (i, j, k), or its entry at fragment r->q
   (wenter: the rank that looked it up made the re-entry tests).  Returns
   1, or 0 if it has no entry there (cannot happen: the ray is then over,
   its state in r). */
static inline LC_TARGET int SL(slabGive)(const LC_CTX *C, const pvSlab *slab, SL(wlanes) * L, SL(wbook) * B,
                                         int l, SL_RAY *r) {
  const pvContext *sc = C->sc;
  double *dir = B[l].dir;
  pvLaneRay(sc, r->x, r->y, 0, 1, dir);
  B[l].x = r->x;
  B[l].s = 0;
  B[l].ib = sc->frame.ib;
  B[l].sub = NULL;
  B[l].q = r->q;
  B[l].qe = r->qe;
  B[l].tDone = r->tDone;
  B[l].lost = r->lost;
  B[l].stuck = r->stuck;
  B[l].entries = r->entries;
  B[l].nr = 0;
  L->dx[l] = dir[0];
  L->dy[l] = dir[1];
  L->dz[l] = dir[2];
  L->T[l] = r->T;
  L->cr[l] = r->cr;
  L->cg[l] = r->cg;
  L->cb[l] = r->cb;
  L->walls[l] = r->walls;
  L->tests[l] = r->tests;
  L->steps[l] = r->steps;
  SL(wstart)(C, L, B, l, dir);
  L->depth[l] = r->depth;
  L->fV[l] = r->fV;
  L->fR[l] = r->fR;
  L->fG[l] = r->fG;
  L->fB[l] = r->fB;
  L->fS[l] = r->fS;
  L->fC[l] = r->fC;
  B[l].lastValue = r->lastValue;
  for (int a = 0; a < 3; a++) B[l].pe[a] = r->pe[a];
  if (!r->inCell) {
    if (SL(wenter)(C, L, B, l) == 1) return 1;
    r->alpha = 1 - r->T;
    return 0;
  }
  size_t idx[6], p0;
  const float *fv;
  const pvFacePlanes *fp;
  const size_t cell =
      (size_t)r->i + (size_t)C->ci * ((size_t)r->j + (size_t)C->cj * (size_t)(r->k - slab->k0));
  SL(wlaneCell)(C, L, l, 0, cell, r->fe, &fv, &p0, idx, &fp);
  L->hs[l] = r->hs;
  L->tP[l] = r->tP;
  /* the last exit and the exits at no advance, this slab's indices */
  const size_t off = SL(slabPoints)(C, slab);
  L->lf[l] = r->lf;
  L->ltri[l] = r->ltri;
  L->lw[l] = r->lw;
  L->lret[l] = r->lret;
  L->llo[l] = r->llo;
  L->lhi[l] = r->lhi;
  L->lp0[l] = r->lf >= 0 ? (long long)((size_t)r->lp0 - off) : 0;
  L->lpl[l] = r->lf >= 0 ? (long long)((size_t)r->lpl - SL(slabPlanes)(C, slab, r->lf >> 1)) : 0;
  B[l].still.t = r->stillT;
  B[l].still.n = (int)r->stillN;
  for (int q = 0; q < B[l].still.n; q++) B[l].still.key[q] = r->stillKey[q] - 8 * (uint64_t)off;
  return 1;
}

/* Lane l's state into its ray r (where it goes on: in the whole grid's
   cell (i, j, k) through fe, or at entry q; or over), its indices the
   whole grid's. */
static inline LC_TARGET void SL(slabSave)(const LC_CTX *C, const pvSlab *slab, const SL(wlanes) * L,
                                          const SL(wbook) * B, int l, SL_RAY *r, int inCell, int i, int j,
                                          int k, int fe) {
  const size_t off = SL(slabPoints)(C, slab);
  r->q = B[l].q;
  r->qe = B[l].qe;
  r->tDone = B[l].tDone;
  r->lost = B[l].lost;
  r->stuck = B[l].stuck;
  r->entries = B[l].entries;
  r->inCell = inCell;
  r->i = i;
  r->j = j;
  r->k = k;
  r->fe = fe;
  r->hs = L->hs[l];
  r->steps = L->steps[l];
  r->walls = L->walls[l];
  r->tests = L->tests[l];
  r->tP = L->tP[l];
  r->T = L->T[l];
  r->cr = L->cr[l];
  r->cg = L->cg[l];
  r->cb = L->cb[l];
  r->depth = L->depth[l];
  r->fV = L->fV[l];
  r->fR = L->fR[l];
  r->fG = L->fG[l];
  r->fB = L->fB[l];
  r->fS = L->fS[l];
  r->fC = L->fC[l];
  r->alpha = 1 - L->T[l]; /* (lanedrive.h's laneFinish, before its float) */
  r->lastValue = B[l].lastValue;
  for (int a = 0; a < 3; a++) r->pe[a] = B[l].pe[a];
  r->lf = (int32_t)L->lf[l];
  r->ltri = (int32_t)L->ltri[l];
  r->lw = (int32_t)L->lw[l];
  r->lret = (int32_t)L->lret[l];
  r->llo = L->llo[l];
  r->lhi = L->lhi[l];
  r->lp0 = r->lf >= 0 ? (int64_t)((size_t)L->lp0[l] + off) : 0;
  r->lpl = r->lf >= 0 ? (int64_t)((size_t)L->lpl[l] + SL(slabPlanes)(C, slab, r->lf >> 1)) : 0;
  r->stillT = B[l].still.t;
  r->stillN = B[l].still.n;
  for (int q = 0; q < B[l].still.n; q++) r->stillKey[q] = B[l].still.key[q] + 8 * (uint64_t)off;
}

/* Lane l's ray stopped (why: 1 at the step bound, 2 lost, 3 out of its
   cells): lanedrive.h's event, but where the ray goes into a cell of
   another slab (across a k face the slab shares: only a lane that left
   its cells, why 3; or at an entry there, looked up as the event does
   after a lost ray or one out of the grid) its state is handed back.
   Returns SL_GOES_ON if it goes on in this lane (an entry in this slab),
   else its result (pvSimdSlabWalk's res). */
static inline LC_TARGET int SL(slabEvent)(const LC_CTX *C, const pvSlab *slab, SL(wlanes) * L, SL(wbook) * B,
                                          int l, int64_t why, SL_RAY *r) {
  if (why == 1) {
    B[l].stuck = 1;
    B[l].lost = 1;
    SL(slabSave)(C, slab, L, B, l, r, 0, 0, 0, 0, 0);
    return -1;
  }
  if (why == 2) B[l].lost = 1;
  if (why == 3) {
    const int f = (int)(L->fe[l] & 7), kk = (int)L->kk[l];
    if (f == 4 && kk == 0 && slab->k0 > 0) {
      SL(slabSave)(C, slab, L, B, l, r, 1, (int)L->ii[l], (int)L->jj[l], slab->k0 - 1, 5);
      return slab->k0 - 1;
    }
    if (f == 5 && kk == C->ck - 1 && slab->k1 < slab->nk - 1) {
      SL(slabSave)(C, slab, L, B, l, r, 1, (int)L->ii[l], (int)L->jj[l], slab->k1, 4);
      return slab->k1;
    }
  }
  /* its next entry (laneEnter's test), here or in another slab */
  const pvItemBuffer *ib = C->sc->frame.ib;
  B[l].tDone = L->tP[l];
  for (; B[l].q < B[l].qe; B[l].q++) {
    const pvFrag *fr = &ib->frag[B[l].q];
    if (pvReentryBehind(fr->t, B[l].tDone)) continue;
    const int kg = (int)(fr->cell / ((size_t)C->ci * (size_t)C->cj));
    if (kg >= slab->k0 && kg < slab->k1 && SL(wenter)(C, L, B, l) == 1) return SL_GOES_ON;
    SL(slabSave)(C, slab, L, B, l, r, 0, 0, 0, 0, 0);
    return kg;
  }
  SL(slabSave)(C, slab, L, B, l, r, 0, 0, 0, 0, 0);
  return -1;
}
#endif

/* The rays r[0..n) in LC_W lanes, each lane given the next ray when its
   own stops (pvFwtSlabWalk, pvSimdSlabWalk). */
static LC_TARGET void SL(slabWalk)(const LC_CTX *C, const pvSlab *slab, SL_RAY *const *r, size_t n,
                                   int *res) {
  SL(wlanes) L;
  SL(wbook) B[LC_W];
  size_t slot[LC_W], next = 0;
  memset(&L, 0, sizeof L);
  memset(B, 0, sizeof B);
  SL(vi) active = (SL(vi)){0};
  int live = 0;
  for (int l = 0; l < LC_W; l++) {
    SL(widle)(&L, B, l);
    while (next < n) {
      slot[l] = next;
      if (SL(slabGive)(C, slab, &L, B, l, r[next++])) {
        active[l] = -1;
        live++;
        break;
      }
      res[slot[l]] = -1;
    }
  }
  long slots = 0, busy = 0, slow = 0;
  while (live) {
    slots += LC_W;
    busy += live;
    SL(vi) why;
#if LC_F32
    SL(wstep)(C, &L, B, active, &why, &slow, 0);
#else
    if (C->rel) /* (two copies, as the scanline driver's) */
      SL(wstep)(C, &L, B, active, &why, &slow, 1);
    else
      SL(wstep)(C, &L, B, active, &why, &slow, 0);
#endif
    if (!SL(any)(why)) continue;
    for (int l = 0; l < LC_W; l++) {
      if (!why[l]) continue;
      const int g = SL(slabEvent)(C, slab, &L, B, l, why[l], r[slot[l]]);
      if (g == SL_GOES_ON) continue;
      res[slot[l]] = g;
      int given = 0;
      while (!given && next < n) {
        slot[l] = next;
        if (!(given = SL(slabGive)(C, slab, &L, B, l, r[next++]))) res[slot[l]] = -1;
      }
      if (!given) {
        SL(widle)(&L, B, l);
        active[l] = 0;
        live--;
      }
    }
  }
  C->st->laneSlots += slots;
  C->st->laneBusy += busy;
  C->st->laneScalar += slow;
}

#undef SL
#undef SL_RAY
#undef SL_GOES_ON
#undef SL_CAT
#undef SL_CAT2
