/*
** simdframes.h -- the engine tests' frames of the SIMD engine: one of a
** scene for each of the engine's paths the processor has (AVX2, SSE, the
** scalar lanes).  Header-only, for the cmocka tests.
*/
#ifndef SIMDFRAMES_H
#define SIMDFRAMES_H

#include "pvolvis.h"

/* fr[q] sc's frame of path q (AVX2, SSE, scalar), NULL where the
   processor lacks it; sc is one the SIMD engine walks (a mode of
   pvSimdWalks or of its face-model hooks, pvSimdFaceWalks). */
static inline void simdFramesNew(const pvContext *sc, pvSimdFrame *fr[3]) {
  const pvSimdPath paths[3] = {PV_SIMD_AVX2, PV_SIMD_SSE, PV_SIMD_SCALAR};
  fr[0] = fr[1] = fr[2] = NULL;
  assert_true(pvSimdWalks(sc) || pvSimdFaceWalks(sc));
  for (int q = 0; q < 3; q++)
    if (pvSimdPathSupported(paths[q])) assert_int_equal(pvSimdFrameNew(sc, paths[q], &fr[q]), PV_OK);
}

static inline void simdFramesNix(pvSimdFrame *fr[3]) {
  for (int q = 0; q < 3; q++) pvSimdFrameNix(fr[q]);
}

#endif
