/*
** image.c -- the float RGBA image and its 8-bit RGB PNG, written through
** libpng under a temporary name and renamed when complete.
*/
#include <math.h>
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "pvolvis.h"
#include "pvbase.h"

int pvImageNew(int width, int height, pvImage **out) {
  pvImage *im;
  *out = NULL;
  if (width < 1 || height < 1)
    return pvErrSet(PV_EARG, "image of %d x %d pixels: expected at least 1 x 1", width, height);
  if (!(im = pvCalloc(1, sizeof *im, "image"))) return PV_ERESOURCE;
  im->width = width;
  im->height = height;
  if (!(im->rgba = pvCalloc((size_t)width * height * 4, sizeof(float), "image pixels"))) {
    free(im);
    return PV_ERESOURCE;
  }
  *out = im;
  return PV_OK;
}

void pvImageNix(pvImage *im) {
  if (!im) return;
  free(im->rgba);
  free(im);
}

/* Each channel clamped to [0, 1] (NaN as 0) and rounded to the nearest of
   0 .. 255, ties to even: lrintf(c * 255) in the default rounding mode,
   written as (x + 2^23) - 2^23, which rounds x in [0, 255] to an integer
   the same way without a call to libm (the same byte for every float,
   checked over all 2^32).  With SSE2 four pixels at once, packed to
   bytes by the saturating packs (exact here: 0 .. 255). */
static inline uint8_t byteOf(float c) {
  c = c > 0 ? c : 0;
  c = c < 1 ? c : 1;
  return (uint8_t)(int)((c * 255.0f + 0x1.0p23f) - 0x1.0p23f);
}
#if defined(__SSE2__)
static inline __m128i lanesOf(const float *f) {
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1), k = _mm_set1_ps(255),
               r = _mm_set1_ps(0x1.0p23f);
  __m128 c = _mm_loadu_ps(f);
  c = _mm_and_ps(c, _mm_cmpgt_ps(c, zero)); /* NaN and below 0: 0 */
  c = _mm_min_ps(c, one);
  return _mm_cvttps_epi32(_mm_sub_ps(_mm_add_ps(_mm_mul_ps(c, k), r), r));
}
#endif
void pvImageRGB8(const pvImage *im, uint8_t *rgb) {
  const size_t n = (size_t)im->width * im->height;
  const float *in = im->rgba;
  size_t p = 0;
#if defined(__SSE2__)
  /* (each pixel's four bytes stored, the fourth overwritten by the next
     pixel: not for the last one) */
  for (; p + 5 <= n; p += 4) {
    const __m128i a = _mm_packs_epi32(lanesOf(in + 4 * p), lanesOf(in + 4 * p + 4)),
                  b = _mm_packs_epi32(lanesOf(in + 4 * p + 8), lanesOf(in + 4 * p + 12));
    uint8_t q[16];
    _mm_storeu_si128((__m128i *)q, _mm_packus_epi16(a, b));
    for (int k = 0; k < 4; k++) memcpy(rgb + 3 * (p + k), q + 4 * k, 4);
  }
#endif
  for (; p < n; p++)
    for (int a = 0; a < 3; a++) rgb[3 * p + a] = byteOf(in[4 * p + a]);
}

static void pngError(png_structp png, png_const_charp msg) {
  char *buf = png_get_error_ptr(png);
  snprintf(buf, 256, "%s", msg);
  png_longjmp(png, 1);
}
static void pngWarning(png_structp png, png_const_charp msg) {
  (void)png;
  (void)msg;
}

/* The PNG of rgb onto fp (emsg: libpng's message on failure); fast: zlib
   level 1 with its run-length strategy (Z_RLE: matches only at distance 1,
   no hash chains) and the Sub filter, else libpng's defaults.  On the
   Table 1 image the fast one takes 3.5 ms and 116 KB against 3.8 ms and
   130 KB at level 1's default strategy (26 ms and 90 KB: libpng's
   defaults). */
static int pngWrite(FILE *fp, int width, int height, const uint8_t *rgb, char *emsg, const char *what,
                    int fast) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, emsg, pngError, pngWarning);
  png_infop info = NULL;
  if (png) info = png_create_info_struct(png);
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    return pvErrSet(PV_ERESOURCE, "%s: libpng could not start", what);
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return pvErrSet(PV_EOUTPUT, "%s: libpng: %s", what, emsg);
  }
  png_init_io(png, fp);
  if (fast) {
    png_set_compression_level(png, 1);
    png_set_compression_strategy(png, Z_RLE);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  }
  png_set_IHDR(png, info, (png_uint_32)width, (png_uint_32)height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; y++) png_write_row(png, (png_const_bytep)(rgb + (size_t)3 * width * y));
  png_write_end(png, NULL);
  png_destroy_write_struct(&png, &info);
  return PV_OK;
}

int pvPngWriteRGB8(const char *path, int width, int height, const uint8_t *rgb) {
  pvOut o;
  char emsg[256] = "";
  int rc = pvOutOpen(&o, path);
  if (rc) return rc;
  if ((rc = pngWrite(o.fp, width, height, rgb, emsg, path, 0))) {
    pvOutAbort(&o);
    return rc;
  }
  return pvOutCommit(&o);
}

static int pngEncode(int width, int height, const uint8_t *rgb, unsigned char **png, size_t *n, int fast) {
  char emsg[256] = "";
  char *buf = NULL;
  size_t len = 0;
  int rc;
  FILE *fp;
  *png = NULL;
  *n = 0;
  if (!(fp = open_memstream(&buf, &len)))
    return pvErrSet(PV_ERESOURCE, "PNG in memory: cannot open a memory stream");
  rc = pngWrite(fp, width, height, rgb, emsg, "PNG in memory", fast);
  if (fclose(fp) != 0 && !rc) rc = pvErrSet(PV_ERESOURCE, "PNG in memory: out of memory");
  if (rc) {
    free(buf);
    return rc;
  }
  *png = (unsigned char *)buf;
  *n = len;
  return PV_OK;
}

int pvPngEncodeRGB8(int width, int height, const uint8_t *rgb, unsigned char **png, size_t *n) {
  return pngEncode(width, height, rgb, png, n, 0);
}

static int imageEncode(const pvImage *im, unsigned char **png, size_t *n, int fast) {
  uint8_t *rgb = pvMalloc((size_t)im->width * im->height, 3, "PNG pixels");
  int rc;
  *png = NULL;
  *n = 0;
  if (!rgb) return PV_ERESOURCE;
  pvImageRGB8(im, rgb);
  rc = pngEncode(im->width, im->height, rgb, png, n, fast);
  free(rgb);
  return rc;
}

int pvImageEncodePNG(const pvImage *im, unsigned char **png, size_t *n) { return imageEncode(im, png, n, 0); }
int pvImageEncodePNGFast(const pvImage *im, unsigned char **png, size_t *n) {
  return imageEncode(im, png, n, 1);
}

int pvImageWritePNG(const pvImage *im, const char *path) {
  uint8_t *rgb = pvMalloc((size_t)im->width * im->height, 3, "PNG pixels");
  if (!rgb) return PV_ERESOURCE;
  pvImageRGB8(im, rgb);
  int rc = pvPngWriteRGB8(path, im->width, im->height, rgb);
  free(rgb);
  return rc;
}
