/*
** image.c -- the float RGBA image and its 8-bit RGB PNG, written through
** libpng under a temporary name and renamed when complete.
*/
#include <math.h>
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

#include "pvolvis.h"

pvImage *pvImageNew(int width, int height) {
  pvImage *im = pvCalloc(1, sizeof *im, "image");
  if (!im) return NULL;
  im->width = width; im->height = height;
  im->rgba = pvCalloc((size_t)width * height * 4, sizeof(float), "image pixels");
  if (!im->rgba) { free(im); return NULL; }
  return im;
}

void pvImageNix(pvImage *im) {
  if (!im) return;
  free(im->rgba);
  free(im);
}

void pvImageRGB8(const pvImage *im, uint8_t *rgb) {
  size_t n = (size_t)im->width * im->height;
  for (size_t p = 0; p < n; p++)
    for (int a = 0; a < 3; a++) {
      float c = im->rgba[4 * p + a];
      if (!(c > 0)) c = 0;
      if (c > 1) c = 1;
      rgb[3 * p + a] = (uint8_t)lrintf(c * 255.0f);
    }
}

static void pngError(png_structp png, png_const_charp msg) {
  char *buf = png_get_error_ptr(png);
  snprintf(buf, 256, "%s", msg);
  png_longjmp(png, 1);
}
static void pngWarning(png_structp png, png_const_charp msg) { (void)png; (void)msg; }

int pvPngWriteRGB8(const char *path, int width, int height, const uint8_t *rgb) {
  pvOut o;
  char emsg[256] = "";
  png_structp png = NULL;
  png_infop info = NULL;
  int rc = pvOutOpen(&o, path);
  if (rc) return rc;
  png = png_create_write_struct(PNG_LIBPNG_VER_STRING, emsg, pngError, pngWarning);
  if (png) info = png_create_info_struct(png);
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    pvOutAbort(&o);
    return pvErrSet(PV_ERESOURCE, "%s: libpng could not start", path);
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    pvOutAbort(&o);
    return pvErrSet(PV_EOUTPUT, "%s: libpng: %s", path, emsg);
  }
  png_init_io(png, o.fp);
  png_set_IHDR(png, info, (png_uint_32)width, (png_uint_32)height, 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; y++) png_write_row(png, (png_const_bytep)(rgb + (size_t)3 * width * y));
  png_write_end(png, NULL);
  png_destroy_write_struct(&png, &info);
  return pvOutCommit(&o);
}

int pvImageWritePNG(const pvImage *im, const char *path) {
  uint8_t *rgb = pvMalloc((size_t)im->width * im->height, 3, "PNG pixels");
  if (!rgb) return PV_ERESOURCE;
  pvImageRGB8(im, rgb);
  int rc = pvPngWriteRGB8(path, im->width, im->height, rgb);
  free(rgb);
  return rc;
}
