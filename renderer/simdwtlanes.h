/*
** simdwtlanes.h -- the SIMD engine's watertight walk (the default mode),
** included by simdlanes.h once per instruction set: each lane one ray, the
** paper's plane rule and watertight.h's edge tests per step, the scalar
** walk's exit (pvWtExitCell) where they do not settle it; every crossing and
** pixel the scalar walk's bit for bit.  Details: docs/DESIGN.md,
** "renderer/simdwtlanes.h".
*/

/* The lanes' walks (vectors), as SLF(lanes) with the ray in ray space
   (pvWtRay: Ek* the eye's coordinates on its axes, kz0 kz1 the lanes whose
   dominant axis is 0 or 1, sz the lanes whose D[kz] < 0) and the last exit
   (pvWtLast's fields: lf -1 none). */
typedef struct {
  vd tP, dx, dy, dz, Ekx, Eky, Ekz, Sx, Sy, Sz;
  vd T, cr, cg, cb, depth;      /* the ray's transparency, colour, optical depth */
  vd fV, fR, fG, fB, fS;        /* pre-integrated: the front end (pvPreintEnd) */
  vl fC;
  vl kz0, kz1, sz;
  vl fe, hs, cell, p0, bi, bj, bk, ii, jj, kk, steps, walls, tests;
  vl lf, ltri, lw, lp0, lpl, lret;
  vd llo, lhi;
} SLF(wlanes);

/* The driver's per-lane bookkeeping. */
typedef struct {
  int x;
  uint32_t q, qe;
  double tDone;
  int lost, stuck, entries;
  pvWtRay wr;
  double pe[3];     /* trilinear: where the ray entered its cell (parametric) */
  float lastValue;  /* trilinear: the last sample's value */
  long nrec;
} SLF(wbook);

/* x rounded to float, as a double (pvWtProject's rounding). */
typedef float SLF(vf) __attribute__((vector_size(4 * SL_W)));
SL_FN vd SLF(f2d)(vd x) { return __builtin_convertvector(__builtin_convertvector(x, SLF(vf)), vd); }

/* pvWtSide of the directed edges p -> q, lane by lane. */
SL_FN vl SLF(wside)(vd px, vd py, vd qx, vd qy) {
  const vd e = px * qy - py * qx;
  const vl pos = e > 0, neg = e < 0, tie = e == 0;
  const vl one = (vl){0} + 1, mone = (vl){0} - 1, zero = (vl){0};
  vl r = SLF(seli)(tie & (qx != px), SLF(seli)(qx > px, one, mone), zero);
  r = SLF(seli)(tie & (py != qy), SLF(seli)(py > qy, one, mone), r);
  return SLF(seli)(pos, one, SLF(seli)(neg, mone, r));
}

/* pvWtEdgeOn of triangle p q r, lane by lane. */
SL_FN vl SLF(wedgeOn)(vd p0, vd p1, vd q0, vd q1, vd r0, vd r1) {
  const vd det = (q0 - p0) * (r1 - p1) - (q1 - p1) * (r0 - p0);
  vd M = SLF(vabs)(p0);
  const vd c[5] = {p1, q0, q1, r0, r1};
  for (int k = 0; k < 5; k++) {
    const vd a = SLF(vabs)(c[k]);
    M = SLF(sel)(a > M, a, M);
  }
  return SLF(vabs)(det) <= 0x1p-19 * M * M;
}

/* pvWtSettle, lane by lane. */
SL_FN vd SLF(wsettle)(vd t, vd lo, vd hi, vd here) {
  const vd w = hi - lo;
  vd r = SLF(sel)(here < lo, lo, SLF(sel)(here > hi, hi, here));
  r = SLF(sel)((t > hi) & (t - hi <= w), hi, r);
  r = SLF(sel)((t < lo) & (lo - t <= w), lo, r);
  return SLF(sel)((t >= lo) & (t <= hi), t, r);
}

/* One crossing recorded (pvCrossing) for lane l's pixel. */
SL_FN void SLF(wrec)(const simdCtx *C, SLF(wbook) *B, int l, double t, long long cell, int face, double v) {
  if (!C->rec || B[l].nrec >= C->cap) return;
  pvCrossing *r = &C->rec[(size_t)B[l].x * C->cap + B[l].nrec++];
  r->t = t; r->cell = (uint32_t)cell; r->face = (uint8_t)face; r->block = 0; r->value = (float)v;
}

/* Lane l's front end (pre-integrated sampling) as a pvPreintEnd, and back. */
SL_FN void SLF(frontGet)(const SLF(wlanes) *L, int l, pvPreintEnd *e) {
  e->v = L->fV[l]; e->c = (int)L->fC[l];
  e->rgb[0] = L->fR[l]; e->rgb[1] = L->fG[l]; e->rgb[2] = L->fB[l]; e->sig = L->fS[l];
}
SL_FN void SLF(frontPut)(SLF(wlanes) *L, int l, const pvPreintEnd *e) {
  L->fV[l] = e->v; L->fC[l] = e->c;
  L->fR[l] = e->rgb[0]; L->fG[l] = e->rgb[1]; L->fB[l] = e->rgb[2]; L->fS[l] = e->sig;
}

/* Lane l's face crossing of value v and weight wt composited (walkmodes.c's
   onExit under face sampling, float exp). */
SL_FN void SLF(wface1)(SLF(wlanes) *L, int l, const pvTransfer *tf, double v, double wt) {
  pvWalkResult r;
  double T = L->T[l];
  r.rgb[0] = L->cr[l]; r.rgb[1] = L->cg[l]; r.rgb[2] = L->cb[l];
  composite(tf, &r, &T, v, wt);
  L->cr[l] = r.rgb[0]; L->cg[l] = r.rgb[1]; L->cb[l] = r.rgb[2];
  L->T[l] = T;
}

/* The pre-integrated segments of the lanes in go from their front ends to
   the back ends b* over wt (pvPreintAdd's numbers, lane by lane): its
   one-part branch in vectors, pvPreintSegmentEnds lane by lane. */
SL_FN void SLF(wpreint)(const simdCtx *C, SLF(wlanes) *L, vl go, vd wt, vd bV, vl bC, vd bR, vd bG, vd bB, vd bS) {
  go &= wt > 0;
  const vd dp = 0.5 * (L->fS + bS) * wt;
  const vl inl = (L->fC == bC) & (L->depth < PV_PREINT_DEPTH_END) & (dp <= PV_PREINT_PIECE_DEPTH);
  const vl slow = go & ~inl;
  if (SLF(any)(slow))
    for (int l = 0; l < SL_W; l++) {
      if (!slow[l]) continue;
      pvPreintEnd fe, be = {bV[l], (int)bC[l], {bR[l], bG[l], bB[l]}, bS[l]};
      double rgb[3] = {L->cr[l], L->cg[l], L->cb[l]}, T = L->T[l], depth = L->depth[l];
      SLF(frontGet)(L, l, &fe);
      pvPreintAdd(C->sc->preint, &fe, &be, wt[l], rgb, &T, &depth);
      L->cr[l] = rgb[0]; L->cg[l] = rgb[1]; L->cb[l] = rgb[2]; L->T[l] = T; L->depth[l] = depth;
    }
  /* pvPreintPart of one part of length wt behind T = 1, then behind the ray */
  const vd A = L->fS * wt, Bq = 0.5 * (bS - L->fS) * wt, dd = A + Bq;
  const vl ok = go & inl & (dp > 0) & (dd > 0);
  if (!SLF(any)(ok)) return;
  const vd d2 = dd * dd, d4 = d2 * d2;
  const vd p0 = 1 - dd * (1.0 / 2), p1 = 1.0 / 6 - dd * (1.0 / 24), p2 = 1.0 / 120 - dd * (1.0 / 720);
  const vd p3 = 1.0 / 5040 - dd * (1.0 / 40320), p4 = 1.0 / 362880 - dd * (1.0 / 3628800);
  const vd alpha = dd * ((p0 + d2 * p1) + d4 * ((p2 + d2 * p3) + d4 * p4));
  const vd B = Bq;
  const vd r0 = B * (2.0 / 3 + B * (-2.0 / 5 + B * (1.0 / 7 + B * (-1.0 / 27 + B * (1.0 / 132 + B * (-1.0 / 780))))));
  const vd r1 = 1.0 / 2 + B * (-3.0 / 4 + B * (5.0 / 12 + B * (-7.0 / 48 + B * (3.0 / 80 + B * (-11.0 / 1440)))));
  const vd r2 = -1.0 / 3 + B * (2.0 / 5 + B * (-3.0 / 14 + B * (2.0 / 27 + B * (-5.0 / 264))));
  const vd r3 = 1.0 / 8 + B * (-5.0 / 36 + B * (7.0 / 96 + B * (-1.0 / 40)));
  const vd r4 = -1.0 / 30 + B * (1.0 / 28 + B * (-1.0 / 54));
  const vd r5 = 1.0 / 144 + B * (-7.0 / 960);
  const double r6 = -1.0 / 840;
  const vd K = r0 + A * (r1 + A * (r2 + A * (r3 + A * (r4 + A * (r5 + A * r6)))));
  const vl dc = (L->fR != bR) | (L->fG != bG) | (L->fB != bB);
  const vd w = (vd){0} + 1.0, z = (vd){0};
  const vd cr = z + SLF(sel)(dc, w * (L->fR * alpha + (bR - L->fR) * K), w * L->fR * alpha);
  const vd cg = z + SLF(sel)(dc, w * (L->fG * alpha + (bG - L->fG) * K), w * L->fG * alpha);
  const vd cb = z + SLF(sel)(dc, w * (L->fB * alpha + (bB - L->fB) * K), w * L->fB * alpha);
  const vd Tp = w - w * alpha, a = 1 - Tp, d = z + dd;
  const vd Tw = L->T;
  L->cr = SLF(sel)(ok, L->cr + Tw * cr, L->cr);
  L->cg = SLF(sel)(ok, L->cg + Tw * cg, L->cg);
  L->cb = SLF(sel)(ok, L->cb + Tw * cb, L->cb);
  L->T = SLF(sel)(ok, Tw - Tw * a, Tw);
  L->depth = SLF(sel)(ok, L->depth + d, L->depth);
}

/* The pre-integrated end at every lane's value v (pvPreintEndSet's numbers):
   the points at or below v by the bin table, one step either way; a lane
   whose bin holds several points is looked up alone. */
SL_FN void SLF(wend)(const simdCtx *C, vd v, vl use, vl *eC, vd *eR, vd *eG, vd *eB, vd *eS) {
  const pvPreint *pi = C->sc->preint;
  const int n = pi->n;
  const vl below = ~(v >= pi->x[0]), above = ~below & (v >= pi->x[n - 1]);
  const vl mid = ~below & ~above;
  vl c = (vl){0}, many = (vl){0};
  const vd bd = SLF(sel)(mid, (v - pi->lo) * pi->scale, (vd){0});
  for (int l = 0; l < SL_W; l++) {
    int b = (int)bd[l];
    if (b > PV_TF_BINS - 1) b = PV_TF_BINS - 1;
    const int e = pi->bin[b];
    c[l] = e & ~PV_PREINT_BIN_MANY;
    many[l] = e & PV_PREINT_BIN_MANY ? -1 : 0;
  }
  vd xc = (vd){0}, xm = (vd){0};
  const vl cm = SLF(seli)(c > 0, c - 1, (vl){0});
  for (int l = 0; l < SL_W; l++) { xc[l] = pi->x[c[l]]; xm[l] = pi->x[cm[l]]; }
  c = c - (xc <= v) + ((c > 0) & (xm > v)); /* (xc <= v) is -1 where true */
  c = SLF(seli)(below, (vl){0}, SLF(seli)(above, (vl){0} + n, c));
  const vl odd = use & mid & many;
  if (SLF(any)(odd))
    for (int l = 0; l < SL_W; l++)
      if (odd[l]) c[l] = pvPreintLocate(pi, v[l]);
  /* colour and sigma: the point's row at the ends, else the piece's line */
  const vl inner = (c > 0) & (c < n);
  const vl r = SLF(seli)(inner, c - 1, SLF(seli)(c <= 0, (vl){0}, (vl){0} + (n - 1)));
  vd a0, a1, a2, a3, s0, s1, s2, s3, xr = (vd){0};
  SLF(rows4d)(C->pre, 2 * r, &a0, &a1, &a2, &a3);
  SLF(rows4d)(C->pre, 2 * r + 1, &s0, &s1, &s2, &s3);
  for (int l = 0; l < SL_W; l++) xr[l] = pi->x[r[l]];
  const vd dv = v - xr;
  *eC = c;
  *eR = SLF(sel)(inner, a0 + dv * s0, a0);
  *eG = SLF(sel)(inner, a1 + dv * s1, a1);
  *eB = SLF(sel)(inner, a2 + dv * s2, a2);
  *eS = SLF(sel)(inner, a3 + dv * s3, a3);
}

/* Make lane l idle: a valid cell so its loads stay in the arrays. */
SL_FN void SLF(widle)(SLF(wlanes) *L, SLF(wbook) *B, int l) {
  B[l].x = -1;
  L->cell[l] = L->p0[l] = L->bi[l] = L->bj[l] = L->bk[l] = 0;
  L->ii[l] = L->jj[l] = L->kk[l] = 0;
  L->fe[l] = 0; L->hs[l] = 1;
  L->dx[l] = 1; L->dy[l] = L->dz[l] = 0;
  L->tP[l] = 0;
  L->lf[l] = -1;
  L->lret[l] = 0;
}

/* Finish lane l's pixel: write it and the counters. */
SL_FN void SLF(wfinish)(const simdCtx *C, SLF(wlanes) *L, SLF(wbook) *B, int l) {
  const int x = B[l].x;
  C->row[4 * x + 0] = (float)L->cr[l];
  C->row[4 * x + 1] = (float)L->cg[l];
  C->row[4 * x + 2] = (float)L->cb[l];
  C->row[4 * x + 3] = (float)(1 - L->T[l]);
  C->st->pixels_total++;
  C->st->pixels_covered++;
  C->st->walls += L->walls[l];
  C->st->plane_tests += L->tests[l];
  C->st->lost_rays += B[l].lost;
  C->st->stuck_rays += B[l].stuck;
  if (C->nrec) C->nrec[x] = B[l].nrec;
  if (C->rays) {
    pvWalkResult *r = &C->rays[x];
    memset(r, 0, sizeof *r);
    r->rgb[0] = L->cr[l]; r->rgb[1] = L->cg[l]; r->rgb[2] = L->cb[l];
    r->alpha = 1 - L->T[l];
    r->walls = L->walls[l]; r->tests = L->tests[l];
    r->covered = 1; r->lost = B[l].lost; r->stuck = B[l].stuck; r->entries = B[l].entries;
  }
}

/* Lane l enters the grid at its next fragment at or beyond tDone
   (walkmodes.c's watertight entry, in scalar code); 0 if there is none. */
SL_FN int SLF(wenter)(const simdCtx *C, SLF(wlanes) *L, SLF(wbook) *B, int l) {
  const pvContext *sc = C->sc;
  const pvItemBuffer *ib = sc->ib;
  const pvGrid *g = sc->grid;
  for (; B[l].q < B[l].qe; B[l].q++) {
    const pvFrag *fr = &ib->frag[B[l].q];
    const double tDone = B[l].tDone;
    if (fr->t < tDone - PV_REENTRY_TOL * fabs(tDone)) continue;
    int i, j, k, fe = fr->face;
    const size_t cell = fr->cell;
    pvGridCellIJK(g, cell, &i, &j, &k);
    const size_t p0 = PV_PIDX(g, i, j, k);
    size_t idx[6];
    cellFaceIdx((size_t)C->fni, (size_t)C->fnj, i, j, k, idx);
    L->cell[l] = (long long)cell; L->p0[l] = (long long)p0;
    L->bi[l] = (long long)idx[0]; L->bj[l] = (long long)idx[2]; L->bk[l] = (long long)idx[4];
    L->ii[l] = i; L->jj[l] = j; L->kk[l] = k;
    L->fe[l] = fe; L->hs[l] = fr->hand < 0 ? -1 : 1;
    L->lf[l] = -1;
    L->lret[l] = 0;
    B[l].entries++;
    const double t = fr->t;
    double X[3];
    X[0] = C->e[0] + t * L->dx[l]; X[1] = C->e[1] + t * L->dy[l]; X[2] = C->e[2] + t * L->dz[l];
    const pvPlane *pe = sc->planes->fam[fe >> 1] + idx[fe];
    const double v = faceValue(g, C->fv, p0, fe, pe->n, X);
    L->walls[l]++;
    L->tP[l] = t;
    if (C->samp == PV_SAMPLE_TRILINEAR) { /* walkmodes.c's onEntry: the entry point's parametric coordinates */
      size_t o[4];
      double u, w;
      faceOffsets(fe, (size_t)g->ni, (size_t)g->ni * g->nj, o);
      const float *xyz = g->xyz + 3 * p0;
      quadUV(xyz + 3 * o[0], xyz + 3 * o[1], xyz + 3 * o[2], xyz + 3 * o[3], dominantAxis(pe->n), X, &u, &w);
      faceParam(fe, u, w, B[l].pe);
      SLF(wrec)(C, B, l, t, (long long)cell, fe, 0);
    } else {
      SLF(wrec)(C, B, l, t, (long long)cell, fe, v);
      if (C->samp == PV_SAMPLE_PREINT) {
        pvPreintEnd e;
        pvPreintEndSet(sc->preint, v, &e);
        SLF(frontPut)(L, l, &e);
      } else if (C->equal && !(C->blank && C->blank[cell])) SLF(wface1)(L, l, sc->tf, v, 1.0);
    }
    B[l].q++;
    return 1;
  }
  return 0;
}

/* Give lane l the scanline's next pixel with a walk to do, or make it
   idle. */
SL_FN void SLF(wrefill)(const simdCtx *C, SLF(wlanes) *L, SLF(wbook) *B, int l, int *xNext) {
  const pvItemBuffer *ib = C->sc->ib;
  while (*xNext < C->width) {
    const int x = (*xNext)++;
    const size_t p = (size_t)C->y * ib->width + x;
    C->row[4 * x + 0] = C->row[4 * x + 1] = C->row[4 * x + 2] = C->row[4 * x + 3] = 0;
    if (C->nrec) C->nrec[x] = 0;
    if (ib->start[p] == ib->start[p + 1]) {
      C->st->pixels_total++;
      if (C->rays) memset(&C->rays[x], 0, sizeof C->rays[x]);
      continue;
    }
    double dir[3];
    pvCameraRay(C->sc->cam, x + 0.5, C->y + 0.5, dir);
    B[l].x = x; B[l].q = ib->start[p]; B[l].qe = ib->start[p + 1];
    B[l].tDone = -HUGE_VAL; B[l].lost = B[l].stuck = B[l].entries = 0;
    L->T[l] = 1; L->depth[l] = 0; L->cr[l] = L->cg[l] = L->cb[l] = 0;
    B[l].nrec = 0;
    B[l].lastValue = 0;
    B[l].pe[0] = B[l].pe[1] = B[l].pe[2] = 0.5;
    L->fV[l] = L->fR[l] = L->fG[l] = L->fB[l] = L->fS[l] = 0; L->fC[l] = 0;
    pvWtRaySet(&B[l].wr, C->e, dir);
    const pvWtRay *r = &B[l].wr;
    L->dx[l] = dir[0]; L->dy[l] = dir[1]; L->dz[l] = dir[2];
    L->Ekx[l] = r->E[r->kx]; L->Eky[l] = r->E[r->ky]; L->Ekz[l] = r->E[r->kz];
    L->Sx[l] = r->Sx; L->Sy[l] = r->Sy; L->Sz[l] = r->Sz;
    L->kz0[l] = r->kz == 0 ? -1 : 0; L->kz1[l] = r->kz == 1 ? -1 : 0; L->sz[l] = r->sgnz < 0 ? -1 : 0;
    L->walls[l] = L->tests[l] = L->steps[l] = 0;
    if (SLF(wenter)(C, L, B, l)) return;
    SLF(wfinish)(C, L, B, l);
  }
  SLF(widle)(L, B, l);
}

/* One cell step of every lane (walkmodes.c's watertight step); returns
   in *why the lanes that stopped (1 stuck, 2 lost, 3 left the grid) and in
   *slow how many lanes took the scalar exit. */
SL_FN void SLF(wstep)(const simdCtx *C, SLF(wlanes) *L, SLF(wbook) *B, vl active, vl *why, long *slowN,
                      const int rel) {
  const vd e0 = (vd){0} + C->e[0], e1 = (vd){0} + C->e[1], e2 = (vd){0} + C->e[2];
  const vd dx = L->dx, dy = L->dy, dz = L->dz;
  const vl hsign = (L->hs < 0) & ((vl){0} + (-0x7fffffffffffffffLL - 1)); /* the sign bit */
  vl stuck = active & (L->steps + 1 > C->stepBound);
  L->steps += active & 1;
  vl run = active & ~stuck;
  vl fidx[6];
  fidx[0] = L->bi; fidx[1] = L->bi + 1;
  fidx[2] = L->bj; fidx[3] = L->bj + C->dJ;
  fidx[4] = L->bk; fidx[5] = L->bk + C->dK;
  /* the paper's rule: the nearest plane other than the entry's the ray
     goes out through (wtExit's planar guess) */
  vd nF[6][3], tF[6];
  vd bt = (vd){0} + HUGE_VAL;
  vl g = (vl){0} - 1;
#pragma GCC unroll 6
  for (int f = 0; f < 6; f++) {
    vd n0 = (vd){0}, n1 = (vd){0}, n2 = (vd){0}, dr = (vd){0};
    if (rel) {
      SLF(rows4d)(C->fam[f >> 1], fidx[f], &n0, &n1, &n2, &dr);
    } else {
      const pvPlane *fam = C->pfam[f >> 1];
      for (int l = 0; l < SL_W; l++) {
        const pvPlane *P = fam + fidx[f][l];
        n0[l] = P->n[0]; n1[l] = P->n[1]; n2[l] = P->n[2]; dr[l] = P->d;
      }
      dr = dr - (n0 * e0 + n1 * e1 + n2 * e2);
    }
    const vd nd = n0 * dx + n1 * dy + n2 * dz;
    const vd t = dr / nd;
    const vd hn = (vd)((vl)nd ^ hsign);
    const vl out = (f == 1 || f == 2 || f == 5) ? hn > 0 : hn < 0;
    const vl ok = out & (L->fe != f) & (t < bt);
    bt = SLF(sel)(ok, t, bt);
    g = SLF(seli)(ok, (vl){0} + f, g);
    nF[f][0] = n0; nF[f][1] = n1; nF[f][2] = n2; tF[f] = t;
  }
  L->tests += run & 6;
  /* cells whose six faces are all planes */
  vl planar = (vl){0};
  for (int l = 0; l < SL_W; l++) {
    if (C->planar) planar[l] = C->planar[L->cell[l]] ? -1 : 0;
    else {
      int all = 1;
      for (int f = 0; f < 6; f++) all &= !C->model->tri[f >> 1][fidx[f][l]];
      planar[l] = all ? -1 : 0;
    }
  }
  const vl fast = run & planar & (g >= 0);
  vl bf = g, fastOk = (vl){0};
  vd best = bt, lo = (vd){0}, hi = (vd){0};
  vl which = (vl){0};
  if (SLF(any)(fast)) {
    /* face g's corners a b c d in ray space (pvWtProject) */
    vl pidx[4];
#if SL_AVX2
    for (int c = 0; c < 4; c++) {
      const __m256i tab = _mm256_loadu_si256((const __m256i *)C->offs32[c]);
      SLF(u) F = {.l = g}, O;
      SL_EACH { O.i[h] = _mm256_permutevar8x32_epi32(tab, F.i[h]); }
      pidx[c] = L->p0 + (O.l & 0xffffffffLL);
    }
#else
    {
      const vl m1 = g == 1, m2 = g == 2, m3 = g == 3, m4 = g == 4, m5 = g == 5;
      for (int c = 0; c < 4; c++)
        pidx[c] = L->p0 + ((m1 & C->offs[1][c]) | (m2 & C->offs[2][c]) | (m3 & C->offs[3][c]) | (m4 & C->offs[4][c]) |
                           (m5 & C->offs[5][c]) | (~(m1 | m2 | m3 | m4 | m5) & C->offs[0][c]));
    }
#endif
    vd X[4], Y[4], Z[4];
    for (int c = 0; c < 4; c++) {
      vd Px = (vd){0}, Py = (vd){0}, Pz = (vd){0}, Pv = (vd){0};
      if (C->xyzv) SLF(rows4f)(C->xyzv, pidx[c], &Px, &Py, &Pz, &Pv);
      else
        for (int l = 0; l < SL_W; l++) {
          const float *P = C->xyz + 3 * (size_t)pidx[c][l];
          Px[l] = P[0]; Py[l] = P[1]; Pz[l] = P[2];
        }
      (void)Pv;
      /* kz = 0: (kx, ky) = (1, 2); 1: (2, 0); 2: (0, 1) */
      const vd Pkz = SLF(sel)(L->kz0, Px, SLF(sel)(L->kz1, Py, Pz));
      const vd Pkx = SLF(sel)(L->kz0, Py, SLF(sel)(L->kz1, Pz, Px));
      const vd Pky = SLF(sel)(L->kz0, Pz, SLF(sel)(L->kz1, Px, Py));
      const vd a = Pkx - L->Ekx, b = Pky - L->Eky, cz = Pkz - L->Ekz;
      const vd xd = SLF(f2d)(a - L->Sx * cz), yd = SLF(f2d)(b - L->Sy * cz);
      const vl okxy = (SLF(vabs)(xd) <= 0x1.fffffep127) & (SLF(vabs)(yd) <= 0x1.fffffep127);
      X[c] = SLF(sel)(okxy, xd, (vd){0} + NAN);
      Y[c] = SLF(sel)(okxy, yd, (vd){0} + NAN);
      Z[c] = cz * L->Sz;
    }
    /* which of its triangles hold the ray (pvWtFaceHits' tests, as wtFace) */
    const vl sac = SLF(wside)(X[0], Y[0], X[2], Y[2]);
    const vl sab = SLF(wside)(X[0], Y[0], X[1], Y[1]), sbc = SLF(wside)(X[1], Y[1], X[2], Y[2]);
    const vl scd = SLF(wside)(X[2], Y[2], X[3], Y[3]), sda = SLF(wside)(X[3], Y[3], X[0], Y[0]);
    const vl nz = sac != 0;
    const vl hit[2] = {nz & (sab == -sac) & (sbc == sab), nz & (scd == sac) & (sda == sac)};
    const vl sig[2] = {sab, sac};
    /* going out: so[g] sgnz sig > 0, so[g] = -h on faces 0 3 4, h on 1 2 5 */
    const vl soNeg = ((g == 0) | (g == 3) | (g == 4)) ^ (L->hs < 0);
    vd tg = tF[0];
    for (int f = 1; f < 6; f++) tg = SLF(sel)(g == f, tF[f], tg);
    vl behind = (vl){0}, got = (vl){0};
    vd bw = (vd){0} + HUGE_VAL;
    for (int t = 0; t < 2; t++) {
      const vl outw = hit[t] & ~(soNeg ^ L->sz ^ (sig[t] < 0));
      const int q1 = 1 + t, q2 = 2 + t;
      const vd za = Z[0], zb = Z[q1], zc = Z[q2];
      const vd tlo = SLF(sel)(za < zb, SLF(sel)(za < zc, za, zc), SLF(sel)(zb < zc, zb, zc));
      const vd thi = SLF(sel)(za > zb, SLF(sel)(za > zc, za, zc), SLF(sel)(zb > zc, zb, zc));
      const vd th = SLF(wsettle)(tg, tlo, thi, L->tP);
      const vl cand = outw & ~SLF(wedgeOn)(X[0], Y[0], X[q1], Y[q1], X[q2], Y[q2]);
      behind |= cand & (th < L->tP);
      const vl take = cand & (th >= L->tP) & (th < bw);
      bw = SLF(sel)(take, th, bw);
      lo = SLF(sel)(take, tlo, lo);
      hi = SLF(sel)(take, thi, hi);
      which = SLF(seli)(take, (vl){0} + t, which);
      got |= take;
    }
    fastOk = fast & got & ~behind;
    best = SLF(sel)(fastOk, bw, best);
    L->lf = SLF(seli)(fastOk, g, L->lf);
    L->lret = SLF(seli)(fastOk, (vl){0}, L->lret); /* the guess is never the entry face */
    L->ltri = SLF(seli)(fastOk, (vl){0}, L->ltri);
    L->lw = SLF(seli)(fastOk, which, L->lw);
    L->lp0 = SLF(seli)(fastOk, L->p0, L->lp0);
    vl gpl = fidx[0];
    for (int f = 1; f < 6; f++) gpl = SLF(seli)(g == f, fidx[f], gpl);
    L->lpl = SLF(seli)(fastOk, gpl, L->lpl);
    L->llo = SLF(sel)(fastOk, lo, L->llo);
    L->lhi = SLF(sel)(fastOk, hi, L->lhi);
  }
  /* every other lane: the scalar walk's exit */
  const vl slow = run & ~fastOk;
  if (SLF(any)(slow))
    for (int l = 0; l < SL_W; l++) {
      if (!slow[l]) continue;
      const double D[3] = {dx[l], dy[l], dz[l]};
      pvWtLast last = {(int)L->lf[l], (int)L->ltri[l], (int)L->lw[l], (size_t)L->lp0[l], (size_t)L->lpl[l],
                       L->llo[l], L->lhi[l], (int)L->lret[l]};
      double t;
      const int f = pvWtExitCell(C->sc, &B[l].wr, C->e, D, (int)L->hs[l], (int)L->ii[l], (int)L->jj[l], (int)L->kk[l],
                                 (int)L->fe[l], L->tP[l], &last, &t);
      bf[l] = f; best[l] = t;
      L->lf[l] = last.face; L->ltri[l] = last.tri; L->lw[l] = last.which;
      L->lp0[l] = (long long)last.p0; L->lpl[l] = (long long)last.plane; L->lret[l] = last.returned;
      L->llo[l] = last.lo; L->lhi[l] = last.hi;
      (*slowN)++;
    }
  const vl lost = run & (bf < 0);
  run &= ~lost;
  const vd X0 = e0 + best * dx, X1 = e1 + best * dy, X2 = e2 + best * dz;
  const vl m0 = bf == 0, m1 = bf == 1, m2 = bf == 2, m3 = bf == 3, m4 = bf == 4, m5 = bf == 5;
  vd bn0 = nF[0][0], bn1 = nF[0][1], bn2 = nF[0][2];
  for (int f = 1; f < 6; f++) {
    const vl m = bf == f;
    bn0 = SLF(sel)(m, nF[f][0], bn0); bn1 = SLF(sel)(m, nF[f][1], bn1); bn2 = SLF(sel)(m, nF[f][2], bn2);
  }
  const int tri = C->samp == PV_SAMPLE_TRILINEAR;
  vd u = (vd){0}, v = (vd){0};
  const vd val = SLF(faceVal)(C, L->p0, bf, fidx, bn0, bn1, bn2, X0, X1, X2, run, tri ? &u : NULL, tri ? &v : NULL);
  L->walls += run & 1;
  /* the crossing, composited lane by lane (walkmodes.c's onExit) */
  if (SLF(any)(run))
    for (int l = 0; l < SL_W; l++) {
      if (!run[l]) continue;
      const int blank = C->blank && C->blank[L->cell[l]];
      const int f = (int)bf[l];
      if (tri) { /* the cell's segment from its entry point to this one */
        double px[3];
        faceParam(f, u[l], v[l], px);
        if (!blank) {
          const double D[3] = {dx[l], dy[l], dz[l]};
          double rgb[3] = {L->cr[l], L->cg[l], L->cb[l]}, T = L->T[l];
          pvWalkCellSegment(C->sc, C->e, D, (int)L->ii[l], (int)L->jj[l], (int)L->kk[l], L->tP[l], best[l], B[l].pe, px,
                            rgb, &T, &B[l].lastValue);
          L->cr[l] = rgb[0]; L->cg[l] = rgb[1]; L->cb[l] = rgb[2]; L->T[l] = T;
        }
        faceParam(f ^ 1, u[l], v[l], B[l].pe); /* the neighbour's entry */
        SLF(wrec)(C, B, l, best[l], L->cell[l], f, B[l].lastValue);
      } else {
        if (C->samp == PV_SAMPLE_FACE && !blank)
          SLF(wface1)(L, l, C->sc->tf, val[l], C->equal ? 1.0 : (best[l] - L->tP[l]) * C->invUnit);
        SLF(wrec)(C, B, l, best[l], L->cell[l], f, val[l]);
      }
    }
  if (C->samp == PV_SAMPLE_PREINT && SLF(any)(run)) { /* walkmodes.c's onExit, pre-integrated */
    vl bC;
    vd bR, bG, bB, bS;
    SLF(wend)(C, val, run, &bC, &bR, &bG, &bB, &bS);
    vl go = run;
    if (C->blank)
      for (int l = 0; l < SL_W; l++)
        if (C->blank[L->cell[l]]) go[l] = 0;
    const vd wt = C->equal ? (vd){0} + 1.0 : (best - L->tP) * C->invUnit;
    SLF(wpreint)(C, L, go, wt, val, bC, bR, bG, bB, bS);
    /* the neighbour's entry: the same point of the same face */
    L->fV = SLF(sel)(run, val, L->fV); L->fC = SLF(seli)(run, bC, L->fC);
    L->fR = SLF(sel)(run, bR, L->fR); L->fG = SLF(sel)(run, bG, L->fG);
    L->fB = SLF(sel)(run, bB, L->fB); L->fS = SLF(sel)(run, bS, L->fS);
  }
  L->tP = SLF(sel)(run, best, L->tP);

  /* into the neighbour across bf, or out of the grid (simdlanes.h's step) */
  const vl leave = run & ((m0 & (L->ii == 0)) | (m1 & (L->ii == C->ci - 1)) | (m2 & (L->jj == 0)) |
                          (m3 & (L->jj == C->cj - 1)) | (m4 & (L->kk == 0)) | (m5 & (L->kk == C->ck - 1)));
  const vl mv = run & ~leave;
  L->ii += (m0 - m1) & mv; L->jj += (m2 - m3) & mv; L->kk += (m4 - m5) & mv;
  L->fe = SLF(seli)(mv, bf ^ 1, L->fe);
#define SL_D(D) ((m1 & (D)[0]) - (m0 & (D)[0]) + (m3 & (D)[1]) - (m2 & (D)[1]) + (m5 & (D)[2]) - (m4 & (D)[2]))
  L->cell += mv & SL_D(C->dC);
  L->p0 += mv & SL_D(C->dP);
  L->bi += mv & SL_D(C->dFi);
  L->bj += mv & SL_D(C->dFj);
  L->bk += mv & SL_D(C->dFk);
#undef SL_D
  *why = (stuck & 1) | (lost & 2) | (leave & 3);
}

/* The watertight scanline: SL_W lanes, each refilled from the next pixel
   when its ray ends. */
static SL_TARGET void SLF(wscan)(const simdCtx *C) {
  SLF(wlanes) L;
  SLF(wbook) B[SL_W];
  int xNext = 0;
  memset(&L, 0, sizeof L);
  memset(B, 0, sizeof B);
  for (int l = 0; l < SL_W; l++) SLF(wrefill)(C, &L, B, l, &xNext);
  vl active = (vl){0};
  int n = 0;
  long slots = 0, busy = 0, slow = 0;
  for (int l = 0; l < SL_W; l++) { active[l] = B[l].x >= 0 ? -1 : 0; n += B[l].x >= 0; }
  while (n) {
    slots += SL_W;
    busy += n;
    vl why;
    if (C->rel) SLF(wstep)(C, &L, B, active, &why, &slow, 1);
    else SLF(wstep)(C, &L, B, active, &why, &slow, 0);
    if (!SLF(any)(why)) continue;
    for (int l = 0; l < SL_W; l++) {
      if (!why[l]) continue;
      if (why[l] == 1) { B[l].stuck = 1; B[l].lost = 1; }
      else {
        if (why[l] == 2) B[l].lost = 1;
        B[l].tDone = L.tP[l];
        if (SLF(wenter)(C, &L, B, l)) continue;
      }
      SLF(wfinish)(C, &L, B, l);
      SLF(wrefill)(C, &L, B, l, &xNext);
      if (B[l].x < 0) { active[l] = 0; n--; }
    }
  }
  C->st->lane_slots += slots;
  C->st->lane_busy += busy;
  C->st->lane_scalar += slow;
}
