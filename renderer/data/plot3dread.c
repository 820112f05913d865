/*
** plot3dread.c -- PLOT3D grid (xyz) and solution (q) files read, whole or as
** a slab of k, from a file or a buffer, in the layout plot3d.c detected.
** Values are converted to float (a float64 grid far from the origin stored
** relative to its centre), in chunks on the set-up's threads (pread,
** parfor.c); non-finite values are read as they are, with one warning.
*/
#include <errno.h>
#include <stdlib.h>
#include <sys/types.h>
#include <unistd.h>

#include "mproc.h"
#include "plot3dlayout.h"
#include "pvdata.h"

/* convertReals of float32 values into dst without a range: getReal's
   bytes and convertReals' arithmetic (the same bits), each byte order and
   a zero sub its own loop: less a zero, a finite or infinite value is
   itself bit for bit, so only a NaN takes the arithmetic there. */
typedef uint32_t p3v4u __attribute__((vector_size(16)));
typedef int32_t p3v4i __attribute__((vector_size(16)));

static inline void convertFloats(const unsigned char *buf, const int big, const int zeroSub, size_t m,
                                 double sub, float *dst, size_t stride, long *bad) {
  long nb = 0;
  size_t k = 0;
  if (zeroSub) {
    /* four values at a time, their bits copied (as below for a finite or
       infinite value); where one was infinite or NaN, the loop below
       does them all again (its NaN arithmetic, its count) */
    const p3v4u expo = {0x7f800000u, 0x7f800000u, 0x7f800000u, 0x7f800000u};
    p3v4i special = {0, 0, 0, 0};
    for (; m - k >= 4; k += 4) {
      p3v4u u;
      memcpy(&u, buf + 4 * k, sizeof u);
      if (big)
        u = u >> 24 | (u >> 8 & (p3v4u){0xff00u, 0xff00u, 0xff00u, 0xff00u}) |
            (u << 8 & (p3v4u){0xff0000u, 0xff0000u, 0xff0000u, 0xff0000u}) | u << 24;
      special |= (p3v4i)((u & expo) == expo);
      if (stride == 1)
        memcpy(dst + k, &u, sizeof u);
      else
        for (int e = 0; e < 4; e++) {
          const uint32_t ue = u[e]; /* (no address of a vector element: clang refuses it) */
          memcpy(dst + (k + (size_t)e) * stride, &ue, sizeof ue);
        }
    }
    if (special[0] | special[1] | special[2] | special[3]) k = 0;
  }
  for (; k < m; k++) {
    const unsigned char *b = buf + 4 * k;
    const uint32_t u =
        big ? (uint32_t)b[0] << 24 | (uint32_t)b[1] << 16 | (uint32_t)b[2] << 8 | (uint32_t)b[3]
            : (uint32_t)b[3] << 24 | (uint32_t)b[2] << 16 | (uint32_t)b[1] << 8 | (uint32_t)b[0];
    float f;
    memcpy(&f, &u, sizeof f);
    if (!zeroSub) {
      f = toFloat((double)f - sub);
      nb += !isfinite(f);
    } else if ((u & 0x7f800000u) == 0x7f800000u) {
      /* infinite or NaN */
      if (u & 0x007fffffu) f = toFloat((double)f - sub);
      nb++;
    }
    dst[k * stride] = f;
  }
  *bad += nb;
}

/* Convert m values of buf (values done.. of the array) into dst, counting
   the non-finite ones and widening lo/hi to the finite ones' range. */
static void convertReals(const unsigned char *buf, const P3Cand *c, size_t done, size_t m, double sub,
                         float *dst, size_t stride, long *bad, double *lo, double *hi) {
  if (c->prec == 4 && dst && !lo) {
    float *o = dst + done * stride;
    if (sub == 0) {
      if (c->big)
        convertFloats(buf, 1, 1, m, sub, o, stride, bad);
      else
        convertFloats(buf, 0, 1, m, sub, o, stride, bad);
    } else if (c->big)
      convertFloats(buf, 1, 0, m, sub, o, stride, bad);
    else
      convertFloats(buf, 0, 0, m, sub, o, stride, bad);
    return;
  }
  for (size_t k = 0; k < m; k++) {
    const double r = getReal(buf + k * c->prec, c->big, c->prec);
    if (lo && isfinite(r)) {
      if (r < *lo) *lo = r;
      if (r > *hi) *hi = r;
    }
    if (!dst) continue;
    float v = toFloat(r - sub);
    if (!isfinite(v)) (*bad)++;
    dst[(done + k) * stride] = v;
  }
}

/* One parallel read (readReals on an open descriptor): every chunk of
   P3_CHUNK bytes read with pread and converted alone; per chunk its count
   of non-finite values, range, and whether the read failed. */
typedef struct {
  int fd;
  const P3Cand *c;
  long long off;
  size_t n, per;
  double sub;
  float *dst;
  size_t stride;
  long *bad;
  double (*mm)[2]; /* NULL: no range wanted */
  unsigned char *failed;
} p3Par;

static void readChunk(void *ctx, size_t lo, size_t hi, size_t ch) {
  const p3Par *P = ctx;
  unsigned char buf[P3_CHUNK];
  const size_t m = hi - lo, bytes = m * (size_t)P->c->prec;
  size_t got = 0;
  (void)ch;
  const size_t w = lo / P->per;
  while (got < bytes) {
    ssize_t r =
        pread(P->fd, buf + got, bytes - got, (off_t)(P->off + (long long)(lo * P->c->prec) + (long long)got));
    if (r <= 0) {
      P->failed[w] = 1;
      return;
    }
    got += (size_t)r;
  }
  P->bad[w] = 0;
  if (P->mm) {
    P->mm[w][0] = HUGE_VAL;
    P->mm[w][1] = -HUGE_VAL;
  }
  convertReals(buf, P->c, lo, m, P->sub, P->dst, P->stride, &P->bad[w], P->mm ? &P->mm[w][0] : NULL,
               P->mm ? &P->mm[w][1] : NULL);
}

/* readReals on the set-up's threads (parfor.c), for a file with a
   descriptor: 1 if done, 0 if it is to be read on this thread instead (no
   descriptor, one chunk, no memory, or a read failed: the serial read
   then says why). */
static int readRealsParallel(P3File *f, const P3Cand *c, long long off, size_t n, double sub, float *dst,
                             size_t stride, long *bad, double *lo, double *hi) {
  const size_t per = P3_CHUNK / (size_t)c->prec, nc = pvParallelChunks(n, per);
  const int fd = f->fp ? fileno(f->fp) : -1;
  if (fd < 0 || nc < 2 || m_get_numprocs() < 2) return 0;
  if (off < 0 || off > f->size || (long long)(n * (size_t)c->prec) > f->size - off) return 0;
  p3Par P = {fd,
             c,
             off,
             n,
             per,
             sub,
             dst,
             stride,
             calloc(nc, sizeof(long)),
             lo ? malloc(nc * sizeof(double[2])) : NULL,
             calloc(nc, 1)};
  int ok = P.bad && (P.mm || !lo) && P.failed;
  if (ok) {
    pvParallelFor(n, per, readChunk, &P);
    for (size_t w = 0; w < nc && ok; w++) ok = !P.failed[w];
  }
  if (ok) {
    if (lo) {
      *lo = HUGE_VAL;
      *hi = -HUGE_VAL;
    }
    for (size_t w = 0; w < nc; w++) {
      if (bad) *bad += P.bad[w];
      if (lo && P.mm[w][0] < *lo) *lo = P.mm[w][0];
      if (lo && P.mm[w][1] > *hi) *hi = P.mm[w][1];
    }
  }
  free(P.bad);
  free(P.mm);
  free(P.failed);
  return ok;
}

/* Read n reals at off: with dst, each less sub into dst[k*stride], the
   non-finite ones counted in *bad; with lo and hi, the range [*lo, *hi]
   of the finite ones, in double (a float64 grid's, before it is stored). */
static int readReals(P3File *f, const P3Cand *c, long long off, size_t n, double sub, float *dst,
                     size_t stride, long *bad, double *lo, double *hi) {
  if (readRealsParallel(f, c, off, n, sub, dst, stride, bad, lo, hi)) return PV_OK;
  unsigned char *buf = pvMalloc(P3_CHUNK, 1, "PLOT3D read buffer");
  size_t per = P3_CHUNK / (size_t)c->prec;
  if (!buf) return PV_ERESOURCE;
  if (lo) {
    *lo = HUGE_VAL;
    *hi = -HUGE_VAL;
  }
  for (size_t done = 0; done < n;) {
    size_t m = n - done < per ? n - done : per;
    int rc = p3Read(f, off + (long long)(done * c->prec), buf, m * c->prec);
    if (rc) {
      free(buf);
      return rc;
    }
    convertReals(buf, c, done, m, sub, dst, stride, bad, lo, hi);
    done += m;
  }
  free(buf);
  return PV_OK;
}

static int readInts(P3File *f, const P3Cand *c, long long off, size_t n, int *dst) {
  unsigned char *buf = pvMalloc(P3_CHUNK, 1, "PLOT3D read buffer");
  size_t per = P3_CHUNK / 4;
  if (!buf) return PV_ERESOURCE;
  for (size_t done = 0; done < n;) {
    size_t m = n - done < per ? n - done : per;
    int rc = p3Read(f, off + (long long)(done * 4), buf, m * 4);
    if (rc) {
      free(buf);
      return rc;
    }
    for (size_t k = 0; k < m; k++) dst[done + k] = geti32(buf + 4 * k, c->big);
    done += m;
  }
  free(buf);
  return PV_OK;
}

static void warnTrailing(const P3File *f, const P3Cand *c) {
  if (f->size > c->total)
    pvWarn("%s: %lld bytes follow the data (file is %lld bytes, data end at %lld); ignored", f->path,
           f->size - c->total, f->size, c->total);
}

/* A slab's points k0..k1 of a block of nk points in k (k1 < 0: all). */
static int slabCheck(const P3File *f, const P3Cand *c, int block, int *k0, int *k1) {
  const int nk = c->dims[3 * block + 2];
  if (*k1 < 0) {
    *k0 = 0;
    *k1 = nk - 1;
    return PV_OK;
  }
  if (*k0 < 0 || *k1 <= *k0 || *k1 > nk - 1)
    return pvErrSet(PV_EARG,
                    "%s: slab of points k = %d to %d requested, but block %d has k = 0 to %d: expected 0 <= "
                    "k0 < k1 <= %d",
                    f->path, *k0, *k1, block, nk - 1, nk - 1);
  return PV_OK;
}

/* Detect f's layout as kind and check the block and the slab (k1 < 0: the
   whole block, *k0 and *k1 set to it); on failure f is closed and *c
   holds nothing to free. */
static int openBlock(P3File *f, int kind, int block, int *k0, int *k1, P3Cand *c) {
  int rc = p3Detect(f, kind, c);
  if (rc) {
    p3Close(f);
    return rc;
  }
  rc = p3CheckBlock(f, c, block);
  if (!rc) rc = slabCheck(f, c, block, k0, k1);
  if (rc) {
    free(c->dims);
    p3Close(f);
  }
  return rc;
}

/* A block read: the warnings (trailing bytes; bad non-finite `what`
   values) and the layout. */
static void readDone(const P3File *f, const P3Cand *c, long bad, const char *what, int block,
                     pvPlot3dLayout *lay) {
  warnTrailing(f, c);
  if (bad) pvWarn("%s: %ld non-finite %s values in block %d (read as they are)", f->path, bad, what, block);
  p3Layout(f, c, lay);
}

static int readGrid(P3File *fp, int block, int k0, int k1, void *outp, pvPlot3dLayout *lay) {
  pvGrid **out = outp;
  P3File f = *fp;
  P3Cand c;
  pvGrid *g = NULL;
  long long off;
  size_t n;
  long bad = 0;
  int rc;
  if ((rc = openBlock(&f, KIND_GRID, block, &k0, &k1, &c))) return rc;
  if (pvGridNew(c.dims[3 * block], c.dims[3 * block + 1], k1 - k0 + 1, c.iblank, &g)) {
    rc = PV_ERESOURCE;
    goto done;
  }
  /* n: the block's points, each array's length in the file; the slab's
     ns points start at point s0 of each */
  n = (size_t)c.dims[3 * block] * c.dims[3 * block + 1] * c.dims[3 * block + 2];
  const size_t ns = pvGridPoints(g), s0 = (size_t)k0 * g->ni * g->nj;
  off = p3BlockOffset(&c, KIND_GRID, block) + (c.fortran ? 4 : 0);
  if (c.prec == 8) {
    /* float64 far from the origin: stored relative to its centre (the
       whole block's, whatever the slab) */
    double lo[3], hi[3];
    for (int a = 0; a < 3 && !rc; a++)
      rc = readReals(&f, &c, off + (long long)(a * n * c.prec), n, 0, NULL, 0, NULL, lo + a, hi + a);
    if (!rc) pvGridRecentre(lo, hi, g->origin);
  }
  for (int a = 0; a < 3 && !rc; a++)
    rc = readReals(&f, &c, off + (long long)((a * n + s0) * c.prec), ns, g->origin[a], g->xyz + a, 3, &bad,
                   NULL, NULL);
  if (!rc && c.iblank) rc = readInts(&f, &c, off + (long long)(3 * n * c.prec + 4 * s0), ns, g->iblank);
  if (rc) goto done;
  readDone(&f, &c, bad, "coordinate", block, lay);
  pvGridBounds(g);
  *out = g;
  g = NULL;
done:
  pvGridNix(g);
  free(c.dims);
  p3Close(&f);
  return rc;
}

static int readSolution(P3File *fp, int block, int k0, int k1, void *outp, pvPlot3dLayout *lay) {
  pvSolution **out = outp;
  P3File f = *fp;
  P3Cand c;
  pvSolution *s = NULL;
  unsigned char hdr[32];
  long long off;
  size_t n;
  long bad = 0;
  int rc;
  if ((rc = openBlock(&f, KIND_SOL, block, &k0, &k1, &c))) return rc;
  if (pvSolutionNew(c.dims[3 * block], c.dims[3 * block + 1], k1 - k0 + 1, &s)) {
    rc = PV_ERESOURCE;
    goto done;
  }
  n = (size_t)c.dims[3 * block] * c.dims[3 * block + 1] * c.dims[3 * block + 2];
  const size_t ns = (size_t)s->ni * s->nj * s->nk, s0 = (size_t)k0 * s->ni * s->nj;
  off = p3BlockOffset(&c, KIND_SOL, block) + (c.fortran ? 4 : 0);
  rc = p3Read(&f, off, hdr, 4 * (size_t)c.prec);
  if (rc) goto done;
  s->fsmach = getReal(hdr, c.big, c.prec);
  s->alpha = getReal(hdr + c.prec, c.big, c.prec);
  s->re = getReal(hdr + 2 * c.prec, c.big, c.prec);
  s->time = getReal(hdr + 3 * c.prec, c.big, c.prec);
  if (c.nq) {
    /* OVERFLOW: the block's own ratio of specific heats, GAMINF */
    unsigned char g[8];
    double gam;
    rc = p3Read(&f, off + 4LL * c.prec, g, (size_t)c.prec);
    if (rc) goto done;
    gam = getReal(g, c.big, c.prec);
    if (gam > 1 && gam <= 3)
      s->gamma = gam;
    else
      pvWarn("%s: block %d's GAMINF is %g: expected a ratio of specific heats in (1, 3]; not used", f.path,
             block, gam);
  }
  off += (c.nq ? c.hdrLen : 4LL * c.prec) + (c.fortran ? 8 : 0);
  if (ns == n)
    rc = readReals(&f, &c, off, 5 * n, 0, s->q, 1, &bad, NULL, NULL);
  else
    for (int v = 0; v < 5 && !rc; v++)
      rc = readReals(&f, &c, off + (long long)((v * n + s0) * c.prec), ns, 0, s->q + v * ns, 1, &bad, NULL,
                     NULL);
  if (rc) goto done;
  readDone(&f, &c, bad, "solution", block, lay);
  *out = s;
  s = NULL;
done:
  pvSolutionNix(s);
  free(c.dims);
  p3Close(&f);
  return rc;
}

/* The solution in chunks (pvPlot3dReadSolutionChunks): per chunk of
   points, each variable's run read (pread on the set-up's threads, or
   p3Read on this one) and converted as readReals does, then handed to fn. */
typedef struct {
  P3File *f;
  const P3Cand *c;
  int fd;        /* -1: p3Read, on this thread */
  long long off; /* the first variable's first value */
  size_t n, s0;  /* the block's points; the slab's first */
  pvSolutionChunkFn fn;
  void *ctx;
  long *bad; /* per chunk: non-finite values */
  unsigned char *failed;
  int rc;        /* the serial read's error */
  double *gamma; /* the file's ratio of specific heats (GAMINF), 0: none */
} p3Chunks;

static void solutionChunk(void *ctx, size_t lo, size_t hi, size_t ch) {
  p3Chunks *P = ctx;
  const P3Cand *c = P->c;
  unsigned char buf[PV_SOLUTION_CHUNK_POINTS * 8];
  float q[5 * PV_SOLUTION_CHUNK_POINTS];
  const size_t m = hi - lo, bytes = m * (size_t)c->prec;
  long bad = 0;
  for (int v = 0; v < 5; v++) {
    const long long at = P->off + (long long)((v * P->n + P->s0 + lo) * (size_t)c->prec);
    if (P->fd < 0) {
      int rc = p3Read(P->f, at, buf, bytes);
      if (rc) {
        P->rc = rc;
        P->failed[ch] = 1;
        return;
      }
    } else
      for (size_t got = 0; got < bytes;) {
        ssize_t r = pread(P->fd, buf + got, bytes - got, (off_t)(at + (long long)got));
        if (r <= 0) {
          P->failed[ch] = 1;
          return;
        }
        got += (size_t)r;
      }
    convertReals(buf, c, 0, m, 0, q + (size_t)v * m, 1, &bad, NULL, NULL);
  }
  P->bad[ch] = bad;
  P->fn(P->ctx, q, m, lo, ch);
}

static int readSolutionChunks(P3File *fp, int block, int k0, int k1, void *outp, pvPlot3dLayout *lay) {
  p3Chunks *P = outp;
  P3File f = *fp;
  P3Cand c;
  long bad = 0;
  int rc;
  if ((rc = openBlock(&f, KIND_SOL, block, &k0, &k1, &c))) return rc;
  const size_t n = (size_t)c.dims[3 * block] * c.dims[3 * block + 1] * c.dims[3 * block + 2];
  const size_t plane = (size_t)c.dims[3 * block] * c.dims[3 * block + 1];
  const size_t ns = plane * (size_t)(k1 - k0 + 1), nc = pvParallelChunks(ns, PV_SOLUTION_CHUNK_POINTS);
  P->f = &f;
  P->c = &c;
  P->n = n;
  P->s0 = (size_t)k0 * plane;
  const long long hdrAt = p3BlockOffset(&c, KIND_SOL, block) + (c.fortran ? 4 : 0);
  P->off = hdrAt + (c.nq ? c.hdrLen : 4LL * c.prec) + (c.fortran ? 8 : 0);
  if (P->gamma) *P->gamma = 0;
  if (c.nq) {
    /* OVERFLOW: the block's own ratio of specific heats, GAMINF (readSolution's) */
    unsigned char gb[8];
    if ((rc = p3Read(&f, hdrAt + 4LL * c.prec, gb, (size_t)c.prec))) goto done;
    const double gam = getReal(gb, c.big, c.prec);
    if (gam > 1 && gam <= 3) {
      if (P->gamma) *P->gamma = gam;
    } else
      pvWarn("%s: block %d's GAMINF is %g: expected a ratio of specific heats in (1, 3]; not used", f.path,
             block, gam);
  }
  P->bad = pvCalloc(nc ? nc : 1, sizeof(long), "solution chunks");
  P->failed = pvCalloc(nc ? nc : 1, 1, "solution chunks");
  P->rc = PV_OK;
  if (!P->bad || !P->failed) {
    rc = PV_ERESOURCE;
    goto done;
  }
  if ((long long)(5 * n * (size_t)c.prec) > f.size - P->off) {
    rc = pvErrSet(PV_EFORMAT, "%s: file is %lld bytes, expected at least %lld", f.path, f.size,
                  P->off + (long long)(5 * n * (size_t)c.prec));
    goto done;
  }
  P->fd = f.fp ? fileno(f.fp) : -1;
  int again = 1;
  if (P->fd >= 0 && m_get_numprocs() > 1 && nc > 1) {
    pvParallelFor(ns, PV_SOLUTION_CHUNK_POINTS, solutionChunk, P);
    again = 0;
    for (size_t w = 0; w < nc && !again; w++) again = P->failed[w];
  }
  if (again) {
    /* on this thread, in order: a failed read says why */
    P->fd = -1;
    memset(P->failed, 0, nc ? nc : 1);
    for (size_t w = 0, lo = 0; w < nc; w++, lo += PV_SOLUTION_CHUNK_POINTS) {
      solutionChunk(P, lo, lo + PV_SOLUTION_CHUNK_POINTS < ns ? lo + PV_SOLUTION_CHUNK_POINTS : ns, w);
      if (P->failed[w]) {
        rc = P->rc ? P->rc : pvErrSet(PV_EFILE, "%s: cannot read the solution", f.path);
        goto done;
      }
    }
  }
  for (size_t w = 0; w < nc; w++) bad += P->bad[w];
  readDone(&f, &c, bad, "solution", block, lay);
done:
  free(P->bad);
  free(P->failed);
  free(c.dims);
  p3Close(&f);
  return rc;
}

/* A reader of block `block` (points k0..k1 of it; k1 < 0: all) of file f. */
typedef int (*p3Reader)(P3File *f, int block, int k0, int k1, void *out, pvPlot3dLayout *lay);

/* Every public reader: its output checked (fn names it; slab: k1 must be
   given), the file opened (mem: the n bytes at buf, `path` naming them),
   and the block read by rd. */
static int readAt(const char *fn, p3Reader rd, int kind, int mem, const char *path, const void *buf, size_t n,
                  int block, int k0, int k1, int slab, void *out, pvPlot3dLayout *lay) {
  P3File f;
  int rc;
  if (!out && !slab) return pvErrSet(PV_EINTERNAL, "%s: no output pointer", fn);
  if (!out || k1 < (slab ? 0 : -1))
    return pvErrSet(PV_EINTERNAL, "%s: no output pointer, or k1 %d < 0", fn, k1);
  if ((rc = mem ? p3OpenMem(&f, buf, n, path, kind) : p3Open(&f, path, kind))) return rc;
  return rd(&f, block, k0, k1, out, lay);
}

int pvPlot3dReadGrid(const char *path, int block, pvGrid **out, pvPlot3dLayout *lay) {
  if (out) *out = NULL;
  return readAt("pvPlot3dReadGrid", readGrid, KIND_GRID, 0, path, NULL, 0, block, 0, -1, 0, out, lay);
}

int pvPlot3dReadSolution(const char *path, int block, pvSolution **out, pvPlot3dLayout *lay) {
  if (out) *out = NULL;
  return readAt("pvPlot3dReadSolution", readSolution, KIND_SOL, 0, path, NULL, 0, block, 0, -1, 0, out, lay);
}

int pvPlot3dReadGridSlab(const char *path, int block, int k0, int k1, pvGrid **out, pvPlot3dLayout *lay) {
  if (out) *out = NULL;
  return readAt("pvPlot3dReadGridSlab", readGrid, KIND_GRID, 0, path, NULL, 0, block, k0, k1, 1, out, lay);
}

int pvPlot3dReadSolutionSlab(const char *path, int block, int k0, int k1, pvSolution **out,
                             pvPlot3dLayout *lay) {
  if (out) *out = NULL;
  return readAt("pvPlot3dReadSolutionSlab", readSolution, KIND_SOL, 0, path, NULL, 0, block, k0, k1, 1, out,
                lay);
}

int pvPlot3dReadSolutionChunks(const char *path, int block, int k0, int k1, pvSolutionChunkFn fn, void *ctx,
                               double *gamma, pvPlot3dLayout *lay) {
  p3Chunks P;
  memset(&P, 0, sizeof P);
  P.gamma = gamma;
  if (!fn) return pvErrSet(PV_EINTERNAL, "pvPlot3dReadSolutionChunks: no chunk function");
  P.fn = fn;
  P.ctx = ctx;
  return readAt("pvPlot3dReadSolutionChunks", readSolutionChunks, KIND_SOL, 0, path, NULL, 0, block, k0, k1,
                k1 >= 0, &P, lay);
}

/* The same readers over n bytes in memory; `name` stands for the file in
   messages (the fuzz targets and tests use them). */

int pvPlot3dReadGridMem(const void *buf, size_t n, const char *name, int block, pvGrid **out,
                        pvPlot3dLayout *lay) {
  if (out) *out = NULL;
  return readAt("pvPlot3dReadGridMem", readGrid, KIND_GRID, 1, name, buf, n, block, 0, -1, 0, out, lay);
}

int pvPlot3dReadSolutionMem(const void *buf, size_t n, const char *name, int block, pvSolution **out,
                            pvPlot3dLayout *lay) {
  if (out) *out = NULL;
  return readAt("pvPlot3dReadSolutionMem", readSolution, KIND_SOL, 1, name, buf, n, block, 0, -1, 0, out,
                lay);
}

int pvSolutionNew(int ni, int nj, int nk, pvSolution **out) {
  pvSolution *s;
  size_t n;
  int rc;
  *out = NULL;
  if ((rc = pvPointsCheck("solution", ni, nj, nk, 1, PV_EFORMAT, &n))) return rc;
  if (!(s = pvCalloc(1, sizeof *s, "solution"))) return PV_ERESOURCE;
  s->ni = ni;
  s->nj = nj;
  s->nk = nk;
  if (!(s->q = pvCalloc(5 * n, sizeof(float), "solution values"))) {
    free(s);
    return PV_ERESOURCE;
  }
  *out = s;
  return PV_OK;
}

void pvSolutionNix(pvSolution *s) {
  if (!s) return;
  free(s->q);
  free(s);
}
