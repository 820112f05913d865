/*
** pvbase.h -- the private header of renderer/base/: what the library's own
** files (and the unit tests) call that programs outside the library do
** not.  The public API is pvolvis.h; this header adds to it.
*/
#ifndef PVBASE_H
#define PVBASE_H

#include "pvolvis.h"

/* A function built for AVX2 and for the x86-64 baseline, the one this
   processor runs picked at load time (GCC's target_clones: an ifunc).  Not
   under ThreadSanitizer, whose runtime is not yet set up when the dynamic
   loader calls the (instrumented) resolver: a TSan build has the baseline
   copy only.  Both copies give the same bits. */
#if defined(__SANITIZE_THREAD__)
#define PV_CLONES_AVX2
#else
#define PV_CLONES_AVX2 __attribute__((target_clones("avx2", "default")))
#endif

/* ---------------------------------------------------------------- scan.c */
/* How many of v[0..n) are not finite (infinite or NaN). */
size_t pvFloatsNonFinite(const float *v, size_t n);
/* The least and largest value of each of comps (1 or 3; n a multiple of
   it) interleaved components of v[0..n), every value finite, into mn[],
   mx[] (HUGE_VALF, -HUGE_VALF where none): the bits of a scan in order
   with strict comparisons (a bound of zero: the first zero's sign). */
void pvFloatsRange(const float *v, size_t n, int comps, float *mn, float *mx);

/* --------------------------------------------------------------- image.c */
/* 8-bit RGB of the image (round(255 * clamp(c))), 3 bytes per pixel. */
void pvImageRGB8(const pvImage *im, uint8_t *rgb);

/* -------------------------------------------------------------- output.c */
void pvOutProtectClear(void);

#endif
