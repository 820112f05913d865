/*
** segpreview.c -- a preview of recorded segments (segments.h) under
** another transfer function: what a slider drag shows before the exact
** compositing (segments.c) follows, within PV_PREVIEW_TOL of it.
**
** The same pre-integration (preint.c), tabulated and in float lanes,
** eight crossings at once over a scanline's crossings (fline: values and
** weights as floats) without branches: each crossing's end is located in
** the table of the transfer function's pieces (a bin index and one step,
** as pvPreintLocate) and its colour and sigma interpolated there; each
** segment, from the end before it (a ray's first crossing has weight 0 and
** adds nothing), is composited in one part when no transfer point lies
** between its ends and in two, cut at the point, when one does
** (pvPreintSegmentEnds' cut), each part by pvPreintAlpha's and pvPreintK's
** series in float, shortened to order 7 and 5.  A segment those do not
** cover (a part deeper than PV_PREVIEW_DEEP, more than one point inside,
** an end in a bin with more than one point, or not finite) is composited
** exactly, in double, from the recorded ends (pvPreintSegment).  Then each
** ray's segments are composited front to back as the walk does.  Rays
** without an end where the table differs from the one of the last exact
** image take that image's pixel (exact).  No fused multiply-add (the file
** is built with -ffp-contract=off): the AVX2 and the baseline clone give
** the same bits.  What it leaves out of the exact compositing: the
** series' higher terms, float rounding, and the depth past
** PV_PREINT_DEPTH_END (under exp(-40)).
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mproc.h"
#include "pvbase.h"
#include "pvolvis.h"
#include "pvprivate.h"
#include "pvwalk.h"
#include "segments.h"

typedef float v8f __attribute__((vector_size(32)));
typedef int v8i __attribute__((vector_size(32)));
#define LANES 8
/* previewRays built three times: x86-64-v4 (AVX-512: the same 8-float lanes, with
   32 vector registers: fewer spills), AVX2 and the baseline, the copy this
   processor runs picked at load; the same bits from each (plain IEEE
   operations, no contraction).  Under ThreadSanitizer the baseline only
   (pvbase.h, PV_CLONES_AVX2). */
#if defined(__SANITIZE_THREAD__)
#define PREVIEW_CLONES
#else
#define PREVIEW_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#endif
/* two vectors' lanes picked by constant indices (GCC's and clang's
   builtins) */
#if defined(__clang__)
#define SHUF(a, b, ...) __builtin_shufflevector(a, b, __VA_ARGS__)
#else
#define SHUF(a, b, ...) __builtin_shuffle(a, b, (v8i){__VA_ARGS__})
#endif
#define CHUNK 512 /* crossings per pass (a multiple of LANES) */
#define ROW   16  /* floats in a piece's row */

/* The table: the pieces of the transfer function (pvPreint's merged
   points: sigma and colour linear between neighbours) and a bin index
   that finds a value's piece.  Piece c holds the values with c points at
   or below them (0 .. n; 0 and n constant, beyond the points); its row:
   the value where it starts, sigma there and its slope, colour (3) there
   and its slope (3), then point c (the one that ends it): its value,
   sigma and colour (3), and 2 unused.  bin[b]: the points at or below the
   bin's start, -1 where more than one lies in the bin.  col: the same
   rows by column, pieces 0 .. 7 and 8 .. 15 in two vectors (at most
   COL_PIECES pieces): a lane's float of its piece's row picked by one
   permutation (two with more than 8 pieces) instead of a load and a
   transposition. */
#define COL_PIECES 16
#define COL_FIELDS 14 /* the row's floats the lanes read */
typedef struct {
  v8f col[COL_FIELDS][2];
  float lo, scale, x0, x1;
  int n, nb;
  int *bin;
  float xs[2 * PV_TF_MAXPOINTS]; /* the points' values */
  float (*row)[ROW];
} previewTable;

static int tableBuild(const pvPreint *pi, previewTable *t) {
  const int n = pi->n;
  memset(t, 0, sizeof *t);
  t->n = n;
  t->nb = PV_PREVIEW_BINS;
  t->row = aligned_alloc(64, (size_t)(n + 1) * sizeof *t->row);
  t->bin = malloc((size_t)t->nb * sizeof *t->bin);
  if (!t->row || !t->bin) {
    free(t->row);
    free(t->bin);
    return pvErrSet(PV_ERESOURCE, "preview table: no memory for %d points", n);
  }
  memset(t->row, 0, (size_t)(n + 1) * sizeof *t->row);
  memset(t->bin, 0, (size_t)t->nb * sizeof *t->bin);
  if (n < 1) return PV_OK;
  t->x0 = t->lo = (float)pi->x[0];
  t->x1 = (float)pi->x[n - 1];
  t->scale = n > 1 ? (float)(t->nb / (pi->x[n - 1] - pi->x[0])) : 0;
  for (int c = 0; c < n; c++) t->xs[c] = (float)pi->x[c];
  for (int c = 0; c <= n; c++) {
    float *r = t->row[c];
    const int q = c == 0 ? 0 : c - 1, in = c > 0 && c < n;
    r[0] = (float)pi->x[q];
    r[1] = (float)pi->sig[q];
    r[2] = in ? (float)pi->sigSlope[q] : 0;
    for (int a = 0; a < 3; a++) {
      r[3 + a] = (float)pi->rgb[q][a];
      r[6 + a] = in ? (float)pi->rgbSlope[q][a] : 0;
    }
    const int e = c < n ? c : n - 1;
    r[9] = c < n ? (float)pi->x[e] : HUGE_VALF;
    r[10] = (float)pi->sig[e];
    for (int a = 0; a < 3; a++) r[11 + a] = (float)pi->rgb[e][a];
    if (c < COL_PIECES)
      for (int k = 0; k < COL_FIELDS; k++) t->col[k][c / 8][c % 8] = r[k];
  }
  /* bins over the points' range in float, as the lanes find them */
  int c = 0;
  for (int b = 0; b < t->nb; b++) {
    const float v = n > 1 ? t->lo + b / t->scale : t->lo;
    const float vn = n > 1 && b + 1 < t->nb ? t->lo + (b + 1) / t->scale : HUGE_VALF;
    while (c < n && (float)pi->x[c] <= v) c++;
    int cn = c;
    while (cn < n && (float)pi->x[cn] <= vn) cn++;
    t->bin[b] = cn - c > 1 ? -1 : c;
  }
  return PV_OK;
}

static inline __attribute__((always_inline)) v8f vsel(v8i m, v8f a, v8f b) {
  return (v8f)(((v8i)a & m) | ((v8i)b & ~m));
}
static inline __attribute__((always_inline)) v8f vmin(v8f a, v8f b) { return vsel(a < b, a, b); }
static inline __attribute__((always_inline)) v8f vmax(v8f a, v8f b) { return vsel(a > b, a, b); }

/* Rows i[0..7] of the table, transposed: out[c] lane l = row i[l]'s
   float c (c < 14). */
static inline __attribute__((always_inline)) void gatherRows(const float (*row)[ROW], v8i i, v8f out[16]) {
  int ix[LANES];
  v8f rows[2][8];
  memcpy(ix, &i, sizeof ix); /* the indices as plain ints: one load each */
  for (int l = 0; l < 8; l++) {
    const float *p = row[ix[l]]; /* rows 64-byte aligned */
    rows[0][l] = *(const v8f *)p;
    rows[1][l] = *(const v8f *)(p + 8);
  }
  for (int half = 0; half < 2; half++) {
    const v8f *r = rows[half];
    const v8f t0 = SHUF(r[0], r[1], 0, 8, 1, 9, 4, 12, 5, 13);
    const v8f t1 = SHUF(r[0], r[1], 2, 10, 3, 11, 6, 14, 7, 15);
    const v8f t2 = SHUF(r[2], r[3], 0, 8, 1, 9, 4, 12, 5, 13);
    const v8f t3 = SHUF(r[2], r[3], 2, 10, 3, 11, 6, 14, 7, 15);
    const v8f t4 = SHUF(r[4], r[5], 0, 8, 1, 9, 4, 12, 5, 13);
    const v8f t5 = SHUF(r[4], r[5], 2, 10, 3, 11, 6, 14, 7, 15);
    const v8f t6 = SHUF(r[6], r[7], 0, 8, 1, 9, 4, 12, 5, 13);
    const v8f t7 = SHUF(r[6], r[7], 2, 10, 3, 11, 6, 14, 7, 15);
    const v8f u0 = SHUF(t0, t2, 0, 1, 8, 9, 4, 5, 12, 13);
    const v8f u1 = SHUF(t0, t2, 2, 3, 10, 11, 6, 7, 14, 15);
    const v8f u2 = SHUF(t1, t3, 0, 1, 8, 9, 4, 5, 12, 13);
    const v8f u3 = SHUF(t1, t3, 2, 3, 10, 11, 6, 7, 14, 15);
    const v8f u4 = SHUF(t4, t6, 0, 1, 8, 9, 4, 5, 12, 13);
    const v8f u5 = SHUF(t4, t6, 2, 3, 10, 11, 6, 7, 14, 15);
    const v8f u6 = SHUF(t5, t7, 0, 1, 8, 9, 4, 5, 12, 13);
    const v8f u7 = SHUF(t5, t7, 2, 3, 10, 11, 6, 7, 14, 15);
    v8f *o = out + 8 * half;
    o[0] = SHUF(u0, u4, 0, 1, 2, 3, 8, 9, 10, 11);
    o[1] = SHUF(u1, u5, 0, 1, 2, 3, 8, 9, 10, 11);
    o[2] = SHUF(u2, u6, 0, 1, 2, 3, 8, 9, 10, 11);
    o[3] = SHUF(u3, u7, 0, 1, 2, 3, 8, 9, 10, 11);
    o[4] = SHUF(u0, u4, 4, 5, 6, 7, 12, 13, 14, 15);
    o[5] = SHUF(u1, u5, 4, 5, 6, 7, 12, 13, 14, 15);
    o[6] = SHUF(u2, u6, 4, 5, 6, 7, 12, 13, 14, 15);
    o[7] = SHUF(u3, u7, 4, 5, 6, 7, 12, 13, 14, 15);
  }
}

/* End quantities, one array each (per crossing of a pass): the value,
   sigma, colour (3), its piece (as a float), the point that ends the piece
   (value, sigma, colour (3)), and 1 where the lanes cannot follow it (a
   value not finite, or in a bin with more than one point). */
enum { E_V, E_SIG, E_C, E_K = E_C + 3, E_PX, E_PSIG, E_PC, E_ODD = E_PC + 3, E_N };
/* A segment's: 1 - alpha (what passes it; -1: composited exactly), the
   colour it adds (3). */
enum { G_A, G_E, G_N = G_E + 3 };

typedef struct {
  float e[E_N][CHUNK + LANES]; /* e[.][0]: the end before the pass */
  float g[G_N][CHUNK];
} previewScratch;

/* The ends of crossings v[0 .. n) (n <= CHUNK, a multiple of LANES read:
   the arrays are padded) into s->e[.][1 ..]: pvPreintLocate and
   pvPreintEndSet in the lanes. */
static inline __attribute__((always_inline)) void endsOf(const previewTable *t, const float *v, int n,
                                                         previewScratch *s) {
  const v8f zero = {0};
  const v8f x0 = zero + t->x0, x1 = zero + t->x1, lo = zero + t->lo, scale = zero + t->scale;
  const v8i top = (v8i){0} + (t->nb - 1), none = (v8i){0};
  const int n1 = t->n;
  for (int j = 0; j < n; j += LANES) {
    v8f x;
    memcpy(&x, v + j, sizeof x);
    const v8i fin = (x - x) == zero; /* neither NaN nor infinite */
    const v8f xc = vsel(fin, vmin(vmax(x, x0), x1), x0);
    v8i c, odd = ~fin;
    if (n1 <= PV_PREVIEW_SCAN) {
      /* few points: counted in the lanes (a NaN counts none) */
      c = none;
      for (int r = 0; r < n1; r++) c -= (v8i)((zero + t->xs[r]) <= x);
    } else {
      const v8f u = (xc - lo) * scale;
      v8i b = __builtin_convertvector(u, v8i);
      b = (v8i)vsel(b > top, (v8f)top, (v8f)b);
      b = (v8i)vsel(b < none, (v8f)none, (v8f)b);
      v8i cnt;
      for (int l = 0; l < LANES; l++) cnt[l] = t->bin[b[l]];
      odd |= cnt < none;
      cnt = (v8i)vsel(cnt < none, (v8f)none, (v8f)cnt);
      /* one step either way (pvPreintLocate's): point cnt (inf past the
         last) and point cnt - 1 (where the piece starts) */
      v8f xn, xl;
      for (int l = 0; l < LANES; l++) {
        xn[l] = t->row[cnt[l]][9];
        xl[l] = t->row[cnt[l]][0];
      }
      c = cnt - (v8i)(xn <= x) + (v8i)((cnt > none) & (xl > x)); /* a true comparison is -1 */
    }
    c = (v8i)vsel(x < x0, (v8f)none, (v8f)c);
    c = (v8i)vsel(x >= x1, (v8f)((v8i){0} + n1), (v8f)c);
    c = (v8i)vsel(fin, (v8f)c, (v8f)none);
    v8f r[16];
#if !defined(__clang__)
    /* GCC's shuffle by a variable mask: vpermps (AVX2), vpermt2ps
       (AVX-512) */
    if (n1 + 1 <= 8)
      for (int k = 0; k < COL_FIELDS; k++) r[k] = __builtin_shuffle(t->col[k][0], c);
    else if (n1 + 1 <= COL_PIECES)
      for (int k = 0; k < COL_FIELDS; k++) r[k] = __builtin_shuffle(t->col[k][0], t->col[k][1], c);
    else
#endif
      gatherRows(t->row, c, r);
    const v8f dv = vsel(fin, x, x0) - r[0];
    float *o = &s->e[0][0] + 1 + j;
#define PUT(k, val)                                                                                          \
  do {                                                                                                       \
    const v8f put_ = (val);                                                                                  \
    memcpy(o + (size_t)(k) * (CHUNK + LANES), &put_, sizeof(v8f));                                           \
  } while (0)
    PUT(E_V, x);
    PUT(E_SIG, r[1] + dv * r[2]);
    for (int a = 0; a < 3; a++) PUT(E_C + a, r[3 + a] + dv * r[6 + a]);
    PUT(E_K, __builtin_convertvector(c, v8f));
    PUT(E_PX, r[9]);
    PUT(E_PSIG, r[10]);
    for (int a = 0; a < 3; a++) PUT(E_PC + a, r[11 + a]);
    PUT(E_ODD, vsel(odd, zero + 1, zero));
#undef PUT
  }
}

/* One part of a segment in the lanes (pvPreintPart): colour ca -> cb,
   sigma sa -> sb over length h; its alpha and colour (3). */
static inline __attribute__((always_inline)) void partOf(v8f sa, v8f sb, const v8f ca[3], const v8f cb[3],
                                                         v8f h, v8f *alpha, v8f e[3], v8f *depth) {
  const v8f A = sa * h, B = 0.5f * (sb - sa) * h, d = A + B;
  /* pvPreintAlpha's and pvPreintK's series, to order 7 and 5 (their
     remainders below 4e-10 and 3e-7 at PV_PREVIEW_DEEP) */
  const v8f al =
      d * (1 - d * (1.0f / 2) *
                   (1 - d * (1.0f / 3) *
                            (1 - d * (1.0f / 4) *
                                     (1 - d * (1.0f / 5) * (1 - d * (1.0f / 6) * (1 - d * (1.0f / 7)))))));
  const v8f r0 = B * (2.0f / 3 + B * (-2.0f / 5 + B * (1.0f / 7 + B * (-1.0f / 27 + B * (1.0f / 132)))));
  const v8f r1 = 1.0f / 2 + B * (-3.0f / 4 + B * (5.0f / 12 + B * (-7.0f / 48 + B * (3.0f / 80))));
  const v8f r2 = -1.0f / 3 + B * (2.0f / 5 + B * (-3.0f / 14 + B * (2.0f / 27)));
  const v8f r3 = 1.0f / 8 + B * (-5.0f / 36 + B * (7.0f / 96));
  const v8f r4 = -1.0f / 30 + B * (1.0f / 28);
  const v8f K = r0 + A * (r1 + A * (r2 + A * (r3 + A * (r4 + A * (1.0f / 144)))));
  const v8i some = d > 0;
  *alpha = vsel(some, al, (v8f){0});
  for (int a = 0; a < 3; a++) e[a] = vsel(some, ca[a] * al + (cb[a] - ca[a]) * K, (v8f){0});
  *depth = d;
}

/* The segments of the pass: crossing j's from end j - 1 (s->e[.][j]) to
   end j (s->e[.][j + 1]) with weight w[j]: in one part with no point
   between its ends, in two with one (cut at it, as pvPreintSegmentEnds
   cuts), else (more points, deep, or an odd end) marked for the exact
   compositing. */
static inline __attribute__((always_inline)) void segmentsOf(const float *w, int n, previewScratch *s) {
  const v8f zero = {0};
  for (int j = 0; j < n; j += LANES) {
#define GET(k, off, var)                                                                                     \
  v8f var;                                                                                                   \
  memcpy(&var, &s->e[k][j + (off)], sizeof var)
    GET(E_V, 0, vf);
    GET(E_V, 1, vb);
    GET(E_SIG, 0, sf);
    GET(E_SIG, 1, sb);
    GET(E_K, 0, kf);
    GET(E_K, 1, kb);
    GET(E_ODD, 0, of);
    GET(E_ODD, 1, ob);
    v8f wt;
    memcpy(&wt, w + j, sizeof wt);
    const v8f k = kb - kf;
    const v8i one = k != zero, up = k > zero;
    /* the point between: the front's piece's end going up, the back's
       going down */
    v8f cf[3], cb[3], cp[3];
    for (int a = 0; a < 3; a++) {
      GET(E_C + a, 0, f_);
      GET(E_C + a, 1, b_);
      GET(E_PC + a, 0, pf_);
      GET(E_PC + a, 1, pb_);
      cf[a] = f_;
      cb[a] = b_;
      cp[a] = vsel(one, vsel(up, pf_, pb_), b_);
    }
    GET(E_PX, 0, pxf);
    GET(E_PX, 1, pxb);
    GET(E_PSIG, 0, psf);
    GET(E_PSIG, 1, psb);
    const v8f xp = vsel(up, pxf, pxb), sp = vsel(one, vsel(up, psf, psb), sb);
    const v8f frac = vsel(one, (xp - vf) / vsel(one, vb - vf, zero + 1), zero + 1);
    const v8f w1 = wt * frac, w2 = vsel(one, wt - w1, zero);
    v8f a1, a2 = zero, e1[3], e2[3] = {zero, zero, zero}, d1, d2 = zero;
    partOf(sf, sp, cf, cp, w1, &a1, e1, &d1);
    /* the second part only where a lane has a point between its ends
       (else w2 = 0 in every lane, and partOf's alpha, colour and depth
       are 0: the same numbers) */
    int cut = 0;
    for (int l = 0; l < LANES; l++) cut |= one[l];
    if (cut) partOf(sp, sb, cp, cb, w2, &a2, e2, &d2);
    const v8f t1 = 1 - a1;
    const v8f keep = t1 - t1 * a2;
    const v8i pos = wt > zero;
    const v8i exact = pos & ((vmax(k, zero - k) > 1.5f) | (of > zero) | (ob > zero) |
                             (vmax(d1, vmax(d2, vmax(sf * w1, sp * w2))) > PV_PREVIEW_DEEP));
    const v8f kp = vsel(pos, keep, zero + 1);
    const v8f ka = vsel(exact, zero - 1, kp);
    memcpy(&s->g[G_A][j], &ka, sizeof ka);
    for (int a = 0; a < 3; a++) {
      const v8f e = vsel(pos, e1[a] + t1 * e2[a], zero);
      memcpy(&s->g[G_E + a][j], &e, sizeof e);
    }
#undef GET
  }
}

/* The crossings v, w [0, n) of rays cnt[0 .. nray) (their ends in order;
   ex the same in double) composited: out[q] = rgb, T of ray q. */
PREVIEW_CLONES static void previewRays(const previewTable *t, const pvPreint *pi, const pvSegEnd *ex,
                                       const float *v, const float *w, const uint32_t *cnt, int nray,
                                       double (*out)[4], previewScratch *s, long *exactN) {
  size_t total = 0;
  long nx = 0;
  for (int q = 0; q < nray; q++) total += cnt[q];
  int q = 0;
  uint32_t left = 0;
  float acc[3] = {0, 0, 0}, T = 1;
  while (q < nray && cnt[q] == 0) {
    out[q][0] = out[q][1] = out[q][2] = 0;
    out[q][3] = 1;
    q++;
  }
  if (q < nray) left = cnt[q];
  for (size_t k0 = 0; k0 < total; k0 += CHUNK) {
    const int n = total - k0 < CHUNK ? (int)(total - k0) : CHUNK;
    const int nv = (n + LANES - 1) / LANES * LANES;
    const float *vp = v + k0, *wp = w + k0;
    float vb[CHUNK], wb[CHUNK];
    if (nv > n) {
      /* the last pass's lanes past the end: padded (weight 0) */
      memcpy(vb, vp, (size_t)n * sizeof *vb);
      memcpy(wb, wp, (size_t)n * sizeof *wb);
      for (int j = n; j < nv; j++) vb[j] = t->x0, wb[j] = 0;
      vp = vb;
      wp = wb;
    }
    if (k0 == 0)
      for (int k = 0; k < E_N; k++) s->e[k][0] = 0; /* before the first ray's entry: weight 0 */
    else
      for (int k = 0; k < E_N; k++) s->e[k][0] = s->e[k][CHUNK];
    endsOf(t, vp, nv, s);
    segmentsOf(wp, nv, s);
    /* front to back along each ray (pvPreintAdd's sums) */
    for (int j = 0; j < n; j++) {
      const float keep = s->g[G_A][j];
      if (keep >= 0) {
        acc[0] += T * s->g[G_E][j];
        acc[1] += T * s->g[G_E + 1][j];
        acc[2] += T * s->g[G_E + 2][j];
        T *= keep;
      } else {
        /* deep: the exact segment (preint.c) from the recorded ends */
        const size_t k = k0 + j;
        nx++;
        double rgb[3], a, d;
        pvPreintSegment(pi, ex[k - 1].v, ex[k].v, ex[k].wt, PV_PREINT_DEPTH_END, rgb, &a, &d);
        acc[0] += T * (float)rgb[0];
        acc[1] += T * (float)rgb[1];
        acc[2] += T * (float)rgb[2];
        T *= (float)(1 - a);
      }
      if (--left == 0) {
        out[q][0] = acc[0];
        out[q][1] = acc[1];
        out[q][2] = acc[2];
        out[q][3] = T;
        acc[0] = acc[1] = acc[2] = 0;
        T = 1;
        for (q++; q < nray && cnt[q] == 0; q++) {
          out[q][0] = out[q][1] = out[q][2] = 0;
          out[q][3] = 1;
        }
        if (q < nray) left = cnt[q];
      }
    }
  }
  *exactN += nx;
}

typedef struct {
  const pvSegments *sg;
  const previewTable *t;
  pvImage *im;
  double *cpu;
  double lo, hi;      /* the values where the table changed since the last exact image */
  long *rays, *exact; /* per thread: rays composited, segments of them composited exactly */
  int failed;
} previewOut;

static void previewLoop(const pvContext *shared, previewOut *o) {
  const int id = m_get_myid();
  const double c0 = pvClockThreadCPU();
  const pvContext sc = *shared;
  const pvSegments *sg = o->sg;
  const int nr = sg->nr, W = sg->width;
  const double lo = o->lo, hi = o->hi;
  double(*res)[4] = malloc((size_t)W * nr * sizeof *res);
  int *todo = malloc((size_t)W * sizeof *todo);
  previewScratch *s = aligned_alloc(64, sizeof *s);
  long rays = 0, exact = 0;
  unsigned y;
  while ((y = m_next()) < (unsigned)sg->height) {
    if (sc.cancel && __atomic_load_n(sc.cancel, __ATOMIC_RELAXED)) continue;
    if (!res || !todo || !s) {
      __atomic_store_n(&o->failed, 1, __ATOMIC_RELAXED);
      continue;
    }
    float *row = o->im->rgba + (size_t)4 * W * y;
    const uint32_t *cnt = sg->count[y];
    size_t lineEnds = 0;
    for (int q = 0; q < W * nr; q++) lineEnds += cnt[q];
    const float *fv = sg->fline[y], *fw = fv ? fv + lineEnds : NULL;
    size_t e = 0;
    int ntodo = 0;
    /* runs of pixels to composite: their crossings are contiguous */
    for (int x = 0; x < W;) {
      const size_t r0 = ((size_t)y * W + x) * nr;
      if (pvSegPixelKept(sg, r0, lo, hi)) {
        memcpy(row + 4 * x, sg->last + 4 * r0 / nr, 4 * sizeof(float));
        for (int k = 0; k < nr; k++) e += cnt[(size_t)x * nr + k];
        x++;
        continue;
      }
      int x1 = x;
      size_t e1 = e;
      for (; x1 < W; x1++) {
        if (pvSegPixelKept(sg, ((size_t)y * W + x1) * nr, lo, hi)) break;
        todo[ntodo++] = x1;
        for (int k = 0; k < nr; k++) e1 += cnt[(size_t)x1 * nr + k];
      }
      previewRays(o->t, sc.preint, sg->line[y] + e, fv + e, fw + e, cnt + (size_t)x * nr, (x1 - x) * nr,
                  res + (size_t)(ntodo - (x1 - x)) * nr, s, &exact);
      rays += (long)(x1 - x) * nr;
      e = e1;
      x = x1;
    }
    pvSegPixelsPut(row, todo, ntodo, (const double(*)[4])res, nr);
  }
  free(res);
  free(todo);
  free(s);
  o->rays[id] = rays;
  o->exact[id] = exact;
  o->cpu[id] = pvClockThreadCPU() - c0;
}

int pvSegmentsPreview(pvSegments *sg, const pvContext *sc, int threads, pvImage *im, pvStats *st) {
  int rc;
  previewOut o;
  previewTable t;
  if ((rc = pvSegFrameCheck(sg, sc, threads, im))) return rc;
  const double t0 = pvClockWall();
  if ((rc = tableBuild(sc->preint, &t))) return rc;
  memset(&o, 0, sizeof o);
  o.sg = sg;
  o.t = &t;
  o.im = im;
  o.cpu = pvCalloc((size_t)threads, sizeof *o.cpu, "thread statistics");
  o.rays = pvCalloc((size_t)threads, sizeof *o.rays, "thread statistics");
  o.exact = pvCalloc((size_t)threads, sizeof *o.exact, "thread statistics");
  pvSegChangedRange(&sg->lastTable, sc->preint, &o.lo, &o.hi);
  rc = !o.cpu || !o.rays || !o.exact || m_set_procs(threads) != 0 || m_fork(previewLoop, sc, &o) != 0 ||
               o.failed
           ? PV_ERESOURCE
           : PV_OK;
  const double t1 = pvClockWall();
  free(t.row);
  free(t.bin);
  long rays = 0, exact = 0;
  if (!rc) {
    *st = sg->rec;
    st->cpu_s = 0;
    for (int k = 0; k < threads; k++) st->cpu_s += o.cpu[k], rays += o.rays[k], exact += o.exact[k];
  }
  free(o.cpu);
  free(o.rays);
  free(o.exact);
  if (rc) return rc;
  pvSegStatsFinish(st, threads, t1 - t0);
  st->itembuf_s = 0;
  st->itembufCached = 1;
  /* what ran: this tabulated compositing in float lanes, not the walk */
  snprintf(st->engine, sizeof st->engine, "%s", "preview");
  snprintf(st->precision, sizeof st->precision, "%s", "float");
#if defined(__SANITIZE_THREAD__)
  snprintf(st->isa, sizeof st->isa, "%s", "baseline"); /* PREVIEW_CLONES: the baseline copy only */
#else
  snprintf(st->isa, sizeof st->isa, "%s",
           __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                   __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
                   __builtin_cpu_supports("avx512cd")
               ? "x86-64-v4"
           : __builtin_cpu_supports("avx2") ? "avx2"
                                            : "baseline");
#endif
  st->lanes = LANES;
  sg->lastRays = rays;
  sg->previewExact = exact;
  return PV_OK;
}
