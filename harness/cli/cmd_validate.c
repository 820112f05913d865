/*
** cmd_validate.c -- `pvolvis validate`: the renderer's traversal checked
** ray by ray against the independent Embree reference (harness/reference/), with a
** readable summary, a JSON report, an agreement image and the Embree-driven
** render.  Exit status PV_OK when at least 99.99% of the covered rays match
** and none is lost, else PV_EVALIDATE.  Details: docs/DESIGN.md,
** "harness/cli/cmd_validate.c".
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "pvref.h"

static const pvhFlag validateFlags[] = {
    {"json", 1, "JSON report to write"},
    {"image", 1,
     "agreement PNG: grey match, white edge tie, black uncovered, red wrong coverage, magenta lost, yellow "
     "missed, cyan reordered, blue extra"},
    {"embree-image", 1, "PNG of the Embree-driven render"},
    {"faithful-image", 1, "PNG of the faithful render (the walk's)"},
    {"diagonal", 1,
     "ac|bd: the triangulation of each face (default: the config's [validate] diagonal, else ac)"},
    {"pixel", 1, "X,Y: print both crossing lists of this pixel"},
    {"help", 0, "this list"},
    {NULL, 0, NULL}};

static pvhFlag allFlags[64];

static void usage(void) {
  printf("usage: pvolvis validate [flags]\n");
  printf("  Walks every pixel's ray and traces it through every cell face with Embree;\n");
  printf("  compares coverage, entry cell, walls, the cell sequence and t at each crossing.\n");
  pvhFlagsPrint(allFlags, 14);
  printf("  exit status 0 when >= %.2f%% of covered rays match and none is lost, else %d; on a grid with\n"
         "  bad cells (pvolvis check) judged on the rays that avoid them, both figures stated\n",
         100 * PVR_AGREEMENT, PV_EVALIDATE);
}

/* A JSON string literal of s into out. */
static void jsonString(FILE *fp, const char *s) {
  fputc('"', fp);
  for (; *s; s++) {
    unsigned char ch = (unsigned char)*s;
    if (ch == '"' || ch == '\\')
      fprintf(fp, "\\%c", ch);
    else if (ch < 0x20)
      fprintf(fp, "\\u%04x", ch);
    else
      fputc(ch, fp);
  }
  fputc('"', fp);
}

static int writeJSON(const char *path, const pvhScene *s, const pvhConfig *c, const pvrFaceBVHInfo *info,
                     const pvrReport *r, int diagonal) {
  pvOut o;
  int rc = pvOutOpen(&o, path);
  if (rc) return rc;
  FILE *fp = o.fp;
  const pvrTErr *h = &r->terr;
  fprintf(fp, "{\n  \"command\": \"validate\",\n  \"source\": ");
  jsonString(fp, s->source);
  fprintf(fp, ",\n  \"synthetic\": %d,\n  \"blocks\": %d,\n  \"function\": ", s->synthetic,
          pvhSceneBlockCount(s));
  jsonString(fp, c->function);
  fprintf(fp, ",\n  \"weighting\": \"%s\",\n", c->weighting == PV_WEIGHT_EQUAL ? "equal" : "distance");
  fprintf(fp, "  \"width\": %d,\n  \"height\": %d,\n  \"threads\": %d,\n  \"diagonal\": \"%s\",\n",
          s->cam.width, s->cam.height, r->threads, diagonal ? "bd" : "ac");
  fprintf(fp, "  \"faces\": %ld,\n  \"triangles\": %ld,\n  \"triangles_skipped\": %ld,\n", info->faces,
          info->triangles, info->skipped);
  fprintf(
      fp,
      "  \"rays_total\": %ld,\n  \"rays_covered\": %ld,\n  \"rays_matching\": %ld,\n  \"rays_tied\": %ld,\n"
      "  \"agreement\": %.9f,\n  \"agreement_exact\": %.9f,\n  \"agreement_needed\": %.6f,\n",
      r->rays_total, r->rays_covered, r->rays_matching, r->rays_tied, r->agreement, r->agreement_exact,
      PVR_AGREEMENT);
  fprintf(fp, "  \"edge_tie\": %ld,\n  \"graze_tie\": %ld,\n", r->cls[PVR_TIE], r->rays_grazing);
  fprintf(
      fp,
      "  \"bad_cells\": %ld,\n  \"rays_through_bad_cells\": %ld,\n  \"mismatch_through_bad_cells\": %ld,\n"
      "  \"rays_avoiding_bad_cells\": %ld,\n  \"mismatch_avoiding_bad_cells\": %ld,\n"
      "  \"lost_avoiding_bad_cells\": %ld,\n  \"agreement_avoiding_bad_cells\": %.9f,\n",
      r->bad_cells, r->rays_bad, r->mismatch_bad, r->rays_good, r->mismatch_good, r->lost_good,
      r->agreement_good);
  fprintf(fp,
          "  \"uncovered\": %ld,\n  \"wrong_coverage\": %ld,\n  \"lost_rays\": %ld,\n  \"missed_crossing\": "
          "%ld,\n"
          "  \"reordered\": %ld,\n  \"extra_crossing\": %ld,\n",
          r->cls[PVR_UNCOVERED], r->cls[PVR_COVERAGE], r->lostRays, r->cls[PVR_MISSED], r->cls[PVR_REORDERED],
          r->cls[PVR_EXTRA]);
  fprintf(fp, "  \"crossings_missed\": %ld,\n  \"crossings_extra\": %ld,\n  \"crossings_reordered\": %ld,\n",
          r->crossings_missed, r->crossings_extra, r->crossings_reordered);
  fprintf(fp, "  \"walk_lost\": %ld,\n  \"entry_mismatch\": %ld,\n  \"walls_mismatch\": %ld,\n", r->walk_lost,
          r->entry_mismatch, r->walls_mismatch);
  fprintf(fp, "  \"ref_inconsistent\": %ld,\n  \"ref_inconsistent_mismatch\": %ld,\n", r->ref_inconsistent,
          r->ref_inconsistent_mismatch);
  fprintf(fp, "  \"walk_walls\": %ld,\n  \"ref_walls\": %ld,\n  \"ref_raw_hits\": %ld,\n", r->walk_walls,
          r->ref_walls, r->ref_raw_hits);
  fprintf(
      fp,
      "  \"t_error\": {\"crossings\": %ld, \"max\": %.6g, \"p99\": %.6g, \"p50\": %.6g, \"mean\": %.6g},\n",
      h->n, h->max, pvrTErrQuantile(h, 0.99), pvrTErrQuantile(h, 0.5), h->n ? h->sum / h->n : 0.0);
  fprintf(fp,
          "  \"traversal_s\": %.6f,\n  \"embree_build_s\": %.6f,\n  \"embree_trace_s\": %.6f,\n"
          "  \"embree_shade_s\": %.6f,\n  \"embree_render_s\": %.6f,\n  \"itembuf_s\": %.6f,\n  \"wall_s\": "
          "%.6f,\n",
          r->traversal_s, info->build_s, r->embree_trace_s, r->embree_shade_s,
          r->embree_trace_s + r->embree_shade_s, s->itembuf_s, r->wall_s);
  fprintf(fp,
          "  \"embree_render\": {\"rmse_rgb\": %.6g, \"max_rgb\": %.6g, \"rmse_alpha\": %.6g, \"max_alpha\": "
          "%.6g},\n",
          r->rmse_rgb, r->max_rgb, r->rmse_alpha, r->max_alpha);
  fprintf(fp, "  \"first_mismatch\": {");
  for (int k = PVR_COVERAGE, first = 1; k < PVR_NCLASS; k++, first = 0) {
    fprintf(fp, "%s\"%s\": ", first ? "" : ", ", pvrClassName((pvrClass)k));
    if (r->firstX[k] >= 0)
      fprintf(fp, "[%d, %d]", r->firstX[k], r->firstY[k]);
    else
      fprintf(fp, "null");
  }
  fprintf(fp, "},\n  \"validated\": %s\n}\n", pvrReportPasses(r) ? "true" : "false");
  return pvOutCommit(&o);
}

static int writeAgreement(const char *path, const uint8_t *cls, int W, int H) {
  uint8_t *rgb = pvMalloc((size_t)W * H, 3, "agreement image");
  if (!rgb) return PV_ERESOURCE;
  for (size_t p = 0; p < (size_t)W * H; p++) pvrClassColour((pvrClass)cls[p], rgb + 3 * p);
  int rc = pvPngWriteRGB8(path, W, H, rgb);
  free(rgb);
  return rc;
}

/* Both crossing lists of one pixel, side by side (a multi-block scene's
   cells named by block too): the walk's by the scene's engine's per-ray
   record (op, its frame), as pvrValidate records it. */
static int explainPixelBy(const pvhScene *s, const pvrFaceBVH *ref, const pvEngineOps *op, const void *frame,
                          int x, int y) {
  pvrGrids gs;
  pvrFaceBVHGrids(ref, &gs);
  const pvGrid *g = s->grid;
  const int multi = gs.mb != NULL;
  long cap = 64, nw = 0;
  for (int b = 0; b < (multi ? gs.mb->nb : 1); b++) {
    const pvGrid *gb = multi ? gs.mb->blk[b].grid : g;
    cap += 8 * (long)(gb->ni + gb->nj + gb->nk);
  }
  pvCrossing *w;
  pvWalkResult ray;
  pvrPath p;
  pvrRayCmp cmp;
  double dir[3];
  int rc;
  for (;;) {
    if (!(w = pvMalloc((size_t)cap, sizeof *w, "walk records"))) return PV_ERESOURCE;
    op->record(&s->sc, frame, x, y, &ray, w, cap, &nw);
    if (ray.walls <= cap) break;
    cap = ray.walls;
    free(w);
  }
  pvrPathInit(&p);
  pvCameraRay(&s->cam, x + 0.5, y + 0.5, dir);
  if ((rc = pvrTraceRay(ref, s->cam.eye, dir, &p)) ||
      (rc = pvrCompareRayGrids(&gs, &ray, w, nw, &p, &cmp, NULL))) {
    free(w);
    pvrPathFree(&p);
    return rc;
  }
  printf(
      "pixel (%d,%d): %s (differing crossings span %.3g cell diagonals); walk %ld crossings%s, reference %ld "
      "(%ld Embree hits, %ld taken at an edge, %ld edge repeats dropped%s)\n  ray: eye %.17g %.17g %.17g dir "
      "%.17g %.17g %.17g\n",
      x, y, pvrClassName(cmp.cls), cmp.tieSpan, nw, ray.lost ? " (lost)" : "", p.nx, p.raw, p.edgeFixes,
      p.edgeDups, p.inconsistent ? ", mended" : "", s->cam.eye[0], s->cam.eye[1], s->cam.eye[2], dir[0],
      dir[1], dir[2]);
  if (s->sc.data->bad) {
    /* whether this ray is one the walk cannot vouch for */
    uint8_t *mask = NULL;
    if (pvBadRaysNew(s->sc.data->bad, &s->cam, 1, &mask) == PV_OK)
      printf("  %s\n",
             mask[(size_t)y * s->cam.width + x]
                 ? "the ray crosses a bad cell (or one within PV_CQ_HALO cells of one): the walk cannot "
                   "vouch for it (pvolvis check)"
                 : "the ray avoids the grid's bad cells");
    free(mask);
  }
  printf("  %4s  %-40s  %-40s  %s\n", "#",
         multi ? "walk: t  block:cell (i,j,k) face" : "walk: t  cell (i,j,k) face",
         multi ? "reference: t  block:cell (i,j,k) face" : "reference: t  cell (i,j,k) face", "dt/diag");
  for (long q = 0; q < nw || q < p.nx; q++) {
    char a[80] = "", b[80] = "", d[32] = "", at[16] = "";
    int i, j, k;
    if (q < nw) {
      pvGridCellIJK(multi ? gs.mb->blk[w[q].block].grid : g, w[q].cell, &i, &j, &k);
      if (multi) snprintf(at, sizeof at, "%d:", w[q].block);
      snprintf(a, sizeof a, "%.9f %s(%d,%d,%d) %d", w[q].t, at, i, j, k, w[q].face);
    }
    if (q < p.nx) {
      pvGridCellIJK(multi ? gs.mb->blk[p.x[q].block].grid : g, p.x[q].cell, &i, &j, &k);
      if (multi) snprintf(at, sizeof at, "%d:", p.x[q].block);
      snprintf(b, sizeof b, "%.9f %s(%d,%d,%d) %d", p.x[q].t, at, i, j, k, p.x[q].face);
    }
    if (q < nw && q < p.nx)
      snprintf(d, sizeof d, "%s%.3g",
               w[q].cell == p.x[q].cell && w[q].face == p.x[q].face && w[q].block == p.x[q].block ? "" : "* ",
               (w[q].t - p.x[q].t) / pvrCellDiagGrids(&gs, p.x[q].block, p.x[q].cell));
    printf("  %4ld  %-40s  %-40s  %s\n", q, a, b, d);
  }
  free(w);
  pvrPathFree(&p);
  return PV_OK;
}

static int explainPixel(const pvhScene *s, const pvrFaceBVH *ref, int x, int y) {
  const pvEngineOps *op;
  void *ff = NULL;
  int rc = pvEngineChoose(&s->sc, &op);
  if (rc) return rc;
  if (!s->sc.frame.engineFrame && (rc = op->frameNew(&s->sc, &ff))) return rc;
  rc = explainPixelBy(s, ref, op, s->sc.frame.engineFrame ? s->sc.frame.engineFrame : ff, x, y);
  op->frameNix(ff);
  return rc;
}

int pvhCmdValidate(int argc, char **argv) {
  pvhArgs a;
  pvhConfig c;
  pvhScene s;
  pvrFaceBVH *ref = NULL;
  pvrFaceBVHInfo info;
  pvrReport rep;
  pvImage *faithful = NULL, *embree = NULL;
  uint8_t *cls = NULL;
  int rc, loaded = 0, px = -1, py = -1;
  pvhFlagsJoin(allFlags, 64, pvhSceneFlags, validateFlags, NULL);
  if ((rc = pvhArgsParse(&a, argc, argv, allFlags, 0, "validate"))) goto err;
  if (pvhArgHas(&a, "help")) {
    usage();
    return PV_OK;
  }
  if ((rc = pvhConfigFromArgs(&c, &a))) goto err;
  const char *v = pvhArg(&a, "diagonal");
  if (v) {
    if (!strcmp(v, "ac"))
      c.diagonal = 0;
    else if (!strcmp(v, "bd"))
      c.diagonal = 1;
    else {
      rc = pvErrSet(PV_EUSAGE, "flag '--diagonal': expected 'ac' or 'bd', found '%s'", v);
      goto err;
    }
  }
  if ((v = pvhArg(&a, "pixel")) && (sscanf(v, "%d,%d", &px, &py) != 2 || px < 0 || py < 0)) {
    rc = pvErrSet(PV_EUSAGE, "flag '--pixel': expected X,Y (pixel column and row, 0-based), found '%s'", v);
    goto err;
  }
  if ((rc = pvhSceneLoad(&s, &c))) goto err;
  loaded = 1;
  if (px >= s.cam.width || py >= s.cam.height) {
    rc = pvErrSet(PV_EUSAGE, "flag '--pixel': (%d,%d) is outside the %d x %d image", px, py, s.cam.width,
                  s.cam.height);
    goto err;
  }
  if (s.synthetic) fprintf(stderr, "pvolvis: validating on the synthetic grid (%s)\n", s.source);
  if ((rc = pvhSceneReference(&s, c.diagonal, &ref))) goto err;
  pvrFaceBVHInfoGet(ref, &info);
  if (px >= 0) {
    rc = explainPixel(&s, ref, px, py);
    if (rc) goto err;
    pvrFaceBVHNix(ref);
    pvhSceneNix(&s);
    return PV_OK;
  }
  pvImageNew(s.cam.width, s.cam.height, &faithful);
  pvImageNew(s.cam.width, s.cam.height, &embree);
  cls = pvCalloc((size_t)s.cam.width * s.cam.height, 1, "agreement classes");
  if (!faithful || !embree || !cls) {
    rc = PV_ERESOURCE;
    goto err;
  }
  if ((rc = pvrValidate(&s.sc, ref, c.threads, &rep, cls, faithful, embree))) goto err;

  const pvrTErr *h = &rep.terr;
  int ok = pvrReportPasses(&rep);
  char eng[96];
  const int nb = pvhSceneBlockCount(&s);
  printf("validate: %s, %s, %d x %d, %d thread%s, diagonal %s, %s\n", s.source, c.function, s.cam.width,
         s.cam.height, rep.threads, rep.threads == 1 ? "" : "s", c.diagonal ? "b-d" : "a-c",
         pvEngineDescribe(&s.sc, eng, sizeof eng));
  printf("  reference: %ld faces%s, %ld triangles (%ld degenerate left out), built in %.3f s\n", info.faces,
         nb > 1 ? " of every block (a face two blocks share counted in each)" : "", info.triangles,
         info.skipped, info.build_s);
  printf("  rays %ld, covered %ld, matching %ld exactly (%.4f%%) + %ld edge ties (%ld along the boundary) = "
         "%.4f%% "
         "agreeing\n",
         rep.rays_total, rep.rays_covered, rep.rays_matching, 100 * rep.agreement_exact, rep.rays_tied,
         rep.rays_grazing, 100 * rep.agreement);
  printf("  mismatching rays: wrong coverage %ld, lost %ld, missed crossing %ld, reordered %ld, extra "
         "crossing %ld\n",
         rep.cls[PVR_COVERAGE], rep.lostRays, rep.cls[PVR_MISSED], rep.cls[PVR_REORDERED],
         rep.cls[PVR_EXTRA]);
  printf("  crossings: walk %ld, reference %ld (%ld Embree hits); missed %ld, extra %ld, reordered %ld\n",
         rep.walk_walls, rep.ref_walls, rep.ref_raw_hits, rep.crossings_missed, rep.crossings_extra,
         rep.crossings_reordered);
  printf("  entry cell differs %ld, wall count differs %ld, walk flagged lost %ld, reference mended %ld (%ld "
         "of them mismatching)\n",
         rep.entry_mismatch, rep.walls_mismatch, rep.walk_lost, rep.ref_inconsistent,
         rep.ref_inconsistent_mismatch);
  printf("  |t_walk - t_embree| / cell diagonal over %ld crossings: max %.3g, p99 %.3g, median %.3g, mean "
         "%.3g\n",
         h->n, h->max, pvrTErrQuantile(h, 0.99), pvrTErrQuantile(h, 0.5), h->n ? h->sum / h->n : 0.0);
  for (int k = PVR_COVERAGE; k < PVR_NCLASS; k++)
    if (rep.firstX[k] >= 0)
      printf("  first %s at pixel (%d,%d)  (see: pvolvis validate ... --pixel %d,%d)\n",
             pvrClassName((pvrClass)k), rep.firstX[k], rep.firstY[k], rep.firstX[k], rep.firstY[k]);
  printf("  time (thread-seconds): traversal %.4f s, Embree trace %.4f s, Embree compositing %.4f s; Embree "
         "build %.4f s; wall %.4f s\n",
         rep.traversal_s, rep.embree_trace_s, rep.embree_shade_s, info.build_s, rep.wall_s);
  printf("  Embree render vs faithful: colour RMSE %.3g max %.3g, opacity RMSE %.3g max %.3g\n", rep.rmse_rgb,
         rep.max_rgb, rep.rmse_alpha, rep.max_alpha);
  if (rep.bad_cells) {
    printf(
        "  bad cells %ld (pvolvis check): covered rays through them %ld, %ld of them mismatching; avoiding "
        "them %ld, %ld mismatching (%ld lost)\n",
        rep.bad_cells, rep.rays_bad, rep.mismatch_bad, rep.rays_good, rep.mismatch_good, rep.lost_good);
    printf(
        "%s outside bad cells: %.4f%% of the %ld covered rays that avoid bad cells match (need %.2f%%), %ld "
        "lost; all covered rays: %.4f%%, %ld lost\n",
        ok ? "VALIDATED" : "NOT VALIDATED", 100 * rep.agreement_good, rep.rays_good, 100 * PVR_AGREEMENT,
        rep.lost_good, 100 * rep.agreement, rep.lostRays);
  } else
    printf("%s: %.4f%% of covered rays match (need %.2f%%), %ld lost\n", ok ? "VALIDATED" : "NOT VALIDATED",
           100 * rep.agreement, 100 * PVR_AGREEMENT, rep.lostRays);

  const char *out;
  if ((out = pvhArg(&a, "json")) && (rc = writeJSON(out, &s, &c, &info, &rep, c.diagonal))) goto err;
  if ((out = pvhArg(&a, "image")) && (rc = writeAgreement(out, cls, s.cam.width, s.cam.height))) goto err;
  if ((out = pvhArg(&a, "embree-image")) && (rc = pvImageWritePNG(embree, out))) goto err;
  if ((out = pvhArg(&a, "faithful-image")) && (rc = pvImageWritePNG(faithful, out))) goto err;
  pvImageNix(faithful);
  pvImageNix(embree);
  free(cls);
  pvrFaceBVHNix(ref);
  pvhSceneNix(&s);
  return ok ? PV_OK : PV_EVALIDATE;
err:
  fprintf(stderr, "pvolvis: %s\n", pvErrMsg());
  pvImageNix(faithful);
  pvImageNix(embree);
  free(cls);
  pvrFaceBVHNix(ref);
  if (loaded) pvhSceneNix(&s);
  return rc;
}
