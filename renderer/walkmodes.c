/*
** walkmodes.c -- the accuracy modes of the walk: the same grid-coherence
** walk as walk.c (the item buffer's entries, cell to cell, re-entry of the
** non-convex domain, the step bound), with any of
**   intersection  PV_ISECT_PLANE         the paper's averaged face plane
**                                        in float (walk.c's rule exactly),
**                 PV_ISECT_PLANE_DOUBLE  the same plane in double,
**                 PV_ISECT_PATCH         the face's exact bilinear patch
**                                        (patch.c),
**                 PV_ISECT_EMBREE        the path of Embree's triangles,
**                                        from pvScene.path (not a walk);
**   sampling      PV_SAMPLE_FACE         one value per face crossing,
**                                        bilinear on the face (the paper),
**                 PV_SAMPLE_TRILINEAR    inside each cell crossed, the
**                                        segment split into the fewest equal
**                                        steps no longer than pvScene.step,
**                                        one sample at each step's middle,
**                                        trilinear in the cell's parametric
**                                        coordinates (cellmap.c: Newton from
**                                        the straight line between the entry
**                                        and exit coordinates),
**                 PV_SAMPLE_PREINT       each segment between two face
**                                        crossings of a cell, its value linear
**                                        from the entry face's bilinear value
**                                        to the exit face's, integrated
**                                        exactly (preint.c, pvScene.preint);
**   rays          1 (the pixel centre) or n x n stratified rays, each from
**                 its stratum's item buffer (pvScene.ibs), averaged (a box
**                 filter over the pixel).
** Weighting as walk.c's: under distance weighting a face crossing weighs
** its distance from the previous one, a trilinear sample its step, over the
** unit, a pre-integrated segment its length; under equal weighting every
** face crossing weighs 1, and with trilinear or pre-integrated sampling
** every cell crossed weighs 1, shared by its samples.
** Compositing is walk.c's with float exp under PV_ISECT_PLANE (so plane,
** face, 1 ray is pvWalkPixel's image) and PV_ISECT_WATERTIGHT, and in
** double (expm1) otherwise;
** pre-integrated segments composite in double under every intersection.
**
** The exit from a cell.  Planes (float and double): walk.c's rule, the
** nearest of the other five planes through which the ray goes out (the
** plane normal, oriented outward by the face's side and the entry cell's
** handedness, along the ray), clamped to the entry.  Patch: every root of
** the six patches at which the ray goes out of the cell (the patch normal
** so oriented, along the ray), beyond the entry less PV_PATCH_T_TOL of it;
** the nearest is the exit, clamped to the entry (a ray through an edge
** steps through the cell with zero length).  The entry face takes part: a
** twisted face can be left through its second root.  The patch walk enters
** where the item buffer says, on the entry face's patch or, if the ray
** misses that patch, on one of the eight boundary patches around it; and
** after leaving through a boundary patch it looks at the nine around the
** exit for a patch the ray enters again beyond it (a folded boundary that
** the item buffer, drawing each face once, cannot list).
**
** The mode is chosen once per ray (a function per intersection and
** sampling, the template walkT specialised by constant arguments): the
** faithful path, pvWalkPixel, never sees any of this.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pvolvis.h"
#include "pvprivate.h"
#include "walkinline.h"
#include "watertight.h"

int pvSceneFaithful(const pvScene *sc) {
  return sc->intersect == PV_ISECT_PLANE && sc->sampling == PV_SAMPLE_FACE && sc->rays <= 1;
}

static const char *const isectNames[PV_ISECT_COUNT] = {"plane", "plane-double", "patch", "embree", "watertight"};
static const char *const sampNames[] = {"face", "trilinear", "preintegrated"};

const char *pvIntersectName(pvIntersect m) { return (unsigned)m < PV_ISECT_COUNT ? isectNames[m] : "?"; }
const char *pvSamplingName(pvSampling m) { return (unsigned)m < 3 ? sampNames[m] : "?"; }
int pvIntersectParse(const char *s) {
  for (int q = 0; q < PV_ISECT_COUNT; q++) if (!strcmp(s, isectNames[q])) return q;
  return -1;
}
int pvSamplingParse(const char *s) {
  for (int q = 0; q < 3; q++) if (!strcmp(s, sampNames[q])) return q;
  return -1;
}

/* One ray being walked, and its compositing. */
typedef struct {
  const pvScene *sc;
  const pvGrid *g;
  const float *fv;
  const pvTransfer *tf;
  const uint8_t *blank;
  const pvFacePlanes *planes;   /* the grid's (the block's, multi-block) */
  const pvFacePlanesD *planesD;
  const pvFaceModel *model;
  const pvMultiBlock *mb;       /* NULL, or the scene's blocks */
  int blk;                      /* the block walked */
  pvRay *ray;
  double E[3], D[3];
  pvRayFrame rf;
  pvWtRay wr;         /* watertight: the ray in ray space */
  float cxy[8][2];    /* watertight: the cell's corners in ray space, */
  double cz[8];       /* ... their z, */
  int8_t sd[8][8];    /* ... the sides of the ray from its edges (memo) */
  int wtShift;        /* the face stepped across into this cell, or -1 */
  int cvalid;         /* the corners of cxy known (a bit each) */
  /* the last crossing's face, for its slack (pvWtSlack) when the next
     cell needs it (inSlack < 0: not yet computed) */
  pvPlane inPl;       /* (a copy: the cell's planes may be computed) */
  int inHas, inTri;
  const float *inV[3];
  double inLo, inHi, inSlack;
  size_t corner[8];   /* watertight: point offsets of a cell's corners */
  pvCellPlanes cp;    /* watertight: the planes of the cell wtExit is in */
  double T, invUnit, step;
  int equal, hand;
  size_t sj, sk;
  double pe[3];       /* trilinear: where the ray entered the current cell */
  float lastValue;
  const pvPreint *pi; /* pre-integrated: the table, */
  pvPreintEnd front;  /* the value where the ray entered the current cell, */
  double depth;       /* the ray's optical depth so far */
} walker;

/* The cell being walked. */
typedef struct {
  int i, j, k;
  size_t cell, p0;
  int blank;
} wcell;

PV_INLINE void cellAt(const walker *w, wcell *c, int i, int j, int k) {
  c->i = i; c->j = j; c->k = k;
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

PV_INLINE int domAxisD(const double n[3]) {
  double a0 = fabs(n[0]), a1 = fabs(n[1]), a2 = fabs(n[2]);
  return a1 > a0 ? (a2 > a1 ? 2 : 1) : (a2 > a0 ? 2 : 0);
}

/* The double planes of cell (i,j,k), indexed as cellPlanes. */
PV_INLINE void cellPlanesD(const pvFacePlanesD *fp, int i, int j, int k, const pvPlaneD *pl[6]) {
  size_t idx[6];
  cellFaceIdx((size_t)fp->ni, (size_t)fp->nj, i, j, k, idx);
  for (int f = 0; f < 6; f++) pl[f] = fp->fam[f >> 1] + idx[f];
}

PV_INLINE void compositeD(const pvTransfer *tf, pvRay *ray, double *T, double v, double w) {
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
  if (fexp) composite(w->tf, w->ray, &w->T, v, wt);
  else compositeD(w->tf, w->ray, &w->T, v, wt);
}

/* Parametric coordinates of point (u,v) of face f. */
PV_INLINE void faceParam(int f, double u, double v, double rst[3]) {
  const double s = (double)(f & 1);
  switch (f >> 1) {
  case 0: rst[0] = s; rst[1] = u; rst[2] = v; break;
  case 1: rst[0] = u; rst[1] = s; rst[2] = v; break;
  default: rst[0] = u; rst[1] = v; rst[2] = s; break;
  }
}

/* Trilinear samples of the segment [t0, t1] of cell c, from parametric
   coordinates p0 to p1 (the guesses). */
static void segment(walker *w, const wcell *c, double t0, double t1, const double p0[3], const double p1[3],
                    const int fexp) {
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

/* The pre-integrated segment of length wt (opacity units) from the front
   end to be, composited: in one part inline when no transfer point lies
   between its ends and it is shallow (pvPreintSegmentEnds' numbers, bit for
   bit), else by pvPreintSegmentEnds. */
PV_INLINE void addSegment(walker *w, const pvPreintEnd *be, double wt) {
  double rgb[3] = {0, 0, 0}, a, d;
  if (!(wt > 0)) return;
  const pvPreintEnd *fe = &w->front;
  const double dp = 0.5 * (fe->sig + be->sig) * wt;
  if (fe->c == be->c && w->depth < PV_PREINT_DEPTH_END && dp <= PV_PREINT_PIECE_DEPTH) {
    if (!(dp > 0)) return;
    const int dc = fe->rgb[0] != be->rgb[0] || fe->rgb[1] != be->rgb[1] || fe->rgb[2] != be->rgb[2];
    double T = 1;
    d = 0;
    pvPreintPart(fe->rgb, be->rgb, fe->sig, be->sig, wt, dc, rgb, &T, &d);
    a = 1 - T;
  } else
    pvPreintSegmentEnds(w->pi, fe, be, wt, PV_PREINT_DEPTH_END - w->depth, rgb, &a, &d);
  if (!(d > 0)) return;
  const double T = w->T;
  w->ray->rgb[0] += T * rgb[0];
  w->ray->rgb[1] += T * rgb[1];
  w->ray->rgb[2] += T * rgb[2];
  w->T = T - T * a;
  w->depth += d;
}

/* A crossing entering the grid through face fe of c at t, (u,v) on it. */
PV_INLINE void onEntry(walker *w, const wcell *c, int fe, double t, double u, double v, pvCrossing *rec, long cap,
                       long *nr, const int samp, const int fexp) {
  w->ray->walls++;
  float val = 0;
  if (samp == PV_SAMPLE_FACE) {
    const float *P[4];
    float f4[4];
    faceCorners(w, c, fe, P, f4);
    double x = blend4(f4, u, v);
    val = (float)x;
    if (w->equal && !c->blank) add(w, x, 1.0, fexp);
  } else if (samp == PV_SAMPLE_PREINT) {
    const float *P[4];
    float f4[4];
    faceCorners(w, c, fe, P, f4);
    double x = blend4(f4, u, v);
    pvPreintEndSet(w->pi, x, &w->front);
    val = (float)x;
  } else {
    faceParam(fe, u, v, w->pe);
  }
  if (rec && *nr < cap) {
    pvCrossing *r = &rec[(*nr)++];
    r->t = t; r->cell = (uint32_t)c->cell; r->face = (uint8_t)fe; r->block = (uint16_t)w->blk; r->value = val;
  }
}

/* A crossing leaving c through face bf at t (the previous crossing at
   tPrev), (u,v) on it. */
PV_INLINE void onExit(walker *w, const wcell *c, int bf, double tPrev, double t, double u, double v, pvCrossing *rec,
                      long cap, long *nr, const int samp, const int fexp) {
  w->ray->walls++;
  float val;
  if (samp == PV_SAMPLE_FACE) {
    const float *P[4];
    float f4[4];
    faceCorners(w, c, bf, P, f4);
    double x = blend4(f4, u, v);
    val = (float)x;
    if (!c->blank) add(w, x, w->equal ? 1.0 : (t - tPrev) * w->invUnit, fexp);
  } else if (samp == PV_SAMPLE_PREINT) {
    const float *P[4];
    float f4[4];
    faceCorners(w, c, bf, P, f4);
    double x = blend4(f4, u, v);
    pvPreintEnd be;
    val = (float)x;
    pvPreintEndSet(w->pi, x, &be);
    if (!c->blank) addSegment(w, &be, w->equal ? 1.0 : (t - tPrev) * w->invUnit);
    w->front = be; /* the neighbour's entry: the same point of the same face */
  } else {
    double px[3];
    faceParam(bf, u, v, px);
    if (!c->blank) segment(w, c, tPrev, t, w->pe, px, fexp);
    val = w->lastValue;
    faceParam(bf ^ 1, u, v, w->pe); /* the neighbour's entry */
  }
  if (rec && *nr < cap) {
    pvCrossing *r = &rec[(*nr)++];
    r->t = t; r->cell = (uint32_t)c->cell; r->face = (uint8_t)bf; r->block = (uint16_t)w->blk; r->value = val;
  }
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

/* Patch entry for the item buffer's fragment (cell c, boundary face fe,
   plane parameter tGuess): the inward root of that face's patch nearest
   tGuess, or, if that patch has none (the pixel's centre lies in the
   face's projected triangles but the ray misses the curved patch: its
   silhouette is not the quad's), of one of the eight boundary faces around
   it on the same side of the grid.  *c is moved to the cell entered.
   Returns 0 if none of them is hit going in: not an entry of the exact
   geometry.  With after = 1 (c, fe the cell and boundary face the ray has
   just left through at tGuess): the nearest inward root beyond tGuess of
   those nine faces, a re-entry through a folded (twisted) boundary that
   the item buffer, drawing each face once, does not list. */
PV_INLINE int patchEntry(walker *w, wcell *c, int fe, double tGuess, int after, double *t, double *u, double *v) {
  const pvGrid *g = w->g;
  const int ax = fe >> 1;
  const int n[3] = {g->ni - 1, g->nj - 1, g->nk - 1};
  int bi = -1, bj = 0, bk = 0;
  double bd = HUGE_VAL;
  for (int r = 0; r < 9; r++) {
    /* r = 0: the face itself; then its neighbours in the two directions
       across the boundary side */
    int d1 = r == 0 ? 0 : (r - 1) % 3 - 1, d2 = r == 0 ? 0 : (r - 1) / 3 - 1;
    if (r > 0 && d1 == 0 && d2 == 0) continue;
    if (r > 0 && bi >= 0 && !after) break; /* the face itself is hit */
    int at[3] = {c->i, c->j, c->k};
    at[ax == 0 ? 1 : 0] += d1;
    at[ax == 2 ? 1 : 2] += d2;
    if (at[0] < 0 || at[1] < 0 || at[2] < 0 || at[0] >= n[0] || at[1] >= n[1] || at[2] >= n[2]) continue;
    wcell cc;
    const float *P[4];
    float f4[4];
    pvPatchHit h[2];
    cellAt(w, &cc, at[0], at[1], at[2]);
    faceCorners(w, &cc, fe, P, f4);
    int nh = pvPatchIntersect(&w->rf, P[0], P[1], P[2], P[3], h);
    for (int q = 0; q < nh; q++) {
      if (!(pvFaceSideOut[fe] * w->hand * h[q].nd < 0)) continue;
      double d = fabs(h[q].t - tGuess);
      if (after && !(h[q].t > tGuess + PV_PATCH_T_TOL * fabs(tGuess))) continue;
      if (d < bd) { bd = d; bi = at[0]; bj = at[1]; bk = at[2]; *t = h[q].t; *u = h[q].u; *v = h[q].v; }
    }
    if (after && r == 0) continue; /* look at all nine */
  }
  if (bi < 0) return 0;
  if (bi != c->i || bj != c->j || bk != c->k) cellAt(w, c, bi, bj, bk);
  return 1;
}

/* The watertight exit from cell c entered through face fe at tPrev: of
   the faces' triangles that hold the ray (watertight.h) and that it
   crosses going out (so: each face's outward sign), the nearest at or
   beyond tPrev; if rounding put every one behind, the latest, clamped to
   tPrev.  The entry face's other triangle (a face folded across the ray)
   is an exit like the others where the ray crosses it beyond the entry by
   more than the two crossings' slack (pvWtSlack), and nearer than that
   only when no other face lets the ray out; a triangle the ray lies
   edge-on to within rounding (pvWtEdgeOn: which side of it the ray is on
   is rounding) last of all, where the ray is.
   Each t is the face model's, settled into the crossed triangle's extent
   along the ray (pvWtSettle).  Returns the face (or -1: no way out, a
   lost ray) and its t. */
/* The side of the ray from cell corner p to corner q, memoised per cell
   (sd: 2 = not yet known). */
PV_INLINE int wtSideMemo(walker *w, int p, int q) {
  int s = w->sd[p][q];
  if (s != 2) return s;
  s = pvWtSide(w->cxy[p], w->cxy[q]);
  w->sd[p][q] = (int8_t)s;
  w->sd[q][p] = (int8_t)-s;
  return s;
}

/* The candidates of face f: for each of its triangles that holds the ray
   going out, its settled t, sorted into the three classes of wtExit. */
typedef struct {
  double best, behind, ef, bestSlack;
  int bf, bb, ill, illE, efF;
  const pvPlane *bPl;
  int bTri;
  const float *bV[3];
  double bLo, bHi;
} wtCand;

PV_INLINE void wtFace(walker *w, const wcell *c, const double so[6], int f, int fe, double tPrev, const size_t idx[6],
                      wtCand *k) {
  const float *xyz = w->g->xyz;
  const uint8_t *fc = pvFaceCorner[f];
  const int sac = wtSideMemo(w, fc[0], fc[2]);
  if (!sac) return;
  int m = 0, sig[2];
  {
    const int sab = wtSideMemo(w, fc[0], fc[1]);
    if (sab == -sac && wtSideMemo(w, fc[1], fc[2]) == sab) { m |= 1; sig[0] = sab; }
    if (wtSideMemo(w, fc[2], fc[3]) == sac && wtSideMemo(w, fc[3], fc[0]) == sac) { m |= 2; sig[1] = sac; }
  }
  for (int t = 0; t < 2; t++) {
    if (!(m >> t & 1) || !(so[f] * pvWtDirSign(&w->wr, sig[t]) > 0)) continue;
    const int q0 = fc[0], q1 = fc[1 + t], q2 = fc[2 + t];
    const double za = w->cz[q0], zb = w->cz[q1], zc = w->cz[q2];
    const double lo = za < zb ? (za < zc ? za : zc) : (zb < zc ? zb : zc);
    const double hi = za > zb ? (za > zc ? za : zc) : (zb > zc ? zb : zc);
    const int tri = w->model->tri[f >> 1][idx[f]];
    const pvPlane *pl = w->cp.p[f];
    const float *a = xyz + 3 * (c->p0 + w->corner[fc[0]]), *b = xyz + 3 * (c->p0 + w->corner[fc[1]]);
    const float *cc = xyz + 3 * (c->p0 + w->corner[fc[2]]), *d = xyz + 3 * (c->p0 + w->corner[fc[3]]);
    double th = pvWtSettle(pvWtFaceT(tri, pl, w->E, w->D, a, b, cc, d, t), lo, hi, tPrev);
    if (pvWtEdgeOn(w->cxy[q0], w->cxy[q1], w->cxy[q2])) {
      /* the entry face's after every other face's */
      if (f == fe) { if (k->illE < 0) k->illE = f; }
      else if (k->ill < 0) k->ill = f;
      continue;
    }
    const float *v1 = t ? cc : b, *v2 = t ? d : cc;
    if (f == fe) {
      /* the entry face's other triangle (the face folded across the ray):
         beyond the entry by more than the two crossings' slack, an exit
         like any other (the ray crosses the fold there); nearer, where
         the ray entered, a last resort */
      if (w->inSlack < 0)
        w->inSlack = w->inHas ? pvWtSlack(w->inTri, &w->inPl, w->D, w->inV[0], w->inV[1], w->inV[2], w->inLo, w->inHi) : 0;
      if (!(th > tPrev + pvWtSlack(tri, pl, w->D, a, v1, v2, lo, hi) + w->inSlack)) {
        if (th > k->ef) { k->ef = th; k->efF = f; }
        continue;
      }
    } else if (th < tPrev) {
      /* behind the entry: by less than the two crossings' slack, it is at
         the entry (a vertex or edge both pass through) */
      if (w->inSlack < 0)
        w->inSlack = w->inHas ? pvWtSlack(w->inTri, &w->inPl, w->D, w->inV[0], w->inV[1], w->inV[2], w->inLo, w->inHi) : 0;
      const double slack = pvWtSlack(tri, pl, w->D, a, v1, v2, lo, hi);
      if (!(th >= tPrev - (slack + w->inSlack))) {
        if (th > k->behind) { k->behind = th; k->bb = f; }
        continue;
      }
      th = tPrev;
    }
    if (th < k->best) {
      k->best = th; k->bf = f;
      k->bPl = pl; k->bTri = tri; k->bV[0] = a; k->bV[1] = v1; k->bV[2] = v2; k->bLo = lo; k->bHi = hi;
    }
  }
}

/* Project the corners of c in `need` (a bit per corner) not yet known. */
PV_INLINE void wtCorners(walker *w, const wcell *c, int need) {
  const float *xyz = w->g->xyz;
  int miss = need & ~w->cvalid;
  while (miss) {
    const int q = __builtin_ctz((unsigned)miss);
    miss &= miss - 1;
    pvWtProject(&w->wr, xyz + 3 * (c->p0 + w->corner[q]), w->cxy[q], &w->cz[q]);
  }
  w->cvalid |= need;
}

static const uint8_t wtFaceMask[6] = {0x55, 0xaa, 0x33, 0xcc, 0x0f, 0xf0};

PV_INLINE int wtExit(walker *w, const wcell *c, const double so[6], int fe, double tPrev, double *tOut) {
  size_t idx[6];
  wtCand k;
  k.best = HUGE_VAL; k.behind = -HUGE_VAL; k.ef = -HUGE_VAL;
  k.bf = k.bb = k.ill = k.illE = k.efF = -1;
  k.bPl = NULL; k.bTri = 0; k.bLo = k.bHi = 0;
  k.bV[0] = k.bV[1] = k.bV[2] = NULL;
  /* the corners in ray space known so far: those of the entry face,
     carried over from the cell left when the walk stepped across it */
  if (w->wtShift >= 0) {
    const int bit = 1 << (w->wtShift >> 1), up = w->wtShift & 1;
    int valid = 0;
    for (int q = 0; q < 8; q++) {
      if (!(q & bit) == !up) continue; /* q is on the far side */
      const int o = q ^ bit;
      if (!(w->cvalid >> o & 1)) continue;
      w->cxy[q][0] = w->cxy[o][0]; w->cxy[q][1] = w->cxy[o][1]; w->cz[q] = w->cz[o];
      valid |= 1 << q;
    }
    w->cvalid = valid;
  } else {
    w->cvalid = 0;
  }
  memset(w->sd, 2, sizeof w->sd);
  cellFaceIdx((size_t)w->planes->ni, (size_t)w->planes->nj, c->i, c->j, c->k, idx);
  pvCellPlanesAt(w->planes, c->i, c->j, c->k, &w->cp);
  /* where every face is its face plane, the paper's rule (the nearest
     plane the ray goes out through) names the likely exit: if that face's
     exact test agrees, the ray leaves there (a cell of planar faces is
     left through one face only, unless it is not convex, when the full
     search below decides) */
  int planar = 1;
  for (int f = 0; f < 6 && planar; f++) planar = !w->model->tri[f >> 1][idx[f]];
  if (planar) {
    double bt = HUGE_VAL;
    int g = -1;
    for (int f = 0; f < 6; f++) {
      if (f == fe) continue;
      const pvPlane *P = w->cp.p[f];
      const double nd = (double)P->n[0] * w->D[0] + (double)P->n[1] * w->D[1] + (double)P->n[2] * w->D[2];
      const double t = (P->d - ((double)P->n[0] * w->E[0] + (double)P->n[1] * w->E[1] + (double)P->n[2] * w->E[2])) / nd;
      if (so[f] * nd > 0 && t < bt) { bt = t; g = f; }
    }
    if (g >= 0) {
      wtCorners(w, c, wtFaceMask[g]);
      wtFace(w, c, so, g, fe, tPrev, idx, &k);
      if (k.bf == g) goto found;
    }
  }
  wtCorners(w, c, 0xff);
  for (int f = 0; f < 6; f++)
    if (f != k.bf) wtFace(w, c, so, f, fe, tPrev, idx, &k);
found:;
  int bf = k.bf;
  double best = k.best;
  if (bf < 0 && k.bb >= 0) { bf = k.bb; best = tPrev; }
  if (bf < 0 && k.ef > -HUGE_VAL) { bf = fe; best = k.ef > tPrev ? k.ef : tPrev; }
  if (k.ill < 0) k.ill = k.illE;
  if (bf < 0 && k.ill >= 0) { bf = k.ill; best = tPrev; }
  /* the exit's slack, for the next cell, if it needs it */
  w->inHas = k.bf >= 0 && k.bPl;
  if (w->inHas) {
    w->inPl = *k.bPl;
    w->inTri = k.bTri; w->inV[0] = k.bV[0]; w->inV[1] = k.bV[1]; w->inV[2] = k.bV[2];
    w->inLo = k.bLo; w->inHi = k.bHi;
  }
  w->inSlack = -1;
  *tOut = best;
  return bf;
}

/* Walk block b of the scene's blocks from now on. */
PV_INLINE void walkerBlock(walker *w, int b) {
  const pvMbBlock *B = &w->mb->blk[b];
  w->blk = b;
  w->g = B->grid;
  w->fv = B->field->v;
  w->blank = B->cellBlank;
  w->planes = B->planes;
  w->planesD = B->planesD;
  w->model = B->model;
  w->sj = (size_t)B->grid->ni;
  w->sk = (size_t)B->grid->ni * B->grid->nj;
  for (int q = 0; q < 8; q++) w->corner[q] = (size_t)(q & 1) + (q >> 1 & 1) * w->sj + (q >> 2) * w->sk;
}

/* The walk of one ray from item buffer ib's pixel p, specialised by isect
   (PLANE, PLANE_DOUBLE, PATCH) and samp. */
PV_INLINE void walkT(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *rec, long cap, long *nrec,
                     const int isect, const int samp) {
  const pvScene *sc = w->sc;
  const pvGrid *g = w->g;
  const int fexp = isect == PV_ISECT_PLANE || isect == PV_ISECT_WATERTIGHT;
  int ci = g->ni - 1, cj = g->nj - 1, ck = g->nk - 1;
  pvRay *ray = w->ray;
  uint32_t q = ib->start[p];
  const uint32_t qe = ib->start[p + 1];
  const double *E = w->E, *D = w->D;
  double tDone = -HUGE_VAL;
  long nr = 0, steps = 0;
  if (q == qe) goto done;
  ray->covered = 1;
  for (; q < qe; q++) {
    const pvFrag *fr = &ib->frag[q];
    wcell c;
    int i, j, k, fe = fr->face;
    if (w->mb) {
      walkerBlock(w, fr->block);
      g = w->g; ci = g->ni - 1; cj = g->nj - 1; ck = g->nk - 1;
    }
    double tPrev = fr->t, u = 0.5, v = 0.5;
    w->inHas = 0;
    w->inSlack = 0;
    w->wtShift = -1;
    w->cvalid = 0;
    /* the outward sign of each face (walk.c): the entry cell's handedness */
    const double hd = fr->hand < 0 ? -1.0 : 1.0;
    double so[6] = {-hd, hd, hd, -hd, -hd, hd};
    w->hand = fr->hand < 0 ? -1 : 1;
    pvGridCellIJK(g, fr->cell, &i, &j, &k);
    cellAt(w, &c, i, j, k);
    /* where this mode enters */
    if (isect == PV_ISECT_PLANE) {
      if (tPrev < tDone - PV_REENTRY_TOL * fabs(tDone)) continue;
      pvCellPlanes pl;
      pvCellPlanesAt(w->planes, i, j, k, &pl);
      uvAt(w, &c, fe, dominantAxis(pl.p[fe]->n), tPrev, &u, &v);
    } else if (isect == PV_ISECT_WATERTIGHT) {
      /* the item buffer's t is this model's (pvItemBufferBuild) */
      if (tPrev < tDone - PV_REENTRY_TOL * fabs(tDone)) continue;
      pvCellPlanes pl;
      pvCellPlanesAt(w->planes, i, j, k, &pl);
      uvAt(w, &c, fe, dominantAxis(pl.p[fe]->n), tPrev, &u, &v);
    } else if (isect == PV_ISECT_PLANE_DOUBLE) {
      const pvPlaneD *pd[6];
      cellPlanesD(w->planesD, i, j, k, pd);
      const pvPlaneD *P = pd[fe];
      double t = (P->d - (P->n[0] * E[0] + P->n[1] * E[1] + P->n[2] * E[2])) / (P->n[0] * D[0] + P->n[1] * D[1] + P->n[2] * D[2]);
      if (isfinite(t)) tPrev = t;
      if (tPrev < tDone - PV_REENTRY_TOL * fabs(tDone)) continue;
      uvAt(w, &c, fe, domAxisD(P->n), tPrev, &u, &v);
    } else {
      double t;
      if (!patchEntry(w, &c, fe, fr->t, 0, &t, &u, &v)) continue;
      tPrev = t;
      if (tPrev < tDone - PV_REENTRY_TOL * fabs(tDone)) continue;
    }
  enter:
    ray->entries++;
    onEntry(w, &c, fe, tPrev, u, v, rec, cap, &nr, samp, fexp);

    for (;;) {
      if (++steps > sc->stepBound) { ray->stuck = 1; ray->lost = 1; goto done; }
      double best = HUGE_VAL, bu = 0.5, bv = 0.5;
      int bf = -1;
      if (isect == PV_ISECT_PLANE) {
        pvCellPlanes pl;
        pvCellPlanesAt(w->planes, c.i, c.j, c.k, &pl);
        for (int f = 0; f < 6; f++) {
          const pvPlane *P = pl.p[f];
          double nd = (double)P->n[0] * D[0] + (double)P->n[1] * D[1] + (double)P->n[2] * D[2];
          double no = (double)P->n[0] * E[0] + (double)P->n[1] * E[1] + (double)P->n[2] * E[2];
          double t = (P->d - no) / nd;
          if (f != fe && so[f] * nd > 0 && t < best) { best = t; bf = f; }
        }
        if (bf >= 0 && best < tPrev) best = tPrev;
        ray->tests += 5;
        if (bf >= 0) uvAt(w, &c, bf, dominantAxis(pl.p[bf]->n), best, &bu, &bv);
      } else if (isect == PV_ISECT_WATERTIGHT) {
        bf = wtExit(w, &c, so, fe, tPrev, &best);
        ray->tests += 6;
        /* the exit's plane from wtExit's (the cell's) */
        if (bf >= 0) uvAt(w, &c, bf, dominantAxis(w->cp.p[bf]->n), best, &bu, &bv);
      } else if (isect == PV_ISECT_PLANE_DOUBLE) {
        const pvPlaneD *pd[6];
        cellPlanesD(w->planesD, c.i, c.j, c.k, pd);
        for (int f = 0; f < 6; f++) {
          const pvPlaneD *P = pd[f];
          double nd = P->n[0] * D[0] + P->n[1] * D[1] + P->n[2] * D[2];
          double no = P->n[0] * E[0] + P->n[1] * E[1] + P->n[2] * E[2];
          double t = (P->d - no) / nd;
          if (f != fe && so[f] * nd > 0 && t < best) { best = t; bf = f; }
        }
        ray->tests += 5;
        if (bf >= 0 && best < tPrev) best = tPrev;
        if (bf >= 0) uvAt(w, &c, bf, domAxisD(pd[bf]->n), best, &bu, &bv);
      } else {
        const double tol = PV_PATCH_T_TOL * fabs(tPrev);
        for (int f = 0; f < 6; f++) {
          const float *P[4];
          float f4[4];
          pvPatchHit h[2];
          faceCorners(w, &c, f, P, f4);
          int n = pvPatchIntersect(&w->rf, P[0], P[1], P[2], P[3], h);
          for (int r = 0; r < n; r++)
            if (so[f] * h[r].nd > 0 && h[r].t > tPrev - tol && h[r].t < best) {
              best = h[r].t; bf = f; bu = h[r].u; bv = h[r].v;
            }
        }
        ray->tests += 6;
        if (bf >= 0 && best < tPrev) best = tPrev;
      }
      if (bf < 0) { ray->lost = 1; tDone = tPrev; break; }
      onExit(w, &c, bf, tPrev, best, bu, bv, rec, cap, &nr, samp, fexp);
      tPrev = best;
      /* step into the neighbour, or leave the grid */
      int ni = c.i, nj = c.j, nk = c.k;
      const int leave = pvFaceAcross(bf, ci, cj, ck, &ni, &nj, &nk);
      if (leave) {
        const pvLink *ln;
        if (w->mb && (ln = pvMultiBlockLink(&w->mb->blk[w->blk], c.i, c.j, c.k, bf))->block >= 0 &&
            !(w->mb->blk[ln->block].cellBlank && w->mb->blk[ln->block].cellBlank[ln->cell])) {
          /* a face shared with another block: the same face of its cell
             ln->cell, entered at the same t and point (one wall, counted
             by onExit) */
          walkerBlock(w, ln->block);
          g = w->g; ci = g->ni - 1; cj = g->nj - 1; ck = g->nk - 1;
          const double hn = isect == PV_ISECT_WATERTIGHT ? w->model->hand : ln->hand < 0 ? -1.0 : 1.0;
          so[0] = -hn; so[1] = hn; so[2] = hn; so[3] = -hn; so[4] = -hn; so[5] = hn;
          w->hand = hn < 0 ? -1 : 1;
          pvGridCellIJK(g, ln->cell, &ni, &nj, &nk);
          fe = ln->face;
          if (samp == PV_SAMPLE_TRILINEAR) faceParam(fe, bu, bv, w->pe);
          cellAt(w, &c, ni, nj, nk);
          w->wtShift = -1;
          continue;
        }
        tDone = tPrev;
        if (isect == PV_ISECT_PATCH && patchEntry(w, &c, bf, tDone, 1, &tPrev, &u, &v)) { fe = bf; goto enter; }
        break;
      }
      /* in a multi-block scene a blanked cell is outside the block (walk.c) */
      if (w->mb && w->blank && w->blank[PV_CIDX(g, ni, nj, nk)]) { tDone = tPrev; break; }
      fe = bf ^ 1;
      cellAt(w, &c, ni, nj, nk);
      w->wtShift = bf;
    }
  }
done:
  if (nrec) *nrec = nr;
}

/* The path of the external source (Embree), sampled as samp says. */
PV_INLINE void walkExtT(walker *w, pvCrossing *rec, long cap, long *nrec, const int samp) {
  const pvScene *sc = w->sc;
  const pvPathHit *h;
  long n = sc->path->trace(sc->path, w->E, w->D, &h), nr = 0;
  pvRay *ray = w->ray;
  wcell c;
  double tPrev = 0;
  int inside = 0;
  memset(&c, 0, sizeof c);
  if (n < 0) { ray->lost = 1; n = 0; }
  for (long q = 0; q < n; q++) {
    int i, j, k, f = h[q].face;
    double u, v;
    pvGridCellIJK(w->g, h[q].cell, &i, &j, &k);
    if (h[q].entry || !inside || h[q].cell != c.cell) {
      if (!h[q].entry && inside) ray->lost = 1; /* a path that jumps cells */
      cellAt(w, &c, i, j, k);
    }
    size_t vv[4];
    double nn[3];
    const float *xyz = w->g->xyz;
    pvFaceVertices(w->g, i, j, k, f, vv);
    pvFaceDiagNormal(xyz + 3 * vv[0], xyz + 3 * vv[1], xyz + 3 * vv[2], xyz + 3 * vv[3], nn);
    uvAt(w, &c, f, domAxisD(nn), h[q].t, &u, &v);
    if (h[q].entry) {
      ray->covered = 1;
      ray->entries++;
      onEntry(w, &c, f, h[q].t, u, v, rec, cap, &nr, samp, 0);
      inside = 1;
    } else {
      onExit(w, &c, f, tPrev, h[q].t, u, v, rec, cap, &nr, samp, 0);
      /* the next cell: across the face, if the next crossing agrees */
      inside = q + 1 < n && !h[q + 1].entry;
      if (inside) {
        int ni, nj, nk;
        pvGridCellIJK(w->g, h[q + 1].cell, &ni, &nj, &nk);
        cellAt(w, &c, ni, nj, nk);
        if (!(abs(ni - i) + abs(nj - j) + abs(nk - k) == 1)) w->pe[0] = w->pe[1] = w->pe[2] = 0.5;
      }
    }
    tPrev = h[q].t;
  }
  ray->tests += n;
  if (nrec) *nrec = nr;
}

static void wPF(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_PLANE, PV_SAMPLE_FACE); }
static void wPT(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_PLANE, PV_SAMPLE_TRILINEAR); }
static void wDF(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_PLANE_DOUBLE, PV_SAMPLE_FACE); }
static void wDT(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_PLANE_DOUBLE, PV_SAMPLE_TRILINEAR); }
static void wBF(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_PATCH, PV_SAMPLE_FACE); }
static void wBT(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_PATCH, PV_SAMPLE_TRILINEAR); }
static void wEF(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { (void)ib; (void)p; walkExtT(w, r, cap, n, PV_SAMPLE_FACE); }
static void wET(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { (void)ib; (void)p; walkExtT(w, r, cap, n, PV_SAMPLE_TRILINEAR); }
static void wPP(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_PLANE, PV_SAMPLE_PREINT); }
static void wDP(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_PLANE_DOUBLE, PV_SAMPLE_PREINT); }
static void wBP(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_PATCH, PV_SAMPLE_PREINT); }
static void wEP(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { (void)ib; (void)p; walkExtT(w, r, cap, n, PV_SAMPLE_PREINT); }

static void wWF(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_WATERTIGHT, PV_SAMPLE_FACE); }
static void wWT(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_WATERTIGHT, PV_SAMPLE_TRILINEAR); }
static void wWP(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) { walkT(w, ib, p, r, cap, n, PV_ISECT_WATERTIGHT, PV_SAMPLE_PREINT); }

typedef void (*walkFn)(walker *, const pvItemBuffer *, size_t, pvCrossing *, long, long *);
static const walkFn walks[PV_ISECT_COUNT][3] = {
  {wPF, wPT, wPP}, {wDF, wDT, wDP}, {wBF, wBT, wBP}, {wEF, wET, wEP}, {wWF, wWT, wWP}};

static void walkerInit(walker *w, const pvScene *sc, const double org[3], const double dir[3], pvRay *ray) {
  w->sc = sc;
  w->g = sc->grid;
  w->fv = sc->field->v;
  w->tf = sc->tf;
  w->blank = sc->cellBlank;
  w->planes = sc->planes;
  w->planesD = sc->planesD;
  w->model = sc->model;
  w->mb = sc->mb;
  w->blk = 0;
  w->ray = ray;
  for (int a = 0; a < 3; a++) { w->E[a] = org[a]; w->D[a] = dir[a]; }
  if (sc->intersect == PV_ISECT_PATCH) pvRayFrameSet(&w->rf, org, dir);
  if (sc->intersect == PV_ISECT_WATERTIGHT) {
    pvWtRaySet(&w->wr, org, dir);
    const size_t sj = (size_t)sc->grid->ni, sk = (size_t)sc->grid->ni * sc->grid->nj;
    for (int q = 0; q < 8; q++) w->corner[q] = pvCornerOffset(q, sj, sk);
  }
  w->T = 1;
  w->invUnit = 1.0 / sc->unit;
  w->step = sc->step > 0 ? sc->step : PV_STEP_UNIT_FRACTION * sc->unit;
  w->equal = sc->weighting == PV_WEIGHT_EQUAL;
  w->hand = 1;
  w->sj = (size_t)sc->grid->ni;
  w->sk = (size_t)sc->grid->ni * sc->grid->nj;
  w->pe[0] = w->pe[1] = w->pe[2] = 0.5;
  w->lastValue = 0;
  w->pi = sc->preint;
  memset(&w->front, 0, sizeof w->front);
  w->depth = 0;
}

void pvWalkModesRay(const pvScene *sc, const pvItemBuffer *ib, size_t p, const double org[3], const double dir[3],
                    pvRay *ray, pvCrossing *rec, long cap, long *nrec) {
  walker w;
  memset(ray, 0, sizeof *ray);
  if (nrec) *nrec = 0;
  walkerInit(&w, sc, org, dir, ray);
  walks[(unsigned)sc->intersect < PV_ISECT_COUNT ? sc->intersect : 0][(unsigned)sc->sampling < 3 ? sc->sampling : 0](
      &w, ib, p, rec, cap, nrec);
  ray->alpha = 1 - w.T;
}

void pvWalkModesPixel(const pvScene *sc, int x, int y, pvRay *ray) {
  const int n = sc->rays > 1 ? pvRaysSide(sc->rays) : 1;
  const size_t p = (size_t)y * sc->cam->width + x;
  memset(ray, 0, sizeof *ray);
  for (int s = 0; s < n * n; s++) {
    double px, py, dir[3];
    pvRay r;
    pvSamplePoint(x, y, s, n, &px, &py);
    pvCameraRay(sc->cam, px, py, dir);
    pvWalkModesRay(sc, n == 1 ? sc->ib : sc->ibs[s], p, sc->cam->eye, dir, &r, NULL, 0, NULL);
    for (int a = 0; a < 3; a++) ray->rgb[a] += r.rgb[a];
    ray->alpha += r.alpha;
    ray->walls += r.walls;
    ray->tests += r.tests;
    ray->entries += r.entries;
    ray->covered |= r.covered;
    ray->lost |= r.lost;
    ray->stuck |= r.stuck;
  }
  if (n > 1) {
    const double inv = 1.0 / (n * n);
    for (int a = 0; a < 3; a++) ray->rgb[a] *= inv;
    ray->alpha *= inv;
  }
}

void pvWalkPixelRecord(const pvScene *sc, int x, int y, pvRay *ray, pvCrossing *rec, long cap, long *nrec) {
  if (pvSceneFaithful(sc)) { pvWalkPixel(sc, x, y, ray, rec, cap, nrec); return; }
  double dir[3];
  pvCameraRay(sc->cam, x + 0.5, y + 0.5, dir);
  pvWalkModesRay(sc, sc->ib, (size_t)y * sc->cam->width + x, sc->cam->eye, dir, ray, rec, cap, nrec);
}
