/*
** walkmodes.c -- the accuracy modes of the walk: walk.c's grid-coherence
** walk with any face intersection (plane, plane-double, patch, Embree's
** path, watertight), sampling (face, trilinear, pre-integrated) and rays per
** pixel, chosen once per ray (walkT specialised by constant arguments); the
** patch walk's steps are in walkpatch.c, the path walk in walkpath.c.
** The modes, their weighting, compositing and exits: docs/DESIGN.md,
** "renderer/walk/walkmodes.c".
*/
#include "walkmodes.h"
#include "pvgeom.h"

int pvContextFaithful(const pvContext *sc) {
  return sc->mode.intersect == PV_ISECT_PLANE && sc->mode.sampling == PV_SAMPLE_FACE && sc->mode.rays <= 1;
}

static const char *const isectNames[PV_ISECT_COUNT] = {"plane", "plane-double", "patch", "embree",
                                                       "watertight"};
static const char *const sampNames[] = {"face", "trilinear", "preintegrated"};

const char *pvIntersectName(pvIntersect m) { return (unsigned)m < PV_ISECT_COUNT ? isectNames[m] : "?"; }
const char *pvSamplingName(pvSampling m) { return (unsigned)m < 3 ? sampNames[m] : "?"; }
int pvIntersectParse(const char *s) {
  for (int q = 0; q < PV_ISECT_COUNT; q++)
    if (!strcmp(s, isectNames[q])) return q;
  return -1;
}
int pvSamplingParse(const char *s) {
  for (int q = 0; q < 3; q++)
    if (!strcmp(s, sampNames[q])) return q;
  return -1;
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

/* Walk grid g from now on: its field values fv, cell blanks, face planes
   (float, double), face model and point strides, and with corners a
   cell's corner offsets (the watertight walk's). */
PV_INLINE void walkerGrid(walker *w, const pvGrid *g, const float *fv, const uint8_t *blank,
                          const pvFacePlanes *planes, const pvFacePlanesD *planesD, const pvFaceModel *model,
                          int corners) {
  w->g = g;
  w->fv = fv;
  w->blank = blank;
  w->planes = planes;
  w->planesD = planesD;
  w->model = model;
  w->sj = (size_t)g->ni;
  w->sk = (size_t)g->ni * g->nj;
  w->wtCells[0] = g->ni - 1;
  w->wtCells[1] = g->nj - 1;
  w->wtCells[2] = g->nk - 1;
  w->wtKOff = 0;
  if (corners)
    for (int q = 0; q < 8; q++) w->corner[q] = pvCornerOffset(q, w->sj, w->sk);
}

/* A trilinear segment of one cell, for walks that keep the ray their own
   way (the SIMD engine, pvprivate.h), composited with float exp (fexp) or
   libm's expm1 in double (the plane-double and patch walks'). */
PV_INLINE void cellSegment(const pvContext *sc, int blk, const double E[3], const double D[3], int i, int j,
                           int k, double t0, double t1, const double p0[3], const double p1[3], double rgb[3],
                           double *T, float *lastValue, const int fexp) {
  walker w;
  wcell c;
  pvWalkResult ray;
  if (blk >= 0) {
    const pvMbBlock *B = &sc->data->mb->blk[blk];
    walkerGrid(&w, B->grid, B->field->v, B->cellBlank, B->planes, B->planesD, B->model, 0);
  } else
    walkerGrid(&w, sc->data->grid, sc->data->field->v, sc->data->cellBlank, sc->data->planes,
               sc->data->planesD, sc->data->model, 0);
  w.tf = sc->tf;
  w.ray = &ray;
  ray.rgb[0] = rgb[0];
  ray.rgb[1] = rgb[1];
  ray.rgb[2] = rgb[2];
  for (int a = 0; a < 3; a++) {
    w.E[a] = E[a];
    w.D[a] = D[a];
  }
  w.T = *T;
  w.invUnit = 1.0 / sc->mode.unit;
  w.step = sc->mode.step > 0 ? sc->mode.step : PV_STEP_UNIT_FRACTION * sc->mode.unit;
  w.equal = sc->mode.weighting == PV_WEIGHT_EQUAL;
  w.lastValue = *lastValue;
  cellAt(&w, &c, i, j, k);
  segment(&w, &c, t0, t1, p0, p1, fexp);
  rgb[0] = ray.rgb[0];
  rgb[1] = ray.rgb[1];
  rgb[2] = ray.rgb[2];
  *T = w.T;
  *lastValue = w.lastValue;
}
void pvWalkCellSegment(const pvContext *sc, int blk, const double E[3], const double D[3], int i, int j,
                       int k, double t0, double t1, const double p0[3], const double p1[3], double rgb[3],
                       double *T, float *lastValue) {
  cellSegment(sc, blk, E, D, i, j, k, t0, t1, p0, p1, rgb, T, lastValue, 1);
}
void pvWalkCellSegmentD(const pvContext *sc, int blk, const double E[3], const double D[3], int i, int j,
                        int k, double t0, double t1, const double p0[3], const double p1[3], double rgb[3],
                        double *T, float *lastValue) {
  cellSegment(sc, blk, E, D, i, j, k, t0, t1, p0, p1, rgb, T, lastValue, 0);
}

void pvWalkAddD(const pvTransfer *tf, double rgb[3], double *T, double v, double wt) {
  pvWalkResult r;
  r.rgb[0] = rgb[0];
  r.rgb[1] = rgb[1];
  r.rgb[2] = rgb[2];
  compositeD(tf, &r, T, v, wt);
  rgb[0] = r.rgb[0];
  rgb[1] = r.rgb[1];
  rgb[2] = r.rgb[2];
}

/* A candidate exit's triangle: its face's plane, which of the face's
   triangles, its corners, the extent of its corners' t. */
typedef struct {
  const pvPlane *pl;
  int tri;
  const float *v[3];
  double lo, hi;
} wtTri;

/* The candidates of face f: for each of its triangles that holds the ray
   going out, its settled t, sorted into the three classes of wtExit. */
typedef struct {
  double best, behind, ef, bestSlack;
  double floor; /* only exits beyond it are candidates for best (-inf: all) */
  /* the first crossing after the entry's at the vertex on the ray the
     walk is at (wtKey's order; sF < 0: none): before any other exit */
  int sF;
  double sT, sKey[2];
  wtTri s;
  int bf, bb, ill, illE, efF;
  int efFar; /* ef is behind the entry by more than the two crossings' slack */
  wtTri b;   /* best's triangle */
} wtCand;

/* 1 if the walk has left cell c through face f at this t already. */
PV_INLINE int wtTaken(const walker *w, const wcell *c, int f) {
  const pvWtStill *st = w->still;
  const uint64_t key = (uint64_t)c->p0 * 8 + (uint64_t)f;
  for (int q = 0; q < st->n; q++)
    if (st->key[q] == key) return 1;
  return 0;
}

/* Project the corners of c in `need` (a bit per corner) not yet known. */
PV_INLINE void wtCorners(walker *w, const wcell *c, int need) {
  const float *xyz = w->g->xyz;
  int miss = need & ~w->cvalid;
  while (miss) {
    const int q = __builtin_ctz((unsigned)miss);
    miss &= miss - 1;
    pvWtProject(&w->wr, xyz + 3 * (c->p0 + w->corner[q]), w->cxy[q], &w->cz[q]);
    if (w->cxy[q][0] == 0 && w->cxy[q][1] == 0) w->onRay |= 1 << q;
  }
  w->cvalid |= need;
}

static const uint8_t wtFaceMask[6] = {0x55, 0xaa, 0x33, 0xcc, 0x0f, 0xf0};

/* The order of the crossings at a vertex V on the ray (ray space (0, 0)
   exactly, pvWtCoord's snap): they all have V's t, and the moved ray of
   pvWtSide's rule, (eps, eps^2) off the ray, crosses triangle V A B at t
   = z_V + c1 eps + c2 eps^2 (A, B at a, b, their z beyond V's dza, dzb;
   the same for either order of A and B).  key = (c1, c2), compared in
   that order: which of two triangles through V the moved ray crosses
   first, where their t cannot tell. */
PV_INLINE void wtKey(const walker *w, int v, int qa, int qb, double key[2]) {
  const float *a = w->cxy[qa], *b = w->cxy[qb];
  const double dza = w->cz[qa] - w->cz[v], dzb = w->cz[qb] - w->cz[v];
  const double det = (double)a[0] * b[1] - (double)a[1] * b[0];
  key[0] = ((double)b[1] * dza - (double)a[1] * dzb) / det;
  key[1] = ((double)a[0] * dzb - (double)b[0] * dza) / det;
}
PV_INLINE int wtKeyLess(const double x[2], const double y[2]) {
  return x[0] < y[0] || (x[0] == y[0] && x[1] < y[1]);
}

/* The corner of triangle q[0] q[1] q[2] that is the vertex on the ray the
   walk is at (at tPrev), or -1. */
PV_INLINE int wtVertexAt(const walker *w, const int q[3], double tPrev) {
  for (int r = 0; r < 3; r++)
    if (w->cxy[q[r]][0] == 0 && w->cxy[q[r]][1] == 0 && fabs(w->cz[q[r]] - tPrev) <= 0x1p-24 * fabs(tPrev))
      return r;
  return -1;
}

/* The key of the crossing the walk entered cell c by, at a vertex on the
   ray: the triangle of entry face fe through that vertex that holds the
   ray going in (w->inKey; returns 1), or none (0).  Once per cell. */
PV_INLINE int wtEntryKey(walker *w, const wcell *c, const double so[6], int fe, double tPrev) {
  if (w->inKeyState != 2) return w->inKeyState;
  w->inKeyState = 0;
  wtCorners(w, c, wtFaceMask[fe]);
  const uint8_t *fc = pvFaceCorner[fe];
  const int sac = pvWtSide(w->cxy[fc[0]], w->cxy[fc[2]]);
  if (!sac) return 0;
  const int sab = pvWtSide(w->cxy[fc[0]], w->cxy[fc[1]]), sbc = pvWtSide(w->cxy[fc[1]], w->cxy[fc[2]]);
  const int scd = pvWtSide(w->cxy[fc[2]], w->cxy[fc[3]]), sda = pvWtSide(w->cxy[fc[3]], w->cxy[fc[0]]);
  const int hold[2] = {sab == -sac && sbc == sab, scd == sac && sda == sac}, sig[2] = {sab, sac};
  int n = 0;
  for (int t = 0; t < 2; t++) {
    if (!hold[t] || !(so[fe] * pvWtDirSign(&w->wr, sig[t]) < 0)) continue;
    const int q[3] = {fc[0], fc[1 + t], fc[2 + t]}, r = wtVertexAt(w, q, tPrev);
    if (r < 0) continue;
    wtKey(w, q[r], q[(r + 1) % 3], q[(r + 2) % 3], w->inKey);
    n++;
  }
  w->inKeyState = n == 1;
  return w->inKeyState;
}

PV_INLINE void wtFace(walker *w, const wcell *c, const double so[6], int f, int fe, double tPrev,
                      const size_t idx[6], wtCand *k) {
  const float *xyz = w->g->xyz;
  const uint8_t *fc = pvFaceCorner[f];
  const int sac = wtSideMemo(w, fc[0], fc[2]);
  if (!sac) return;
  int m = 0, sig[2];
  {
    const int sab = wtSideMemo(w, fc[0], fc[1]);
    if (sab == -sac && wtSideMemo(w, fc[1], fc[2]) == sab) {
      m |= 1;
      sig[0] = sab;
    }
    if (wtSideMemo(w, fc[2], fc[3]) == sac && wtSideMemo(w, fc[3], fc[0]) == sac) {
      m |= 2;
      sig[1] = sac;
    }
  }
  for (int t = 0; t < 2; t++) {
    if (!(m >> t & 1) || !(so[f] * pvWtDirSign(&w->wr, sig[t]) > 0)) continue;
    const int q0 = fc[0], q1 = fc[1 + t], q2 = fc[2 + t];
    /* a triangle through the vertex on the ray the walk is at: crossed
       there, before or after the entry by the moved ray's order (wtKey) */
    int sym = 0;
    double key[2] = {0, 0};
    if (w->onRay >> q0 & 1 || w->onRay >> q1 & 1 || w->onRay >> q2 & 1) {
      const int q[3] = {q0, q1, q2}, r = wtVertexAt(w, q, tPrev);
      if (r >= 0 && wtEntryKey(w, c, so, fe, tPrev)) {
        wtKey(w, q[r], q[(r + 1) % 3], q[(r + 2) % 3], key);
        if (w->still->n && wtTaken(w, c, f)) continue;
        if (!wtKeyLess(w->inKey, key)) {
          /* crossed before the entry: a last resort, as one behind it */
          if (tPrev > k->behind) {
            k->behind = tPrev;
            k->bb = f;
          }
          continue;
        }
        sym = 1;
      }
    }
    const double za = w->cz[q0], zb = w->cz[q1], zc = w->cz[q2];
    const double lo = za < zb ? (za < zc ? za : zc) : (zb < zc ? zb : zc);
    const double hi = za > zb ? (za > zc ? za : zc) : (zb > zc ? zb : zc);
    const int tri = w->model->tri[f >> 1][idx[f]];
    const pvPlane *pl = w->cp.p[f];
    const float *a = xyz + 3 * (c->p0 + w->corner[fc[0]]), *b = xyz + 3 * (c->p0 + w->corner[fc[1]]);
    const float *cc = xyz + 3 * (c->p0 + w->corner[fc[2]]), *d = xyz + 3 * (c->p0 + w->corner[fc[3]]);
    const float *v1 = t ? cc : b, *v2 = t ? d : cc;
    if (sym) {
      if (k->floor < tPrev && (k->sF < 0 || wtKeyLess(key, k->sKey))) {
        const double ts = pvWtSettle(pvWtFaceT(tri, pl, w->E, w->D, a, b, cc, d, t), lo, hi, tPrev);
        k->sF = f;
        k->sT = ts > tPrev ? ts : tPrev;
        k->sKey[0] = key[0];
        k->sKey[1] = key[1];
        k->s = (wtTri){pl, tri, {a, v1, v2}, lo, hi};
      }
      continue;
    }
    double th = pvWtSettle(pvWtFaceT(tri, pl, w->E, w->D, a, b, cc, d, t), lo, hi, tPrev);
    if (pvWtEdgeOn(w->cxy[q0], w->cxy[q1], w->cxy[q2])) {
      /* the entry face's after every other face's (an edge-on exit is
         at no advance in t: not through a face taken at this t) */
      if (w->still->n && wtTaken(w, c, f)) continue;
      if (f == fe) {
        if (k->illE < 0) k->illE = f;
      } else if (k->ill < 0)
        k->ill = f;
      continue;
    }
    if (f == fe) {
      /* the entry face's other triangle (the face folded across the ray):
         beyond the entry by more than the two crossings' slack, an exit
         like any other (the ray crosses the fold there); nearer, where
         the ray entered, a last resort */
      if (w->inSlack < 0)
        w->inSlack =
            w->inHas ? pvWtSlack(w->inTri, &w->inPl, w->D, w->inV[0], w->inV[1], w->inV[2], w->inLo, w->inHi)
                     : 0;
      const double slack = pvWtSlack(tri, pl, w->D, a, v1, v2, lo, hi) + w->inSlack;
      if (!(th > tPrev + slack)) {
        if (th > k->ef && !(th <= tPrev && w->still->n && wtTaken(w, c, f))) {
          k->ef = th;
          k->efF = f;
          k->efFar = !(th >= tPrev - slack);
        }
        continue;
      }
    } else if (th < tPrev) {
      /* behind the entry: by less than the two crossings' slack, it is at
         the entry (a vertex or edge both pass through) */
      if (w->inSlack < 0)
        w->inSlack =
            w->inHas ? pvWtSlack(w->inTri, &w->inPl, w->D, w->inV[0], w->inV[1], w->inV[2], w->inLo, w->inHi)
                     : 0;
      const double slack = pvWtSlack(tri, pl, w->D, a, v1, v2, lo, hi);
      if (!(th >= tPrev - (slack + w->inSlack))) {
        if (th > k->behind && !(w->still->n && wtTaken(w, c, f))) {
          k->behind = th;
          k->bb = f;
        }
        continue;
      }
      th = tPrev;
    }
    /* an exit at no advance in t: not through a face taken at this t */
    if (th <= tPrev && w->still->n && wtTaken(w, c, f)) continue;
    if (th < k->best && th > k->floor) {
      k->best = th;
      k->bf = f;
      k->b = (wtTri){pl, tri, {a, v1, v2}, lo, hi};
    }
  }
}

/* No candidates yet; best only from exits beyond floor. */
PV_INLINE void wtCandInit(wtCand *k, double floor) {
  k->floor = floor;
  k->sF = -1; /* (the s fields are read only where sF >= 0; these four
                 for the compiler, which cannot tell) */
  k->sKey[0] = k->sKey[1] = 0;
  k->s = (wtTri){NULL, 0, {NULL, NULL, NULL}, 0, 0};
  k->best = HUGE_VAL;
  k->behind = -HUGE_VAL;
  k->ef = -HUGE_VAL;
  k->bf = k->bb = k->ill = k->illE = k->efF = -1;
  k->efFar = 0;
  k->b = (wtTri){NULL, 0, {NULL, NULL, NULL}, 0, 0};
}

/* 1 if face f of cell c is on the grid's boundary: the walk leaves the
   grid through it (walkT's rule: not a face shared with another block's
   cell that is not blanked). */
PV_INLINE int wtOnBoundary(const walker *w, const wcell *c, int f) {
  const int id[3] = {c->i, c->j, c->k + w->wtKOff}, a = f >> 1;
  if (!(f & 1 ? id[a] == w->wtCells[a] - 1 : id[a] == 0)) return 0;
  if (!w->mb) return 1;
  const pvLink *ln = pvMultiBlockLink(&w->mb->blk[w->blk], c->i, c->j, c->k, f);
  return !(ln->block >= 0 && !(w->mb->blk[ln->block].cellBlank && w->mb->blk[ln->block].cellBlank[ln->cell]));
}

/* A ray along a boundary edge of the grid: the grid is closed, and a ray
   that runs along its boundary is inside it there.  The exact ray-space
   coordinates (pvWtCoord) put both ends of such an edge at (0, 0), the
   edge functions along it are ties, and pvWtSide's rule (the ray moved by
   (eps, eps^2)) puts the moved ray on one fixed side of the edge: outside
   the cell for most directions of the cell's wedge at a convex edge,
   where the walk would enter at the edge's first end and leave at once
   through a boundary face (or find no exit), whichever way the grid is
   twisted or mirrored.  Where the exit found (bf, at *best; bf < 0: none)
   leaves the grid at no advance in t and the ray runs on along an edge
   u -> v of c (both corners at (0, 0), u at or behind tPrev, v beyond) on
   the grid's boundary, the ray goes on along it: through the nearest face
   it crosses going out beyond the point and before v (a face folded
   across the edge), else out at v, through the face of c ahead of v on
   the grid's boundary or, if that face is inside the grid, through the
   boundary face along the edge.  Returns the face and sets *best; k the
   exit's candidate (its slack for the next cell) or none. */
PV_INLINE int wtAlongEdge(walker *w, const wcell *c, const double so[6], int fe, double tPrev,
                          const size_t idx[6], wtCand *k, int bf, double *best) {
  wtCorners(w, c, 0xff);
  const double tol = 0x1p-40 * fabs(tPrev);
  int u = -1, v = -1;
  for (int q = 0; q < 8; q++) {
    if (w->cxy[q][0] != 0 || w->cxy[q][1] != 0 || !(w->cz[q] <= tPrev + tol)) continue;
    for (int b = 1; b < 8; b <<= 1) {
      const int o = q ^ b;
      if (w->cxy[o][0] != 0 || w->cxy[o][1] != 0 || !(w->cz[o] > tPrev + tol)) continue;
      if (v < 0 || w->cz[o] < w->cz[v]) {
        u = q;
        v = o;
      }
    }
  }
  if (v < 0) return bf;
  /* the faces along the edge (the two axes other than the edge's), and the
     one ahead of v (the edge's axis) */
  const int ax = __builtin_ctz((unsigned)(u ^ v)), a1 = (ax + 1) % 3, a2 = (ax + 2) % 3;
  const int s1 = 2 * a1 + (u >> a1 & 1), s2 = 2 * a2 + (u >> a2 & 1), ahead = 2 * ax + (v >> ax & 1);
  const int side = wtOnBoundary(w, c, s1) ? s1 : wtOnBoundary(w, c, s2) ? s2 : -1;
  if (side < 0) return bf;
  wtCand n;
  wtCandInit(&n, tPrev + tol);
  for (int f = 0; f < 6; f++) wtFace(w, c, so, f, fe, tPrev, idx, &n);
  const double tv = w->cz[v];
  if (n.bf >= 0 && n.best <= tv + 0x1p-40 * fabs(tv)) {
    *k = n;
    *best = n.best;
    return n.bf;
  }
  wtCandInit(k, -HUGE_VAL);
  *best = tv;
  return wtOnBoundary(w, c, ahead) ? ahead : side;
}

PV_INLINE int wtExit(walker *w, const wcell *c, const double so[6], int fe, double tPrev, double *tOut) {
  size_t idx[6];
  wtCand k;
  /* the exits taken at this point end at the one that entered here */
  if (!(tPrev == w->still->t)) w->still->n = 0;
  wtCandInit(&k, -HUGE_VAL);
  w->inKeyState = 2;
  /* the corners in ray space known so far: those of the entry face,
     carried over from the cell left when the walk stepped across it */
  if (w->wtShift >= 0) {
    const int bit = 1 << (w->wtShift >> 1), up = w->wtShift & 1;
    int valid = 0;
    for (int q = 0; q < 8; q++) {
      if (!(q & bit) == !up) continue; /* q is on the far side */
      const int o = q ^ bit;
      if (!(w->cvalid >> o & 1)) continue;
      w->cxy[q][0] = w->cxy[o][0];
      w->cxy[q][1] = w->cxy[o][1];
      w->cz[q] = w->cz[o];
      valid |= 1 << q;
    }
    w->cvalid = valid;
    /* (the corners on the ray among them: bit o to bit o ^ bit) */
    const int hi = bit == 1 ? 0xaa : bit == 2 ? 0xcc : 0xf0;
    w->onRay = (up ? (w->onRay & hi) >> bit : (w->onRay & ~hi & 0xff) << bit) & valid;
  } else {
    w->cvalid = 0;
    w->onRay = 0;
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
    double bt;
    const int g = pvPlaneExit(w->cp.p, so, fe, w->E, w->D, &bt);
    if (g >= 0) {
      wtCorners(w, c, wtFaceMask[g]);
      wtFace(w, c, so, g, fe, tPrev, idx, &k);
      if (k.bf == g) goto found;
    }
  }
  wtCorners(w, c, 0xff);
  for (int f = 0; f < 6; f++)
    if (f != k.bf) wtFace(w, c, so, f, fe, tPrev, idx, &k);
found:
  if (k.sF >= 0) {
    /* crossed at the vertex, after the entry: first */
    k.bf = k.sF;
    k.best = k.sT;
    k.b = k.s;
  }
  int bf = k.bf;
  double best = k.best;
  /* the last resorts: a face behind by more than the slack, the entry
     face's other triangle at the entry, an edge-on face (the entry face's
     last), the entry face's other triangle behind the entry by more than
     the slack (crossed before the entry by its own t, where an edge-on
     face's t is rounding: a ray along a twisted grid's boundary edge,
     through a face folded across it near a vertex, leaves by the edge-on
     boundary face).  Going back through the entry face at no advance in t
     is a return; a second return in a row would only go back to the cell
     the first one left, at the same t and with the same choices (a grazing
     ray on a boundary edge near 1e6 did so to the step bound), so a cell
     entered by a return does not return: it takes another edge-on face, or
     none (the ray is lost there and resumes at its next entry) */
  const int noReturn = w->wtReturned;
  const int efOk = k.ef > -HUGE_VAL && !(noReturn && !(k.ef > tPrev));
  if (bf < 0 && k.bb >= 0) {
    bf = k.bb;
    best = tPrev;
  }
  if (bf < 0 && efOk && !k.efFar) {
    bf = fe;
    best = k.ef > tPrev ? k.ef : tPrev;
  }
  if (k.ill < 0 && !noReturn) k.ill = k.illE;
  if (bf < 0 && k.ill >= 0) {
    bf = k.ill;
    best = tPrev;
  }
  if (bf < 0 && efOk) {
    bf = fe;
    best = k.ef > tPrev ? k.ef : tPrev;
  }
  if (bf < 0 || (!(best > tPrev + 0x1p-40 * fabs(tPrev)) && wtOnBoundary(w, c, bf)))
    bf = wtAlongEdge(w, c, so, fe, tPrev, idx, &k, bf, &best);
  w->wtReturned = bf == fe && !(best > tPrev);
  if (bf >= 0) pvWtStillNote(w->still, tPrev, best, (uint64_t)c->p0 * 8 + (uint64_t)bf);
  /* the exit's slack, for the next cell, if it needs it */
  w->inHas = k.bf >= 0 && k.b.pl;
  if (w->inHas) {
    w->inPl = *k.b.pl;
    w->inTri = k.b.tri;
    w->inV[0] = k.b.v[0];
    w->inV[1] = k.b.v[1];
    w->inV[2] = k.b.v[2];
    w->inLo = k.b.lo;
    w->inHi = k.b.hi;
  }
  w->inSlack = -1;
  *tOut = best;
  return bf;
}

/* Walk block b of the scene's blocks from now on. */
PV_INLINE void walkerBlock(walker *w, int b) {
  const pvMbBlock *B = &w->mb->blk[b];
  w->blk = b;
  walkerGrid(w, B->grid, B->field->v, B->cellBlank, B->planes, B->planesD, B->model, 1);
}

/* pvWtExitCell on one grid (multi 0: no link looked up, as the one-grid
   walk's wtOnBoundary) or in block blk (multi 1). */
PV_INLINE int wtExitCellT(const pvContext *sc, int blk, const pvWtRay *wr, const double E[3],
                          const double D[3], int hand, int i, int j, int k, int fe, double tPrev,
                          pvWtLast *last, double *tOut, const int multi) {
  walker w;
  wcell c;
  const pvMultiBlock *mb = multi ? sc->data->mb : NULL;
  w.mb = mb;
  if (mb)
    walkerBlock(&w, blk);
  else {
    walkerGrid(&w, sc->data->grid, sc->data->field->v, sc->data->cellBlank, sc->data->planes,
               sc->data->planesD, sc->data->model, 1);
    w.blk = 0;
  }
  if (last->kCells > 0) { /* (a slab: its k faces inside the grid are not the boundary, walkT's) */
    w.wtCells[2] = last->kCells;
    w.wtKOff = last->kOff;
  }
  w.wr = *wr;
  for (int a = 0; a < 3; a++) {
    w.E[a] = E[a];
    w.D[a] = D[a];
  }
  w.wtShift = -1;
  w.wtReturned = last->returned;
  w.still0.n = 0;
  w.still0.t = NAN;
  w.still = last->still ? last->still : &w.still0;
  w.cvalid = 0;
  w.onRay = 0;
  w.inHas = 0;
  w.inSlack = -1;
  const float *xyz = w.g->xyz;
  if (last->face >= 0) {
    /* the last exit's face, in its own grid (another block's after a
       hand-over: its points and plane, as the scalar walk keeps them) */
    const int other = mb && last->block != blk;
    const pvGrid *lg = other ? mb->blk[last->block].grid : w.g;
    const pvFacePlanes *lp = other ? mb->blk[last->block].planes : w.planes;
    const float *lx = lg->xyz;
    size_t own[8];
    const size_t *lc = w.corner;
    if (other) {
      for (int q = 0; q < 8; q++) own[q] = pvCornerOffset(q, (size_t)lg->ni, (size_t)lg->ni * lg->nj);
      lc = own;
    }
    const uint8_t *fc = pvFaceCorner[last->face];
    w.inHas = 1;
    if (lp->computed) /* the store's rule (planestore.h): the stored plane's bits */
      pvFacePlaneOf(lx + 3 * (last->p0 + lc[fc[0]]), lx + 3 * (last->p0 + lc[fc[1]]),
                    lx + 3 * (last->p0 + lc[fc[2]]), lx + 3 * (last->p0 + lc[fc[3]]), &w.inPl);
    else
      w.inPl = lp->fam[last->face >> 1][last->plane];
    w.inTri = last->tri;
    w.inV[0] = lx + 3 * (last->p0 + lc[fc[0]]);
    w.inV[1] = lx + 3 * (last->p0 + lc[fc[1 + last->which]]);
    w.inV[2] = lx + 3 * (last->p0 + lc[fc[2 + last->which]]);
    w.inLo = last->lo;
    w.inHi = last->hi;
  }
  cellAt(&w, &c, i, j, k);
  double so[6];
  pvFaceSignsOut(hand < 0 ? -1.0 : 1.0, so);
  const int bf = wtExit(&w, &c, so, fe, tPrev, tOut);
  last->returned = w.wtReturned;
  last->face = -1;
  if (w.inHas) {
    /* the exit's face (inHas is set only for the face returned) */
    size_t idx[6];
    cellFaceIdx((size_t)w.planes->ni, (size_t)w.planes->nj, i, j, k, idx);
    last->face = bf;
    last->tri = w.inTri;
    last->which = w.inV[1] == xyz + 3 * (c.p0 + w.corner[pvFaceCorner[bf][2]]);
    last->p0 = c.p0;
    last->plane = idx[bf];
    last->lo = w.inLo;
    last->hi = w.inHi;
    last->block = w.blk;
  }
  return bf;
}

int pvWtExitCell(const pvContext *sc, int blk, const pvWtRay *wr, const double E[3], const double D[3],
                 int hand, int i, int j, int k, int fe, double tPrev, pvWtLast *last, double *tOut) {
  if (blk >= 0 && sc->data->mb)
    return wtExitCellT(sc, blk, wr, E, D, hand, i, j, k, fe, tPrev, last, tOut, 1);
  return wtExitCellT(sc, -1, wr, E, D, hand, i, j, k, fe, tPrev, last, tOut, 0);
}

/* A ray tends to go on the way it came: the points and values of the cell
   beyond c across face bf (the face c was entered opposite) asked into the
   cache before the next step needs them (four rows of two points; a hint
   only, nothing read: the walk is the same). */
PV_INLINE void prefetchAhead(const walker *w, const wcell *c, int bf) {
  const size_t d = bf >> 1 == 0 ? 1 : bf >> 1 == 1 ? w->sj : w->sk, np = pvGridPoints(w->g);
  const size_t p = bf & 1 ? c->p0 + d : c->p0 - d;
  if (p >= np || p + w->sj + w->sk + 1 >= np) return;
  const size_t row[4] = {p, p + w->sj, p + w->sk, p + w->sj + w->sk};
  for (int q = 0; q < 4; q++) {
    __builtin_prefetch(w->g->xyz + 3 * row[q]);
    __builtin_prefetch(w->fv + row[q]);
  }
}

/* The walk of one ray from item buffer ib's pixel p, specialised by isect
   (PLANE, PLANE_DOUBLE, PATCH) and samp. */
/* With rs and sl (a data-parallel slab, `slabbed`): the walk goes on from
   rs where it stopped, in slab sl's grid (w->g holds its points k0..k1,
   cells kept in its own k), and stops where the ray goes into a cell of
   another slab: rs then holds where and what it is, and the whole grid's k
   of that cell is returned (-1: the walk is over). */
PV_INLINE int walkT(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *rec, long cap, long *nrec,
                    const int isect, const int samp, const int slabbed, pvModeState *rs, const pvSlab *sl) {
  const pvContext *sc = w->sc;
  const pvGrid *g = w->g;
  const int fexp = isect == PV_ISECT_PLANE || isect == PV_ISECT_WATERTIGHT;
  int ci = g->ni - 1, cj = g->nj - 1, ck = slabbed ? sl->nk - 1 : g->nk - 1;
  const int kOff = slabbed ? sl->k0 : 0, kEnd = slabbed ? sl->k1 - sl->k0 : 0;
  if (slabbed) {
    w->wtCells[2] = ck; /* wtOnBoundary: the whole grid's layers */
    w->wtKOff = kOff;
  }
  pvWalkResult *ray = w->ray;
  uint32_t q = ib->start[p];
  const uint32_t qe = ib->start[p + 1];
  const double *E = w->E, *D = w->D;
  double tDone = -HUGE_VAL;
  long nr = 0, steps = 0;
  int fe = 0; /* the entry face: the fragment's, or the handed-over walk's (resume) */
  if (slabbed) {
    q = rs->q;
    tDone = rs->tDone;
    steps = rs->steps;
    if (rs->inCell) goto resume;
  }
  if (q == qe) goto done;
  ray->covered = 1;
  for (; q < qe; q++) {
    const pvFrag *fr = &ib->frag[q];
    wcell c;
    int i, j, k;
    fe = fr->face;
    if (slabbed) {
      /* an entry in another slab: handed over before anything is done */
      const int kg = (int)(fr->cell / ((size_t)ci * cj));
      if (kg < sl->k0 || kg >= sl->k1) {
        rs->q = q;
        rs->tDone = tDone;
        rs->steps = steps;
        rs->inCell = 0;
        return kg;
      }
    }
    if (w->mb) {
      walkerBlock(w, fr->block);
      g = w->g;
      ci = g->ni - 1;
      cj = g->nj - 1;
      ck = g->nk - 1;
    }
    double tPrev = fr->t, u = 0.5, v = 0.5;
    w->inHas = 0;
    w->inSlack = 0;
    w->wtShift = -1;
    w->wtReturned = 0;
    w->still->n = 0;
    w->cvalid = 0;
    w->onRay = 0;
    /* the outward sign of each face (walk.c): the entry cell's handedness */
    double so[6];
    pvFaceSignsOut(fr->hand < 0 ? -1.0 : 1.0, so);
    w->hand = fr->hand < 0 ? -1 : 1;
    if (slabbed) {
      i = (int)(fr->cell % (size_t)ci);
      j = (int)(fr->cell / (size_t)ci % (size_t)cj);
      k = (int)(fr->cell / ((size_t)ci * cj)) - kOff;
    } else
      pvGridCellIJK(g, fr->cell, &i, &j, &k);
    cellAt(w, &c, i, j, k);
    /* where this mode enters */
    if (isect == PV_ISECT_PLANE) {
      if (pvReentryBehind(tPrev, tDone)) continue;
      pvCellPlanes pl;
      pvCellPlanesAt(w->planes, i, j, k, &pl);
      uvAt(w, &c, fe, dominantAxis(pl.p[fe]->n), tPrev, &u, &v);
    } else if (isect == PV_ISECT_WATERTIGHT) {
      /* the item buffer's t is this model's (pvItemBufferBuild) */
      if (pvReentryBehind(tPrev, tDone)) continue;
      pvCellPlanes pl;
      pvCellPlanesAt(w->planes, i, j, k, &pl);
      uvAt(w, &c, fe, dominantAxis(pl.p[fe]->n), tPrev, &u, &v);
    } else if (isect == PV_ISECT_PLANE_DOUBLE) {
      const pvPlaneD *pd[6];
      cellPlanesD(w->planesD, i, j, k, pd);
      const pvPlaneD *P = pd[fe];
      double t = pvPlaneDT(P, E, D);
      if (isfinite(t)) tPrev = t;
      if (pvReentryBehind(tPrev, tDone)) continue;
      uvAt(w, &c, fe, domAxisD(P->n), tPrev, &u, &v);
    } else {
      double t;
      if (!pvWalkPatchEntry(w, &c, fe, fr->t, 0, &t, &u, &v)) continue;
      tPrev = t;
      if (pvReentryBehind(tPrev, tDone)) continue;
    }
  enter:
    ray->entries++;
    onEntry(w, &c, fe, tPrev, u, v, rec, cap, &nr, samp, fexp);
    if (slabbed && w->kWalls) w->kWalls[c.k + kOff]++;
  resume:
    if (slabbed && rs->inCell) {
      /* a walk handed over from another slab: in cell (i, j, k), entered
         through fe at tPrev, the walker as it was (pvWalkModesSlab) */
      rs->inCell = 0;
      fe = rs->fe;
      tPrev = rs->tPrev;
      for (int f = 0; f < 6; f++) so[f] = pvFaceSideOut[f] * (double)rs->h;
      cellAt(w, &c, rs->i, rs->j, rs->k - kOff);
    }
    for (;;) {
      if (++steps > sc->stepBound) {
        ray->stuck = 1;
        ray->lost = 1;
        goto done;
      }
      double best = HUGE_VAL, bu = 0.5, bv = 0.5;
      int bf = -1;
      if (isect == PV_ISECT_PLANE) {
        pvCellPlanes pl;
        pvCellPlanesAt(w->planes, c.i, c.j, c.k, &pl);
        bf = pvPlaneExit(pl.p, so, fe, E, D, &best);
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
        bf = pvPlaneExitD(pd, so, fe, E, D, &best);
        ray->tests += 5;
        if (bf >= 0 && best < tPrev) best = tPrev;
        if (bf >= 0) uvAt(w, &c, bf, domAxisD(pd[bf]->n), best, &bu, &bv);
      } else {
        bf = pvWalkPatchExit(w, &c, so, tPrev, &best, &bu, &bv);
        ray->tests += 6;
      }
      if (bf < 0) {
        ray->lost = 1;
        tDone = tPrev;
        break;
      }
      onExit(w, &c, bf, tPrev, best, bu, bv, rec, cap, &nr, samp, fexp);
      if (slabbed && w->kWalls) w->kWalls[c.k + kOff]++;
      tPrev = best;
      /* step into the neighbour, or leave the grid */
      int ni = c.i, nj = c.j, nk = c.k + kOff;
      const int leave = pvFaceAcross(bf, ci, cj, ck, &ni, &nj, &nk);
      nk -= kOff;
      if (leave) {
        const pvLink *ln;
        if (w->mb && (ln = pvMultiBlockLink(&w->mb->blk[w->blk], c.i, c.j, c.k, bf))->block >= 0 &&
            !(w->mb->blk[ln->block].cellBlank && w->mb->blk[ln->block].cellBlank[ln->cell])) {
          /* a face shared with another block: the same face of its cell
             ln->cell, entered at the same t and point (one wall, counted
             by onExit) */
          walkerBlock(w, ln->block);
          g = w->g;
          ci = g->ni - 1;
          cj = g->nj - 1;
          ck = g->nk - 1;
          const double hn = isect == PV_ISECT_WATERTIGHT ? w->model->hand : ln->hand < 0 ? -1.0 : 1.0;
          pvFaceSignsOut(hn, so);
          w->hand = hn < 0 ? -1 : 1;
          pvGridCellIJK(g, ln->cell, &ni, &nj, &nk);
          fe = ln->face;
          if (samp == PV_SAMPLE_TRILINEAR) faceParam(fe, bu, bv, w->pe);
          cellAt(w, &c, ni, nj, nk);
          w->wtShift = -1;
          w->wtReturned = 0;
          w->still->n = 0;
          continue;
        }
        tDone = tPrev;
        if (isect == PV_ISECT_PATCH && pvWalkPatchEntry(w, &c, bf, tDone, 1, &tPrev, &u, &v)) {
          fe = bf;
          goto enter;
        }
        break;
      }
      /* in a multi-block scene a blanked cell is outside the block (walk.c) */
      if (w->mb && w->blank && w->blank[PV_CIDX(g, ni, nj, nk)]) {
        tDone = tPrev;
        break;
      }
      fe = bf ^ 1;
      if (slabbed && (nk < 0 || nk >= kEnd)) {
        /* into another slab's cell: handed over there */
        rs->q = q;
        rs->tDone = tDone;
        rs->steps = steps;
        rs->inCell = 1;
        rs->i = ni;
        rs->j = nj;
        rs->k = nk + kOff;
        rs->fe = fe;
        rs->tPrev = tPrev;
        rs->h = so[1] < 0 ? -1 : 1;
        w->wtShift = bf;
        return nk + kOff;
      }
      cellAt(w, &c, ni, nj, nk);
      w->wtShift = bf;
      prefetchAhead(w, &c, bf);
    }
  }
done:
  if (nrec) *nrec = nr;
  return -1;
}

/* The walk of each mode, its intersect and sampling constant in walkT (one
   copy of the loop each, as the compiler specialises it); the embree
   path's (pvWalkPath) walks the reference's recorded hits. */
#define PV_WALK_MODE(name, isect, samp)                                                                      \
  static void name(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) {          \
    walkT(w, ib, p, r, cap, n, isect, samp, 0, NULL, NULL);                                                  \
  }
#define PV_WALK_PATH(name, samp)                                                                             \
  static void name(walker *w, const pvItemBuffer *ib, size_t p, pvCrossing *r, long cap, long *n) {          \
    (void)ib, (void)p;                                                                                       \
    pvWalkPath(w, r, cap, n, samp);                                                                          \
  }
PV_WALK_MODE(wPF, PV_ISECT_PLANE, PV_SAMPLE_FACE)
PV_WALK_MODE(wPT, PV_ISECT_PLANE, PV_SAMPLE_TRILINEAR)
PV_WALK_MODE(wPP, PV_ISECT_PLANE, PV_SAMPLE_PREINT)
PV_WALK_MODE(wDF, PV_ISECT_PLANE_DOUBLE, PV_SAMPLE_FACE)
PV_WALK_MODE(wDT, PV_ISECT_PLANE_DOUBLE, PV_SAMPLE_TRILINEAR)
PV_WALK_MODE(wDP, PV_ISECT_PLANE_DOUBLE, PV_SAMPLE_PREINT)
PV_WALK_MODE(wBF, PV_ISECT_PATCH, PV_SAMPLE_FACE)
PV_WALK_MODE(wBT, PV_ISECT_PATCH, PV_SAMPLE_TRILINEAR)
PV_WALK_MODE(wBP, PV_ISECT_PATCH, PV_SAMPLE_PREINT)
PV_WALK_PATH(wEF, PV_SAMPLE_FACE)
PV_WALK_PATH(wET, PV_SAMPLE_TRILINEAR)
PV_WALK_PATH(wEP, PV_SAMPLE_PREINT)
PV_WALK_MODE(wWF, PV_ISECT_WATERTIGHT, PV_SAMPLE_FACE)
PV_WALK_MODE(wWT, PV_ISECT_WATERTIGHT, PV_SAMPLE_TRILINEAR)
PV_WALK_MODE(wWP, PV_ISECT_WATERTIGHT, PV_SAMPLE_PREINT)
#undef PV_WALK_MODE
#undef PV_WALK_PATH

typedef void (*walkFn)(walker *, const pvItemBuffer *, size_t, pvCrossing *, long, long *);
static const walkFn walks[PV_ISECT_COUNT][3] = {
    {wPF, wPT, wPP}, {wDF, wDT, wDP}, {wBF, wBT, wBP}, {wEF, wET, wEP}, {wWF, wWT, wWP}};

static void walkerInit(walker *w, const pvContext *sc, const double org[3], const double dir[3],
                       pvWalkResult *ray) {
  w->sc = sc;
  walkerGrid(w, sc->data->grid, sc->data->field->v, sc->data->cellBlank, sc->data->planes, sc->data->planesD,
             sc->data->model, sc->mode.intersect == PV_ISECT_WATERTIGHT);
  w->tf = sc->tf;
  w->mb = sc->data->mb;
  w->blk = 0;
  w->ray = ray;
  w->still = &w->still0;
  w->still0.n = 0;
  w->still0.t = NAN;
  for (int a = 0; a < 3; a++) {
    w->E[a] = org[a];
    w->D[a] = dir[a];
  }
  if (sc->mode.intersect == PV_ISECT_PATCH) pvRayFrameSet(&w->rf, org, dir);
  if (sc->mode.intersect == PV_ISECT_WATERTIGHT) pvWtRaySet(&w->wr, org, dir);
  w->T = 1;
  w->invUnit = 1.0 / sc->mode.unit;
  w->step = sc->mode.step > 0 ? sc->mode.step : PV_STEP_UNIT_FRACTION * sc->mode.unit;
  w->equal = sc->mode.weighting == PV_WEIGHT_EQUAL;
  w->hand = 1;
  w->pe[0] = w->pe[1] = w->pe[2] = 0.5;
  w->lastValue = 0;
  w->pi = sc->preint;
  memset(&w->front, 0, sizeof w->front);
  w->depth = 0;
  w->kWalls = NULL;
  w->seg = NULL;
}

static void modesRay(const pvContext *sc, const pvItemBuffer *ib, size_t p, const double org[3],
                     const double dir[3], pvWalkResult *ray, pvCrossing *rec, long cap, long *nrec,
                     pvSegRecord *seg) {
  walker w;
  memset(ray, 0, sizeof *ray);
  if (nrec) *nrec = 0;
  walkerInit(&w, sc, org, dir, ray);
  w.seg = seg;
  walks[(unsigned)sc->mode.intersect < PV_ISECT_COUNT ? sc->mode.intersect : 0]
       [(unsigned)sc->mode.sampling < 3 ? sc->mode.sampling : 0](&w, ib, p, rec, cap, nrec);
  ray->alpha = 1 - w.T;
}

void pvWalkModesRay(const pvContext *sc, const pvItemBuffer *ib, size_t p, const double org[3],
                    const double dir[3], pvWalkResult *ray, pvCrossing *rec, long cap, long *nrec) {
  modesRay(sc, ib, p, org, dir, ray, rec, cap, nrec, NULL);
}

void pvWalkModesRaySegments(const pvContext *sc, const pvItemBuffer *ib, size_t p, const double org[3],
                            const double dir[3], pvWalkResult *ray, pvSegRecord *seg) {
  modesRay(sc, ib, p, org, dir, ray, NULL, 0, NULL, seg);
}

void pvWalkModesPixel(const pvContext *sc, int x, int y, pvWalkResult *ray) {
  const int n = sc->mode.rays > 1 ? pvRaysSide(sc->mode.rays) : 1;
  const size_t p = (size_t)y * sc->frame.cam->width + x;
  memset(ray, 0, sizeof *ray);
  for (int s = 0; s < n * n; s++) {
    double px, py, dir[3];
    pvWalkResult r;
    pvSamplePoint(x, y, s, n, &px, &py);
    pvCameraRay(sc->frame.cam, px, py, dir);
    pvWalkModesRay(sc, n == 1 ? sc->frame.ib : sc->frame.ibs[s], p, sc->frame.cam->eye, dir, &r, NULL, 0,
                   NULL);
    pvRayAdd(ray, &r);
  }
  pvRaysMean(ray, n * n);
}

void pvWalkPixelRecord(const pvContext *sc, int x, int y, pvWalkResult *ray, pvCrossing *rec, long cap,
                       long *nrec) {
  if (pvContextFaithful(sc)) {
    pvWalkPixel(sc, x, y, ray, rec, cap, nrec);
    return;
  }
  double dir[3];
  pvCameraRay(sc->frame.cam, x + 0.5, y + 0.5, dir);
  pvWalkModesRay(sc, sc->frame.ib, (size_t)y * sc->frame.cam->width + x, sc->frame.cam->eye, dir, ray, rec,
                 cap, nrec);
}

/* ------------------------------------------------- the data-parallel walk */

typedef int (*slabWalkFn)(walker *, const pvItemBuffer *, size_t, pvModeState *, const pvSlab *);
#define SLAB_WALK(name, isect, samp)                                                                         \
  static int name(walker *w, const pvItemBuffer *ib, size_t p, pvModeState *rs, const pvSlab *sl) {          \
    return walkT(w, ib, p, NULL, 0, NULL, isect, samp, 1, rs, sl);                                           \
  }
SLAB_WALK(sPF, PV_ISECT_PLANE, PV_SAMPLE_FACE)
SLAB_WALK(sPT, PV_ISECT_PLANE, PV_SAMPLE_TRILINEAR)
SLAB_WALK(sPP, PV_ISECT_PLANE, PV_SAMPLE_PREINT)
SLAB_WALK(sDF, PV_ISECT_PLANE_DOUBLE, PV_SAMPLE_FACE)
SLAB_WALK(sDT, PV_ISECT_PLANE_DOUBLE, PV_SAMPLE_TRILINEAR)
SLAB_WALK(sDP, PV_ISECT_PLANE_DOUBLE, PV_SAMPLE_PREINT)
SLAB_WALK(sBF, PV_ISECT_PATCH, PV_SAMPLE_FACE)
SLAB_WALK(sBT, PV_ISECT_PATCH, PV_SAMPLE_TRILINEAR)
SLAB_WALK(sBP, PV_ISECT_PATCH, PV_SAMPLE_PREINT)
SLAB_WALK(sWF, PV_ISECT_WATERTIGHT, PV_SAMPLE_FACE)
SLAB_WALK(sWT, PV_ISECT_WATERTIGHT, PV_SAMPLE_TRILINEAR)
SLAB_WALK(sWP, PV_ISECT_WATERTIGHT, PV_SAMPLE_PREINT)
static const slabWalkFn slabWalks[PV_ISECT_COUNT][3] = {
    {sPF, sPT, sPP}, {sDF, sDT, sDP}, {sBF, sBT, sBP}, {NULL, NULL, NULL}, {sWF, sWT, sWP}};

int pvWalkModesSlabs(const pvContext *sc) {
  /* a context of a mode alone (no scene data: a check before the data is
     read) has no blocks */
  return (!sc->data || !sc->data->mb) && (unsigned)sc->mode.intersect < PV_ISECT_COUNT &&
         (unsigned)sc->mode.sampling < 3 && slabWalks[sc->mode.intersect][sc->mode.sampling] != NULL;
}

static const pvItemBuffer *stratumBuffer(const pvContext *sc, int s) {
  return sc->mode.rays > 1 && pvRaysSide(sc->mode.rays) > 1 ? sc->frame.ibs[s] : sc->frame.ib;
}

int pvWalkModesStart(const pvContext *sc, int x, int y, int s, pvModeState *st) {
  const pvItemBuffer *ib = stratumBuffer(sc, s);
  const size_t p = (size_t)y * ib->width + x;
  memset(st, 0, sizeof *st);
  st->x = x;
  st->y = y;
  st->s = s;
  st->q = ib->start[p];
  st->tDone = -HUGE_VAL;
  /* walkerInit's */
  st->T = 1;
  st->hand = 1;
  st->pe[0] = st->pe[1] = st->pe[2] = 0.5;
  st->stillT = NAN;
  st->wtShift = -1;
  return ib->start[p] != ib->start[p + 1];
}

int pvWalkModesSlab(const pvContext *sc, const pvSlab *slab, pvModeState *st, long *kWalls) {
  walker w;
  const int n = sc->mode.rays > 1 ? pvRaysSide(sc->mode.rays) : 1;
  double px, py, dir[3];
  pvSamplePoint(st->x, st->y, st->s, n, &px, &py);
  pvCameraRay(sc->frame.cam, px, py, dir);
  walkerInit(&w, sc, sc->frame.cam->eye, dir, &st->ray);
  w.kWalls = kWalls;
  /* what the walker carries, as it was where the walk stopped; the whole
     grid's point indices made this slab's */
  const pvGrid *g = sc->data->grid;
  const size_t off = (size_t)slab->k0 * (size_t)g->ni * (size_t)g->nj;
  w.T = st->T;
  w.depth = st->depth;
  for (int a = 0; a < 3; a++) w.pe[a] = st->pe[a];
  w.lastValue = st->lastValue;
  w.hand = st->hand;
  w.wtShift = st->wtShift;
  w.wtReturned = st->wtReturned;
  w.cvalid = 0; /* the corners' projections made again: the same bits */
  w.onRay = 0;
  w.front = st->front;
  w.inHas = st->inHas;
  w.inTri = st->inTri;
  w.inPl = st->inPl;
  for (int q = 0; q < 3; q++) w.inV[q] = st->inHas ? g->xyz + 3 * (size_t)(st->inV[q] - off) : NULL;
  w.inLo = st->inLo;
  w.inHi = st->inHi;
  w.inSlack = st->inSlack;
  w.still0.t = st->stillT;
  w.still0.n = st->stillN;
  for (int q = 0; q < st->stillN; q++) w.still0.key[q] = st->stillKey[q] - 8 * (uint64_t)off;
  const pvItemBuffer *ib = stratumBuffer(sc, st->s);
  const int k =
      slabWalks[sc->mode.intersect][sc->mode.sampling](&w, ib, (size_t)st->y * ib->width + st->x, st, slab);
  if (k < 0) {
    st->ray.alpha = 1 - w.T;
    return -1;
  }
  st->T = w.T;
  st->depth = w.depth;
  for (int a = 0; a < 3; a++) st->pe[a] = w.pe[a];
  st->lastValue = w.lastValue;
  st->hand = w.hand;
  st->wtShift = w.wtShift;
  st->wtReturned = w.wtReturned;
  st->front = w.front;
  st->inHas = w.inHas;
  st->inTri = w.inTri;
  st->inPl = w.inPl;
  for (int q = 0; q < 3; q++) st->inV[q] = w.inHas ? (uint64_t)((w.inV[q] - g->xyz) / 3) + off : 0;
  st->inLo = w.inLo;
  st->inHi = w.inHi;
  st->inSlack = w.inSlack;
  st->stillT = w.still0.t;
  st->stillN = w.still0.n;
  for (int q = 0; q < w.still0.n; q++) st->stillKey[q] = w.still0.key[q] + 8 * (uint64_t)off;
  return k;
}
