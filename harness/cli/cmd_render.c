/*
** cmd_render.c -- `pvolvis render`: one image of a scene, its PNG and its
** statistics, all or nothing (both outputs reserved before any work,
** committed together).  Details: docs/DESIGN.md, "harness/cli/cmd_render.c".
*/
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const pvhFlag renderFlags[] = {{"out", 1, "PNG file to write (default render.png)"},
                                      {"stats", 1, "JSON file for the statistics"},
                                      {"help", 0, "this list"},
                                      {NULL, 0, NULL}};

/* The flags of render: the scene's and its own. */
static pvhFlag allFlags[64];

static void usage(void) {
  printf("usage: pvolvis render [flags]\n");
  pvhFlagsPrint(allFlags, 10);
}

/* s as the inside of a JSON string (paths may hold quotes, backslashes,
   control characters). */
static const char *jsonText(const char *s, char *buf, size_t n) {
  size_t o = 0;
  for (; *s && o + 7 < n; s++) {
    unsigned char ch = (unsigned char)*s;
    if (ch == '"' || ch == '\\')
      buf[o++] = '\\', buf[o++] = (char)ch;
    else if (ch < 0x20)
      o += (size_t)snprintf(buf + o, n - o, "\\u%04x", ch);
    else
      buf[o++] = (char)ch;
  }
  buf[o] = 0;
  return buf;
}

/* ------------------------------------------------- the command */

int pvhCmdRender(int argc, char **argv) {
  pvhArgs a;
  pvhConfig c;
  pvhScene s;
  pvStats st;
  pvImage *im = NULL;
  pvhStaged png, js;
  int rc, loaded = 0;
  memset(&png, 0, sizeof png);
  memset(&js, 0, sizeof js);
  pvhFlagsJoin(allFlags, 64, pvhSceneFlags, renderFlags, NULL);
  if ((rc = pvhArgsParse(&a, argc, argv, allFlags, 0, "render"))) goto err;
  if (pvhArgHas(&a, "help")) {
    usage();
    return PV_OK;
  }
  if ((rc = pvhConfigFromArgs(&c, &a))) goto err;
  const char *out = pvhArg(&a, "out") ? pvhArg(&a, "out") : "render.png";
  const char *stats = pvhArg(&a, "stats");
  if (stats && !strcmp(stats, out)) {
    rc = pvErrSet(PV_EUSAGE, "render: --out and --stats both name '%s': expected two different files", out);
    goto err;
  }
  if ((rc = pvhStageOpen(&png, out))) goto err;
  if (stats && (rc = pvhStageOpen(&js, stats))) goto err;
  if ((rc = pvhSceneLoad(&s, &c))) goto err;
  loaded = 1;
  if (pvImageNew(s.cam.width, s.cam.height, &im)) {
    rc = PV_ERESOURCE;
    goto err;
  }
  if ((rc = pvhSceneFrame(&s, c.threads, im, &st))) goto err;
  if (st.pixelsCovered == 0) {
    /* pvhSceneLoad refuses a view whose item buffer is empty; this is the same check after the fact */
    rc = pvErrSet(PV_ECONFIG,
                  "%s: view sees no part of the grid: no pixel of the %d x %d image is covered: expected "
                  "[view] eye and center that look at the grid",
                  c.path[0] ? c.path : "default view", s.cam.width, s.cam.height);
    goto err;
  }
  printf("render: %s, %s, %d x %d, %d thread%s\n", s.source, c.array[0] ? c.array : c.function, s.cam.width,
         s.cam.height, st.threads, st.threads == 1 ? "" : "s");
  printf("  pixels covered %ld of %ld, walls per ray %.3f, intersections %ld, lost rays %ld\n",
         st.pixelsCovered, st.pixelsTotal, st.wallsPerRay, st.intersections, st.lostRays);
  printf("  frame %.6f s (item buffer %.6f s, walk %.6f s), %.3f ns per intersection for the frame, %.3f for "
         "the walk;"
         " cpu %.6f s\n",
         st.frame_s, st.itembuf_s, st.walk_s, st.nsPerIntersectionFrame, st.nsPerIntersection, st.cpu_s);
  if (s.fieldAsRead)
    printf(
        "  set-up: load %.6f s (the field derived as the solution was read), setup %.6f s (face planes %.6f "
        "(%s), mode data %.6f)\n",
        st.load_s, st.setup_s, s.planes_s, s.planes->computed ? "computed" : "stored", s.modes_s);
  else
    printf("  set-up: load %.6f s, setup %.6f s (field %.6f, face planes %.6f (%s), mode data %.6f)\n",
           st.load_s, st.setup_s, s.field_s, s.planes_s, s.planes->computed ? "computed" : "stored",
           s.modes_s);
  double triFrac = s.sc.data->model ? pvFaceModelTriangleFraction(s.sc.data->model) : 0;
  if (s.sc.data->mb && s.sc.data->model) {
    /* every block's faces */
    double tri = 0, all = 0;
    for (int b = 0; b < s.sc.data->mb->nb; b++)
      for (int f = 0; f < 3; f++) {
        tri += (double)s.sc.data->mb->blk[b].model->triangles[f];
        all += (double)s.sc.data->mb->blk[b].model->count[f];
      }
    triFrac = all > 0 ? tri / all : 0;
  }
  {
    char line[512];
    fputs(pvhSceneCheckLine(&s, &st, line, sizeof line), stdout);
  }
  printf("  engine %s (%d lane%s, %s, %s)", st.engine, st.lanes, st.lanes == 1 ? "" : "s", st.precision,
         st.isa);
  if (st.handoffs) printf(", %ld rays handed to the scalar watertight walk", st.handoffs);
  printf("\n");
  printf("  intersect %s, sampling %s", pvIntersectName(s.sc.mode.intersect),
         pvSamplingName(s.sc.mode.sampling));
  if (s.sc.data->model)
    printf(": %.4f%% of faces modelled as two triangles (planar tolerance %g)", 100 * triFrac,
           s.sc.data->model->tol);
  printf("\n");
  {
    char extra[3 * PV_PATH_MAX + 1024], src[2 * PV_PATH_MAX], cq[1024];
    snprintf(
        extra, sizeof extra,
        "  \"source\": \"%s\",\n  \"synthetic\": %d,\n  \"function\": \"%s\",\n  \"weighting\": \"%s\",\n"
        "  \"width\": %d,\n  \"height\": %d,\n  \"peak_rss_kib\": %ld,\n"
        "  \"intersect\": \"%s\",\n  \"sampling\": \"%s\",\n  \"face_triangle_fraction\": %.6f,\n"
        "  \"setup_read_s\": %.6f,\n  \"setup_field_s\": %.6f,\n  \"setup_planes_s\": %.6f,\n  "
        "\"setup_modes_s\": %.6f,\n"
        "  \"load_cpu_s\": %.6f,\n  \"setup_cpu_s\": %.6f,\n  \"itembuf_cpu_s\": %.6f,\n"
        "  \"planes\": \"%s\",\n  \"field_as_read\": %d,\n%s",
        jsonText(s.source, src, sizeof src), s.synthetic, c.array[0] ? c.array : c.function,
        c.weighting == PV_WEIGHT_EQUAL ? "equal" : "distance", s.cam.width, s.cam.height, pvhPeakRSSKiB(),
        pvIntersectName(s.sc.mode.intersect), pvSamplingName(s.sc.mode.sampling), triFrac, s.read_s,
        s.field_s, s.planes_s, s.modes_s, s.load_cpu_s, s.setup_cpu_s, s.itembuf_cpu_s,
        s.planes->computed ? "computed" : "stored", s.fieldAsRead, pvCellQualityJSON(&s.cq, cq, sizeof cq));
    /* regular files onto their temporaries, then devices, then the
       renames; output_s is the PNG's writing, when it precedes the stats'
       (not measured when the PNG goes to a device and the stats to a file) */
    for (int pass = 0; pass < 2; pass++) {
      errno = 0;
      double t0 = pvClockWall();
      if (png.direct == pass && (rc = pvImageWritePNG(im, pvhStageTarget(&png)))) {
        rc = pvhStageFail(&png, rc, errno);
        goto err;
      }
      if (png.direct == pass) st.output_s = pvClockWall() - t0;
      errno = 0;
      if (stats && js.direct == pass && (rc = pvStatsWriteJSON(&st, pvhStageTarget(&js), extra))) {
        rc = pvhStageFail(&js, rc, errno);
        goto err;
      }
    }
  }
  if (stats && (rc = pvhStageCommit(&js))) goto err;
  if ((rc = pvhStageCommit(&png))) goto err;
  pvImageNix(im);
  pvhSceneNix(&s);
  return PV_OK;
err:
  pvhStageAbort(&png);
  pvhStageAbort(&js);
  pvImageNix(im);
  if (loaded) pvhSceneNix(&s);
  fprintf(stderr, "pvolvis: %s\n", pvErrMsg());
  return rc;
}
