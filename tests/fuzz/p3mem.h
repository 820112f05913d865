/*
** p3mem.h -- the in-memory PLOT3D readers of renderer/plot3d.c, for the fuzz
** targets and tests/test_badinput.c.  They are the file readers over
** fmemopen: the same detection and checks, `name` standing for the file in
** messages.  (Their prototypes would belong in pvolvis.h, which is not the
** bad-input work's to change.)
*/
#ifndef P3MEM_H
#define P3MEM_H

#include "pvolvis.h"

int pvPlot3dReadGridMem(const void *buf, size_t n, const char *name, int block, pvGrid **out, pvPlot3dLayout *lay);
int pvPlot3dReadSolutionMem(const void *buf, size_t n, const char *name, int block, pvSolution **out,
                            pvPlot3dLayout *lay);
/* Block `block`'s dimensions from the header alone (solution: 1 for a q
   file), with the same detection and checks as a read. */
int pvPlot3dReadDims(const char *path, int solution, int block, int dims[3], pvPlot3dLayout *lay);

#endif
