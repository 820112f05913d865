/*
** lanewt.h -- the watertight walk (the default mode) in the double lanes
** of lanecore.h, included by it once per instruction set: each lane one ray, the
** paper's plane rule and watertight.h's edge tests per step, the scalar
** walk's exit (pvWtExitCell) where they do not settle it; every crossing and
** pixel the scalar walk's bit for bit.  Details: docs/DESIGN.md,
** "renderer/walk/lanewt.h".
*/

/* The lanes' walks (vectors), as LCF(lanes) with the ray in ray space
   (pvWtRay: Ek* the eye's coordinates on its axes, kz0 kz1 the lanes whose
   dominant axis is 0 or 1, sz the lanes whose D[kz] < 0) and the last exit
   (pvWtLast's fields: lf -1 none). */
typedef struct {
  LC_LANES;
  vt Ekx, Eky, Ekz, Sx, Sy, Sz;
  vt depth;              /* the ray's optical depth */
  vt fV, fR, fG, fB, fS; /* pre-integrated: the front end (pvPreintEnd) */
  vi fC;
  vi kz0, kz1, sz;
  vi lf, ltri, lw, lp0, lpl, lret;
  vt llo, lhi;
} LCF(wlanes);

/* The driver's per-lane bookkeeping. */
typedef struct {
  LC_BOOK;
  pvWtRay wr;
  pvWtStill still; /* the exits taken at no advance in t (pvWtExitCell) */
  double pe[3];    /* trilinear: where the ray entered its cell (parametric) */
  float lastValue; /* trilinear: the last sample's value */
} LCF(wbook);

/* the watertight walk's share of lanedrive.h */
LC_FN void LCF(wstart)(const LC_CTX *C, LCF(wlanes) * L, LCF(wbook) * B, int l, const double dir[3]);
#define LC_LT                     LCF(wlanes)
#define LC_BT                     LCF(wbook)
#define LC_P(x)                   LCF(w##x)
#define LC_START(C, L, B, l, dir) LCF(wstart)(C, L, B, l, dir)
#define LC_FLUSH(C, L)
#if LC_MB
LC_FN void LCF(whand)(const LC_CTX *C, LCF(wlanes) * L, LCF(wbook) * B, int l, const pvLink *ln, int f);
#endif
#define LC_HANDOVER(C, L, B, l, ln, f) LCF(whand)(C, L, B, l, ln, f)
#include "lanedrive.h"
#undef LC_LT
#undef LC_BT
#undef LC_P
#undef LC_START
#undef LC_FLUSH
#undef LC_HANDOVER

#if LC_MB
/* Lane l handed over to the linked cell (lanedrive.h's handover;
   walkmodes.c's) from face f: the handedness of that block's face model,
   no return and no exits at no advance kept, the last exit kept (its
   block's face: the next cell's slack); trilinear: the entry point's
   (u, v) on face f, on the linked face. */
LC_FN void LCF(whand)(const LC_CTX *C, LCF(wlanes) * L, LCF(wbook) * B, int l, const pvLink *ln, int f) {
  L->hs[l] = C->lb->blk[ln->block].mb->model->hand < 0 ? LC_SIGN : 0;
  L->lret[l] = 0;
  B[l].still.n = 0;
  if (C->samp == PV_SAMPLE_TRILINEAR) { /* pe: faceParam(f ^ 1, u, v), set at the exit */
    const double *pe = B[l].pe;
    const int a = f >> 1;
    const double u = a == 0 ? pe[1] : pe[0], v = a == 2 ? pe[1] : pe[2];
    faceParam(ln->face, u, v, B[l].pe);
  }
}
#endif

/* x rounded to float, as a double (pvWtProject's rounding). */
typedef float LCF(vf) __attribute__((vector_size(4 * LC_W)));
LC_FN vt LCF(f2d)(vt x) { return __builtin_convertvector(__builtin_convertvector(x, LCF(vf)), vt); }

/* Lane l's point index p as its grid's (on a multi-block scene, its
   block's): the still exits' key (pvWtStillNote) is the scalar walk's. */
#if LC_MB
#define LC_WPOINT(L, l, p) ((size_t)((p) - (L)->gd[PV_LB_POINT][l]))
#else
#define LC_WPOINT(L, l, p) ((size_t)(p))
#endif

/* pvWtSide of the directed edges p -> q, lane by lane. */
LC_FN vi LCF(wside)(vt px, vt py, vt qx, vt qy) {
  const vt e = px * qy - py * qx;
  const vi pos = e > 0, neg = e < 0, tie = e == 0;
  const vi one = (vi){0} + 1, mone = (vi){0} - 1, zero = (vi){0};
  vi r = LCF(seli)(tie & (qx != px), LCF(seli)(qx > px, one, mone), zero);
  r = LCF(seli)(tie & (py != qy), LCF(seli)(py > qy, one, mone), r);
  return LCF(seli)(pos, one, LCF(seli)(neg, mone, r));
}

/* pvWtEdgeOn of triangle p q r, lane by lane. */
LC_FN vi LCF(wedgeOn)(vt p0, vt p1, vt q0, vt q1, vt r0, vt r1) {
  const vt det = (q0 - p0) * (r1 - p1) - (q1 - p1) * (r0 - p0);
  vt M = LCF(vabs)(p0);
  const vt c[5] = {p1, q0, q1, r0, r1};
  for (int k = 0; k < 5; k++) {
    const vt a = LCF(vabs)(c[k]);
    M = LCF(sel)(a > M, a, M);
  }
  return LCF(vabs)(det) <= 0x1p-19 * M * M;
}

/* pvWtSettle, lane by lane. */
LC_FN vt LCF(wsettle)(vt t, vt lo, vt hi, vt here) {
  const vt w = hi - lo;
  vt r = LCF(sel)(here < lo, lo, LCF(sel)(here > hi, hi, here));
  r = LCF(sel)((t > hi) & (t - hi <= w), hi, r);
  r = LCF(sel)((t < lo) & (lo - t <= w), lo, r);
  return LCF(sel)((t >= lo) & (t <= hi), t, r);
}

/* Lane l's front end (pre-integrated sampling) as a pvPreintEnd, and back. */
LC_FN void LCF(frontGet)(const LCF(wlanes) * L, int l, pvPreintEnd *e) {
  e->v = L->fV[l];
  e->c = (int)L->fC[l];
  e->rgb[0] = L->fR[l];
  e->rgb[1] = L->fG[l];
  e->rgb[2] = L->fB[l];
  e->sig = L->fS[l];
}
LC_FN void LCF(frontPut)(LCF(wlanes) * L, int l, const pvPreintEnd *e) {
  L->fV[l] = e->v;
  L->fC[l] = e->c;
  L->fR[l] = e->rgb[0];
  L->fG[l] = e->rgb[1];
  L->fB[l] = e->rgb[2];
  L->fS[l] = e->sig;
}

/* Lane l's face crossing of value v and weight wt composited (walkmodes.c's
   onExit under face sampling, float exp). */
LC_FN void LCF(wface1)(LCF(wlanes) * L, int l, const pvTransfer *tf, double v, double wt) {
  pvWalkResult r;
  double T = L->T[l];
  r.rgb[0] = L->cr[l];
  r.rgb[1] = L->cg[l];
  r.rgb[2] = L->cb[l];
  composite(tf, &r, &T, v, wt);
  L->cr[l] = r.rgb[0];
  L->cg[l] = r.rgb[1];
  L->cb[l] = r.rgb[2];
  L->T[l] = T;
}

/* pvPreintAlpha and pvPreintK (pvprivate.h) in the lanes: the same bodies. */
LC_FN vt LCF(preAlpha)(vt d) { PV_PREINT_ALPHA_BODY(vt, d); }
LC_FN vt LCF(preK)(vt A, vt B) { PV_PREINT_K_BODY(vt, A, B); }

/* The pre-integrated segments of the lanes in go from their front ends to
   the back ends b* over wt (pvPreintAdd's numbers, lane by lane): its
   one-part branch in vectors, pvPreintSegmentEnds lane by lane. */
LC_FN void LCF(wpreint)(const LC_CTX *C, LCF(wlanes) * L, vi go, vt wt, vt bV, vi bC, vt bR, vt bG, vt bB,
                        vt bS) {
  go &= wt > 0;
  const vt dp = 0.5 * (L->fS + bS) * wt;
  const vi inl = (L->fC == bC) & (L->depth < PV_PREINT_DEPTH_END) & (dp <= PV_PREINT_PIECE_DEPTH);
  const vi slow = go & ~inl;
  if (LCF(any)(slow))
    for (int l = 0; l < LC_W; l++) {
      if (!slow[l]) continue;
      pvPreintEnd fe, be = {bV[l], (int)bC[l], {bR[l], bG[l], bB[l]}, bS[l]};
      double rgb[3] = {L->cr[l], L->cg[l], L->cb[l]}, T = L->T[l], depth = L->depth[l];
      LCF(frontGet)(L, l, &fe);
      pvPreintAdd(C->sc->preint, &fe, &be, wt[l], rgb, &T, &depth);
      L->cr[l] = rgb[0];
      L->cg[l] = rgb[1];
      L->cb[l] = rgb[2];
      L->T[l] = T;
      L->depth[l] = depth;
    }
  /* pvPreintPart of one part of length wt behind T = 1, then behind the ray */
  const vt A = L->fS * wt, Bq = 0.5 * (bS - L->fS) * wt, dd = A + Bq;
  const vi ok = go & inl & (dp > 0) & (dd > 0);
  if (!LCF(any)(ok)) return;
  const vt alpha = LCF(preAlpha)(dd), K = LCF(preK)(A, Bq);
  const vi dc = (L->fR != bR) | (L->fG != bG) | (L->fB != bB);
  const vt w = (vt){0} + 1.0, z = (vt){0};
  const vt cr = z + LCF(sel)(dc, w * (L->fR * alpha + (bR - L->fR) * K), w * L->fR * alpha);
  const vt cg = z + LCF(sel)(dc, w * (L->fG * alpha + (bG - L->fG) * K), w * L->fG * alpha);
  const vt cb = z + LCF(sel)(dc, w * (L->fB * alpha + (bB - L->fB) * K), w * L->fB * alpha);
  const vt Tp = w - w * alpha, a = 1 - Tp, d = z + dd;
  const vt Tw = L->T;
  L->cr = LCF(sel)(ok, L->cr + Tw * cr, L->cr);
  L->cg = LCF(sel)(ok, L->cg + Tw * cg, L->cg);
  L->cb = LCF(sel)(ok, L->cb + Tw * cb, L->cb);
  L->T = LCF(sel)(ok, Tw - Tw * a, Tw);
  L->depth = LCF(sel)(ok, L->depth + d, L->depth);
}

/* The pre-integrated end at every lane's value v (pvPreintEndSet's numbers):
   the points at or below v by the bin table, one step either way; a lane
   whose bin holds several points is looked up alone. */
LC_FN void LCF(wend)(const LC_CTX *C, vt v, vi use, vi *eC, vt *eR, vt *eG, vt *eB, vt *eS) {
  const pvPreint *pi = C->sc->preint;
  const int n = pi->n;
  const vi below = ~(v >= pi->x[0]), above = ~below & (v >= pi->x[n - 1]);
  const vi mid = ~below & ~above;
  vi c = (vi){0}, many = (vi){0};
  const vt bd = LCF(sel)(mid, (v - pi->lo) * pi->scale, (vt){0});
  for (int l = 0; l < LC_W; l++) {
    int b = (int)bd[l];
    if (b > PV_TF_BINS - 1) b = PV_TF_BINS - 1;
    const int e = pi->bin[b];
    c[l] = e & ~PV_PREINT_BIN_MANY;
    many[l] = e & PV_PREINT_BIN_MANY ? -1 : 0;
  }
  vt xc = (vt){0}, xm = (vt){0};
  const vi cm = LCF(seli)(c > 0, c - 1, (vi){0});
  for (int l = 0; l < LC_W; l++) {
    xc[l] = pi->x[c[l]];
    xm[l] = pi->x[cm[l]];
  }
  c = c - (xc <= v) + ((c > 0) & (xm > v)); /* (xc <= v) is -1 where true */
  c = LCF(seli)(below, (vi){0}, LCF(seli)(above, (vi){0} + n, c));
  const vi odd = use & mid & many;
  if (LCF(any)(odd))
    for (int l = 0; l < LC_W; l++)
      if (odd[l]) c[l] = pvPreintLocate(pi, v[l]);
  /* colour and sigma: the point's row at the ends, else the piece's line */
  const vi inner = (c > 0) & (c < n);
  const vi r = LCF(seli)(inner, c - 1, LCF(seli)(c <= 0, (vi){0}, (vi){0} + (n - 1)));
  vt a0, a1, a2, a3, s0, s1, s2, s3, xr = (vt){0};
  LCF(rows4)(C->pre, 8 * r, &a0, &a1, &a2, &a3);
  LCF(rows4)(C->pre, 8 * r + 4, &s0, &s1, &s2, &s3);
  for (int l = 0; l < LC_W; l++) xr[l] = pi->x[r[l]];
  const vt dv = v - xr;
  *eC = c;
  *eR = LCF(sel)(inner, a0 + dv * s0, a0);
  *eG = LCF(sel)(inner, a1 + dv * s1, a1);
  *eB = LCF(sel)(inner, a2 + dv * s2, a2);
  *eS = LCF(sel)(inner, a3 + dv * s3, a3);
}

LC_FN void LCF(widle)(LCF(wlanes) * L, LCF(wbook) * B, int l) {
  LCF(wlaneIdle)(L, B, l);
  L->lf[l] = -1;
  L->lret[l] = 0;
  B[l].still.n = 0;
}

LC_FN void LCF(wfinish)(const LC_CTX *C, LCF(wlanes) * L, LCF(wbook) * B, int l) {
  LCF(wlaneFinish)(C, L, B, l);
}

/* Lane l enters the grid at its next fragment at or beyond tDone
   (walkmodes.c's watertight entry, in scalar code); 0 if there is none. */
LC_FN int LCF(wenter)(const LC_CTX *C, LCF(wlanes) * L, LCF(wbook) * B, int l) {
  const pvContext *sc = C->sc;
  double X[3], v;
  pvPlane pe;
  const pvFrag *fr = LCF(wlaneEnter)(C, L, B, l, X, &v, &pe);
  if (!fr) return 0;
  const int fe = fr->face;
  const size_t cell = (size_t)L->cell[l];
  size_t p0;
  const float *fv;
  const pvGrid *g = LCF(gridAt)(C, L->p0[l], 0, 0, &fv, &p0, NULL, NULL);
  const double t = fr->t;
  L->lf[l] = -1;
  L->lret[l] = 0;
  B[l].still.n = 0;
  B[l].still.t = NAN;
  if (C->samp == PV_SAMPLE_TRILINEAR) { /* walkmodes.c's onEntry: the entry point's parametric coordinates */
    size_t o[4];
    double u, w;
    faceOffsets(fe, (size_t)g->ni, (size_t)g->ni * g->nj, o);
    const float *xyz = g->xyz + 3 * p0;
    quadUV(xyz + 3 * o[0], xyz + 3 * o[1], xyz + 3 * o[2], xyz + 3 * o[3], dominantAxis(pe.n), X, &u, &w);
    faceParam(fe, u, w, B[l].pe);
    LCF(wrecord)(C, B, l, t, (long long)cell, fe, 0);
  } else {
    LCF(wrecord)(C, B, l, t, (long long)cell, fe, v);
    if (C->samp == PV_SAMPLE_PREINT) {
      pvPreintEnd e;
      pvPreintEndSet(sc->preint, v, &e);
      LCF(frontPut)(L, l, &e);
    } else if (C->equal && !(C->blank && C->blank[cell]))
      LCF(wface1)(L, l, sc->tf, v, 1.0);
  }
  return 1;
}

/* Lane l's watertight state for a new pixel's ray along dir (the rest is
   wlaneStart's). */
LC_FN void LCF(wstart)(const LC_CTX *C, LCF(wlanes) * L, LCF(wbook) * B, int l, const double dir[3]) {
  L->depth[l] = 0;
  B[l].lastValue = 0;
  B[l].pe[0] = B[l].pe[1] = B[l].pe[2] = 0.5;
  L->fV[l] = L->fR[l] = L->fG[l] = L->fB[l] = L->fS[l] = 0;
  L->fC[l] = 0;
  pvWtRaySet(&B[l].wr, C->e, dir);
  const pvWtRay *r = &B[l].wr;
  L->Ekx[l] = r->E[r->kx];
  L->Eky[l] = r->E[r->ky];
  L->Ekz[l] = r->E[r->kz];
  L->Sx[l] = r->Sx;
  L->Sy[l] = r->Sy;
  L->Sz[l] = r->Sz;
  L->kz0[l] = r->kz == 0 ? -1 : 0;
  L->kz1[l] = r->kz == 1 ? -1 : 0;
  L->sz[l] = r->sgnz < 0 ? -1 : 0;
}

/* One cell step of every lane (walkmodes.c's watertight step); returns
   in *why the lanes that stopped (1 stuck, 2 lost, 3 left the grid) and in
   *slow how many lanes took the scalar exit. */
LC_FN void LCF(wstep)(const LC_CTX *C, LCF(wlanes) * L, LCF(wbook) * B, vi active, vi *why, long *slowN,
                      const int rel) {
  const vt e0 = (vt){0} + C->e[0], e1 = (vt){0} + C->e[1], e2 = (vt){0} + C->e[2];
  const vt dx = L->dx, dy = L->dy, dz = L->dz;
  vi stuck, fidx[6];
  vi run = LCF(wstepStart)(C, L, active, &stuck, fidx);
  /* the paper's rule: the nearest plane other than the entry's the ray
     goes out through (wtExit's planar guess) */
  vt nF[6][3], tF[6];
  vt bt = (vt){0} + HUGE_VAL;
  vi g = (vi){0} - 1;
#pragma GCC unroll 6
  for (int f = 0; f < 6; f++) {
    vi out;
    vt nd;
    const vt t = LCF(facePlane)(C, f, fidx[f], L->p0, dx, dy, dz, L->hs, rel, nF[f], &nd, &out);
    const vi ok = out & (L->fe != f) & (t < bt);
    bt = LCF(sel)(ok, t, bt);
    g = LCF(seli)(ok, (vi){0} + f, g);
    tF[f] = t;
  }
  L->tests += run & 6;
  /* cells whose six faces are all planes */
  vi planar = (vi){0};
  for (int l = 0; l < LC_W; l++) {
    if (C->planar)
      planar[l] = C->planar[L->cell[l]] ? -1 : 0;
    else {
      int all = 1;
      for (int f = 0; f < 6; f++) all &= !C->model->tri[f >> 1][fidx[f][l]];
      planar[l] = all ? -1 : 0;
    }
  }
  const vi fast = run & planar & (g >= 0);
  vi bf = g, fastOk = (vi){0};
  vt best = bt, lo = (vt){0}, hi = (vt){0};
  vi which = (vi){0};
  if (LCF(any)(fast)) {
    /* face g's corners a b c d in ray space (pvWtProject) */
    vi pidx[4];
    LCF(faceCorners)(C, L->p0, g, LC_GD(L), pidx);
    vt X[4], Y[4], Z[4];
    for (int c = 0; c < 4; c++) {
      vt Px = (vt){0}, Py = (vt){0}, Pz = (vt){0}, Pv = (vt){0};
      if (C->pts)
        LCF(rows4f)(C->pts, LC_ROW(pidx[c]), &Px, &Py, &Pz, &Pv);
      else
        for (int l = 0; l < LC_W; l++) {
          const float *P = C->xyz + 3 * (size_t)pidx[c][l];
          Px[l] = P[0];
          Py[l] = P[1];
          Pz[l] = P[2];
        }
      (void)Pv;
      /* kz = 0: (kx, ky) = (1, 2); 1: (2, 0); 2: (0, 1) */
      const vt Pkz = LCF(sel)(L->kz0, Px, LCF(sel)(L->kz1, Py, Pz));
      const vt Pkx = LCF(sel)(L->kz0, Py, LCF(sel)(L->kz1, Pz, Px));
      const vt Pky = LCF(sel)(L->kz0, Pz, LCF(sel)(L->kz1, Px, Py));
      const vt a = Pkx - L->Ekx, b = Pky - L->Eky, cz = Pkz - L->Ekz;
      const vt sx = L->Sx * cz, sy = L->Sy * cz;
      vt xr = a - sx, yr = b - sy;
      /* a coordinate near zero exactly, as pvWtProject's (pvWtCoord) */
      const vi nx = LCF(vabs)(xr) <= 0x1p-26 * LCF(vabs)(a), ny = LCF(vabs)(yr) <= 0x1p-26 * LCF(vabs)(b);
      if (LCF(any)(run & (nx | ny)))
        for (int l = 0; l < LC_W; l++) {
          if (nx[l]) xr[l] = pvWtCoord((float)Pkx[l], L->Ekx[l], L->Sx[l], (float)Pkz[l], L->Ekz[l]);
          if (ny[l]) yr[l] = pvWtCoord((float)Pky[l], L->Eky[l], L->Sy[l], (float)Pkz[l], L->Ekz[l]);
        }
      const vt xd = LCF(f2d)(xr), yd = LCF(f2d)(yr);
      const vi okxy = (LCF(vabs)(xd) <= 0x1.fffffep127) & (LCF(vabs)(yd) <= 0x1.fffffep127);
      X[c] = LCF(sel)(okxy, xd, (vt){0} + NAN);
      Y[c] = LCF(sel)(okxy, yd, (vt){0} + NAN);
      Z[c] = cz * L->Sz;
    }
    /* which of its triangles hold the ray (pvWtFaceHits' tests, as wtFace) */
    const vi sac = LCF(wside)(X[0], Y[0], X[2], Y[2]);
    const vi sab = LCF(wside)(X[0], Y[0], X[1], Y[1]), sbc = LCF(wside)(X[1], Y[1], X[2], Y[2]);
    const vi scd = LCF(wside)(X[2], Y[2], X[3], Y[3]), sda = LCF(wside)(X[3], Y[3], X[0], Y[0]);
    const vi nz = sac != 0;
    const vi hit[2] = {nz & (sab == -sac) & (sbc == sab), nz & (scd == sac) & (sda == sac)};
    const vi sig[2] = {sab, sac};
    /* going out: so[g] sgnz sig > 0, so[g] = -h on faces 0 3 4, h on 1 2 5 */
    vi soNeg = (vi){0};
    for (int f = 0; f < 6; f++)
      if (pvFaceSideOut[f] < 0) soNeg |= g == f;
    soNeg ^= L->hs < 0;
    vt tg = tF[0];
    for (int f = 1; f < 6; f++) tg = LCF(sel)(g == f, tF[f], tg);
    vi behind = (vi){0}, got = (vi){0}, atv = (vi){0};
    vt bw = (vt){0} + HUGE_VAL;
    /* corners on the ray (ray space (0, 0)): a crossing through one is
       ordered by the scalar walk's rule (wtKey) */
    vi onRay[4];
    for (int c = 0; c < 4; c++) onRay[c] = (X[c] == 0) & (Y[c] == 0);
    for (int t = 0; t < 2; t++) {
      const vi outw = hit[t] & ~(soNeg ^ L->sz ^ (sig[t] < 0));
      const int q1 = 1 + t, q2 = 2 + t;
      const vt za = Z[0], zb = Z[q1], zc = Z[q2];
      const vt tlo = LCF(sel)(za < zb, LCF(sel)(za < zc, za, zc), LCF(sel)(zb < zc, zb, zc));
      const vt thi = LCF(sel)(za > zb, LCF(sel)(za > zc, za, zc), LCF(sel)(zb > zc, zb, zc));
      const vt th = LCF(wsettle)(tg, tlo, thi, L->tP);
      const vi cand = outw & ~LCF(wedgeOn)(X[0], Y[0], X[q1], Y[q1], X[q2], Y[q2]);
      behind |= cand & (th < L->tP);
      const vi take = cand & (th >= L->tP) & (th < bw);
      bw = LCF(sel)(take, th, bw);
      lo = LCF(sel)(take, tlo, lo);
      hi = LCF(sel)(take, thi, hi);
      which = LCF(seli)(take, (vi){0} + t, which);
      atv = LCF(seli)(take, onRay[0] | onRay[q1] | onRay[q2], atv);
      got |= take;
    }
    /* (an exit at no advance in t is the scalar walk's: it keeps the
       exits taken at that t, pvWtStill) */
    fastOk = fast & got & ~behind & ~atv & (bw > L->tP);
    best = LCF(sel)(fastOk, bw, best);
    L->lf = LCF(seli)(fastOk, g, L->lf);
    L->lret = LCF(seli)(fastOk, (vi){0}, L->lret); /* the guess is never the entry face */
    L->ltri = LCF(seli)(fastOk, (vi){0}, L->ltri);
    L->lw = LCF(seli)(fastOk, which, L->lw);
    L->lp0 = LCF(seli)(fastOk, L->p0, L->lp0);
    vi gpl = fidx[0];
    for (int f = 1; f < 6; f++) gpl = LCF(seli)(g == f, fidx[f], gpl);
    L->lpl = LCF(seli)(fastOk, gpl, L->lpl);
    L->llo = LCF(sel)(fastOk, lo, L->llo);
    L->lhi = LCF(sel)(fastOk, hi, L->lhi);
    /* the exits taken at this point (wtExit's pvWtStillNote) */
    if (LCF(any)(fastOk))
      for (int l = 0; l < LC_W; l++)
        if (fastOk[l])
          pvWtStillNote(&B[l].still, L->tP[l], bw[l],
                        (uint64_t)LC_WPOINT(L, l, L->p0[l]) * 8 + (uint64_t)g[l]);
  }
  /* every other lane: the scalar walk's exit */
  const vi slow = run & ~fastOk;
  if (LCF(any)(slow))
    for (int l = 0; l < LC_W; l++) {
      if (!slow[l]) continue;
      const double D[3] = {dx[l], dy[l], dz[l]};
      pvWtLast last = {(int)L->lf[l], (int)L->ltri[l], (int)L->lw[l],   (size_t)L->lp0[l], (size_t)L->lpl[l],
                       L->llo[l],     L->lhi[l],       (int)L->lret[l], &B[l].still,       0};
      double t;
      int blk = -1; /* (one grid) */
#if LC_MB
      /* the cell's block, and the last exit's (its indices in its block) */
      blk = (int)L->gd[PV_LB_BLOCK][l];
      if (last.face >= 0) {
        last.block = pvLaneBlockOfPoint(C->lb, L->lp0[l]);
        last.p0 -= (size_t)C->lb->blk[last.block].point;
        last.plane -= (size_t)C->lb->blk[last.block].plane[last.face >> 1];
      }
#endif
      const int f = pvWtExitCell(C->sc, blk, &B[l].wr, C->e, D, L->hs[l] ? -1 : 1, (int)L->ii[l],
                                 (int)L->jj[l], (int)L->kk[l], (int)L->fe[l], L->tP[l], &last, &t);
      bf[l] = f;
      best[l] = t;
      L->lf[l] = last.face;
      L->ltri[l] = last.tri;
      L->lw[l] = last.which;
#if LC_MB
      if (last.face >= 0) {
        last.p0 += (size_t)C->lb->blk[blk].point;
        last.plane += (size_t)C->lb->blk[blk].plane[last.face >> 1];
      }
#endif
      L->lp0[l] = (long long)last.p0;
      L->lpl[l] = (long long)last.plane;
      L->lret[l] = last.returned;
      L->llo[l] = last.lo;
      L->lhi[l] = last.hi;
      (*slowN)++;
    }
  const vi lost = run & (bf < 0);
  run &= ~lost;
  const vt X0 = e0 + best * dx, X1 = e1 + best * dy, X2 = e2 + best * dz;
  vt bn0 = nF[0][0], bn1 = nF[0][1], bn2 = nF[0][2];
  for (int f = 1; f < 6; f++) {
    const vi m = bf == f;
    bn0 = LCF(sel)(m, nF[f][0], bn0);
    bn1 = LCF(sel)(m, nF[f][1], bn1);
    bn2 = LCF(sel)(m, nF[f][2], bn2);
  }
  const int tri = C->samp == PV_SAMPLE_TRILINEAR;
  vt u = (vt){0}, v = (vt){0};
  const vt val = LCF(faceVal)(C, L->p0, bf, fidx, LC_GD(L), bn0, bn1, bn2, X0, X1, X2, best, B[0].dir,
                              sizeof B[0] / sizeof(double), run, tri ? &u : NULL, tri ? &v : NULL);
  L->walls += run & 1;
  /* the crossing, composited lane by lane (walkmodes.c's onExit) */
  if (LCF(any)(run))
    for (int l = 0; l < LC_W; l++) {
      if (!run[l]) continue;
      const int blank = C->blank && C->blank[L->cell[l]];
      const int f = (int)bf[l];
      if (tri) { /* the cell's segment from its entry point to this one */
        double px[3];
        faceParam(f, u[l], v[l], px);
        if (!blank) {
          const double D[3] = {dx[l], dy[l], dz[l]};
          double rgb[3] = {L->cr[l], L->cg[l], L->cb[l]}, T = L->T[l];
#if LC_MB
          const int blk = (int)L->gd[PV_LB_BLOCK][l];
#else
          const int blk = -1; /* (one grid) */
#endif
          pvWalkCellSegment(C->sc, blk, C->e, D, (int)L->ii[l], (int)L->jj[l], (int)L->kk[l], L->tP[l],
                            best[l], B[l].pe, px, rgb, &T, &B[l].lastValue);
          L->cr[l] = rgb[0];
          L->cg[l] = rgb[1];
          L->cb[l] = rgb[2];
          L->T[l] = T;
        }
        faceParam(f ^ 1, u[l], v[l], B[l].pe); /* the neighbour's entry */
        LCF(wrecord)(C, B, l, best[l], L->cell[l], f, B[l].lastValue);
      } else {
        if (C->samp == PV_SAMPLE_FACE && !blank)
          LCF(wface1)(L, l, C->sc->tf, val[l], C->equal ? 1.0 : (best[l] - L->tP[l]) * C->invUnit);
        LCF(wrecord)(C, B, l, best[l], L->cell[l], f, val[l]);
      }
    }
  if (C->samp == PV_SAMPLE_PREINT && LCF(any)(run)) { /* walkmodes.c's onExit, pre-integrated */
    vi bC;
    vt bR, bG, bB, bS;
    LCF(wend)(C, val, run, &bC, &bR, &bG, &bB, &bS);
    vi go = run;
    if (C->blank)
      for (int l = 0; l < LC_W; l++)
        if (C->blank[L->cell[l]]) go[l] = 0;
    const vt wt = C->equal ? (vt){0} + 1.0 : (best - L->tP) * C->invUnit;
    LCF(wpreint)(C, L, go, wt, val, bC, bR, bG, bB, bS);
    /* the neighbour's entry: the same point of the same face */
    L->fV = LCF(sel)(run, val, L->fV);
    L->fC = LCF(seli)(run, bC, L->fC);
    L->fR = LCF(sel)(run, bR, L->fR);
    L->fG = LCF(sel)(run, bG, L->fG);
    L->fB = LCF(sel)(run, bB, L->fB);
    L->fS = LCF(sel)(run, bS, L->fS);
  }
  L->tP = LCF(sel)(run, best, L->tP);

  /* into the neighbour across bf, or out of the grid */
  const vi leave = LCF(wcross)(C, L, run, bf, 0);
  *why = (stuck & 1) | (lost & 2) | (leave & 3);
}
#undef LC_WPOINT
