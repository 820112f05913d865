/*
** cmd_gen.c -- `pvolvis gen bluntfin`: the synthetic blunt-fin-style grid
** and solution written as PLOT3D (PREFIX.xyz and PREFIX.q), in the real
** blunt fin's layout (plain binary, big-endian, float32, single grid)
** unless flags say otherwise.
**
** The pair is all or nothing: both files are reserved first (a bad prefix
** fails before any work), both are written in full onto their temporaries,
** and only then are both renamed; if either cannot be written, neither
** appears (an existing pair is left as it was).
*/
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "harness.h"


static const pvhFlag genFlags[] = {
  {"dims", 1, "NIxNJxNK (default 40x32x32)"},
  {"out", 1, "output prefix"},
  {"fortran", 0, "Fortran unformatted records"},
  {"little", 0, "little-endian"},
  {"double", 0, "float64 values"},
  {"help", 0, "this list"},
  {NULL, 0, NULL}
};


int pvhCmdGen(int argc, char **argv) {
  pvhArgs a;
  pvGrid *g = NULL;
  pvSolution *s = NULL;
  int d[3] = {40, 32, 32}, rc;
  char px[PV_PATH_MAX], pq[PV_PATH_MAX];
  pvhStaged sx, sq;
  memset(&sx, 0, sizeof sx);
  memset(&sq, 0, sizeof sq);
  if ((rc = pvhArgsParse(&a, argc, argv, genFlags, 1, "gen"))) goto err;
  if (pvhArgHas(&a, "help")) {
    printf("usage: pvolvis gen bluntfin|twisted --out PREFIX [flags]\n");
    pvhFlagsPrint(genFlags, 10);
    return PV_OK;
  }
  if (a.npos != 1 || (strcmp(a.pos[0], "bluntfin") && strcmp(a.pos[0], "twisted"))) {
    rc = pvErrSet(PV_EUSAGE, "gen: expected the model name 'bluntfin' or 'twisted', found '%s'", a.npos ? a.pos[0] : "nothing");
    goto err;
  }
  const int twistedModel = !strcmp(a.pos[0], "twisted");
  const char *dims = pvhArg(&a, "dims"), *out = pvhArg(&a, "out");
  if (dims && pvhParseDims(dims, 4, 2048, d) != 0) {
    rc = pvErrSet(PV_EUSAGE, "flag '--dims': expected NIxNJxNK with each 4 to 2048, found '%s'", dims);
    goto err;
  }
  if ((double)d[0] * d[1] * d[2] > (double)PV_MAX_POINTS) {
    rc = pvErrSet(PV_EUSAGE, "flag '--dims': %s makes %.0f points: expected at most %ld", dims ? dims : "", (double)d[0] * d[1] * d[2],
                  (long)PV_MAX_POINTS);
    goto err;
  }
  if (!out || !*out) { rc = pvErrSet(PV_EUSAGE, "gen: expected --out PREFIX, found none"); goto err; }
  if (strlen(out) + 24 > sizeof px) { rc = pvErrSet(PV_EUSAGE, "flag '--out': prefix too long: expected at most %zu characters", sizeof px - 24); goto err; }
  snprintf(px, sizeof px, "%s.xyz", out);
  snprintf(pq, sizeof pq, "%s.q", out);
  if ((rc = pvhStageOpen(&sx, px)) || (rc = pvhStageOpen(&sq, pq))) goto err;
  if ((rc = (twistedModel ? pvSynthTwisted : pvSynthBluntFin)(d[0], d[1], d[2], &g, &s))) goto err;
  pvPlot3dLayout lay;
  memset(&lay, 0, sizeof lay);
  lay.bigEndian = !pvhArgHas(&a, "little");
  lay.fortran = pvhArgHas(&a, "fortran");
  lay.doublePrec = pvhArgHas(&a, "double");
  for (int pass = 0; pass < 2; pass++) {
    errno = 0;
    if (sx.direct == pass && (rc = pvPlot3dWriteGrid(pvhStageTarget(&sx), g, &lay))) { rc = pvhStageFail(&sx, rc, errno); goto err; }
    errno = 0;
    if (sq.direct == pass && (rc = pvPlot3dWriteSolution(pvhStageTarget(&sq), s, &lay))) { rc = pvhStageFail(&sq, rc, errno); goto err; }
  }
  if ((rc = pvhStageCommit(&sx)) || (rc = pvhStageCommit(&sq))) goto err;
  printf("gen: synthetic %s %d x %d x %d -> %s, %s\n", twistedModel ? "twisted duct" : "blunt fin", d[0], d[1], d[2], px, pq);
  pvGridNix(g); pvSolutionNix(s);
  return PV_OK;
err:
  pvhStageAbort(&sx);
  pvhStageAbort(&sq);
  fprintf(stderr, "pvolvis: %s\n", pvErrMsg());
  pvGridNix(g); pvSolutionNix(s);
  return rc;
}
