/*
** pvwalk.h -- the private header of renderer/walk/: what the library's own
** files (and the unit tests) call that programs outside the library do
** not.  The public API is pvolvis.h; this header adds to it.
*/
#ifndef PVWALK_H
#define PVWALK_H

#include "pvolvis.h"

/* ------------------------------------------------------------ transfer.c */
/* Build the lookup tables (Parse and Default call it). */
void pvTransferPrepare(pvTransfer *tf);

/* -------------------------------------------------------------- preint.c */
/* 1 if pi was built from tf's points (bit for bit), else 0: the scene
   check's test of a table left over from another transfer function. */
int pvPreintOf(const pvPreint *pi, const pvTransfer *tf);
/* The segment of length len (in opacity units) over which the value runs
   linearly from sf to sb: its colour (premultiplied: what it adds in front
   of black), opacity and optical depth, as one compositing step of the
   emission-absorption integral with the transfer functions' colour and
   sigma.  Colour is dropped once the segment's depth passes dEnd (at most
   PV_PREINT_DEPTH_END; the walk passes that less the ray's depth so far). */
void pvPreintSegment(const pvPreint *pi, double sf, double sb, double len, double dEnd, double rgb[3],
                     double *alpha, double *depth);
void pvPreintEndAt(const pvPreint *pi, double v, pvPreintEnd *e);
/* pvPreintSegment from two ends (the same numbers). */
void pvPreintSegmentEnds(const pvPreint *pi, const pvPreintEnd *f, const pvPreintEnd *b, double len,
                         double dEnd, double rgb[3], double *alpha, double *depth);

/* Moved from pvolvis.h: called inside the library only. */

/* -------------------------------------------------------------- engine.c */
/* How many entries the engine table has. */
int pvEngineCount(void);

/* -------------------------------------------------------------- render.c */
/* The stats as JSON members (no braces), for a larger object: buf of n
   bytes; returns buf. */
const char *pvStatsJSON(const pvStats *st, char *buf, size_t n);
/* *sc with the rays that cross a bad cell for its camera (pvBadRaysNew),
   where the scene has bad cells and *sc does not carry them: *local a copy
   with the mask (*badRays, to free), *sc pointed at it; else nothing. */
int pvContextBadRays(const pvContext **sc, pvContext *local, uint8_t **badRays);

/* ------------------------------------------------------------ simdwalk.c */
/* The instruction set's word ([render] simd). */
const char *pvSimdPathName(pvSimdPath p);
/* The scalar engine's walk (engine = scalar where the lane core walks the
   scene, engine.c): pixels [x0, x1) of scanline y by the lane core's
   one-lane double instance that composites with libm's expf as walk.c
   does (simdwalk.c's Scalar lanes), so its cells, walls, values and colour
   are the scalar walk's bit for bit; row + 4 (x - x0) as pvRenderScanline
   fills it, *st's counters added to (laneSlots, laneBusy: one lane), each
   pixel's pvWalkResult at rays[x - x0] and its crossings at
   rec + (x - x0) cap, their counts in nrec[x - x0] (rays, rec NULL: none).
   fr: a frame made with PV_SIMD_SCALAR, or NULL (one grid: the planes,
   points and transfer function read where the scalar walk reads them; a
   multi-block scene: a frame made for the call). */
void pvSimdScalarSpan(const pvContext *sc, const pvSimdFrame *fr, int y, int x0, int x1, float *row,
                      pvStats *st, pvWalkResult *rays, pvCrossing *rec, long cap, long *nrec);
/* Pixel (x, y) by pvSimdScalarSpan (the same bits as in its scanline), its
   crossings recorded as pvWalkPixelRecord records them: at most cap in
   rec, their number in *nrec. */
void pvSimdScalarPixelRecord(const pvContext *sc, const pvSimdFrame *fr, int x, int y, pvWalkResult *ray,
                             pvCrossing *rec, long cap, long *nrec);

/* ----------------------------------------------------------- simdfloat.c */
/* 1 if a frame made for sc by pvRender fuses multiply-adds ([render] simd
   = auto on a processor with FMA). */
int pvSimdFloatFmaFor(const pvContext *sc);
/* 1 if the frame's walk fuses multiply-adds. */
int pvSimdFloatFrameFma(const pvSimdFloatFrame *fr);
/* The frame's instruction set: avx2, avx2+fma (the paper's mode), avx2 or
   avx512 (the default mode, simdfwt.c). */
const char *pvSimdFloatFrameIsa(const pvSimdFloatFrame *fr);

/* ------------------------------------------------------------- simdfwt.c */
/* The instruction set's word. */
const char *pvFwtIsaName(pvFwtIsa isa);
/* The instruction set the frame's walk runs. */
pvFwtIsa pvFwtFrameIsa(const pvFwtFrame *fr);

#endif
