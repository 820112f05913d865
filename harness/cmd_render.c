/*
** cmd_render.c -- `pvolvis render`: one image of a scene, its PNG and its
** statistics.
*/
#include <stdlib.h>
#include <string.h>

#include "harness.h"

static const pvhFlag renderFlags[] = {
  {"out", 1, "PNG file to write (default render.png)"},
  {"stats", 1, "JSON file for the statistics"},
  {"help", 0, "this list"},
  {NULL, 0, NULL}
};

/* The flags of render: the scene's and its own. */
static pvhFlag allFlags[64];

static void usage(void) {
  printf("usage: pvolvis render [flags]\n");
  for (const pvhFlag *f = allFlags; f->name; f++) printf("  --%-10s %s %s\n", f->name, f->hasValue ? "V" : " ", f->help);
}

int pvhCmdRender(int argc, char **argv) {
  pvhArgs a;
  pvhConfig c;
  pvhScene s;
  pvStats st;
  pvImage *im = NULL;
  int rc, n = 0;
  for (const pvhFlag *f = pvhSceneFlags; f->name; f++) allFlags[n++] = *f;
  for (const pvhFlag *f = renderFlags; f->name; f++) allFlags[n++] = *f;
  allFlags[n].name = NULL;
  if ((rc = pvhArgsParse(&a, argc, argv, allFlags, 0, "render"))) goto err;
  if (pvhArgHas(&a, "help")) { usage(); return PV_OK; }
  if ((rc = pvhConfigFromArgs(&c, &a))) goto err;
  const char *out = pvhArg(&a, "out") ? pvhArg(&a, "out") : "render.png";
  const char *stats = pvhArg(&a, "stats");
  if ((rc = pvhSceneLoad(&s, &c))) goto err;
  if (s.synthetic) fprintf(stderr, "pvolvis: rendering the synthetic blunt-fin grid (%s)\n", s.source);
  if (!(im = pvImageNew(s.cam.width, s.cam.height))) { rc = PV_ERESOURCE; pvhSceneNix(&s); goto err; }
  if ((rc = pvRender(&s.sc, c.threads, im, &st))) { pvImageNix(im); pvhSceneNix(&s); goto err; }
  if (st.pixels_covered == 0)
    pvWarn("the view sees no part of the grid: every pixel is background");
  printf("render: %s, %s, %d x %d, %d thread%s\n", s.source, c.function, s.cam.width, s.cam.height, st.threads, st.threads == 1 ? "" : "s");
  printf("  pixels covered %ld of %ld, walls per ray %.3f, intersections %ld, lost rays %ld\n",
         st.pixels_covered, st.pixels_total, st.walls_per_ray, st.intersections, st.lost_rays);
  printf("  elapsed %.6f s, cpu %.6f s, %.3f ns per intersection (item buffer %.6f s)\n",
         st.elapsed_s, st.cpu_s, st.ns_per_intersection, s.itembuf_s);
  if ((rc = pvImageWritePNG(im, out))) { pvImageNix(im); pvhSceneNix(&s); goto err; }
  if (stats) {
    char extra[3 * PV_PATH_MAX];
    snprintf(extra, sizeof extra,
             "  \"source\": \"%s\",\n  \"synthetic\": %d,\n  \"function\": \"%s\",\n  \"weighting\": \"%s\",\n"
             "  \"width\": %d,\n  \"height\": %d,\n  \"itembuf_s\": %.6f",
             s.source, s.synthetic, c.function, c.weighting == PV_WEIGHT_EQUAL ? "equal" : "distance",
             s.cam.width, s.cam.height, s.itembuf_s);
    if ((rc = pvStatsWriteJSON(&st, stats, extra))) { pvImageNix(im); pvhSceneNix(&s); goto err; }
  }
  pvImageNix(im);
  pvhSceneNix(&s);
  return PV_OK;
err:
  fprintf(stderr, "pvolvis: %s\n", pvErrMsg());
  return rc;
}
