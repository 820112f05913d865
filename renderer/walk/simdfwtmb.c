/*
** simdfwtmb.c -- the float default-mode engine's lanes on a multi-block
** scene (simdfwt.c's walk with LC_MB 1: the lanes' indices into every
** block's part of the frame, each lane carrying its block's shape and
** handed over at a linked face; laneblock.h, lanedrive.h's handover).  A
** file of its own so that simdfwt.c's one-grid lanes are compiled as
** they were (one more instantiation in that file changes how the
** compiler inlines the shared helpers, about +0.15% instructions per
** intersection).  Details: docs/DESIGN.md, "renderer/walk/simdfwt.c".
*/
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "laneblock.h"
#include "pvgeom.h"
#include "pvolvis.h"
#include "pvprivate.h"
#include "simdfwt.h"
#include "walkinline.h"
#include "watertight.h"

#ifdef PV_FW_HAVE
#define LC_MB     1 /* (the multi-block lanes: laneblock.h) */
#define LC_NAME   Avx2Mb
#define LC_TARGET __attribute__((target("avx2")))
#include "lanecore.h"
#undef LC_NAME
#undef LC_TARGET

#ifdef PV_FW_AVX512
#define LC_NAME   Avx512Mb
#define LC_TARGET __attribute__((target("avx2,avx512f,avx512vl,avx512dq,avx512bw")))
#include "lanecore.h"
#undef LC_NAME
#undef LC_TARGET
#endif

#undef LC_MB

void pvFwtScanMb(const fwCtx *C, int avx512) {
#ifdef PV_FW_AVX512
  if (avx512)
    wscanAvx512Mb(C);
  else
#endif
    wscanAvx2Mb(C);
  (void)avx512;
}
#endif
