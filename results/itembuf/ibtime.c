/*
** ibtime.c -- CPU seconds of the item buffer and of the walk on one thread
** (results/itembuf/README.md): the Table 1 view in the default mode
** (watertight, pre-integrated) with the engine named, the item buffer drawn
** by pvItemBufferDraw on 1 thread and the frame's walk and compositing by
** pvRender on 1 thread, each REPS times, the process's CPU clock around
** each (less sensitive to the machine's load than the wall clock); the
** minimum and median printed.  Built against a build's libraries:
**   cc -O2 -std=gnu11 -Irenderer -Irenderer/geom -Iharness/scene ... (measure-cpu.sh)
**   ibtime ENGINE REPS   (ENGINE: scalar | simd-float)
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "scene.h"
#include "pvgeom.h"

static double cpuNow(void) {
  struct timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmpd(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

int main(int argc, char **argv) {
  pvhConfig c;
  pvhScene s;
  const int reps = argc > 2 ? atoi(argv[2]) : 5;
  if (argc < 2 || reps < 1 || reps > 100) {
    fprintf(stderr, "usage: ibtime scalar|simd-float REPS (1 to 100)\n");
    return 2;
  }
  pvWarnQuiet = 1;
  pvhConfigDefaults(&c);
  if (pvhConfigLoad(&c, "configs/table1.ini")) {
    fprintf(stderr, "configs/table1.ini: %s\n", pvErrMsg());
    return 1;
  }
  c.intersect = PV_ISECT_WATERTIGHT;
  c.sampling = PV_SAMPLE_PREINT;
  c.engine = !strcmp(argv[1], "simd-float") ? PV_ENGINE_SIMD_FLOAT : PV_ENGINE_SCALAR;
  c.threads = 1;
  if (pvhSceneLoad(&s, &c)) {
    fprintf(stderr, "scene: %s\n", pvErrMsg());
    return 1;
  }
  pvImage *im = NULL;
  if (pvImageNew(s.cam.width, s.cam.height, &im)) return 1;
  double *ib = calloc((size_t)reps, sizeof *ib), *wk = calloc((size_t)reps, sizeof *wk);
  long walls = 0;
  for (int r = 0; r < reps; r++) {
    pvItemBuffer *b = NULL;
    double t0 = cpuNow();
    if (pvItemBufferDraw(s.grid, s.planes, s.sc.data->model, &s.cam, 1, 0, 1, &b)) return 1;
    ib[r] = cpuNow() - t0;
    pvItemBufferNix(b);
    pvStats st;
    t0 = cpuNow();
    if (pvRender(&s.sc, 1, im, &st)) {
      fprintf(stderr, "render: %s\n", pvErrMsg());
      return 1;
    }
    wk[r] = cpuNow() - t0;
    walls = st.walls;
  }
  qsort(ib, (size_t)reps, sizeof *ib, cmpd);
  qsort(wk, (size_t)reps, sizeof *wk, cmpd);
  printf("engine %s reps %d walls %ld: item buffer cpu min %.4f median %.4f s; walk cpu min %.4f median %.4f s; "
         "share of the frame (medians) %.1f%%\n",
         argv[1], reps, walls, ib[0], ib[reps / 2], wk[0], wk[reps / 2],
         100 * ib[reps / 2] / (ib[reps / 2] + wk[reps / 2]));
  free(ib);
  free(wk);
  pvImageNix(im);
  pvhSceneNix(&s);
  return 0;
}
