/*
** scan.c -- the set-up's scans over arrays of floats, four values at a
** time (GCC's vector extensions, SSE2 on the x86-64 baseline): how many
** values are not finite, and the least and largest value of each of one
** or three interleaved components.  The finiteness count is exact for
** every array; the range is that of a scan in order with strict
** comparisons (the first value in order that has the bound, as grid.c and
** field.c keep it): among finite values only +0 and -0 compare equal with
** different bits, and a bound of zero takes the first zero's.
*/
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "pvbase.h"

typedef uint32_t v4u __attribute__((vector_size(16)));
typedef float v4f __attribute__((vector_size(16)));
typedef int32_t v4i __attribute__((vector_size(16)));

size_t pvFloatsNonFinite(const float *v, size_t n) {
  const v4u expo = {0x7f800000u, 0x7f800000u, 0x7f800000u, 0x7f800000u};
  v4u acc = {0, 0, 0, 0};
  size_t p = 0, bad = 0;
  /* at most 2^28 a lane before the lanes are added up */
  while (n - p >= 4) {
    const size_t m = (n - p) & ~(size_t)3, stop = p + (m < ((size_t)1 << 30) ? m : (size_t)1 << 30);
    for (; p < stop; p += 4) {
      v4u u;
      memcpy(&u, v + p, sizeof u);
      acc -= (v4u)((u & expo) == expo); /* -1 in a lane not finite */
    }
    bad += (size_t)acc[0] + acc[1] + acc[2] + acc[3];
    acc = (v4u){0, 0, 0, 0};
  }
  for (; p < n; p++) {
    uint32_t u;
    memcpy(&u, v + p, sizeof u);
    bad += (u & 0x7f800000u) == 0x7f800000u;
  }
  return bad;
}

static inline v4f vmin(v4f a, v4f b) {
  const v4i m = a < b;
  return (v4f)((m & (v4i)a) | (~m & (v4i)b));
}
static inline v4f vmax(v4f a, v4f b) {
  const v4i m = a > b;
  return (v4f)((m & (v4i)a) | (~m & (v4i)b));
}

void pvFloatsRange(const float *v, size_t n, int comps, float *mn, float *mx) {
  /* 12 values a step (4 points of 3 components, 12 of 1): lane e of
     accumulator r holds component (4 r + e) % comps */
  v4f lo[3], hi[3];
  size_t p = 0;
  for (int a = 0; a < comps; a++) {
    mn[a] = HUGE_VALF;
    mx[a] = -HUGE_VALF;
  }
  if (n >= 12) {
    for (int r = 0; r < 3; r++) {
      memcpy(&lo[r], v + 4 * r, sizeof lo[r]);
      hi[r] = lo[r];
    }
    for (p = 12; n - p >= 12; p += 12)
      for (int r = 0; r < 3; r++) {
        v4f x;
        memcpy(&x, v + p + 4 * r, sizeof x);
        lo[r] = vmin(x, lo[r]);
        hi[r] = vmax(x, hi[r]);
      }
    for (int r = 0; r < 3; r++)
      for (int e = 0; e < 4; e++) {
        const int a = (4 * r + e) % comps;
        if (lo[r][e] < mn[a]) mn[a] = lo[r][e];
        if (hi[r][e] > mx[a]) mx[a] = hi[r][e];
      }
  }
  for (; p < n; p++) {
    const int a = (int)(p % (size_t)comps);
    if (v[p] < mn[a]) mn[a] = v[p];
    if (v[p] > mx[a]) mx[a] = v[p];
  }
  /* a bound of zero: the in-order scan's is the first zero of its
     component (every value before it is on the other side of zero, and
     -0 < +0 is false) */
  for (int a = 0; a < comps; a++)
    for (int side = 0; side < 2; side++) {
      float *b = side ? &mx[a] : &mn[a];
      if (*b != 0) continue;
      for (size_t q = (size_t)a; q < n; q += (size_t)comps)
        if (v[q] == 0) {
          *b = v[q];
          break;
        }
    }
}
