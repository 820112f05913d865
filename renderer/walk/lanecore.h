/*
** lanecore.h -- the SIMD engines' walk step, written once over a lane type
** and width: every lane one ray, refilled from the scanline's next pixel.
** Included once per instantiation by an engine (simdwalk.c: double lanes,
** 4 on AVX2, 2 on SSE2, 1; simdfloat.c: 8 float lanes on AVX2, the
** paper's walk; simdfwt.c: 8 float lanes on AVX2 and AVX-512, the
** watertight walk) with
**   LC_T      the lanes' element type (double or float), LC_IT the integer
**             lane of the same size (long long or int32_t), LC_F32 1 for float
**   LC_W      the lane count, LC_AVX2 1 for AVX2 intrinsics (256 bits)
**   LC_FMA    1: fused multiply-adds (float only)
**   LC_NAME   the functions' suffix, LC_TARGET their target
**   LC_CTX    the engine's per-scanline context (the fields read here)
**   LC_ISCALE the lanes keep point and plane indices times this (1 or 4)
**   LC_PLANE(C, f, fi, p0, out): face f's plane (fi its family index, p0
**             the cell's first point, both unscaled): the planes' hook
**   LC_WT     1: the watertight walk too (lanewt.h); LC_PAPER 0: not the
**             paper's (lanepaper.h; default 1)
**   LC_MB     1: a multi-block scene (laneblock.h: the lanes' indices into
**             every block's stores, C->lb the blocks; each lane carries its
**             block's shape, gd, and is handed over at a linked face,
**             lanedrive.h's handover); 0 or unset: one grid
** and optional hooks: LC_RAY(C, x, s, dir) pixel x's ray s of C->side^2
** (default the camera's), LC_REL(C) whether the lanes read the frame's
** planes (default C->rel), LC_PLANEIDX 0 (the lanes keep no plane
** indices), LC_WTRAY(C, x, s) that ray in ray space (default pvWtRaySet),
** LC_EXP(x, m) the paper's compositing's exponential in the lanes m
** (default vexp; expLibm: libm's expf as the scalar walk takes it).
** Here: the vector operations (select, loads, gathers, exponential), the
** face pieces both walks read (a face's plane in every lane, its corners,
** the bilinear value at the exit); lanedrive.h: a lane's pixel, entry, the
** step bound, the step into the neighbour, the refill and the scanline
** driver; lanepaper.h: the paper's step and compositing; lanewt.h: the
** watertight step.  A lane's numbers are its own, so every width gives
** the same bits; where the double and float engines' arithmetic differs
** (the quadratic's roots, the float engines' near ties, the float
** watertight exit and compositing) the type decides.
** Not a header of its own: no include guard.
*/

#ifndef LC_MB
#define LC_MB 0
#define LC_MB_OWN
#endif

#define LCF(x)        LC_CAT(x, LC_NAME)
#define LC_CAT(a, b)  LC_CAT2(a, b)
#define LC_CAT2(a, b) a##b
#define LC_FN         static inline LC_TARGET __attribute__((always_inline))

typedef LC_T LCF(vt) __attribute__((vector_size(sizeof(LC_T) * LC_W)));
typedef LC_IT LCF(vi) __attribute__((vector_size(sizeof(LC_T) * LC_W)));
/* doubles of the lanes' width (the float watertight step's ray in double) */
typedef double LCF(vd) __attribute__((vector_size(8 * LC_W)));
#define vt         LCF(vt)
#define vi         LCF(vi)
#define vd         LCF(vd)
#define LC_ALL(x)  ((vt){0} + (LC_T)(x))
#define LC_ALLI(x) ((vi){0} + (LC_IT)(x))
/* the sign bit of a lane */
#define LC_SIGN ((LC_IT)(1ULL << (8 * sizeof(LC_T) - 1)))
/* a lane's point or plane index as the lanes keep it, and the element
   offset of its row of 4 */
#define LC_ROW(i) ((i) * (4 / LC_ISCALE))

#if LC_FMA
#define LC_MADD(a, b, c) ((vt)_mm256_fmadd_ps((__m256)(a), (__m256)(b), (__m256)(c)))
#else
#define LC_MADD(a, b, c) ((a) * (b) + (c))
#endif
/* a b - c (the same bits as a * b - c without fusing) */
#define LC_MSUB(a, b, c) LC_MADD(a, b, -(c))

#if LC_AVX2
/* a vector as its 256-bit parts */
#define LC_H (sizeof(vt) / 32)
typedef union {
  vt v;
  vi l;
  __m256 f[LC_H];
  __m256d d[LC_H];
  __m256i i[LC_H];
} LCF(u);
#define LC_EACH _Pragma("GCC unroll 2") for (unsigned h = 0; h < LC_H; h++)
LC_FN vt LCF(sel)(vi m, vt a, vt b) {
  LCF(u) M = {.l = m}, A = {.v = a}, B = {.v = b}, R;
#if LC_F32
  LC_EACH { R.f[h] = _mm256_blendv_ps(B.f[h], A.f[h], M.f[h]); }
#else
  LC_EACH { R.d[h] = _mm256_blendv_pd(B.d[h], A.d[h], M.d[h]); }
#endif
  return R.v;
}
LC_FN int LCF(any)(vi m) {
  LCF(u) M = {.l = m};
  int r = 0;
  LC_EACH { r |= !_mm256_testz_si256(M.i[h], M.i[h]); }
  return r;
}
#else
LC_FN vt LCF(sel)(vi m, vt a, vt b) { return (vt)(((vi)a & m) | ((vi)b & ~m)); }
LC_FN int LCF(any)(vi m) {
  LC_IT r = 0;
  for (int l = 0; l < LC_W; l++) r |= m[l];
  return r != 0;
}
#endif
#if LC_AVX2 && LC_F32
/* (on AVX2 float lanes sel and seli read the mask's sign bit alone: the
   watertight float step's sign-bit masks) */
LC_FN vi LCF(seli)(vi m, vi a, vi b) { return (vi)LCF(sel)(m, (vt)a, (vt)b); }
#else
LC_FN vi LCF(seli)(vi m, vi a, vi b) { return (a & m) | (b & ~m); }
#endif
LC_FN vt LCF(vabs)(vt a) { return (vt)((vi)a & ~LC_ALLI(LC_SIGN)); }

/* The four elements at base + off of each lane (off in elements), as four
   vectors (a row per lane, transposed); from floats into the lanes' type
   (rows4f) or from the lanes' type (rows4). */
/* (the portable loads: lane by lane from base of elements ET) */
#define LC_ROWS_LOOP(ET)                                                                                     \
  do {                                                                                                       \
    *a = *b = *c = *d = (vt){0};                                                                             \
    for (int l = 0; l < LC_W; l++) {                                                                         \
      const ET *P = base + off[l];                                                                           \
      (*a)[l] = P[0], (*b)[l] = P[1], (*c)[l] = P[2], (*d)[l] = P[3];                                        \
    }                                                                                                        \
  } while (0)
LC_FN void LCF(rows4)(const LC_T *base, vi off, vt *a, vt *b, vt *c, vt *d) {
#if LC_AVX2
  LCF(u) A, B, Cc, D;
#if LC_F32
  {
    const float *fb = (const float *)base;
#define LC_ROWF(l) _mm_loadu_ps(fb + (uint32_t)off[l])
    const __m256 r0 = _mm256_insertf128_ps(_mm256_castps128_ps256(LC_ROWF(0)), LC_ROWF(4), 1);
    const __m256 r1 = _mm256_insertf128_ps(_mm256_castps128_ps256(LC_ROWF(1)), LC_ROWF(5), 1);
    const __m256 r2 = _mm256_insertf128_ps(_mm256_castps128_ps256(LC_ROWF(2)), LC_ROWF(6), 1);
    const __m256 r3 = _mm256_insertf128_ps(_mm256_castps128_ps256(LC_ROWF(3)), LC_ROWF(7), 1);
#undef LC_ROWF
    const __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1);
    const __m256 t2 = _mm256_unpacklo_ps(r2, r3), t3 = _mm256_unpackhi_ps(r2, r3);
    A.f[0] = _mm256_shuffle_ps(t0, t2, 0x44);
    B.f[0] = _mm256_shuffle_ps(t0, t2, 0xee);
    Cc.f[0] = _mm256_shuffle_ps(t1, t3, 0x44);
    D.f[0] = _mm256_shuffle_ps(t1, t3, 0xee);
  }
#else
  {
    const double *db = (const double *)base;
    LC_EACH {
      const __m256d r0 = _mm256_loadu_pd(db + off[4 * h]), r1 = _mm256_loadu_pd(db + off[4 * h + 1]);
      const __m256d r2 = _mm256_loadu_pd(db + off[4 * h + 2]), r3 = _mm256_loadu_pd(db + off[4 * h + 3]);
      const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
      const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
      A.d[h] = _mm256_permute2f128_pd(t0, t2, 0x20);
      B.d[h] = _mm256_permute2f128_pd(t1, t3, 0x20);
      Cc.d[h] = _mm256_permute2f128_pd(t0, t2, 0x31);
      D.d[h] = _mm256_permute2f128_pd(t1, t3, 0x31);
    }
  }
#endif
  *a = A.v;
  *b = B.v;
  *c = Cc.v;
  *d = D.v;
#else
  LC_ROWS_LOOP(LC_T);
#endif
}

LC_FN void LCF(rows4f)(const float *base, vi off, vt *a, vt *b, vt *c, vt *d) {
#if LC_AVX2 && LC_F32
  LCF(rows4)((const LC_T *)(const void *)base, off, a, b, c, d);
#elif LC_AVX2
  {
    LCF(u) A, B, Cc, D;
    LC_EACH {
      __m128 r0 = _mm_loadu_ps(base + off[4 * h]), r1 = _mm_loadu_ps(base + off[4 * h + 1]);
      __m128 r2 = _mm_loadu_ps(base + off[4 * h + 2]), r3 = _mm_loadu_ps(base + off[4 * h + 3]);
      _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
      A.d[h] = _mm256_cvtps_pd(r0);
      B.d[h] = _mm256_cvtps_pd(r1);
      Cc.d[h] = _mm256_cvtps_pd(r2);
      D.d[h] = _mm256_cvtps_pd(r3);
    }
    *a = A.v;
    *b = B.v;
    *c = Cc.v;
    *d = D.v;
  }
#else
  LC_ROWS_LOOP(float);
#endif
}

/* base[idx] in every lane: elements (gather), integers (gatheri); on AVX2
   by the gather INTRIN of element type PT, scale SC, into the union's
   part P (member M). */
#if LC_AVX2
#define LC_GATHER_FN(name, ET, RT, P, M, INTRIN, PT, SC)                                                     \
  LC_FN RT LCF(name)(const ET *base, vi idx) {                                                               \
    LCF(u) I = {.l = idx}, R;                                                                                \
    LC_EACH { R.P[h] = INTRIN((const PT *)base, I.i[h], SC); }                                               \
    return R.M;                                                                                              \
  }
#else
#define LC_GATHER_FN(name, ET, RT, P, M, INTRIN, PT, SC)                                                     \
  LC_FN RT LCF(name)(const ET *base, vi idx) {                                                               \
    RT r = (RT){0};                                                                                          \
    for (int l = 0; l < LC_W; l++) r[l] = base[idx[l]];                                                      \
    return r;                                                                                                \
  }
#endif
#if LC_F32
LC_GATHER_FN(gather, LC_T, vt, f, v, _mm256_i32gather_ps, float, 4)
LC_GATHER_FN(gatheri, LC_IT, vi, i, l, _mm256_i32gather_epi32, int, 4)
#else
LC_GATHER_FN(gather, LC_T, vt, d, v, _mm256_i64gather_pd, double, 8)
LC_GATHER_FN(gatheri, LC_IT, vi, i, l, _mm256_i64gather_epi64, long long, 8)
#endif
#undef LC_GATHER_FN

/* Each lane truncated to an integer (as a 32-bit int). */
LC_FN vi LCF(trunc)(vt x) {
#if LC_AVX2
  LCF(u) D = {.v = x}, I;
#if LC_F32
  LC_EACH { I.i[h] = _mm256_cvttps_epi32(D.f[h]); }
#else
  LC_EACH { I.i[h] = _mm256_cvtepi32_epi64(_mm256_cvttpd_epi32(D.d[h])); }
#endif
  return I.l;
#else
  vi r = (vi){0};
  for (int l = 0; l < LC_W; l++) r[l] = (LC_IT)(int)x[l];
  return r;
#endif
}

LC_FN vt LCF(vsqrt)(vt w) {
#if LC_AVX2
  LCF(u) W = {.v = w};
#if LC_F32
  LC_EACH { W.f[h] = _mm256_sqrt_ps(W.f[h]); }
#else
  LC_EACH { W.d[h] = _mm256_sqrt_pd(W.d[h]); }
#endif
  return W.v;
#else
  for (int l = 0; l < LC_W; l++) w[l] = __builtin_sqrt(w[l]);
  return w;
#endif
}

/* exp(x) for x <= 0: 2^k exp(r), k = round(x / ln 2), r by Cody and
   Waite's two-part ln 2, exp(r) by its Taylor series in Estrin's scheme (a
   short dependency chain), 2^k put into the exponent.  Double: order 10
   (|r| <= 0.35: relative error below 1e-12, against the 6e-8 of the scalar
   walk's float expf), 0 below -708; float: order 7 (truncation below 1e-8,
   the float rounding of expf), 0 below -87. */
LC_FN vt LCF(vexp)(vt x) {
#if LC_F32
  const vt shift = LC_ALL(0x1.8p23f);
  vt kf = LC_MADD(x, LC_ALL(0x1.715476p0f), shift);
  const vi ki = (vi)kf - (vi)shift;
  kf = kf - shift;
  const vt r = LC_MADD(kf, LC_ALL(2.12194440e-4f), LC_MADD(kf, LC_ALL(-0.693359375f), x));
  const vt r2 = r * r, r4 = r2 * r2;
  const vt p01 = LC_MADD(r, LC_ALL(1.0f), LC_ALL(1.0f)), p23 = LC_MADD(r, LC_ALL(1.0f / 6), LC_ALL(0.5f));
  const vt p45 = LC_MADD(r, LC_ALL(1.0f / 120), LC_ALL(1.0f / 24)),
           p67 = LC_MADD(r, LC_ALL(1.0f / 5040), LC_ALL(1.0f / 720));
  const vt p = LC_MADD(r4, LC_MADD(r2, p67, p45), LC_MADD(r2, p23, p01));
  const vt s = (vt)((ki + 127) << 23);
  return LCF(sel)(x > -87.0f, p * s, LC_ALL(0.0f));
#else
  const vt shift = (vt){0} + 0x1.8p52, inv = (vt){0} + 0x1.71547652b82fep0;
  const vt l2h = (vt){0} + 0x1.62e42fee00000p-1, l2l = (vt){0} + 0x1.a39ef35793c76p-33;
  vt kd = x * inv + shift;
  vi ki = (vi)kd - 0x4338000000000000LL;
  kd = kd - shift;
  const vt r = (x - kd * l2h) - kd * l2l;
  const vt r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const vt p01 = 1.0 + r, p23 = 0.5 + r * (1.0 / 6.0), p45 = 1.0 / 24.0 + r * (1.0 / 120.0);
  const vt p67 = 1.0 / 720.0 + r * (1.0 / 5040.0), p89 = 1.0 / 40320.0 + r * (1.0 / 362880.0);
  const vt p10 = (vt){0} + 1.0 / 3628800.0;
  const vt p = (p01 + r2 * p23) + r4 * (p45 + r2 * p67) + r8 * (p89 + r2 * p10);
  vt s = (vt)((ki + 1023) << 52);
  return LCF(sel)(x > -708.0, p * s, (vt){0});
#endif
}

/* libm's expf of each lane in m, rounded to float and back as walk.c's
   composite takes it (walkinline.h), 0 in the others: the exponential of
   the scalar engine's instance (simdwalk.c, LC_EXP), whose colour is then
   the scalar walk's bit for bit. */
LC_FN vt LCF(expLibm)(vt x, vi m) {
  vt r = (vt){0};
  for (int l = 0; l < LC_W; l++)
    if (m[l]) r[l] = (LC_T)expf((float)x[l]);
  return r;
}
/* the compositing's exponential (the hook: exp(x) in the lanes m, any
   value in the others; default vexp in every lane) */
#ifndef LC_EXP
#define LC_EXP(x, m) LCF(vexp)(x)
#define LC_EXP_OWN
#endif

/* The lanes' shape (LC_LANES' gd, multi-block), as faceCorners and
   faceVal take it: NULL on one grid. */
#if LC_MB
#define LC_GD(L) ((L)->gd)
#else
#define LC_GD(L) NULL
#endif

/* Where a lane's point index p (as the lanes keep it) is: the grid it is
   a point of (on a multi-block scene its block's), that grid's field in
   *fv and p's index there in *q; with P, face f's plane of index fi (as
   the lanes keep it) of that grid's cell whose first point is p.  *blk:
   the block (0 on one grid). */
LC_FN const pvGrid *LCF(gridAt)(const LC_CTX *C, long long p, int f, long long fi, const float **fv,
                                size_t *q, pvPlane *P, int *blk) {
#if LC_MB
  const int b = pvLaneBlockOfPoint(C->lb, p / LC_ISCALE);
  const pvLaneBlock *lk = &C->lb->blk[b];
  *q = (size_t)(p / LC_ISCALE - lk->point);
  *fv = lk->mb->field->v;
  if (P) LC_PLANE(C, f, (size_t)fi / LC_ISCALE, (size_t)p / LC_ISCALE, P); /* (the block's store) */
  if (blk) *blk = b;
  return lk->mb->grid;
#else
  *q = (size_t)p / LC_ISCALE;
  *fv = C->fv;
  if (P) LC_PLANE(C, f, (size_t)fi / LC_ISCALE, *q, P);
  if (blk) *blk = 0;
  return C->sc->data->grid;
#endif
}

/* Face f's plane in every lane (fi its index in the face's family, as the
   lanes keep it): the frame's (rel: offsets relative to the eye), or
   else the face plane itself (LC_PLANE), relative to the eye here as the
   frame makes it (pvPlaneEyeRow, rounded once: the frame's bits).  Its normal in
   n, n.d in *nd, the lanes whose ray goes out through it in *out (nd with
   the sign of the lane's handedness, hsign its sign bit: pvFaceSideOut
   times h); returns the ray's parameter on it. */
LC_FN vt LCF(facePlane)(const LC_CTX *C, int f, vi fi, vi p0, vt dx, vt dy, vt dz, vi hsign, const int rel,
                        vt n[3], vt *ndOut, vi *out) {
  vt n0 = (vt){0}, n1 = (vt){0}, n2 = (vt){0}, dr = (vt){0};
  if (rel) {
    LCF(rows4)(C->fam[f >> 1], LC_ROW(fi), &n0, &n1, &n2, &dr);
  } else {
    for (int l = 0; l < LC_W; l++) {
      pvPlane P;
      double o[4];
      LC_PLANE(C, f, (size_t)fi[l] / LC_ISCALE, (size_t)p0[l] / LC_ISCALE, &P);
      pvPlaneEyeRow(&P, C->e, o);
      n0[l] = (LC_T)o[0];
      n1[l] = (LC_T)o[1];
      n2[l] = (LC_T)o[2];
      dr[l] = (LC_T)o[3];
    }
  }
  const vt nd = LC_MADD(n2, dz, LC_MADD(n1, dy, n0 * dx));
  const vt t = dr / nd;
  const vt hn = (vt)((vi)nd ^ hsign);
  *out = pvFaceSideOut[f] > 0 ? hn > 0 : hn < 0;
  n[0] = n0;
  n[1] = n1;
  n[2] = n2;
  *ndOut = nd;
  return t;
}

/* The point indices (as the lanes keep them) of face bf's four corners
   (walkinline.h's faceOffsets) of the cells whose first points are p0;
   face 0's for a lane with no exit.  gd: the lanes' shapes (multi-block:
   each lane's block's point steps), or NULL. */
LC_FN void LCF(faceCorners)(const LC_CTX *C, vi p0, vi bf, const vi *gd, vi pidx[4]) {
  (void)gd;
#if LC_MB
  /* corner c's number q on face bf (C->lb->code), its offset q & 1 +
     (q >> 1 & 1) sj + (q >> 2) sk by the lane's block's sj, sk (as the
     lanes keep indices: times LC_ISCALE) */
  const vi sj = gd[PV_LB_DP1], sk = gd[PV_LB_DP2];
  for (int c = 0; c < 4; c++) {
#if LC_AVX2
    const __m256i tab = _mm256_loadu_si256((const __m256i *)C->lb->code[c]);
    LCF(u) F = {.l = bf & 7}, O;
    LC_EACH { O.i[h] = _mm256_permutevar8x32_epi32(tab, F.i[h]); }
    const vi q = O.l & 7;
#else
    vi q = LC_ALLI(0);
    for (int l = 0; l < LC_W; l++) q[l] = C->lb->code[c][bf[l] & 7];
#endif
    pidx[c] = p0 + LC_ISCALE * (q & 1) + (-(q >> 1 & 1) & sj) + (-(q >> 2 & 1) & sk);
  }
#elif LC_AVX2
  /* offs32[c][bf & 7] in each lane (its low half: entries 6, 7 face 0's) */
  for (int c = 0; c < 4; c++) {
    const __m256i tab = _mm256_loadu_si256((const __m256i *)C->offs32[c]);
    LCF(u) F = {.l = bf & 7}, O;
    LC_EACH { O.i[h] = _mm256_permutevar8x32_epi32(tab, F.i[h]); }
#if LC_F32
    pidx[c] = p0 + O.l;
#else
    pidx[c] = p0 + (O.l & 0xffffffffLL);
#endif
  }
#else
  const vi m1 = bf == 1, m2 = bf == 2, m3 = bf == 3, m4 = bf == 4, m5 = bf == 5;
  for (int c = 0; c < 4; c++)
    pidx[c] =
        p0 + ((m1 & C->offs[1][c]) | (m2 & C->offs[2][c]) | (m3 & C->offs[3][c]) | (m4 & C->offs[4][c]) |
              (m5 & C->offs[5][c]) | (~(m1 | m2 | m3 | m4 | m5) & C->offs[0][c]));
#endif
}

/* walkinline.h's quadUV and blend4 on the quad P0 P1 P2 P3 (2-D: P*x,
   P*y) at the point h = (hx, hy) from P0, the corners' values A: the
   value there, (u, v) in *uo, *vo, and in *special the lanes of run with
   both roots on the face (a collapsed edge: the scalar rule's).  The
   quadratic's roots: double, quadUV's; float, taken stably (q = -(k1 +
   sign(k1) w) / 2, roots q / k2 and k0 / q), a linear map's -k0 / k1 by
   its own division where divLin, else k0 / q. */
LC_FN vt LCF(bilin)(const vt Px[4], const vt Py[4], vt hx, vt hy, const vt A[4], vi run, const int divLin,
                    vi *special, vt *uo, vt *vo) {
  const vt ex = Px[1] - Px[0], ey = Py[1] - Py[0], fx = Px[3] - Px[0], fy = Py[3] - Py[0];
  const vt gx = (Px[0] - Px[1]) + (Px[2] - Px[3]), gy = (Py[0] - Py[1]) + (Py[2] - Py[3]);
  const vt k2 = LC_MSUB(gx, fy, gy * fx);
  const vt k0 = LC_MSUB(hx, ey, hy * ex);
  const vt scale = LCF(vabs)(LC_MSUB(ex, fy, ey * fx)) + (LC_T)(LC_F32 ? 1e-30 : 1e-300);
  const vi lin = LCF(vabs)(k2) < (LC_T)PV_FACE_INV_LINEAR_TOL * scale;
  const LC_T tol = (LC_T)PV_FACE_INV_UV_TOL;
#if LC_F32
  const vt k1 = LC_MSUB(ex, fy, ey * fx) + LC_MSUB(hx, gy, hy * gx);
  vt w = LC_MADD(k1, k1, -(4.0f * k0 * k2));
  w = LCF(sel)(w > 0, w, LC_ALL(0));
  w = LCF(vsqrt)(w);
  const vi k1neg = k1 < 0;
  const vt qq = -0.5f * (k1 + LCF(sel)(k1neg, -w, w));
  const vt rA = qq / k2, rB = k0 / qq;
  const vt va = LCF(sel)(k1neg, rB, rA), vb = LCF(sel)(k1neg, rA, rB);
  const vt vlin = LCF(sel)(k1 != 0, divLin ? -k0 / k1 : rB, LC_ALL(0.5));
#else
  (void)divLin;
  const vt k1 = ex * fy - ey * fx + hx * gy - hy * gx;
  /* one division for -k0 / k1 (linear) or 0.5 / k2 (quadratic) */
  const vt q = LCF(sel)(lin, -k0, LC_ALL(0.5)) / LCF(sel)(lin, k1, k2);
  const vt vlin = LCF(sel)(k1 != 0, q, LC_ALL(0.5));
  vt w = k1 * k1 - 4.0 * k0 * k2;
  w = LCF(sel)(w > 0, w, (vt){0});
  w = LCF(vsqrt)(w);
  const vt va = (-k1 - w) * q, vb = (-k1 + w) * q;
#endif
  const vi outA = (va < -tol) | (va > 1 + tol);
  *special = run & ~lin & ~outA & (vb >= -tol) & (vb <= 1 + tol) & (vb != va);
  vt v = LCF(sel)(lin, vlin, LCF(sel)(outA, vb, va));
  const vt ddx = LC_MADD(gx, v, ex), ddy = LC_MADD(gy, v, ey);
  const vi alongX = LCF(vabs)(ddx) > LCF(vabs)(ddy);
  const vt uq = LCF(sel)(alongX, LC_MADD(-fx, v, hx), LC_MADD(-fy, v, hy)) / LCF(sel)(alongX, ddx, ddy);
  vt u = LCF(sel)(alongX | (ddy != 0), uq, LC_ALL(0.5));
  u = LCF(sel)(u >= 0, u, LC_ALL(0));
  u = LCF(sel)(u <= 1, u, LC_ALL(1));
  v = LCF(sel)(v >= 0, v, LC_ALL(0));
  v = LCF(sel)(v <= 1, v, LC_ALL(1));
  const vt iu = 1 - u, iv = 1 - v;
  *uo = u;
  *vo = v;
  return LC_MADD(iu * v, A[3], LC_MADD(u * v, A[2], LC_MADD(u * iv, A[1], iu * iv * A[0])));
}

/* The bilinear value on face bf (its plane's normal bn, its plane indices
   fidx) of the cells whose first points are p0, at X (walkinline.h's
   faceValue: the dropped axis the normal's dominant one, bilin's quadUV
   and blend4, so non-finite values blend as in the scalar walk), and if
   uo is not NULL the point's (u, v) on the face.  Both roots on the face
   (a collapsed edge): the scalar walk's rule for that lane in double, at
   t = best on its ray (the lane's direction at dir0 + l dstride).  Lanes
   not in run: any value. */
LC_FN vt LCF(faceVal)(const LC_CTX *C, vi p0, vi bf, const vi *fidx, const vi *gd, vt bn0, vt bn1, vt bn2,
                      vt X0, vt X1, vt X2, vt best, const double *dir0, size_t dstride, vi run, vt *uo,
                      vt *vo) {
  vt Pq[2][4], A[4], hpx, hpy;
  {
    const vt A0 = LCF(vabs)(bn0), A1 = LCF(vabs)(bn1), A2 = LCF(vabs)(bn2);
    const vi ax2 = ((A1 > A0) & (A2 > A1)) | (~(A1 > A0) & (A2 > A0));
    const vi ax0 = ~(A1 > A0) & ~(A2 > A0);
    vt Px[4], Py[4], Pz[4];
    vi pidx[4];
    LCF(faceCorners)(C, p0, bf, gd, pidx);
    if (C->pts) /* the frame's points: x y z value together */
      for (int c = 0; c < 4; c++) LCF(rows4f)(C->pts, LC_ROW(pidx[c]), &Px[c], &Py[c], &Pz[c], &A[c]);
    else {
      for (int c = 0; c < 4; c++) Px[c] = Py[c] = Pz[c] = A[c] = (vt){0};
      for (int l = 0; l < LC_W; l++)
        for (int c = 0; c < 4; c++) {
          const size_t pi = (size_t)pidx[c][l] / LC_ISCALE;
          const float *Q = C->xyz + 3 * pi;
          Px[c][l] = Q[0];
          Py[c][l] = Q[1];
          Pz[c][l] = Q[2];
          A[c][l] = C->fv[pi];
        }
    }
    /* x = ax == 0 ? 1 : 0, y = ax == 2 ? 1 : 2 */
    for (int c = 0; c < 4; c++) {
      Pq[0][c] = LCF(sel)(ax0, Py[c], Px[c]);
      Pq[1][c] = LCF(sel)(ax2, Py[c], Pz[c]);
    }
    hpx = LCF(sel)(ax0, X1, X0);
    hpy = LCF(sel)(ax2, X1, X2);
  }
  vi special;
  vt u, v;
  vt val = LCF(bilin)(Pq[0], Pq[1], hpx - Pq[0][0], hpy - Pq[1][0], A, run, 0, &special, &u, &v);
  if (uo) {
    *uo = u;
    *vo = v;
  }
  if (LCF(any)(special))
    for (int l = 0; l < LC_W; l++) {
      if (!special[l]) continue;
      const int f = (int)bf[l];
      size_t q0;
      const float *fv;
      pvPlane P;
      const pvGrid *g = LCF(gridAt)(C, p0[l], f, fidx[f][l], &fv, &q0, &P, NULL);
      const double t = best[l], *d = dir0 + (size_t)l * dstride;
      const double X[3] = {C->e[0] + t * d[0], C->e[1] + t * d[1], C->e[2] + t * d[2]};
      val[l] = (LC_T)faceValue(g, fv, q0, f, P.n, X);
      if (uo) {
        size_t o[4];
        double uu, vv;
        faceOffsets(f, (size_t)g->ni, (size_t)g->ni * g->nj, o);
        const float *xyz = g->xyz + 3 * q0;
        quadUV(xyz + 3 * o[0], xyz + 3 * o[1], xyz + 3 * o[2], xyz + 3 * o[3], dominantAxis(P.n), X, &uu,
               &vv);
        (*uo)[l] = (LC_T)uu;
        (*vo)[l] = (LC_T)vv;
      }
    }
  return val;
}

/* pixel x's ray s direction (of side x side: the hook's default, the
   camera's ray through its sample point, pvprivate.h's pvLaneRay) */
#ifndef LC_RAY
#define LC_RAY(C, x, s, dir) pvLaneRay((C)->sc, x, (C)->y, s, (C)->side, dir)
#define LC_RAY_OWN
#endif

/* Every walk's lanes' state (LC_LANES). */
#define LC_LANES                                                                                             \
  vt tP, T, cr, cg, cb, dx, dy, dz;                                                                          \
  vi fe, hs, cell, p0, bi, bj, bk, ii, jj, kk, steps, walls, tests LC_LANES_MB
/* (a multi-block scene: each lane's block's shape, laneblock.h) */
#if LC_MB
#define LC_LANES_MB , gd[PV_LB_N]
#else
#define LC_LANES_MB
#endif
/* The driver's per-lane bookkeeping (LC_BOOK): pixel (-1: lane idle), the
   item-buffer fragment being walked and the end, the re-entry bound, the
   ray's direction in double, counts, crossings recorded; with several
   rays a pixel the ray's number s, its item buffer and where its result
   is kept (sub; NULL: one ray, the pixel written at once). */
#define LC_BOOK                                                                                              \
  int x;                                                                                                     \
  uint32_t q, qe;                                                                                            \
  int s;                                                                                                     \
  double tDone;                                                                                              \
  double dir[3];                                                                                             \
  int lost, stuck, entries;                                                                                  \
  long nr;                                                                                                   \
  const pvItemBuffer *ib;                                                                                    \
  pvWalkResult *sub

/* the paper's walk (unless LC_PAPER is 0), then the watertight walk */
#if !defined(LC_PAPER) || LC_PAPER
#include "lanepaper.h"
#endif
#if LC_WT
#include "lanewt.h"
#endif

#ifdef LC_H
#undef LC_H
#undef LC_EACH
#endif
#undef vt
#undef vi
#undef vd
#undef LCF
#undef LC_CAT
#undef LC_CAT2
#undef LC_FN
#undef LC_ALL
#undef LC_ALLI
#undef LC_SIGN
#undef LC_ROW
#undef LC_MADD
#undef LC_MSUB
#undef LC_ROWS_LOOP
#undef LC_GD
#undef LC_LANES_MB
#ifdef LC_MB_OWN
#undef LC_MB
#undef LC_MB_OWN
#endif
#ifdef LC_RAY_OWN
#undef LC_RAY
#undef LC_RAY_OWN
#endif
#ifdef LC_EXP_OWN
#undef LC_EXP
#undef LC_EXP_OWN
#endif
