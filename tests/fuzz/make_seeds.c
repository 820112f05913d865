/*
** make_seeds.c -- the PLOT3D seed corpus (tests/fuzz/corpus_plot3d/): the
** synthetic blunt fin at 4 x 4 x 4 in every layout the reader knows, run
** once by hand (the files are committed).  The layouts and the command:
** docs/DESIGN.md, "tests/fuzz/make_seeds.c".
*/
#include <stdio.h>
#include <string.h>

#include "pvolvis.h"

int main(int argc, char **argv) {
  pvGrid *g[2];
  pvSolution *s[2];
  char path[PV_PATH_MAX];
  int count = 0;
  if (argc != 2) {
    fprintf(stderr, "usage: make_seeds DIR\n");
    return 2;
  }
  if (pvSynthBluntFin(4, 4, 4, &g[0], &s[0]) || pvSynthBluntFin(4, 3, 4, &g[1], &s[1])) {
    fprintf(stderr, "make_seeds: %s\n", pvErrMsg());
    return 1;
  }
  for (int lay = 0; lay < 32; lay++) {
    pvPlot3dLayout L;
    memset(&L, 0, sizeof L);
    L.fortran = lay & 1;
    L.bigEndian = (lay >> 1) & 1;
    L.doublePrec = (lay >> 2) & 1;
    L.multiGrid = (lay >> 3) & 1;
    L.iblank = (lay >> 4) & 1;
    const char *name = L.fortran ? "fortran" : "plain";
    const char *end = L.bigEndian ? "be" : "le";
    const char *prec = L.doublePrec ? "f64" : "f32";
    const char *multi = L.multiGrid ? "multi" : "single";
    int nb = L.multiGrid ? 2 : 1;
    snprintf(path, sizeof path, "%s/%s_%s_%s_%s%s.xyz", argv[1], name, end, prec, multi,
             L.iblank ? "_iblank" : "");
    if (pvPlot3dWriteGrids(path, (const pvGrid *const *)g, nb, &L)) goto bad;
    count++;
    if (!L.iblank) {
      snprintf(path, sizeof path, "%s/%s_%s_%s_%s.q", argv[1], name, end, prec, multi);
      if (pvPlot3dWriteSolutions(path, (const pvSolution *const *)s, nb, &L)) goto bad;
      count++;
    }
  }
  printf("make_seeds: %d files in %s\n", count, argv[1]);
  return 0;
bad:
  fprintf(stderr, "make_seeds: %s\n", pvErrMsg());
  return 1;
}
