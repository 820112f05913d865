/*
** fuzzcase.c -- a traversal case made from bytes (a mode, a perturbed
** small grid, its field and a view), and the properties every render of it
** must have: the fuzzed walk (tests/fuzz/fuzz_walk.c) and its seeded driver
** (tests/test_walkfuzz.c).  The perturbations and the properties:
** docs/DESIGN.md, "harness/experiments/fuzzcase.c".
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "experiments.h"
#include "pvref.h"

/* ------------------------------------------------------------ the bytes */

typedef struct {
  const uint8_t *d;
  size_t n, at;
} bytes;

static unsigned u8(bytes *b) { return b->at < b->n ? b->d[b->at++] : 0u; }
static double unit(bytes *b) { return u8(b) / 255.0; }
static double sym(bytes *b) { return 2 * unit(b) - 1; }
static int pick(bytes *b, int n) { return n > 0 ? (int)(u8(b) % (unsigned)n) : 0; }

int pvhFuzzIntersectCount(void) {
  int n = 0;
  while (strcmp(pvIntersectName((pvIntersect)n), "?") != 0) n++;
  return n;
}

int pvhFuzzSamplingCount(void) {
  int n = 0;
  while (strcmp(pvSamplingName((pvSampling)n), "?") != 0) n++;
  return n;
}

/* ------------------------------------------------------------ the grid */

static float *P(pvGrid *g, int i, int j, int k) { return g->xyz + 3 * PV_PIDX(g, i, j, k); }

static void catf(pvhFuzzCase *fc, const char *s) {
  size_t l = strlen(fc->what);
  if (l + strlen(s) + 2 < sizeof fc->what)
    snprintf(fc->what + l, sizeof fc->what - l, "%s%s", l ? " " : "", s);
}

/* Perturbations of the box. */
enum {
  OP_TWIST,
  OP_SHEAR,
  OP_BEND,
  OP_FOLD,
  OP_COLLAPSE_EDGE,
  OP_COLLAPSE_FACE,
  OP_COLLAPSE_LAYER,
  OP_INVERT,
  OP_JITTER,
  OP_MIRROR,
  OP_NAN_POINT,
  OP_NAN_DATA,
  OP_BLANK,
  OP_COUNT
};
static const char *const opNames[OP_COUNT] = {
    "twist",  "shear",  "bend",   "fold",      "collapse-edge", "collapse-face", "collapse-layer",
    "invert", "jitter", "mirror", "nan-point", "nan-data",      "blank"};

static float badValue(unsigned s) {
  switch (s % 5) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return 3e38f;
    default: return -NAN;
  }
}

static void perturb(pvhFuzzCase *fc, bytes *b, pvGrid *g, float *data, const double c[3], const double L[3]) {
  const int n[3] = {g->ni, g->nj, g->nk};
  int op = pick(b, OP_COUNT), a = pick(b, 3), a2 = (a + 1 + pick(b, 2)) % 3;
  int at[3] = {pick(b, n[0]), pick(b, n[1]), pick(b, n[2])};
  catf(fc, opNames[op]);
  switch (op) {
    case OP_TWIST: { /* layers along a turned about the box's centre line */
      double ang = sym(b) * M_PI * 1.2;
      int x = (a + 1) % 3, y = (a + 2) % 3;
      for (int k = 0; k < g->nk; k++)
        for (int j = 0; j < g->nj; j++)
          for (int i = 0; i < g->ni; i++) {
            int id[3] = {i, j, k};
            float *p = P(g, i, j, k);
            double t = ang * id[a] / (n[a] - 1.0), dx = p[x] - c[x], dy = p[y] - c[y];
            p[x] = (float)(c[x] + dx * cos(t) - dy * sin(t));
            p[y] = (float)(c[y] + dx * sin(t) + dy * cos(t));
          }
      break;
    }
    case OP_SHEAR: {
      double s = 1.5 * sym(b);
      for (size_t q = 0; q < pvGridPoints(g); q++)
        g->xyz[3 * q + a] += (float)(s * (g->xyz[3 * q + a2] - c[a2]));
      break;
    }
    case OP_BEND: {
      double s = 0.6 * sym(b) * L[a];
      for (size_t q = 0; q < pvGridPoints(g); q++) {
        double u = (g->xyz[3 * q + a2] - (c[a2] - 0.5 * L[a2])) / L[a2];
        g->xyz[3 * q + a] += (float)(s * sin(M_PI * u));
      }
      break;
    }
    case OP_FOLD: { /* layer at[a] pushed back past the one below: folded cells */
      int l = at[a] > 0 ? at[a] : 1;
      if (l >= n[a]) break;
      double s = (0.5 + 1.5 * unit(b)) * L[a] / (n[a] - 1);
      for (int k = 0; k < g->nk; k++)
        for (int j = 0; j < g->nj; j++)
          for (int i = 0; i < g->ni; i++) {
            int id[3] = {i, j, k};
            if (id[a] == l) P(g, i, j, k)[a] -= (float)s;
          }
      break;
    }
    case OP_COLLAPSE_EDGE: { /* a point onto its neighbour along a */
      int to[3] = {at[0], at[1], at[2]};
      to[a] += to[a] + 1 < n[a] ? 1 : -1;
      memcpy(P(g, to[0], to[1], to[2]), P(g, at[0], at[1], at[2]), 3 * sizeof(float));
      break;
    }
    case OP_COLLAPSE_FACE: { /* the four points of a face (at, at + a2, at + a3) to one, or two pairs */
      int a3 = 3 - a - a2, pt = u8(b) & 1;
      int base[3] = {at[0], at[1], at[2]};
      if (base[a2] + 1 >= n[a2]) base[a2]--;
      if (base[a3] + 1 >= n[a3]) base[a3]--;
      float p0[3], p1[3];
      memcpy(p0, P(g, base[0], base[1], base[2]), sizeof p0);
      int o[3] = {base[0], base[1], base[2]};
      o[a3]++;
      memcpy(p1, P(g, o[0], o[1], o[2]), sizeof p1);
      for (int q = 0; q < 4; q++) {
        int v[3] = {base[0], base[1], base[2]};
        v[a2] += q & 1;
        v[a3] += q >> 1;
        memcpy(P(g, v[0], v[1], v[2]), pt || !(q >> 1) ? p0 : p1, sizeof p0);
      }
      break;
    }
    case OP_COLLAPSE_LAYER: { /* layer at[a] + 1 onto layer at[a]: cells of no thickness */
      int l = at[a] + 1 < n[a] ? at[a] : at[a] - 1;
      for (int k = 0; k < g->nk; k++)
        for (int j = 0; j < g->nj; j++)
          for (int i = 0; i < g->ni; i++) {
            int id[3] = {i, j, k};
            if (id[a] != l) continue;
            id[a]++;
            memcpy(P(g, id[0], id[1], id[2]), P(g, i, j, k), 3 * sizeof(float));
          }
      break;
    }
    case OP_INVERT: { /* two points swapped along a: the cells between turned inside out */
      int to[3] = {at[0], at[1], at[2]};
      to[a] += to[a] + 1 < n[a] ? 1 : -1;
      float t[3];
      memcpy(t, P(g, to[0], to[1], to[2]), sizeof t);
      memcpy(P(g, to[0], to[1], to[2]), P(g, at[0], at[1], at[2]), sizeof t);
      memcpy(P(g, at[0], at[1], at[2]), t, sizeof t);
      break;
    }
    case OP_JITTER: {
      float *p = P(g, at[0], at[1], at[2]);
      for (int q = 0; q < 3; q++) p[q] += (float)(0.45 * sym(b) * L[q] / (n[q] - 1));
      break;
    }
    case OP_MIRROR: /* a left-handed grid */
      for (size_t q = 0; q < pvGridPoints(g); q++) g->xyz[3 * q + a] = (float)(2 * c[a] - g->xyz[3 * q + a]);
      break;
    case OP_NAN_POINT:
      P(g, at[0], at[1], at[2])[a] = badValue(u8(b));
      fc->nanPoints++;
      break;
    case OP_NAN_DATA:
      data[PV_PIDX(g, at[0], at[1], at[2])] = badValue(u8(b));
      fc->nanData++;
      break;
    default: { /* OP_BLANK: a box of IBLANK = 0 points */
      if (!g->iblank) {
        g->iblank = pvMalloc(pvGridPoints(g), sizeof *g->iblank, "fuzz IBLANK");
        if (!g->iblank) break;
        for (size_t q = 0; q < pvGridPoints(g); q++) g->iblank[q] = 1;
      }
      int hi[3];
      for (int q = 0; q < 3; q++) hi[q] = at[q] + pick(b, 3);
      for (int k = at[2]; k <= hi[2] && k < g->nk; k++)
        for (int j = at[1]; j <= hi[1] && j < g->nj; j++)
          for (int i = at[0]; i <= hi[0] && i < g->ni; i++) g->iblank[PV_PIDX(g, i, j, k)] = 0;
      fc->blanked = 1;
      break;
    }
  }
}

/* Cells whose trilinear map has, at one of 27 points (the corners, edge
   middles, face centres and centre: r, s, q in {0, 1/2, 1}), a Jacobian
   of the sign opposite to the grid's handedness beyond rounding: inverted
   or folded.  (A collapsed edge gives a zero Jacobian: not counted.) */
static long countInverted(const pvGrid *g) {
  const int hand = pvGridHand(g);
  long bad = 0;
  for (int k = 0; k + 1 < g->nk; k++)
    for (int j = 0; j + 1 < g->nj; j++)
      for (int i = 0; i + 1 < g->ni; i++) {
        double X[8][3], len = 0;
        for (int c = 0; c < 8; c++) {
          const float *p = g->xyz + 3 * PV_PIDX(g, i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2));
          for (int a = 0; a < 3; a++) X[c][a] = p[a];
        }
        for (int c = 0; c < 8; c++)
          for (int a = 0; a < 3; a++) len = fmax(len, fabs(X[c][a] - X[0][a]));
        int inv = 0;
        for (int q = 0; q < 27 && !inv; q++) {
          const double r[3] = {0.5 * (q % 3), 0.5 * (q / 3 % 3), 0.5 * (q / 9)};
          double e[3][3] = {{0}};
          /* the derivatives of x(r) along r, s, q */
          for (int c = 0; c < 8; c++) {
            const int b[3] = {c & 1, (c >> 1) & 1, c >> 2};
            for (int d = 0; d < 3; d++) {
              double w = b[d] ? 1 : -1;
              for (int o = 0; o < 3; o++)
                if (o != d) w *= b[o] ? r[o] : 1 - r[o];
              for (int a = 0; a < 3; a++) e[d][a] += w * X[c][a];
            }
          }
          double J = (e[0][1] * e[1][2] - e[0][2] * e[1][1]) * e[2][0] +
                     (e[0][2] * e[1][0] - e[0][0] * e[1][2]) * e[2][1] +
                     (e[0][0] * e[1][1] - e[0][1] * e[1][0]) * e[2][2];
          if (hand * J < -1e-6 * len * len * len) inv = 1;
        }
        bad += inv;
      }
  return bad;
}

/* ------------------------------------------------------------ the view */

enum { V_FRAME, V_AIM, V_INSIDE, V_GRAZE, V_VERTEX, V_ALONG, V_COUNT };
static const char *const viewNames[V_COUNT] = {"framed",           "aimed",     "inside", "grazing",
                                               "through-vertices", "along-line"};

static void unitDir(bytes *b, double d[3]) {
  double l = 0;
  for (int a = 0; a < 3; a++) {
    d[a] = sym(b);
    l += d[a] * d[a];
  }
  if (!(l > 1e-6)) {
    d[0] = 0.3;
    d[1] = -0.8;
    d[2] = 0.5;
    l = 0.98;
  }
  l = sqrt(l);
  for (int a = 0; a < 3; a++) d[a] /= l;
}

/* The view of the case (framed if the bytes' camera cannot be set). */
static void makeView(pvhFuzzCase *fc, bytes *b, const pvGrid *g, pvView *v) {
  const int kind = pick(b, V_COUNT);
  double c[3], R = 0, d[3];
  for (int a = 0; a < 3; a++) {
    c[a] = 0.5 * (g->bmin[a] + g->bmax[a]);
    R += 0.25 * (g->bmax[a] - g->bmin[a]) * (g->bmax[a] - g->bmin[a]);
  }
  R = R > 0 ? sqrt(R) : 1;
  memset(v, 0, sizeof *v);
  v->fov = 10 + 100 * unit(b);
  v->width = 3 + pick(b, 14);
  v->height = 3 + pick(b, 14);
  unitDir(b, v->up);
  const int at[3] = {pick(b, g->ni), pick(b, g->nj), pick(b, g->nk)};
  const float *p1 = g->xyz + 3 * PV_PIDX(g, at[0], at[1], at[2]);
  catf(fc, viewNames[kind]);
  switch (kind) {
    case V_AIM:
      unitDir(b, d);
      for (int a = 0; a < 3; a++) {
        v->eye[a] = c[a] + d[a] * R * (1.1 + 4 * unit(b));
        v->center[a] = c[a] + 0.5 * R * sym(b);
      }
      break;
    case V_INSIDE: { /* a point of a cell, trilinear in its corners */
      const int ci = at[0] < g->ni - 1 ? at[0] : g->ni - 2, cj = at[1] < g->nj - 1 ? at[1] : g->nj - 2,
                ck = at[2] < g->nk - 1 ? at[2] : g->nk - 2;
      double r[3] = {unit(b), unit(b), unit(b)};
      for (int a = 0; a < 3; a++) v->eye[a] = 0;
      for (int q = 0; q < 8; q++) {
        const float *p = g->xyz + 3 * PV_PIDX(g, ci + (q & 1), cj + ((q >> 1) & 1), ck + (q >> 2));
        double w = (q & 1 ? r[0] : 1 - r[0]) * ((q >> 1) & 1 ? r[1] : 1 - r[1]) * (q >> 2 ? r[2] : 1 - r[2]);
        for (int a = 0; a < 3; a++) v->eye[a] += w * p[a];
      }
      unitDir(b, d);
      for (int a = 0; a < 3; a++) v->center[a] = v->eye[a] + R * d[a];
      break;
    }
    case V_GRAZE: { /* in the plane of a boundary face, looking along it at one of its points */
      int ax = pick(b, 3), e = pick(b, 3);
      int q[3] = {at[0], at[1], at[2]}, r[3];
      const int n[3] = {g->ni, g->nj, g->nk};
      q[ax] = u8(b) & 1 ? n[ax] - 1 : 0;
      if (e == ax) e = (ax + 1) % 3;
      memcpy(r, q, sizeof r);
      r[e] += r[e] + 1 < n[e] ? 1 : -1;
      const float *pa = g->xyz + 3 * PV_PIDX(g, q[0], q[1], q[2]),
                  *pb = g->xyz + 3 * PV_PIDX(g, r[0], r[1], r[2]);
      double s = 1.5 + 3 * unit(b), off = 1e-7 * sym(b) * R;
      for (int a = 0; a < 3; a++) {
        v->center[a] = pa[a];
        v->eye[a] = pa[a] + s * ((double)pa[a] - pb[a]) + off;
      }
      break;
    }
    case V_VERTEX: { /* the middle pixel's ray through two grid points */
      const float *p2 = g->xyz + 3 * PV_PIDX(g, pick(b, g->ni), pick(b, g->nj), pick(b, g->nk));
      double s = 0.5 + 3 * unit(b);
      v->width |= 1;
      v->height |= 1;
      for (int a = 0; a < 3; a++) {
        v->center[a] = p1[a];
        v->eye[a] = p2[a] + s * ((double)p2[a] - p1[a]);
      }
      break;
    }
    case V_ALONG: { /* the middle pixel's ray along a grid line */
      int ax = pick(b, 3), q[3] = {at[0], at[1], at[2]};
      const int n[3] = {g->ni, g->nj, g->nk};
      q[ax] = 1;
      const float *p2 = g->xyz + 3 * PV_PIDX(g, q[0] - (ax == 0), q[1] - (ax == 1), q[2] - (ax == 2));
      const float *p3 = g->xyz + 3 * PV_PIDX(g, q[0], q[1], q[2]);
      double s = 0.5 + 3 * unit(b);
      (void)n;
      v->width |= 1;
      v->height |= 1;
      for (int a = 0; a < 3; a++) {
        v->center[a] = p3[a];
        v->eye[a] = p2[a] - s * ((double)p3[a] - p2[a]);
      }
      break;
    }
    default: pvViewFrame(v, g); break;
  }
  pvCamera cam;
  if (pvCameraSet(&cam, v) == PV_OK) return;
  static const double ups[3][3] = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
  for (int u = 0; u < 3; u++) {
    memcpy(v->up, ups[u], sizeof v->up);
    if (pvCameraSet(&cam, v) == PV_OK) return;
  }
  catf(fc, "(framed)");
  pvViewFrame(v, g);
}

/* ------------------------------------------------------------ build */

int pvhFuzzCaseBuild(const uint8_t *data, size_t size, int intersect, int sampling, pvhFuzzCase *fc) {
  bytes b = {data, size, 0};
  pvhScene *s = &fc->s;
  int rc;
  memset(fc, 0, sizeof *fc);
  /* the mode */
  const int nI = pvhFuzzIntersectCount(), nS = pvhFuzzSamplingCount();
  int mi = pick(&b, nI), ms = pick(&b, nS);
  unsigned fl = u8(&b);
  fc->intersect = intersect >= 0 ? intersect : mi;
  fc->sampling = sampling >= 0 ? sampling : ms;
  fc->rays = (fl & 7) == 7 ? 4 : 1;
  fc->weighting = fl & 8 ? PV_WEIGHT_EQUAL : PV_WEIGHT_DISTANCE;
  fc->threads = fl & 16 ? 3 : 2;
  const double stepFrac = fl & 32 ? 0.1 + 2 * unit(&b) : 0;
  /* the box */
  const int n[3] = {2 + pick(&b, 7), 2 + pick(&b, 7), 2 + pick(&b, 7)};
  const int scale = pick(&b, 8);
  double O[3] = {0, 0, 0}, L[3], c[3], sc = 1;
  if (scale == 5) {
    O[0] = O[1] = O[2] = 1e6;
    catf(fc, "near-1e6");
  }
  if (scale == 6) {
    sc = 1e-6;
    catf(fc, "near-1e-6");
  }
  if (scale == 7) {
    O[0] = 1e6;
    O[1] = -2e6;
    O[2] = 5e5;
    sc = 8;
    catf(fc, "far-large");
  }
  for (int a = 0; a < 3; a++) {
    L[a] = sc * (0.3 + 2 * unit(&b));
    c[a] = O[a] + 0.5 * L[a];
  }
  pvGrid *g = NULL;
  pvGridNew(n[0], n[1], n[2], 0, &g);
  pvField *f = NULL;
  pvFieldNew(n[0], n[1], n[2], &f);
  if (!g || !f) {
    pvGridNix(g);
    pvFieldNix(f);
    return PV_ERESOURCE;
  }
  for (int k = 0; k < n[2]; k++)
    for (int j = 0; j < n[1]; j++)
      for (int i = 0; i < n[0]; i++) {
        float *p = P(g, i, j, k);
        double u[3] = {i / (n[0] - 1.0), j / (n[1] - 1.0), k / (n[2] - 1.0)};
        for (int a = 0; a < 3; a++) p[a] = (float)(O[a] + u[a] * L[a]);
        f->v[PV_PIDX(g, i, j, k)] =
            (float)(1.3 + 0.45 * sin(5.1 * u[0] + 0.3) * cos(4.3 * u[1]) + 0.3 * u[2]);
      }
  const int ops = pick(&b, 6);
  for (int q = 0; q < ops; q++) perturb(fc, &b, g, f->v, c, L);
  fc->nanPoints = pvGridBounds(g) > 0;
  for (size_t q = 0; q < 3 * pvGridPoints(g); q++)
    if (!(fabsf(g->xyz[q]) <= PVR_MAX_COORD)) fc->nanPoints = 1;
  for (size_t q = 0; q < pvGridPoints(g); q++)
    if (!isfinite(f->v[q])) fc->nanData = 1;
  fc->inverted = fc->nanPoints ? -1 : countInverted(g);
  fc->sound = !fc->nanPoints && fc->inverted == 0;
  pvFieldRange(f);
  /* the scene, as pvhSceneLoad wires it */
  s->grid = g;
  s->field = f;
  if ((rc = pvhSceneAdopt(s, PV_PLANES_STORED, 0))) goto fail;
  if ((rc = pvTransferParse(&s->tf, "0.5 0.1 0.2 1, 1.2 0.1 1 0.3, 2.1 1 0.3 0.1",
                            "0.5 0.05, 1.5 0.4, 2.1 0.2", "fuzz case")))
    goto fail;
  pvhSceneWire(s);
  s->sc.mode.weighting = (pvWeighting)fc->weighting;
  {
    double d = 0;
    for (int a = 0; a < 3; a++)
      if (g->bmax[a] > g->bmin[a]) d += (g->bmax[a] - g->bmin[a]) * (g->bmax[a] - g->bmin[a]);
    s->sc.mode.unit = d > 0 && isfinite(d) ? 0.05 * sqrt(d) : 1;
    long cells = (long)pvGridCells(g);
    s->sc.stepBound =
        PV_WALK_STEP_FACTOR * cells > PV_WALK_STEP_FLOOR ? PV_WALK_STEP_FACTOR * cells : PV_WALK_STEP_FLOOR;
  }
  makeView(fc, &b, g, &s->view);
  if ((rc = pvhSceneSetView(s, &s->view))) goto fail;
  if ((rc = pvhSceneModes(s, fc->intersect, fc->sampling, stepFrac * s->sc.mode.unit, fc->rays))) goto fail;
  return PV_OK;
fail:
  pvhFuzzCaseNix(fc);
  return rc;
}

void pvhFuzzCaseNix(pvhFuzzCase *fc) { pvhSceneNix(&fc->s); }

/* ------------------------------------------------------------ check */

/* Image a against the scalar walk's ref (n floats, 4 a pixel): channels
   outside [0, 1] (or not finite) added to *bad, pixels with a channel
   more than tol apart (or NaN) to *apart, the largest difference (NaN
   kept) in *max. */
static void apartFrom(const float *a, const float *ref, size_t n, double tol, long *bad, long *apart,
                      double *max) {
  for (size_t p = 0; p < n; p += 4) {
    int off = 0;
    for (int c = 0; c < 4; c++) {
      const float v = a[p + c];
      if (!(v >= 0 && v <= 1)) (*bad)++;
      const double d = fabs((double)v - ref[p + c]);
      if (!(d <= tol)) off = 1;
      if (d > *max || d != d) *max = d;
    }
    *apart += off;
  }
}

/* The SIMD engine on every instruction set the machine has, against the
   scalar walk's image ref (1 thread) and counts st: the first set at 1 and
   fc->threads threads, the others at fc->threads. */
static int checkEngines(const pvhFuzzCase *fc, const pvImage *ref, const pvStats *st, pvhFuzzResult *r) {
  static const pvSimdPath paths[3] = {PV_SIMD_AVX2, PV_SIMD_SSE, PV_SIMD_SCALAR};
  const pvhScene *s = &fc->s;
  const int W = s->cam.width, H = s->cam.height;
  const size_t n = (size_t)4 * W * H;
  pvImage *first = NULL, *im = NULL;
  pvImageNew(W, H, &im);
  pvImageNew(W, H, &first);
  int rc = PV_OK;
  if (!first || !im) {
    rc = PV_ERESOURCE;
    goto out;
  }
  for (int q = 0; q < 3 && !rc; q++) {
    if (!pvSimdPathSupported(paths[q])) continue;
    pvContext e = s->sc;
    e.mode.engine = PV_ENGINE_SIMD;
    e.mode.simdPath = paths[q];
    e.frame.engineFrame = NULL;
    if (!pvEngineOpsOf(PV_ENGINE_SIMD)->walks(&e, NULL, 0)) break; /* refused: nothing to compare */
    for (int pass = r->enginePaths ? 1 : 0; pass < 2 && !rc; pass++) {
      pvStats es;
      pvImage *out = r->enginePaths || pass ? im : first;
      if ((rc = pvRender(&e, pass ? fc->threads : 1, out, &es))) break;
      if (out == first) {
        if (es.lostRays > st->lostRays) r->engineLost += es.lostRays - st->lostRays;
        apartFrom(first->rgba, ref->rgba, n, PVH_FUZZ_ENGINE_TOL, &r->engineBad, &r->engineApart,
                  &r->engineMax);
      } else {
        for (size_t p = 0; p < n; p += 4)
          if (memcmp(first->rgba + p, out->rgba + p, 4 * sizeof(float)) != 0) r->enginesDiffer++;
      }
    }
    r->enginePaths++;
  }
out:
  pvImageNix(first);
  pvImageNix(im);
  return rc;
}

/* The float engine (the paper's mode, where the processor runs it)
   against the scalar walk's image ref and counts st, within a tolerance:
   at 1 and fc->threads threads, which must give the same bits. */
static int checkFloatEngine(const pvhFuzzCase *fc, const pvImage *ref, const pvStats *st, pvhFuzzResult *r) {
  const pvhScene *s = &fc->s;
  pvContext e = s->sc;
  e.mode.engine = PV_ENGINE_SIMD_FLOAT;
  e.mode.simdPath = PV_SIMD_AUTO;
  e.frame.engineFrame = NULL;
  if (!pvEngineOpsOf(PV_ENGINE_SIMD_FLOAT)->walks(&e, NULL, 0)) return PV_OK;
  const int W = s->cam.width, H = s->cam.height;
  const size_t n = (size_t)4 * W * H;
  pvImage *a = NULL, *b = NULL;
  pvImageNew(W, H, &b);
  pvImageNew(W, H, &a);
  pvStats sa, sb;
  int rc = PV_OK;
  if (!a || !b) {
    rc = PV_ERESOURCE;
    goto out;
  }
  if ((rc = pvRender(&e, 1, a, &sa)) || (rc = pvRender(&e, fc->threads, b, &sb))) goto out;
  r->floatRan = 1;
  if (sa.lostRays > st->lostRays) r->floatLost += sa.lostRays - st->lostRays;
  apartFrom(a->rgba, ref->rgba, n, PVH_FUZZ_FLOAT_TOL, &r->floatBad, &r->floatApart, &r->floatMax);
  for (size_t p = 0; p < n; p += 4)
    if (memcmp(a->rgba + p, b->rgba + p, 4 * sizeof(float)) != 0) r->floatDiffer++;
out:
  pvImageNix(a);
  pvImageNix(b);
  return rc;
}

int pvhFuzzCaseCheck(pvhFuzzCase *fc, int againstReference, pvhFuzzResult *r) {
  pvhScene *s = &fc->s;
  const pvContext *sc = &s->sc;
  const int W = s->cam.width, H = s->cam.height;
  pvImage *im1 = NULL, *im2 = NULL;
  pvImageNew(W, H, &im2);
  pvImageNew(W, H, &im1);
  pvStats st1, st2;
  int rc = PV_OK;
  memset(r, 0, sizeof *r);
  r->lostRef = r->stuckRef = -1;
  r->firstBad = r->firstLost = r->firstStuck = -1;
  if (!im1 || !im2) {
    rc = PV_ERESOURCE;
    goto out;
  }
  if ((rc = pvRender(sc, 1, im1, &st1))) goto out;
  if ((rc = pvRender(sc, fc->threads, im2, &st2))) goto out;
  r->rays = st1.pixelsTotal;
  r->covered = st1.pixelsCovered;
  r->lost = st1.lostRays;
  r->stuck = st1.stuckRays;
  for (long p = 0; p < (long)W * H; p++) {
    const float *x = im1->rgba + 4 * p;
    int bad = 0;
    for (int c = 0; c < 4; c++)
      if (!(x[c] >= 0 && x[c] <= 1)) bad = 1;
    if (bad && r->badPixels++ == 0) r->firstBad = p;
    if (memcmp(x, im2->rgba + 4 * p, 4 * sizeof(float)) != 0) r->threadsDiffer++;
  }
  if ((rc = checkEngines(fc, im1, &st1, r))) goto out;
  if ((rc = checkFloatEngine(fc, im1, &st1, r))) goto out;
  if (againstReference && fc->sound) {
    /* every centre ray walked with the scene's intersect and sampling,
       traced by Embree, compared crossing by crossing (validate.c) */
    pvrFaceBVH *ref = NULL;
    pvrPath path;
    long cap = 1024;
    pvCrossing *rec = pvMalloc((size_t)cap, sizeof *rec, "fuzz walk records");
    pvrPathInit(&path);
    if (!rec) {
      rc = PV_ERESOURCE;
      goto out;
    }
    if ((rc = pvrFaceBVHNew(s->grid, PVR_DIAG_AC, &ref))) {
      free(rec);
      goto out;
    }
    r->lostRef = r->stuckRef = 0;
    for (int y = 0; y < H && !rc; y++)
      for (int x = 0; x < W && !rc; x++) {
        pvWalkResult ray;
        long nrec;
        double dir[3];
        pvrRayCmp cmp;
        const size_t p = (size_t)y * W + x;
        pvCameraRay(&s->cam, x + 0.5, y + 0.5, dir);
        for (int again = 0; again < 2; again++) {
          if (pvSimdWalks(sc)) /* the scalar engine's walk: the lane core's one lane */
            pvSimdScalarRay(sc, NULL, sc->frame.ib, p, s->cam.eye, dir, &ray, rec, cap, &nrec);
          else if (pvContextFaithful(sc))
            pvWalkPixel(sc, x, y, &ray, rec, cap, &nrec);
          else
            pvWalkModesRay(sc, sc->frame.ib, p, s->cam.eye, dir, &ray, rec, cap, &nrec);
          if (nrec < cap) break;
          pvCrossing *nr = realloc(rec, (size_t)(4 * cap) * sizeof *nr);
          if (!nr) {
            rc = pvErrSet(PV_ERESOURCE, "fuzz: out of memory for walk records");
            break;
          }
          rec = nr;
          cap *= 4;
        }
        if (rc || (rc = pvrTraceRay(ref, s->cam.eye, dir, &path))) break;
        if ((rc = pvrCompareRay(s->grid, &ray, rec, nrec, &path, &cmp, NULL))) break;
        /* a path Embree's hits do not make consistent (from an eye inside
           the grid, through a fold) keeps nothing to compare with */
        if (path.inconsistent) {
          r->refInconsistent++;
          continue;
        }
        if (cmp.cls == PVR_LOST && r->lostRef++ == 0) r->firstLost = (long)p;
        if (cmp.graze) {
          r->grazeTies++;
          if (cmp.grazeRatio > r->grazeMax) r->grazeMax = cmp.grazeRatio;
        }
        if (ray.stuck && r->stuckRef++ == 0) r->firstStuck = (long)p;
      }
    pvrPathFree(&path);
    pvrFaceBVHNix(ref);
    free(rec);
  }
out:
  pvImageNix(im1);
  pvImageNix(im2);
  return rc;
}

const char *pvhFuzzCaseViolation(const pvhFuzzCase *fc, const pvhFuzzResult *r, int exits) {
  if (r->badPixels) return "a pixel not finite or outside [0, 1]";
  if (r->threadsDiffer) return "the image differs between 1 and several threads";
  if (exits && fc->sound && (r->stuckRef >= 0 ? r->stuckRef : r->stuck) > 0)
    return "a walk reached the step bound on a sound grid";
  if (exits && r->lostRef > 0) return "a ray lost that the Embree reference keeps inside the grid";
  if (r->engineBad) return "the SIMD engine's pixel not finite or outside [0, 1]";
  if (r->enginesDiffer) return "the SIMD engine's image differs between instruction sets or thread counts";
  if (fc->sound && r->engineApart > 0)
    return "the SIMD engine's image apart from the scalar walk's on a sound grid";
  if (exits && fc->sound && r->engineLost > 0) return "the SIMD engine loses a ray the scalar walk keeps";
  if (r->floatBad) return "the float engine's pixel not finite or outside [0, 1]";
  if (r->floatDiffer) return "the float engine's image differs between thread counts";
  if (exits && fc->sound && r->floatLost > 0) return "the float engine loses a ray the scalar walk keeps";
  return NULL;
}
