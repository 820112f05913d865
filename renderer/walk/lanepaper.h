/*
** lanepaper.h -- the paper's walk (walk.c; plane, face) in the lanes of
** lanecore.h: the nearest face plane the ray goes out through, the
** bilinear value there, the crossing composited at the start of the next
** step (its latency then overlaps that step's plane tests), the step into
** the neighbour.  Double lanes do the scalar walk's arithmetic in its
** order, so their cells, walls and values are its bits (only the
** exponential may differ: vexp, or libm's expf by LC_EXP); float lanes decide near ties
** (the runner-up plane within PV_SIMDF_TIE of the exit, or a plane the ray
** runs nearly in) by the scalar walk's exit in double for that lane.
** Included by lanecore.h.
*/

/* The lanes: every walk's state (LC_LANES), and the crossing still to
   composite: value, weight, lanes. */
typedef struct {
  LC_LANES;
  vt pv, pw;
  vi pc;
} LCF(lanes);

typedef struct {
  LC_BOOK;
} LCF(book);

#define LC_LT   LCF(lanes)
#define LC_BT   LCF(book)
#define LC_P(x) LCF(x)
#define LC_START(C, L, B, l, dir)
#define LC_FLUSH(C, L) LCF(compose)(C, L) /* every lane's crossing before its ray ends or re-enters */
/* handed over: the neighbour cell's handedness by the link (walk.c) */
#define LC_HANDOVER(C, L, B, l, ln, f) ((void)(B), (void)(f), (L)->hs[l] = (ln)->hand < 0 ? LC_SIGN : 0)
LC_FN void LCF(compose)(const LC_CTX *C, LCF(lanes) * L);
#include "lanedrive.h" /* (it undefines the walk's hooks above) */

/* The transfer functions at every lane's value (pvprivate.h's
   pvTransferLookup, its regions): the region from the frame's bin table,
   a step either way, the region's row of the frame's table (outside the
   inner regions the row's constants: v may be NaN there); a lane whose
   value needs more steps (several points in one bin) is looked up alone. */
LC_FN void LCF(tfLook)(const LC_CTX *C, vt v, vi use, vt *r, vt *g, vt *b, vt *sig) {
  const pvTransfer *tf = C->sc->tf;
  const LC_T *mx = C->mx;
  const int nm = tf->nm;
  const vi below = ~(v > mx[0]), above = ~below & (v >= mx[nm - 1]);
  const vi inner = ~below & ~above;
  const vt bd = LCF(sel)(inner, (v - C->mLo) * C->mScale, LC_ALL(0));
  vi bi = LCF(trunc)(bd);
  bi = LCF(seli)(bi > PV_TF_BINS - 1, LC_ALLI(PV_TF_BINS - 1), bi);
  bi = bi & ~(bi < 0);
  vi ri = LCF(gatheri)(C->bin, bi);
  vt xr = LCF(gather)(mx, ri);
  ri -= (ri < nm - 1) & (v >= xr);
  xr = LCF(gather)(mx, ri);
  vi rm = ri - 1;
  rm = rm & ~(rm < 0);
  vt xl = LCF(gather)(mx, rm);
  const vi more = (ri < nm - 1) & (v >= xr);
  const vi down = (ri > 1) & (v < xl);
  ri += down;
  rm = ri - 1;
  rm = rm & ~(rm < 0);
  xl = LCF(gather)(mx, rm);
  const vi odd = use & inner & (more | (down & (ri > 1) & (v < xl)));
  ri = LCF(seli)(inner, ri, LCF(seli)(below, LC_ALLI(0), LC_ALLI(nm)));
  vt cx, c0, c1, c2, s0, s1, s2, ax, sg, ss, z0, z1; /* rows4 sets them whole */
  LCF(rows4)(C->reg, 12 * ri, &cx, &c0, &c1, &c2);
  LCF(rows4)(C->reg, 12 * ri + 4, &s0, &s1, &s2, &ax);
  LCF(rows4)(C->reg, 12 * ri + 8, &sg, &ss, &z0, &z1);
  (void)z0, (void)z1;
  const vt dc = LCF(sel)(inner, v - cx, LC_ALL(0)), da = LCF(sel)(inner, v - ax, LC_ALL(0));
  *r = LCF(sel)(inner, LC_MADD(dc, s0, c0), c0);
  *g = LCF(sel)(inner, LC_MADD(dc, s1, c1), c1);
  *b = LCF(sel)(inner, LC_MADD(dc, s2, c2), c2);
  *sig = LCF(sel)(inner, LC_MADD(da, ss, sg), sg);
  if (LCF(any)(odd))
    for (int l = 0; l < LC_W; l++) {
      if (!odd[l]) continue;
      double rgb[3], s;
      pvTransferLookup(tf, v[l], rgb, &s);
      (*r)[l] = (LC_T)rgb[0];
      (*g)[l] = (LC_T)rgb[1];
      (*b)[l] = (LC_T)rgb[2];
      (*sig)[l] = (LC_T)s;
    }
}

/* Composite the lanes' pending crossings (walk.c's composite, with LC_EXP),
   in each lane's order. */
LC_FN void LCF(compose)(const LC_CTX *C, LCF(lanes) * L) {
  vi comp = L->pc;
  if (!LCF(any)(comp)) return;
  vt sr, sg, sb, sig;
  if (C->reg)
    LCF(tfLook)(C, L->pv, comp, &sr, &sg, &sb, &sig);
  else {
    sr = sg = sb = sig = (vt){0};
    for (int l = 0; l < LC_W; l++) {
      if (!comp[l]) continue;
      double rgb[3], s;
      pvTransferLookup(C->sc->tf, L->pv[l], rgb, &s);
      sr[l] = (LC_T)rgb[0];
      sg[l] = (LC_T)rgb[1];
      sb[l] = (LC_T)rgb[2];
      sig[l] = (LC_T)s;
    }
  }
  comp &= sig > 0;
  const vt ta = L->T * (1 - LC_EXP(-(sig * L->pw), comp)); /* (the instance's exponential) */
  const vt tz = LCF(sel)(comp, ta, LC_ALL(0));
  L->cr = LC_MADD(tz, sr, L->cr);
  L->cg = LC_MADD(tz, sg, L->cg);
  L->cb = LC_MADD(tz, sb, L->cb);
  L->T -= tz;
  L->pc = LC_ALLI(0);
}

/* Lane l's crossing of value v, weight w, composited alone (an entry): the
   step's numbers. */
LC_FN void LCF(comp1)(const LC_CTX *C, LCF(lanes) * L, int l, LC_T v, LC_T w) {
  LCF(lanes) one = *L;
  one.pv = LC_ALL(v);
  one.pw = LC_ALL(w);
  one.pc = LC_ALLI(0);
  one.pc[l] = -1;
  LCF(compose)(C, &one);
  L->cr[l] = one.cr[l];
  L->cg[l] = one.cg[l];
  L->cb[l] = one.cb[l];
  L->T[l] = one.T[l];
}

LC_FN void LCF(idle)(LCF(lanes) * L, LCF(book) * B, int l) { LCF(laneIdle)(L, B, l); }

LC_FN void LCF(finish)(const LC_CTX *C, LCF(lanes) * L, LCF(book) * B, int l) { LCF(laneFinish)(C, L, B, l); }

/* Lane l enters the grid at its next fragment at or beyond tDone (the
   entry crossing done here, in scalar code: the scalar walk's value in
   double, in the lanes' type); 0 if there is none. */
LC_FN int LCF(enter)(const LC_CTX *C, LCF(lanes) * L, LCF(book) * B, int l) {
  double X[3], v;
  pvPlane pe;
  const pvFrag *fr = LCF(laneEnter)(C, L, B, l, X, &v, &pe);
  if (!fr) return 0;
  const LC_T vl = (LC_T)v;
  /* (the cell as the lanes keep it: on a multi-block scene its place in
     every block's stores, as record and the frame's blanked cells take it) */
  LCF(record)(C, B, l, fr->t, L->cell[l], fr->face, vl);
  if (C->equal && !(C->blank && C->blank[L->cell[l]])) LCF(comp1)(C, L, l, vl, 1);
  return 1;
}

#if LC_F32
/* Lane l's exit as the scalar walk takes it (walk.c's planeExit: the face
   planes' double offsets, the double direction), from the lane's cell and
   entry face: the face (-1: none), its t (clamped to the lane's), the
   value there. */
LC_FN void LCF(exitD)(const LC_CTX *C, const LCF(lanes) * L, const LCF(book) * B, int l, int *face,
                      double *tOut, double *v) {
  const double *d = B[l].dir, e0 = C->e[0], e1 = C->e[1], e2 = C->e[2];
  double so[6];
  pvFaceSignsOut(L->hs[l] ? -1.0 : 1.0, so);
  const size_t bi = (size_t)L->bi[l] / LC_ISCALE, bj = (size_t)L->bj[l] / LC_ISCALE,
               bk = (size_t)L->bk[l] / LC_ISCALE;
#if LC_MB
  const size_t dJ = (size_t)L->gd[PV_LB_DFJ1][l] / LC_ISCALE, dK = (size_t)L->gd[PV_LB_DFK2][l] / LC_ISCALE;
#else
  const size_t dJ = (size_t)C->dJ, dK = (size_t)C->dK;
#endif
  const size_t idx[6] = {bi, bi + 1, bj, bj + dJ, bk, bk + dK};
  pvPlane P[6];
  const pvPlane *pl[6];
  size_t p0;
  const float *fv;
  const pvGrid *g = NULL;
  for (int f = 0; f < 6; f++) { /* (the lane's grid, its block's on a multi-block scene) */
    g = LCF(gridAt)(C, L->p0[l], f, (long long)(LC_ISCALE * idx[f]), &fv, &p0, &P[f], NULL);
    pl[f] = &P[f];
  }
  double best;
  const int bf = pvPlaneExit(pl, so, (int)L->fe[l], C->e, d, &best);
  *face = bf;
  *v = 0;
  if (bf < 0) {
    *tOut = HUGE_VAL;
    return;
  }
  if (best < (double)L->tP[l]) best = L->tP[l];
  const double X[3] = {e0 + best * d[0], e1 + best * d[1], e2 + best * d[2]};
  *tOut = best;
  *v = faceValue(g, fv, p0, bf, pl[bf]->n, X);
}
#endif

/* The paper's exit from every lane's cell (walk.c's and walkmodes.c's
   pvPlaneExit, in its order and arithmetic): of the face planes other
   than the entry's (fe) that the ray (dx, dy, dz; hs the handedness' sign
   bit) goes out through, the nearest, face 0 to 5, a later one only if
   strictly nearer.  Its face in *bfo (-1: none), its plane's normal in
   bn; float lanes also the runner-up's t in *secondo and the lanes with a
   plane the ray runs nearly in in *edgeOno (the near ties).  Returns the
   exit's t (HUGE_VAL where none; not clamped to the entry's). */
LC_FN vt LCF(planeExit)(const LC_CTX *C, const vi fidx[6], vi p0, vt dx, vt dy, vt dz, vi hs, vi fe,
                        const int rel, vi *bfo, vt bn[3], vt *secondo, vi *edgeOno) {
  vt best = LC_ALL(HUGE_VAL), second = LC_ALL(HUGE_VAL);
  vi bf = LC_ALLI(-1), edgeOn = LC_ALLI(0);
  vt bn0 = (vt){0}, bn1 = (vt){0}, bn2 = (vt){0};
  (void)second, (void)edgeOn, (void)secondo, (void)edgeOno;
#pragma GCC unroll 6
  for (int f = 0; f < 6; f++) {
    vt n[3], nd;
    vi out;
    const vt t = LCF(facePlane)(C, f, fidx[f], p0, dx, dy, dz, hs, rel, n, &nd, &out);
    const vi other = fe != f;
    const vi cand = out & other;
    const vi ok = cand & (t < best);
#if LC_F32
    /* the runner-up, and planes the ray runs nearly in (the sign of nd
       rounding's): near ties the float test may decide otherwise */
    second = LCF(sel)(ok, best, LCF(sel)(cand & (t < second), t, second));
    edgeOn |= other & (LCF(vabs)(nd) <= PV_SIMDF_TIE * (LCF(vabs)(n[0]) + LCF(vabs)(n[1]) + LCF(vabs)(n[2])));
#endif
    best = LCF(sel)(ok, t, best);
    bf = LCF(seli)(ok, LC_ALLI(f), bf);
    bn0 = LCF(sel)(ok, n[0], bn0);
    bn1 = LCF(sel)(ok, n[1], bn1);
    bn2 = LCF(sel)(ok, n[2], bn2);
  }
#if LC_F32
  *secondo = second;
  *edgeOno = edgeOn;
#endif
  *bfo = bf;
  bn[0] = bn0;
  bn[1] = bn1;
  bn[2] = bn2;
  return best;
}

/* One cell step of every lane: the exit plane, the exit point's value,
   the compositing, the step into the neighbour.  Returns the lanes that
   stopped (stuck, lost or left the grid) in *why (1 stuck, 2 lost,
   3 left). */
LC_FN void LCF(step)(const LC_CTX *C, LCF(lanes) * L, LCF(book) * B, vi active, vi *why, long *slowN,
                     const int rel) {
  (void)slowN; /* the watertight step's */
  const vt dx = L->dx, dy = L->dy, dz = L->dz;
  LCF(compose)(C, L); /* the previous step's crossing */
  vi stuck, fidx[6];
  vi run = LCF(stepStart)(C, L, active, &stuck, fidx);
  vi bf, edgeOn = LC_ALLI(0);
  vt bn[3], second = LC_ALL(HUGE_VAL);
  vt best = LCF(planeExit)(C, fidx, L->p0, dx, dy, dz, L->hs, L->fe, rel, &bf, bn, &second, &edgeOn);
  const vt bn0 = bn[0], bn1 = bn[1], bn2 = bn[2];
  (void)second, (void)edgeOn;
  vi tie = LC_ALLI(0);
#if LC_F32
  /* near ties: the scalar walk's exit in double for that lane */
  tie = run & ((second - best <= PV_SIMDF_TIE * LCF(vabs)(best)) | edgeOn);
  double tieVal[LC_W];
  if (LCF(any)(tie))
    for (int l = 0; l < LC_W; l++)
      if (tie[l]) {
        int f;
        double t;
        LCF(exitD)(C, L, B, l, &f, &t, &tieVal[l]);
        bf[l] = f;
        best[l] = (LC_T)t;
      }
#endif
  L->tests += run & 5;
  const vi lost = run & (bf < 0);
  run &= ~lost;
  best = LCF(sel)(best < L->tP, L->tP, best);
#if LC_F32 /* the frame's points are relative to the eye */
  const vt X0 = best * dx, X1 = best * dy, X2 = best * dz;
#else
  const vt X0 = C->e[0] + best * dx, X1 = C->e[1] + best * dy, X2 = C->e[2] + best * dz;
#endif

  vt val = LCF(faceVal)(C, L->p0, bf, fidx, LC_GD(L), bn0, bn1, bn2, X0, X1, X2, best, B[0].dir,
                        sizeof B[0] / sizeof(double), run & ~tie, NULL, NULL);
#if LC_F32
  if (LCF(any)(tie))
    for (int l = 0; l < LC_W; l++)
      if (tie[l] && bf[l] >= 0) val[l] = (LC_T)tieVal[l];
#endif

  L->walls += run & 1;
  vi comp = run;
  if (C->blank)
    for (int l = 0; l < LC_W; l++)
      if (C->blank[L->cell[l]]) comp[l] = 0;
  const vt wt = C->equal ? LC_ALL(1) : (best - L->tP) * C->invUnit;
  comp &= wt > 0;
  if (C->rec)
    for (int l = 0; l < LC_W; l++)
      if (run[l]) LCF(record)(C, B, l, best[l], L->cell[l], (int)bf[l], val[l]);
  /* composited at the start of the next step (or at an event) */
  L->pv = val;
  L->pw = wt;
  L->pc = comp;
  L->tP = LCF(sel)(run, best, L->tP);

  /* into the neighbour across bf, or out of the grid */
  const vi leave = LCF(cross)(C, L, run, bf, 1);
  *why = (stuck & 1) | (lost & 2) | (leave & 3);
}
