/*
** fuzz_plot3d.c -- libFuzzer target for the PLOT3D reader: the input bytes
** read as a grid and as a solution file; a read succeeds consistently or
** fails with a message, anything else is a finding.  `make fuzz`; details:
** docs/DESIGN.md, "tests/fuzz/fuzz_plot3d.c".
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pvolvis.h"

static void check(int cond) {
  if (!cond) abort();
}

static void grid(const uint8_t *d, size_t n, int block) {
  pvGrid *g = NULL;
  pvPlot3dLayout lay;
  int rc = pvPlot3dReadGridMem(d, n, "fuzz.xyz", block, &g, &lay);
  if (rc == PV_OK) {
    check(g && g->ni >= 2 && g->nj >= 2 && g->nk >= 2 && g->xyz);
    check(lay.nblocks >= 1 && block < lay.nblocks && lay.trailing >= 0);
    pvGridBounds(g);
    pvGridNix(g);
    if (block == 0 && lay.nblocks > 1) grid(d, n, lay.nblocks - 1);
  } else {
    check(g == NULL && pvErrMsg()[0] != 0);
  }
}

static void solution(const uint8_t *d, size_t n, int block) {
  pvSolution *s = NULL;
  pvPlot3dLayout lay;
  int rc = pvPlot3dReadSolutionMem(d, n, "fuzz.q", block, &s, &lay);
  if (rc == PV_OK) {
    check(s && s->ni >= 1 && s->nj >= 1 && s->nk >= 1 && s->q);
    check(lay.nblocks >= 1 && block < lay.nblocks && lay.trailing >= 0);
    pvSolutionNix(s);
    if (block == 0 && lay.nblocks > 1) solution(d, n, lay.nblocks - 1);
  } else {
    check(s == NULL && pvErrMsg()[0] != 0);
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  pvWarnQuiet = 1;
  grid(data, size, 0);
  solution(data, size, 0);
  return 0;
}
