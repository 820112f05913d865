/*
** cmd_gen.c -- `pvolvis gen bluntfin`: the synthetic blunt-fin-style grid
** and solution written as PLOT3D (PREFIX.xyz and PREFIX.q), in the real
** blunt fin's layout (plain binary, big-endian, float32, single grid).
*/
#include <stdio.h>
#include <string.h>

#include "harness.h"

static const pvhFlag genFlags[] = {
  {"dims", 1, "NIxNJxNK (default 40x32x32)"},
  {"out", 1, "output prefix"},
  {"fortran", 0, "Fortran unformatted records"},
  {"little", 0, "little-endian"},
  {"double", 0, "float64 values"},
  {NULL, 0, NULL}
};

int pvhCmdGen(int argc, char **argv) {
  pvhArgs a;
  pvGrid *g = NULL;
  pvSolution *s = NULL;
  int d[3] = {40, 32, 32}, rc;
  char px[PV_PATH_MAX], pq[PV_PATH_MAX];
  if ((rc = pvhArgsParse(&a, argc, argv, genFlags, 1, "gen"))) goto err;
  if (a.npos != 1 || strcmp(a.pos[0], "bluntfin")) {
    rc = pvErrSet(PV_EUSAGE, "gen: expected the model name 'bluntfin', found '%s'", a.npos ? a.pos[0] : "nothing");
    goto err;
  }
  const char *dims = pvhArg(&a, "dims"), *out = pvhArg(&a, "out");
  if (dims && (sscanf(dims, "%dx%dx%d", &d[0], &d[1], &d[2]) != 3 || d[0] < 4 || d[1] < 4 || d[2] < 4 || d[0] > 2048 || d[1] > 2048 || d[2] > 2048)) {
    rc = pvErrSet(PV_EUSAGE, "flag '--dims': expected NIxNJxNK with each 4 to 2048, found '%s'", dims);
    goto err;
  }
  if (!out || !*out) { rc = pvErrSet(PV_EUSAGE, "gen: expected --out PREFIX, found none"); goto err; }
  if (strlen(out) + 8 > sizeof px) { rc = pvErrSet(PV_EUSAGE, "flag '--out': prefix too long"); goto err; }
  snprintf(px, sizeof px, "%s.xyz", out);
  snprintf(pq, sizeof pq, "%s.q", out);
  if ((rc = pvSynthBluntFin(d[0], d[1], d[2], &g, &s))) goto err;
  pvPlot3dLayout lay;
  memset(&lay, 0, sizeof lay);
  lay.bigEndian = !pvhArgHas(&a, "little");
  lay.fortran = pvhArgHas(&a, "fortran");
  lay.doublePrec = pvhArgHas(&a, "double");
  if ((rc = pvPlot3dWriteGrid(px, g, &lay))) goto err;
  if ((rc = pvPlot3dWriteSolution(pq, s, &lay))) goto err;
  printf("gen: synthetic blunt fin %d x %d x %d -> %s, %s\n", d[0], d[1], d[2], px, pq);
  pvGridNix(g); pvSolutionNix(s);
  return PV_OK;
err:
  fprintf(stderr, "pvolvis: %s\n", pvErrMsg());
  pvGridNix(g); pvSolutionNix(s);
  return rc;
}
