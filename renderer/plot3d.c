/*
** plot3d.c -- PLOT3D grid (xyz) and solution (q) files: reading, with the
** layout detected from the file itself, and writing in any layout.
**
** Layouts (pvPlot3dLayout):
**   plain binary, or Fortran unformatted (a 4-byte record length before and
**   after every record); big- or little-endian; float32 or float64 values;
**   single-grid header (IDIM JDIM KDIM) or multi-grid header (NGRID, then
**   IDIM JDIM KDIM of every block); grids optionally carry IBLANK (one
**   int32 per point after the block's coordinates).  Records:
**     single header      IDIM JDIM KDIM
**     multi header       NGRID | IDIM(1) JDIM(1) KDIM(1) ... (two records)
**     grid block         x[N] y[N] z[N] [iblank[N]]              (one)
**     solution block     FSMACH ALPHA RE TIME | rho[N] rhou[N] rhov[N]
**                        rhow[N] rhoe0[N]                        (two)
**   every array i fastest, then j, then k; N = IDIM*JDIM*KDIM.
**
** Detection.  Eight header readings are tried: {Fortran, plain} x
** {multi, single} x {big, little endian}.  A Fortran reading needs the
** record markers of the header to hold the header's lengths (12, or 4 and
** 12*NGRID); every reading needs dimensions that are plausible (each at
** least 2, product at most PV_MAX_POINTS).  Precision and IBLANK then come
** from the sizes: for Fortran, from the first data record's length (12N,
** 16N, 24N, 28N bytes for float32, float32+IBLANK, float64, float64+IBLANK
** grids; 16 or 32 bytes for a solution's four-real header), after which
** every marker of the file is checked; for plain files, from the file size,
** an exact fit winning over a fit that leaves trailing bytes, and an
** IBLANK option taken only if its values are small integers.  Trailing
** bytes (the real bluntfinq.bin has 484 zero bytes after its data) are
** accepted with a warning when they are zero padding of fewer than half a
** value array of the smallest block (N*P/2 bytes); anything else is
** refused as a size mismatch (the header does not describe the file): this
** catches a solution given as a grid, a float64 grid given as a float32
** solution, and a block count that lies low.  When no reading
** fits, the message of the most plausible one is reported (a short file:
** "file is X bytes, expected at least Y for a ..."); when none is even
** plausible, the first bytes are shown (and recognised as text or PNG).
**
** Values are converted to float (coordinates and solution arrays); the
** four q header reals are kept as double.  A file's value arrays are read
** and converted in chunks on the set-up's threads (pread, parfor.c).  Non-finite values are read as
** they are, with one warning giving their count.
*/
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "mproc.h"
#include "pvolvis.h"

/* Header integers beyond this magnitude are not counts or dimensions. */
#define P3_SANE_INT (1L << 24)
/* Largest IBLANK magnitude taken as plausible when detecting IBLANK. */
#define P3_IBLANK_MAX (1L << 20)
/* Conversion buffer. */
#define P3_CHUNK 65536

enum { KIND_GRID = 0, KIND_SOL = 1 };
static const char *const kindName[2] = {"grid", "solution"};

/* ------------------------------------------------------- byte order */

static uint32_t get32(const unsigned char *b, int big) {
  if (big)
    return (uint32_t)b[0] << 24 | (uint32_t)b[1] << 16 | (uint32_t)b[2] << 8 | (uint32_t)b[3];
  return (uint32_t)b[3] << 24 | (uint32_t)b[2] << 16 | (uint32_t)b[1] << 8 | (uint32_t)b[0];
}

static uint64_t get64(const unsigned char *b, int big) {
  uint64_t first = get32(b, big), second = get32(b + 4, big);
  return big ? (first << 32 | second) : (second << 32 | first);
}

static int32_t geti32(const unsigned char *b, int big) {
  return (int32_t)get32(b, big);
}

static double getReal(const unsigned char *b, int big, int prec) {
  if (prec == 8) {
    uint64_t u = get64(b, big);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
  } else {
    uint32_t u = get32(b, big);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
  }
}

static void put32(unsigned char *b, uint32_t v, int big) {
  for (int n = 0; n < 4; n++) {
    int sh = big ? 24 - 8 * n : 8 * n;
    b[n] = (unsigned char)(v >> sh);
  }
}

static void put64(unsigned char *b, uint64_t v, int big) {
  for (int n = 0; n < 8; n++) {
    int sh = big ? 56 - 8 * n : 8 * n;
    b[n] = (unsigned char)(v >> sh);
  }
}

/* double -> float without undefined behaviour on overflow. */
static float toFloat(double v) {
  if (v > FLT_MAX) return INFINITY;
  if (v < -FLT_MAX) return -INFINITY;
  return (float)v;
}

/* ------------------------------------------------------- file access */

typedef struct {
  const char *path;
  FILE *fp;
  long long size;
} P3File;

static int p3Open(P3File *f, const char *path, int kind) {
  struct stat st;
  memset(f, 0, sizeof *f);
  f->path = path;
  if (!path || !*path)
    return pvErrSet(PV_EFILE, "PLOT3D %s file name is empty: expected a path", kindName[kind]);
  f->fp = fopen(path, "rb");
  if (!f->fp)
    return pvErrSet(PV_EFILE, "%s: cannot open PLOT3D %s file: %s", path, kindName[kind], strerror(errno));
  if (fstat(fileno(f->fp), &st) != 0) {
    int e = errno;
    fclose(f->fp); f->fp = NULL;
    return pvErrSet(PV_EFILE, "%s: cannot stat PLOT3D %s file: %s", path, kindName[kind], strerror(e));
  }
  if (!S_ISREG(st.st_mode)) {
    fclose(f->fp); f->fp = NULL;
    return pvErrSet(PV_EFILE, "%s: not a regular file: expected a PLOT3D %s file", path, kindName[kind]);
  }
  f->size = (long long)st.st_size;
  return PV_OK;
}

/* An in-memory file (fuzzing, tests): the same reader over fmemopen. */
static int p3OpenMem(P3File *f, const void *buf, size_t n, const char *name, int kind) {
  memset(f, 0, sizeof *f);
  f->path = name && *name ? name : "(memory)";
  f->size = (long long)n;
  if (n == 0) return PV_OK; /* reported as empty by p3Detect; fmemopen refuses 0 bytes */
  f->fp = fmemopen((void *)buf, n, "rb");
  if (!f->fp)
    return pvErrSet(PV_ERESOURCE, "%s: cannot open %zu bytes in memory as a PLOT3D %s file: %s", f->path, n,
                    kindName[kind], strerror(errno));
  return PV_OK;
}

static void p3Close(P3File *f) {
  if (f->fp) fclose(f->fp);
  f->fp = NULL;
}

static int p3Read(P3File *f, long long off, void *buf, size_t n) {
  if (off < 0 || off > f->size || (long long)n > f->size - off)
    return pvErrSet(PV_EFORMAT, "%s: file is %lld bytes, expected at least %lld", f->path, f->size, off + (long long)n);
  if (fseeko(f->fp, (off_t)off, SEEK_SET) != 0)
    return pvErrSet(PV_EFILE, "%s: cannot seek to byte %lld: %s", f->path, off, strerror(errno));
  if (fread(buf, 1, n, f->fp) != n)
    return pvErrSet(PV_EFILE, "%s: cannot read %zu bytes at byte %lld: %s", f->path, n, off,
                    ferror(f->fp) ? strerror(errno) : "unexpected end of file");
  return PV_OK;
}

/* ------------------------------------------------------- candidates */

/* One reading of the header, and its fit to the file's size. */
typedef struct {
  int fortran, big, multi;
  int nb;
  int32_t *dims;      /* 3 per block */
  long long dataOff;  /* first byte of block 0 */
  int prec, iblank;   /* from the fit */
  long long total;    /* bytes used by header and data */
  int fit;            /* 0 none, 1 with trailing bytes, 2 exact */
  int score;          /* plausibility of a failed reading */
  int evidence;       /* header parsed: 2 Fortran, 1 plain multi-grid of 2+ blocks, 0 plain */
  int code;
  char msg[PV_ERR_MAX];
} P3Cand;

static void candFail(P3Cand *c, int score, int code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void candFail(P3Cand *c, int score, int code, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(c->msg, sizeof c->msg, fmt, ap);
  va_end(ap);
  c->score = 2 * score; /* room for the half steps set by callers */
  c->code = code;
  c->fit = 0;
}

static const char *layoutName(const P3Cand *c, char *buf, size_t n) {
  snprintf(buf, n, "%s %s-endian %s", c->fortran ? "Fortran" : "plain", c->big ? "big" : "little",
           c->multi ? "multi-grid" : "single-grid");
  return buf;
}

static const char *precName(int prec, int ib) {
  if (prec == 8) return ib ? "float64 + IBLANK" : "float64";
  return ib ? "float32 + IBLANK" : "float32";
}

/* 0 plausible; 1 small integers but not dimensions (< 2); 2 too many
   points; -1 not integers of a header at all. */
static int dimsCheck(const int32_t d[3]) {
  long long n;
  for (int a = 0; a < 3; a++)
    if (d[a] < -P3_SANE_INT || d[a] > P3_SANE_INT) return -1;
  for (int a = 0; a < 3; a++)
    if (d[a] < 2) return 1;
  n = (long long)d[0] * d[1];
  if (n > PV_MAX_POINTS) return 2;
  n *= d[2];
  if (n > PV_MAX_POINTS) return 2;
  return 0;
}

static long long blockPoints(const P3Cand *c, int b) {
  return (long long)c->dims[3 * b] * c->dims[3 * b + 1] * c->dims[3 * b + 2];
}

static long long blockBytes(int kind, int fortran, long long n, int prec, int ib) {
  if (kind == KIND_GRID) return n * (3 * prec + 4 * ib) + (fortran ? 8 : 0);
  return 4LL * prec + 5 * n * prec + (fortran ? 16 : 0);
}

static long long totalBytes(const P3Cand *c, int kind, int prec, int ib) {
  long long t = c->dataOff;
  for (int b = 0; b < c->nb; b++) t += blockBytes(kind, c->fortran, blockPoints(c, b), prec, ib);
  return t;
}

static long long padLimit(const P3Cand *c, int prec) {
  long long m = blockPoints(c, 0);
  for (int b = 1; b < c->nb; b++)
    if (blockPoints(c, b) < m) m = blockPoints(c, b);
  return m * prec / 2;
}

/* "a 40 x 32 x 32 grid" or "3 blocks (40 x 32 x 32, ...)". */
static const char *whatName(const P3Cand *c, int kind, char *buf, size_t n) {
  if (c->nb == 1) {
    snprintf(buf, n, "a %d x %d x %d %s", c->dims[0], c->dims[1], c->dims[2], kindName[kind]);
  } else {
    int len = snprintf(buf, n, "a %s of %d blocks (", kindName[kind], c->nb);
    for (int b = 0; b < c->nb && len > 0 && (size_t)len < n; b++) {
      if (b == 4 && c->nb > 5) {
        len += snprintf(buf + len, n - len, ", ...");
        break;
      }
      len += snprintf(buf + len, n - len, "%s%d x %d x %d", b ? ", " : "", c->dims[3 * b], c->dims[3 * b + 1],
                      c->dims[3 * b + 2]);
    }
    if (len > 0 && (size_t)len < n) snprintf(buf + len, n - len, ")");
  }
  return buf;
}

/* Hint when the file would fit the other kind (grid vs solution): the
   size must fit exactly, or with zero padding as a read would accept. */
static int tailIsZero(P3File *f, long long off);

static int sizeFits(P3File *f, const P3Cand *c, long long tot, int prec, long long size) {
  if (tot > size) return 0;
  if (tot == size) return 1;
  return size - tot < padLimit(c, prec) && tailIsZero(f, tot);
}

static const char *otherKindHint(P3File *f, const P3Cand *c, int kind, long long size) {
  if (kind == KIND_GRID) {
    for (int p = 4; p <= 8; p += 4)
      if (sizeFits(f, c, totalBytes(c, KIND_SOL, p, 0), p, size))
        return " (its size is that of a solution file: was a q file given as the grid?)";
  } else {
    for (int p = 4; p <= 8; p += 4)
      for (int ib = 0; ib <= 1; ib++)
        if (sizeFits(f, c, totalBytes(c, KIND_GRID, p, ib), p, size))
          return " (its size is that of a grid file: was an xyz file given as the solution?)";
  }
  return "";
}

/* Hint when a plain multi-grid header is followed by what reads as one
   more block's dimensions: a block count that lies low. */
static const char *countHint(P3File *f, const P3Cand *c, char *buf, size_t n) {
  unsigned char b[12];
  int32_t d[3];
  buf[0] = 0;
  if (!c->multi || c->fortran || c->dataOff + 12 > f->size) return buf;
  if (p3Read(f, c->dataOff, b, 12) != PV_OK) return buf;
  for (int a = 0; a < 3; a++) d[a] = geti32(b + 4 * a, c->big);
  if (d[0] >= 2 && d[1] >= 2 && d[2] >= 2 && d[0] <= 65536 && d[1] <= 65536 && d[2] <= 65536)
    snprintf(buf, n, " (the dimensions of the header's %d block%s are followed by what reads as another block's, "
             "%d x %d x %d: does the block count lie?)", c->nb, c->nb == 1 ? "" : "s", d[0], d[1], d[2]);
  return buf;
}

/* Parse the header under candidate c's reading.  On success c->nb, dims
   and dataOff are set and 0 returned. */
static int candHeader(P3File *f, const unsigned char *hb, size_t hn, P3Cand *c) {
  char ln[96];
  int big = c->big, r;
  long long size = f->size;
  layoutName(c, ln, sizeof ln);
  if (!c->multi) {
    long long off = c->fortran ? 4 : 0;
    int32_t d[3];
    if (c->fortran) {
      if (hn < 4 || geti32(hb, big) != 12) {
        candFail(c, 0, PV_EFORMAT, "%s: no %s header", f->path, ln);
        return -1;
      }
      if (size < 20) {
        candFail(c, 1, PV_EFORMAT, "%s: file is %lld bytes, expected at least 20 for a %s header", f->path, size, ln);
        return -1;
      }
      if (geti32(hb + 16, big) != 12) {
        candFail(c, 1, PV_EFORMAT, "%s: record marker at byte 16 is %d, expected 12 (end of the %s dimensions record)",
                 f->path, geti32(hb + 16, big), ln);
        return -1;
      }
    }
    for (int a = 0; a < 3; a++) d[a] = geti32(hb + off + 4 * a, big);
    r = dimsCheck(d);
    if (r != 0) {
      int sc = (r < 0 ? 0 : r) + (c->fortran ? 2 : 0);
      if (r == 2)
        candFail(c, sc, PV_EFORMAT, "%s: dimensions %d x %d x %d (%s) make more than the %ld points allowed",
                 f->path, d[0], d[1], d[2], ln, (long)PV_MAX_POINTS);
      else
        candFail(c, sc, PV_EFORMAT, "%s: dimensions %d x %d x %d (%s): expected at least 2 points in each direction",
                 f->path, d[0], d[1], d[2], ln);
      return -1;
    }
    c->nb = 1;
    c->dims = pvMalloc(3, sizeof *c->dims, "PLOT3D dimensions");
    if (!c->dims) {
      candFail(c, 9, PV_ERESOURCE, "%s", pvErrMsg());
      return -1;
    }
    memcpy(c->dims, d, sizeof d);
    c->dataOff = off + 12 + (c->fortran ? 4 : 0);
    return 0;
  } else {
    long long nb, dimOff, need;
    unsigned char *db;
    if (c->fortran) {
      if (hn < 4 || geti32(hb, big) != 4) {
        candFail(c, 0, PV_EFORMAT, "%s: no %s header", f->path, ln);
        return -1;
      }
      if (size < 16) {
        candFail(c, 1, PV_EFORMAT, "%s: file is %lld bytes, expected at least 16 for a %s header", f->path, size, ln);
        return -1;
      }
      if (geti32(hb + 8, big) != 4) {
        candFail(c, 1, PV_EFORMAT, "%s: record marker at byte 8 is %d, expected 4 (end of the %s block count record)",
                 f->path, geti32(hb + 8, big), ln);
        return -1;
      }
      nb = geti32(hb + 4, big);
      if (nb < 1 || nb > P3_SANE_INT) {
        candFail(c, 2, PV_EFORMAT, "%s: block count %lld (%s): expected at least 1", f->path, nb, ln);
        return -1;
      }
      if (geti32(hb + 12, big) != 12 * nb) {
        /* the count's record is framed right: strong evidence */
        candFail(c, 4, PV_EFORMAT,
                 "%s: record marker at byte 12 is %d, expected %lld for the dimensions of %lld blocks (%s): "
                 "does the block count lie?",
                 f->path, geti32(hb + 12, big), 12 * nb, nb, ln);
        return -1;
      }
      dimOff = 16;
      need = 16 + 12 * nb + 4;
    } else {
      nb = hn >= 4 ? geti32(hb, big) : 0;
      if (nb < 1 || nb > P3_SANE_INT) {
        candFail(c, 0, PV_EFORMAT, "%s: block count %lld (%s): expected at least 1", f->path, nb, ln);
        return -1;
      }
      dimOff = 4;
      need = 4 + 12 * nb;
    }
    if (need > size) {
      candFail(c, c->fortran ? 3 : 1, PV_EFORMAT,
               "%s: file is %lld bytes, expected at least %lld for the header of %lld blocks (%s)", f->path, size, need,
               nb, ln);
      /* a plain count with no room for its dimensions is weak evidence:
         below a single-grid header's implausible dimensions */
      if (!c->fortran) c->score = 1;
      return -1;
    }
    db = pvMalloc((size_t)nb * 12 + 4, 1, "PLOT3D header");
    if (!db) {
      candFail(c, 9, PV_ERESOURCE, "%s", pvErrMsg());
      return -1;
    }
    if (p3Read(f, dimOff, db, (size_t)(need - dimOff)) != PV_OK) {
      candFail(c, 9, PV_EFILE, "%s", pvErrMsg());
      free(db);
      return -1;
    }
    if (c->fortran && geti32(db + 12 * nb, big) != 12 * nb) {
      candFail(c, 3, PV_EFORMAT, "%s: record marker at byte %lld is %d, expected %lld (end of the %s dimensions record)",
               f->path, dimOff + 12 * nb, geti32(db + 12 * nb, big), 12 * nb, ln);
      free(db);
      return -1;
    }
    c->dims = pvMalloc((size_t)nb * 3, sizeof *c->dims, "PLOT3D dimensions");
    if (!c->dims) {
      candFail(c, 9, PV_ERESOURCE, "%s", pvErrMsg());
      free(db);
      return -1;
    }
    for (long long b = 0; b < nb; b++) {
      int32_t *d = c->dims + 3 * b;
      for (int a = 0; a < 3; a++) d[a] = geti32(db + 12 * b + 4 * a, big);
      r = dimsCheck(d);
      if (r != 0) {
        int sc;
        if (b == 0)
          sc = (r < 0 ? 0 : r) + (c->fortran ? 2 : 0);
        else
          sc = 3 + (c->fortran ? 2 : 0);
        if (r == 2)
          candFail(c, sc, PV_EFORMAT, "%s: block %lld of %lld has dimensions %d x %d x %d (%s): more than the %ld points allowed",
                   f->path, b, nb, d[0], d[1], d[2], ln, (long)PV_MAX_POINTS);
        else
          candFail(c, sc, PV_EFORMAT,
                   "%s: block %lld of %lld has dimensions %d x %d x %d (%s): expected at least 2 points in each direction%s",
                   f->path, b, nb, d[0], d[1], d[2], ln, b > 0 ? " (does the block count lie?)" : "");
        free(db);
        free(c->dims);
        c->dims = NULL;
        return -1;
      }
    }
    free(db);
    c->nb = (int)nb;
    c->dataOff = need;
    return 0;
  }
}

/* 1 if every byte from off to the end of the file is zero. */
static int tailIsZero(P3File *f, long long off) {
  unsigned char buf[4096];
  while (off < f->size) {
    size_t m = f->size - off < (long long)sizeof buf ? (size_t)(f->size - off) : sizeof buf;
    if (p3Read(f, off, buf, m) != PV_OK) return 0;
    for (size_t q = 0; q < m; q++)
      if (buf[q]) return 0;
    off += (long long)m;
  }
  return 1;
}

/* IBLANK values are small integers (0 hole, 1 field, 2 fringe, minus a
   block number); float bits read as int32 are not (|v| >= 2^23 for every
   normal float).  Samples the start of each of the first blocks' arrays. */
static int iblankPlausible(P3File *f, const P3Cand *c, int prec) {
  unsigned char buf[4 * 1024];
  long long off = c->dataOff;
  for (int b = 0; b < c->nb; b++) {
    long long n = blockPoints(c, b), m = n < 1024 ? n : 1024;
    if (b < 8) {
      if (p3Read(f, off + 3 * n * prec, buf, (size_t)(4 * m)) != PV_OK) return 0;
      for (long long q = 0; q < m; q++) {
        int32_t v = geti32(buf + 4 * q, c->big);
        if (v > P3_IBLANK_MAX || v < -P3_IBLANK_MAX) return 0;
      }
    }
    off += blockBytes(KIND_GRID, 0, n, prec, 1);
  }
  return 1;
}

/* Fit a plain candidate's data to the file size. */
static void candFitPlain(P3File *f, P3Cand *c, int kind) {
  static const int opt[4][2] = {{4, 0}, {4, 1}, {8, 0}, {8, 1}};
  int nopt = kind == KIND_GRID ? 4 : 2, best = -1;
  long long tot[4], bestTot = -1, size = f->size;
  char ln[96], wn[256];
  for (int o = 0; o < nopt; o++) {
    int p = kind == KIND_GRID ? opt[o][0] : 4 * (o + 1), ib = kind == KIND_GRID ? opt[o][1] : 0;
    tot[o] = totalBytes(c, kind, p, ib);
    if (tot[o] > size || (tot[o] < size && (size - tot[o] >= padLimit(c, p) || !tailIsZero(f, tot[o])))) continue;
    if (ib && !iblankPlausible(f, c, p)) continue;
    if (tot[o] == size) {
      c->prec = p; c->iblank = ib; c->total = size; c->fit = 2;
      return;
    }
    if (tot[o] > bestTot) {
      best = o;
      bestTot = tot[o];
    }
  }
  if (best >= 0) {
    c->prec = kind == KIND_GRID ? opt[best][0] : 4 * (best + 1);
    c->iblank = kind == KIND_GRID ? opt[best][1] : 0;
    c->total = bestTot;
    c->fit = 1;
    return;
  }
  layoutName(c, ln, sizeof ln);
  whatName(c, kind, wn, sizeof wn);
  const char *hint = otherKindHint(f, c, kind, size);
  char lie[200];
  if (!*hint) hint = countHint(f, c, lie, sizeof lie);
  if (tot[0] > size) {
    candFail(c, 3, PV_EFORMAT, "%s: file is %lld bytes, expected at least %lld for %s (%s, float32)%s", f->path, size,
             tot[0], wn, ln, hint);
  } else if (kind == KIND_GRID) {
    candFail(c, 3, PV_EFORMAT,
             "%s: file is %lld bytes, which fits no layout of %s (%s): expected %lld (float32), %lld (float32 + "
             "IBLANK), %lld (float64) or %lld (float64 + IBLANK), with less than half a value array of zero padding%s",
             f->path, size, wn, ln, tot[0], tot[1], tot[2], tot[3], hint);
  } else {
    candFail(c, 3, PV_EFORMAT,
             "%s: file is %lld bytes, which fits no layout of %s (%s): expected %lld (float32) or %lld (float64), "
             "with less than half a value array of zero padding%s",
             f->path, size, wn, ln, tot[0], tot[1], hint);
  }
}

/* Read the 4-byte marker at off (candidate's byte order). */
static int readMarker(P3File *f, const P3Cand *c, long long off, int32_t *m) {
  unsigned char b[4];
  int rc = p3Read(f, off, b, 4);
  if (rc) return rc;
  *m = geti32(b, c->big);
  return PV_OK;
}

/* Fit a Fortran candidate: precision and IBLANK from the first data
   record, then every marker checked. */
static void candFitFortran(P3File *f, P3Cand *c, int kind) {
  char ln[96], wn[256];
  long long size = f->size, n0 = blockPoints(c, 0), off, minTot;
  int32_t m;
  int prec = 0, ib = 0;
  layoutName(c, ln, sizeof ln);
  whatName(c, kind, wn, sizeof wn);
  minTot = totalBytes(c, kind, 4, 0);
  if (c->dataOff + 4 > size) {
    candFail(c, 5, PV_EFORMAT, "%s: file is %lld bytes, expected at least %lld for %s (%s, float32)", f->path, size,
             minTot, wn, ln);
    return;
  }
  if (readMarker(f, c, c->dataOff, &m)) {
    candFail(c, 9, PV_EFILE, "%s", pvErrMsg());
    return;
  }
  if (kind == KIND_GRID) {
    if (m == 12 * n0) prec = 4, ib = 0;
    else if (m == 16 * n0) prec = 4, ib = 1;
    else if (m == 24 * n0) prec = 8, ib = 0;
    else if (m == 28 * n0) prec = 8, ib = 1;
    else {
      candFail(c, 5, PV_EFORMAT,
               "%s: record marker at byte %lld is %d, expected the coordinates record of block 0 (%d x %d x %d, %s): "
               "%lld (float32), %lld (float32 + IBLANK), %lld (float64) or %lld (float64 + IBLANK) bytes%s",
               f->path, c->dataOff, m, c->dims[0], c->dims[1], c->dims[2], ln, 12 * n0, 16 * n0, 24 * n0, 28 * n0,
               (m == 16 || m == 32) ? " (it is the length of a solution's header record: was a q file given as the grid?)" : "");
      return;
    }
  } else {
    if (m == 16) prec = 4;
    else if (m == 32) prec = 8;
    else {
      int gridLike = m == 12 * n0 || m == 16 * n0 || m == 24 * n0 || m == 28 * n0;
      candFail(c, 5, PV_EFORMAT,
               "%s: record marker at byte %lld is %d, expected 16 (float32) or 32 (float64) for the four header reals "
               "of block 0 (%s)%s",
               f->path, c->dataOff, m, ln,
               gridLike ? " (it is the length of a grid's coordinates record: was an xyz file given as the solution?)" : "");
      return;
    }
  }
  c->prec = prec;
  c->iblank = ib;
  c->total = totalBytes(c, kind, prec, ib);
  if (c->total > size) {
    candFail(c, 5, PV_EFORMAT, "%s: file is %lld bytes, expected %lld for %s (%s, %s)", f->path, size, c->total, wn, ln,
             precName(prec, ib));
    return;
  }
  off = c->dataOff;
  for (int b = 0; b < c->nb; b++) {
    long long n = blockPoints(c, b);
    long long rec[2];
    int nrec;
    if (kind == KIND_GRID) {
      rec[0] = n * (3 * prec + 4 * ib);
      nrec = 1;
    } else {
      rec[0] = 4LL * prec;
      rec[1] = 5 * n * prec;
      nrec = 2;
    }
    for (int r = 0; r < nrec; r++) {
      long long at[2] = {off, off + 4 + rec[r]};
      for (int e = 0; e < 2; e++) {
        if (readMarker(f, c, at[e], &m)) {
          candFail(c, 9, PV_EFILE, "%s", pvErrMsg());
          return;
        }
        if (m != rec[r]) {
          candFail(c, 5, PV_EFORMAT,
                   "%s: record marker at byte %lld is %d, expected %lld (%s of the %s record of block %d of %d, "
                   "%d x %d x %d, %s)",
                   f->path, at[e], m, rec[r], e ? "end" : "start",
                   kind == KIND_GRID ? "coordinates" : (r == 0 ? "header" : "solution"), b, c->nb, c->dims[3 * b],
                   c->dims[3 * b + 1], c->dims[3 * b + 2], precName(prec, ib));
          return;
        }
      }
      off += 8 + rec[r];
    }
  }
  if (size > c->total && (size - c->total >= padLimit(c, prec) || !tailIsZero(f, c->total))) {
    candFail(c, 5, PV_EFORMAT,
             "%s: file is %lld bytes, expected %lld for %s (%s, %s): the %lld bytes after the data are not zero "
             "padding of less than half a value array",
             f->path, size, c->total, wn, ln, precName(prec, ib), size - c->total);
    return;
  }
  c->fit = size == c->total ? 2 : 1;
}

/* Describe a file no reading makes sense of. */
static int p3Garbage(P3File *f, const unsigned char *hb, size_t hn, int kind) {
  char hex[64], asc[24];
  const char *what = "";
  size_t nh = hn < 16 ? hn : 16, text = 1;
  int len = 0;
  for (size_t b = 0; b < nh; b++) len += snprintf(hex + len, sizeof hex - len, "%s%02x", b ? " " : "", hb[b]);
  for (size_t b = 0; b < nh; b++) asc[b] = (hb[b] >= 32 && hb[b] < 127) ? (char)hb[b] : '.';
  asc[nh] = 0;
  for (size_t b = 0; b < hn; b++)
    if (!((hb[b] >= 32 && hb[b] < 127) || hb[b] == '\n' || hb[b] == '\r' || hb[b] == '\t')) text = 0;
  if (hn >= 8 && memcmp(hb, "\x89PNG\r\n\x1a\n", 8) == 0) what = ", a PNG image signature";
  else if (hn >= 2 && hb[0] == 0x1f && hb[1] == 0x8b) what = ", a gzip signature";
  else if (text) what = ", text";
  if (hn >= 12)
    return pvErrSet(PV_EFORMAT,
                    "%s: not a PLOT3D %s file: no plausible layout (plain or Fortran, single- or multi-grid, either byte "
                    "order); the first bytes are %s (\"%s\"%s), as int32 %d %d %d big-endian or %d %d %d little-endian, "
                    "not dimensions",
                    f->path, kindName[kind], hex, asc, what, geti32(hb, 1), geti32(hb + 4, 1), geti32(hb + 8, 1),
                    geti32(hb, 0), geti32(hb + 4, 0), geti32(hb + 8, 0));
  return pvErrSet(PV_EFORMAT, "%s: not a PLOT3D %s file: the first bytes are %s (\"%s\"%s)", f->path, kindName[kind],
                  hex, asc, what);
}

/* Detect the layout; on success *sel is a copy of the chosen candidate
   (dims owned by the caller). */
static int p3Detect(P3File *f, int kind, P3Cand *sel) {
  /* order: Fortran before plain (markers are strong evidence), multi before
     single (a multi-grid header read as single looks plausible) */
  static const int order[8][3] = {{1, 1, 1}, {1, 0, 1}, {1, 1, 0}, {1, 0, 0},
                                  {0, 1, 1}, {0, 0, 1}, {0, 1, 0}, {0, 0, 0}};
  P3Cand cand[8];
  unsigned char hb[64];
  size_t hn = f->size < (long long)sizeof hb ? (size_t)f->size : sizeof hb;
  int rc, pick = -1, best = -1, maxEv = 0;
  if (f->size == 0) return pvErrSet(PV_EFORMAT, "%s: file is empty: expected a PLOT3D %s file", f->path, kindName[kind]);
  rc = p3Read(f, 0, hb, hn);
  if (rc) return rc;
  if (f->size < 12)
    return pvErrSet(PV_EFORMAT, "%s: file is %lld bytes, expected at least 12 for a PLOT3D %s header", f->path, f->size,
                    kindName[kind]);
  for (int n = 0; n < 8; n++) {
    P3Cand *c = cand + n;
    memset(c, 0, sizeof *c);
    c->fortran = order[n][0];
    c->multi = order[n][1];
    c->big = order[n][2];
    if (candHeader(f, hb, hn, c) != 0) continue;
    /* A header that parses under a reading with record markers (all of
       them holding), or as a multi-grid header of two or more blocks whose
       dimensions are all plausible, is evidence that weaker readings of
       the same bytes lack: a truncated Fortran or multi-grid file can read
       as a plain single-grid file whose dimensions are markers or block
       counts, and fit.  The readings are tried strongest first; a weaker
       one is then neither fitted nor taken, and the stronger reading's
       failure is the one reported. */
    c->evidence = c->fortran ? 2 : (c->multi && c->nb >= 2) ? 1 : 0;
    if (c->evidence < maxEv) {
      free(c->dims);
      c->dims = NULL;
      continue;
    }
    maxEv = c->evidence;
    if (c->fortran) candFitFortran(f, c, kind);
    else candFitPlain(f, c, kind);
  }
  for (int n = 0; n < 8 && pick < 0; n++)
    if (cand[n].fit == 2) pick = n;
  for (int n = 0; n < 8 && pick < 0; n++)
    if (cand[n].fit == 1) pick = n;
  if (pick < 0) {
    for (int n = 0; n < 8; n++)
      if ((!maxEv || (cand[n].dims && cand[n].evidence >= maxEv)) && (best < 0 || cand[n].score > cand[best].score))
        best = n;
    if (cand[best].score > 0) rc = pvErrSet(cand[best].code, "%s", cand[best].msg);
    else rc = p3Garbage(f, hb, hn, kind);
  }
  for (int n = 0; n < 8; n++)
    if (n != pick) free(cand[n].dims);
  if (pick < 0) return rc;
  *sel = cand[pick];
  return PV_OK;
}

static int p3CheckBlock(P3File *f, const P3Cand *c, int block) {
  if (block < 0 || block >= c->nb)
    return pvErrSet(PV_EUSAGE, "%s: block %d requested, but the file has %d block%s (0-based: expected 0 to %d)", f->path,
                    block, c->nb, c->nb == 1 ? "" : "s", c->nb - 1);
  return PV_OK;
}

static void p3Layout(const P3Cand *c, long long size, pvPlot3dLayout *lay) {
  if (!lay) return;
  memset(lay, 0, sizeof *lay);
  lay->fortran = c->fortran;
  lay->bigEndian = c->big;
  lay->doublePrec = c->prec == 8;
  lay->multiGrid = c->multi;
  lay->iblank = c->iblank;
  lay->nblocks = c->nb;
  lay->trailing = (long)(size - c->total);
}

/* Read n reals at off: with dst, each less sub into dst[k*stride], the
   non-finite ones counted in *bad; with lo and hi, the range [*lo, *hi]
   of the finite ones, in double (a float64 grid's, before it is stored). */
/* Convert m values of buf (values done.. of the array) into dst, counting
   the non-finite ones and widening lo/hi to the finite ones' range. */
static void convertReals(const unsigned char *buf, const P3Cand *c, size_t done, size_t m, double sub, float *dst,
                         size_t stride, long *bad, double *lo, double *hi) {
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
    ssize_t r = pread(P->fd, buf + got, bytes - got, (off_t)(P->off + (long long)(lo * P->c->prec) + (long long)got));
    if (r <= 0) { P->failed[w] = 1; return; }
    got += (size_t)r;
  }
  P->bad[w] = 0;
  if (P->mm) { P->mm[w][0] = HUGE_VAL; P->mm[w][1] = -HUGE_VAL; }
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
  p3Par P = {fd, c, off, n, per, sub, dst, stride, calloc(nc, sizeof(long)), lo ? malloc(nc * sizeof(double[2])) : NULL,
             calloc(nc, 1)};
  int ok = P.bad && (P.mm || !lo) && P.failed;
  if (ok) {
    pvParallelFor(n, per, readChunk, &P);
    for (size_t w = 0; w < nc && ok; w++) ok = !P.failed[w];
  }
  if (ok) {
    if (lo) { *lo = HUGE_VAL; *hi = -HUGE_VAL; }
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

static int readReals(P3File *f, const P3Cand *c, long long off, size_t n, double sub, float *dst, size_t stride,
                     long *bad, double *lo, double *hi) {
  if (readRealsParallel(f, c, off, n, sub, dst, stride, bad, lo, hi)) return PV_OK;
  unsigned char *buf = pvMalloc(P3_CHUNK, 1, "PLOT3D read buffer");
  size_t per = P3_CHUNK / (size_t)c->prec;
  if (!buf) return PV_ERESOURCE;
  if (lo) { *lo = HUGE_VAL; *hi = -HUGE_VAL; }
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

/* Byte offset of block b's first record (its leading marker if Fortran). */
static long long blockOffset(const P3Cand *c, int kind, int b) {
  long long off = c->dataOff;
  for (int q = 0; q < b; q++) off += blockBytes(kind, c->fortran, blockPoints(c, q), c->prec, c->iblank);
  return off;
}

static void warnTrailing(const P3File *f, const P3Cand *c) {
  if (f->size > c->total)
    pvWarn("%s: %lld bytes follow the data (file is %lld bytes, data end at %lld); ignored", f->path,
           f->size - c->total, f->size, c->total);
}

/* A slab's points k0..k1 of a block of nk points in k (k1 < 0: all). */
static int slabCheck(const P3File *f, const P3Cand *c, int block, int *k0, int *k1) {
  const int nk = c->dims[3 * block + 2];
  if (*k1 < 0) { *k0 = 0; *k1 = nk - 1; return PV_OK; }
  if (*k0 < 0 || *k1 <= *k0 || *k1 > nk - 1)
    return pvErrSet(PV_EUSAGE, "%s: slab of points k = %d to %d requested, but block %d has k = 0 to %d: expected 0 <= k0 < k1 <= %d",
                    f->path, *k0, *k1, block, nk - 1, nk - 1);
  return PV_OK;
}

static int readGrid(P3File *fp, int block, int k0, int k1, pvGrid **out, pvPlot3dLayout *lay) {
  P3File f = *fp;
  const char *path = f.path;
  P3Cand c;
  pvGrid *g = NULL;
  long long off;
  size_t n;
  long bad = 0;
  int rc;
  rc = p3Detect(&f, KIND_GRID, &c);
  if (rc) {
    p3Close(&f);
    return rc;
  }
  rc = p3CheckBlock(&f, &c, block);
  if (!rc) rc = slabCheck(&f, &c, block, &k0, &k1);
  if (rc) goto done;
  g = pvGridNew(c.dims[3 * block], c.dims[3 * block + 1], k1 - k0 + 1, c.iblank);
  if (!g) {
    rc = PV_ERESOURCE;
    goto done;
  }
  /* n: the block's points, each array's length in the file; the slab's
     ns points start at point s0 of each */
  n = (size_t)c.dims[3 * block] * c.dims[3 * block + 1] * c.dims[3 * block + 2];
  const size_t ns = pvGridPoints(g), s0 = (size_t)k0 * g->ni * g->nj;
  off = blockOffset(&c, KIND_GRID, block) + (c.fortran ? 4 : 0);
  if (c.prec == 8) {
    /* float64 far from the origin: stored relative to its centre (the
       whole block's, whatever the slab) */
    double lo[3], hi[3];
    for (int a = 0; a < 3 && !rc; a++) rc = readReals(&f, &c, off + (long long)(a * n * c.prec), n, 0, NULL, 0, NULL, lo + a, hi + a);
    if (!rc) pvGridRecentre(lo, hi, g->origin);
  }
  for (int a = 0; a < 3 && !rc; a++)
    rc = readReals(&f, &c, off + (long long)((a * n + s0) * c.prec), ns, g->origin[a], g->xyz + a, 3, &bad, NULL, NULL);
  if (!rc && c.iblank) rc = readInts(&f, &c, off + (long long)(3 * n * c.prec + 4 * s0), ns, g->iblank);
  if (rc) goto done;
  warnTrailing(&f, &c);
  if (bad) pvWarn("%s: %ld non-finite coordinate values in block %d (read as they are)", path, bad, block);
  pvGridBounds(g);
  p3Layout(&c, f.size, lay);
  *out = g;
  g = NULL;
done:
  pvGridNix(g);
  free(c.dims);
  p3Close(&f);
  return rc;
}

static int readSolution(P3File *fp, int block, int k0, int k1, pvSolution **out, pvPlot3dLayout *lay) {
  P3File f = *fp;
  const char *path = f.path;
  P3Cand c;
  pvSolution *s = NULL;
  unsigned char hdr[32];
  long long off;
  size_t n;
  long bad = 0;
  int rc;
  rc = p3Detect(&f, KIND_SOL, &c);
  if (rc) {
    p3Close(&f);
    return rc;
  }
  rc = p3CheckBlock(&f, &c, block);
  if (!rc) rc = slabCheck(&f, &c, block, &k0, &k1);
  if (rc) goto done;
  s = pvSolutionNew(c.dims[3 * block], c.dims[3 * block + 1], k1 - k0 + 1);
  if (!s) {
    rc = PV_ERESOURCE;
    goto done;
  }
  n = (size_t)c.dims[3 * block] * c.dims[3 * block + 1] * c.dims[3 * block + 2];
  const size_t ns = (size_t)s->ni * s->nj * s->nk, s0 = (size_t)k0 * s->ni * s->nj;
  off = blockOffset(&c, KIND_SOL, block) + (c.fortran ? 4 : 0);
  rc = p3Read(&f, off, hdr, 4 * (size_t)c.prec);
  if (rc) goto done;
  s->fsmach = getReal(hdr, c.big, c.prec);
  s->alpha = getReal(hdr + c.prec, c.big, c.prec);
  s->re = getReal(hdr + 2 * c.prec, c.big, c.prec);
  s->time = getReal(hdr + 3 * c.prec, c.big, c.prec);
  off += 4LL * c.prec + (c.fortran ? 8 : 0);
  if (ns == n) rc = readReals(&f, &c, off, 5 * n, 0, s->q, 1, &bad, NULL, NULL);
  else
    for (int v = 0; v < 5 && !rc; v++)
      rc = readReals(&f, &c, off + (long long)((v * n + s0) * c.prec), ns, 0, s->q + v * ns, 1, &bad, NULL, NULL);
  if (rc) goto done;
  warnTrailing(&f, &c);
  if (bad) pvWarn("%s: %ld non-finite solution values in block %d (read as they are)", path, bad, block);
  p3Layout(&c, f.size, lay);
  *out = s;
  s = NULL;
done:
  pvSolutionNix(s);
  free(c.dims);
  p3Close(&f);
  return rc;
}

int pvPlot3dReadGrid(const char *path, int block, pvGrid **out, pvPlot3dLayout *lay) {
  P3File f;
  int rc;
  if (out) *out = NULL;
  if (!out) return pvErrSet(PV_EINTERNAL, "pvPlot3dReadGrid: no output pointer");
  if ((rc = p3Open(&f, path, KIND_GRID))) return rc;
  return readGrid(&f, block, 0, -1, out, lay);
}

int pvPlot3dReadSolution(const char *path, int block, pvSolution **out, pvPlot3dLayout *lay) {
  P3File f;
  int rc;
  if (out) *out = NULL;
  if (!out) return pvErrSet(PV_EINTERNAL, "pvPlot3dReadSolution: no output pointer");
  if ((rc = p3Open(&f, path, KIND_SOL))) return rc;
  return readSolution(&f, block, 0, -1, out, lay);
}

int pvPlot3dReadGridSlab(const char *path, int block, int k0, int k1, pvGrid **out, pvPlot3dLayout *lay) {
  P3File f;
  int rc;
  if (out) *out = NULL;
  if (!out || k1 < 0) return pvErrSet(PV_EINTERNAL, "pvPlot3dReadGridSlab: no output pointer, or k1 %d < 0", k1);
  if ((rc = p3Open(&f, path, KIND_GRID))) return rc;
  return readGrid(&f, block, k0, k1, out, lay);
}

int pvPlot3dReadSolutionSlab(const char *path, int block, int k0, int k1, pvSolution **out, pvPlot3dLayout *lay) {
  P3File f;
  int rc;
  if (out) *out = NULL;
  if (!out || k1 < 0) return pvErrSet(PV_EINTERNAL, "pvPlot3dReadSolutionSlab: no output pointer, or k1 %d < 0", k1);
  if ((rc = p3Open(&f, path, KIND_SOL))) return rc;
  return readSolution(&f, block, k0, k1, out, lay);
}

/* The same readers over n bytes in memory; `name` stands for the file in
   messages (the fuzz targets and tests use them). */

int pvPlot3dReadGridMem(const void *buf, size_t n, const char *name, int block, pvGrid **out, pvPlot3dLayout *lay) {
  P3File f;
  int rc;
  if (out) *out = NULL;
  if (!out) return pvErrSet(PV_EINTERNAL, "pvPlot3dReadGridMem: no output pointer");
  if ((rc = p3OpenMem(&f, buf, n, name, KIND_GRID))) return rc;
  return readGrid(&f, block, 0, -1, out, lay);
}

int pvPlot3dReadSolutionMem(const void *buf, size_t n, const char *name, int block, pvSolution **out,
                            pvPlot3dLayout *lay) {
  P3File f;
  int rc;
  if (out) *out = NULL;
  if (!out) return pvErrSet(PV_EINTERNAL, "pvPlot3dReadSolutionMem: no output pointer");
  if ((rc = p3OpenMem(&f, buf, n, name, KIND_SOL))) return rc;
  return readSolution(&f, block, 0, -1, out, lay);
}

/* The dimensions of block `block` of a grid (solution 0) or solution
   (solution 1) file, from its header alone, after the same detection and
   checks as a read: to size the work before allocating it.  (Declared in
   tests/fuzz/p3mem.h and where used.) */
int pvPlot3dReadDims(const char *path, int solution, int block, int dims[3], pvPlot3dLayout *lay);
int pvPlot3dReadDims(const char *path, int solution, int block, int dims[3], pvPlot3dLayout *lay) {
  P3File f;
  P3Cand c;
  int rc, kind = solution ? KIND_SOL : KIND_GRID;
  if ((rc = p3Open(&f, path, kind))) return rc;
  rc = p3Detect(&f, kind, &c);
  if (rc) {
    p3Close(&f);
    return rc;
  }
  rc = p3CheckBlock(&f, &c, block);
  if (!rc) {
    memcpy(dims, c.dims + 3 * block, 3 * sizeof *dims);
    p3Layout(&c, f.size, lay);
  }
  free(c.dims);
  p3Close(&f);
  return rc;
}

pvSolution *pvSolutionNew(int ni, int nj, int nk) {
  pvSolution *s;
  size_t n;
  if (ni < 1 || nj < 1 || nk < 1) {
    pvErrSet(PV_EFORMAT, "solution dimensions %d x %d x %d: expected at least 1 point in each direction", ni, nj, nk);
    return NULL;
  }
  n = (size_t)ni * nj * nk;
  if (n > (size_t)PV_MAX_POINTS) {
    pvErrSet(PV_ERESOURCE, "solution dimensions %d x %d x %d: %zu points, more than the %ld allowed", ni, nj, nk, n,
             (long)PV_MAX_POINTS);
    return NULL;
  }
  s = pvCalloc(1, sizeof *s, "solution");
  if (!s) return NULL;
  s->ni = ni; s->nj = nj; s->nk = nk;
  s->q = pvCalloc(5 * n, sizeof(float), "solution values");
  if (!s->q) {
    free(s);
    return NULL;
  }
  return s;
}

void pvSolutionNix(pvSolution *s) {
  if (!s) return;
  free(s->q);
  free(s);
}

/* ------------------------------------------------------- writing */

typedef struct {
  pvOut o;
  int big, prec, fortran;
  int err;
  size_t n;
  unsigned char buf[P3_CHUNK];
} P3Writer;

static void wFlush(P3Writer *w) {
  if (w->n && !w->err && fwrite(w->buf, 1, w->n, w->o.fp) != w->n) w->err = errno ? errno : EIO;
  w->n = 0;
}

static void wBytes(P3Writer *w, const unsigned char *b, size_t n) {
  if (w->n + n > sizeof w->buf) wFlush(w);
  memcpy(w->buf + w->n, b, n);
  w->n += n;
}

static void wI32(P3Writer *w, int32_t v) {
  unsigned char b[4];
  put32(b, (uint32_t)v, w->big);
  wBytes(w, b, 4);
}

static void wReal(P3Writer *w, double v) {
  unsigned char b[8];
  if (w->prec == 8) {
    uint64_t u;
    memcpy(&u, &v, 8);
    put64(b, u, w->big);
  } else {
    float fv = toFloat(v);
    uint32_t u;
    memcpy(&u, &fv, 4);
    put32(b, u, w->big);
  }
  wBytes(w, b, (size_t)w->prec);
}

static void wMarker(P3Writer *w, long long len) {
  if (w->fortran) wI32(w, (int32_t)len);
}

/* Common checks of a layout and block list. */
static int wCheck(const char *path, int nb, const pvPlot3dLayout *L, const int *dims, int kind) {
  if (!path || !*path) return pvErrSet(PV_EOUTPUT, "PLOT3D %s output path is empty: expected a file name", kindName[kind]);
  if (nb < 1) return pvErrSet(PV_EUSAGE, "%s: %d blocks to write: expected at least 1", path, nb);
  if (!L->multiGrid && nb != 1)
    return pvErrSet(PV_EUSAGE, "%s: a single-grid PLOT3D layout holds one block, %d given: expected multiGrid", path, nb);
  for (int b = 0; b < nb; b++) {
    const int *d = dims + 3 * b;
    long long rec;
    if (d[0] < 1 || d[1] < 1 || d[2] < 1)
      return pvErrSet(PV_EUSAGE, "%s: block %d is missing or has dimensions %d x %d x %d: expected a block of at least 1 point each way",
                      path, b, d[0], d[1], d[2]);
    rec = (long long)d[0] * d[1] * d[2] * (kind == KIND_GRID ? 3 * (L->doublePrec ? 8 : 4) + 4 * !!L->iblank
                                                             : 5 * (L->doublePrec ? 8 : 4));
    if (L->fortran && rec > INT32_MAX)
      return pvErrSet(PV_EOUTPUT, "%s: block %d needs a %lld-byte record, more than 4-byte Fortran record markers hold",
                      path, b, rec);
  }
  return PV_OK;
}

static int wOpen(P3Writer **wp, const char *path, const pvPlot3dLayout *L) {
  P3Writer *w = pvCalloc(1, sizeof *w, "PLOT3D writer");
  int rc;
  *wp = NULL;
  if (!w) return PV_ERESOURCE;
  w->big = !!L->bigEndian;
  w->prec = L->doublePrec ? 8 : 4;
  w->fortran = !!L->fortran;
  rc = pvOutOpen(&w->o, path);
  if (rc) {
    free(w);
    return rc;
  }
  *wp = w;
  return PV_OK;
}

static void wHeader(P3Writer *w, int nb, const int *dims, int multi) {
  if (multi) {
    wMarker(w, 4);
    wI32(w, nb);
    wMarker(w, 4);
  }
  wMarker(w, 12LL * nb);
  for (int b = 0; b < 3 * nb; b++) wI32(w, dims[b]);
  wMarker(w, 12LL * nb);
}

static int wClose(P3Writer *w) {
  int rc;
  wFlush(w);
  if (w->err) {
    int e = w->err;
    pvOutAbort(&w->o);
    rc = pvErrSet(PV_EOUTPUT, "cannot write output '%s': %s", w->o.path, strerror(e));
  } else {
    rc = pvOutCommit(&w->o);
  }
  free(w);
  return rc;
}

int pvPlot3dWriteGrids(const char *path, const pvGrid *const *g, int nb, const pvPlot3dLayout *lay) {
  pvPlot3dLayout L;
  P3Writer *w;
  int *dims, rc;
  if (lay) L = *lay;
  else memset(&L, 0, sizeof L);
  if (!g || nb < 1 || nb > P3_SANE_INT) return pvErrSet(PV_EUSAGE, "%s: %d grid blocks to write: expected at least 1", path ? path : "", nb);
  dims = pvCalloc((size_t)nb * 3, sizeof *dims, "PLOT3D dimensions");
  if (!dims) return PV_ERESOURCE;
  for (int b = 0; b < nb; b++)
    if (g[b] && g[b]->xyz) dims[3 * b] = g[b]->ni, dims[3 * b + 1] = g[b]->nj, dims[3 * b + 2] = g[b]->nk;
  rc = wCheck(path, nb, &L, dims, KIND_GRID);
  if (!rc) rc = wOpen(&w, path, &L);
  if (rc) {
    free(dims);
    return rc;
  }
  wHeader(w, nb, dims, L.multiGrid);
  for (int b = 0; b < nb; b++) {
    size_t n = pvGridPoints(g[b]);
    wMarker(w, (long long)n * (3 * w->prec + 4 * !!L.iblank));
    for (int a = 0; a < 3; a++)
      for (size_t p = 0; p < n; p++) wReal(w, g[b]->origin[a] + g[b]->xyz[3 * p + a]);
    if (L.iblank)
      for (size_t p = 0; p < n; p++) wI32(w, g[b]->iblank ? g[b]->iblank[p] : 1);
    wMarker(w, (long long)n * (3 * w->prec + 4 * !!L.iblank));
  }
  free(dims);
  return wClose(w);
}

int pvPlot3dWriteSolutions(const char *path, const pvSolution *const *s, int nb, const pvPlot3dLayout *lay) {
  pvPlot3dLayout L;
  P3Writer *w;
  int *dims, rc;
  if (lay) L = *lay;
  else memset(&L, 0, sizeof L);
  if (!s || nb < 1 || nb > P3_SANE_INT)
    return pvErrSet(PV_EUSAGE, "%s: %d solution blocks to write: expected at least 1", path ? path : "", nb);
  dims = pvCalloc((size_t)nb * 3, sizeof *dims, "PLOT3D dimensions");
  if (!dims) return PV_ERESOURCE;
  for (int b = 0; b < nb; b++)
    if (s[b] && s[b]->q) dims[3 * b] = s[b]->ni, dims[3 * b + 1] = s[b]->nj, dims[3 * b + 2] = s[b]->nk;
  rc = wCheck(path, nb, &L, dims, KIND_SOL);
  if (!rc) rc = wOpen(&w, path, &L);
  if (rc) {
    free(dims);
    return rc;
  }
  wHeader(w, nb, dims, L.multiGrid);
  for (int b = 0; b < nb; b++) {
    size_t n = (size_t)s[b]->ni * s[b]->nj * s[b]->nk;
    wMarker(w, 4LL * w->prec);
    wReal(w, s[b]->fsmach);
    wReal(w, s[b]->alpha);
    wReal(w, s[b]->re);
    wReal(w, s[b]->time);
    wMarker(w, 4LL * w->prec);
    wMarker(w, 5LL * (long long)n * w->prec);
    for (size_t p = 0; p < 5 * n; p++) wReal(w, s[b]->q[p]);
    wMarker(w, 5LL * (long long)n * w->prec);
  }
  free(dims);
  return wClose(w);
}

int pvPlot3dWriteGrid(const char *path, const pvGrid *g, const pvPlot3dLayout *lay) {
  return pvPlot3dWriteGrids(path, &g, 1, lay);
}

int pvPlot3dWriteSolution(const char *path, const pvSolution *s, const pvPlot3dLayout *lay) {
  return pvPlot3dWriteSolutions(path, &s, 1, lay);
}
