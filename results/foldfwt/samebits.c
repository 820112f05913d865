/* samebits.c -- one render of a config in given modes through pvRender, its raw
   RGBA floats written to a file and its counts printed: linked against two
   builds' libraries by samebits.sh, so two trees' images compare bit for
   bit (a PNG keeps 8 bits a channel).  Usage: samebits CONFIG WIDTH ENGINE
   SIMD INTERSECT SAMPLING WEIGHTING THREADS BIGTF OUT (pvolvis.h's enum
   values; BIGTF 1: a 10-point transfer function, read by gathers). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "experiments.h"
#include "scene.h"
#include "pvolvis.h"
int main(int argc, char **argv) {
  if (argc < 11) { fprintf(stderr, "usage: samebits CONFIG WIDTH ENGINE SIMD INTERSECT SAMPLING WEIGHTING THREADS BIGTF OUT\n"); return 2; }
  pvhConfig c;
  pvhConfigDefaults(&c);
  pvWarnQuiet = 1;
  if (pvhConfigLoad(&c, argv[1])) { fprintf(stderr, "load %s\n", pvErrMsg()); return 1; }
  int w = atoi(argv[2]);
  if (w > 0) c.view.width = c.view.height = w;
  c.intersect = atoi(argv[5]);
  c.sampling = atoi(argv[6]);
  c.weighting = atoi(argv[7]);
  if (atoi(argv[9])) {
    snprintf(c.colour, sizeof c.colour, "%s",
             "0 0.15 0.25 1, 0.5 0.3 0.5 0.9, 1 0 0.85 1, 1.5 0.5 0.9 0.5, 2 1 1 0.2, 2.4 1 0.8 0.1, "
             "2.7 1 0.5 0, 2.9 1 0.35 0, 3.1 0.9 0.2 0, 3.4 1 0 0");
    snprintf(c.opacity, sizeof c.opacity, "%s", "0 0.35, 1 0.2, 1.8 0.1, 2.6 0.05, 2.95 0.004, 3.2 0.03, 3.4 0.02");
  }
  pvhScene s;
  if (pvhSceneLoad(&s, &c)) { fprintf(stderr, "scene %s\n", pvErrMsg()); return 1; }
  s.sc.mode.engine = atoi(argv[3]);
  s.sc.mode.simdPath = atoi(argv[4]);
  const int W = s.sc.frame.cam->width, H = s.sc.frame.cam->height;
  pvImage *im = NULL;
  pvImageNew(W, H, &im);
  pvStats st;
  int rc = pvRender(&s.sc, atoi(argv[8]), im, &st);
  if (rc) { fprintf(stderr, "render %s\n", pvErrMsg()); return 1; }
  FILE *f = fopen(argv[10], "wb");
  fwrite(im->rgba, sizeof(float), 4 * (size_t)W * H, f);
  fclose(f);
  printf("engine %s isa %s walls %ld handoffs %ld laneScalar %ld covered %ld lost %ld\n", st.engine, st.isa,
         (long)st.walls, (long)st.handoffs, (long)st.laneScalar, (long)st.pixelsCovered, (long)st.lostRays);
  return 0;
}
