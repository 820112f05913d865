/*
** cmd_render.c -- `pvolvis render`: one image of a scene, its PNG and its
** statistics.
**
** Outputs are all or nothing.  Both the PNG and the --stats file are
** reserved before any work (pvOutOpen makes their temporaries at once, so a
** missing folder, a folder given as the file or a folder that cannot be
** written fails before the scene is even loaded); when the image is done,
** each is written in full onto its temporary, and only when both are
** written are they renamed to their final names.  A failing render, a
** stats file that cannot be written, or an interrupted run (SIGINT,
** SIGTERM, SIGHUP: see renderer/output.c) leaves neither file, nor a
** temporary.  A final name that is a device (/dev/null, /dev/full,
** /dev/stdout) is written in place, after the regular files are written
** and before they are renamed.
*/
#include <errno.h>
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

/* ------------------------------------------------- staged outputs */

/* An output reserved before the work and renamed with the others at the
   end (see the head of this file). */
typedef struct {
  pvOut o;
  int open;   /* reserved, not yet committed or aborted */
  int direct; /* a device: written in place at commit time */
} staged;

static int stageOpen(staged *st, const char *path) {
  int rc;
  memset(st, 0, sizeof *st);
  if ((rc = pvOutOpen(&st->o, path))) return rc;
  st->open = 1;
  st->direct = st->o.tmp[0] == 0;
  fclose(st->o.fp); /* the library's writer writes the file itself */
  st->o.fp = NULL;
  return PV_OK;
}

/* Where the writer writes: the temporary (or the device). */
static const char *stageTarget(const staged *st) { return st->direct ? st->o.path : st->o.tmp; }

static int stageCommit(staged *st) {
  if (!st->open) return PV_OK;
  st->open = 0;
  if (st->direct) return PV_OK;
  if (!(st->o.fp = fopen(st->o.tmp, "ab"))) {
    int e = errno;
    pvOutAbort(&st->o);
    return pvErrSet(PV_EOUTPUT, "cannot write output '%s': its temporary '%s' went away: %s", st->o.path, st->o.tmp,
                    strerror(e));
  }
  return pvOutCommit(&st->o);
}

/* A writer failed on st's temporary: its message names the temporary, say
   the final name instead; libpng's "Write Error" gets the system's reason
   (errno e, taken right after the failure). */
static int stageFail(const staged *st, int rc, int e) {
  char m[PV_ERR_MAX], out[PV_ERR_MAX];
  size_t tl = strlen(st->o.tmp), n = 0;
  const char *p = pvErrMsg();
  snprintf(m, sizeof m, "%s", p);
  for (const char *q = m; *q && n + 1 < sizeof out;) {
    if (tl && !strncmp(q, st->o.tmp, tl)) {
      n += (size_t)snprintf(out + n, sizeof out - n, "%s", st->o.path);
      if (n >= sizeof out) n = sizeof out - 1;
      q += tl;
    } else {
      out[n++] = *q++;
    }
  }
  out[n] = 0;
  if (strstr(out, "libpng:") && e && !strstr(out, strerror(e)))
    return pvErrSet(rc, "%s (%s)", out, strerror(e));
  return pvErrSet(rc, "%s", out);
}

static void stageAbort(staged *st) {
  if (st->open) pvOutAbort(&st->o);
  st->open = 0;
}

/* s as the inside of a JSON string (paths may hold quotes, backslashes,
   control characters). */
static const char *jsonText(const char *s, char *buf, size_t n) {
  size_t o = 0;
  for (; *s && o + 7 < n; s++) {
    unsigned char ch = (unsigned char)*s;
    if (ch == '"' || ch == '\\') buf[o++] = '\\', buf[o++] = (char)ch;
    else if (ch < 0x20) o += (size_t)snprintf(buf + o, n - o, "\\u%04x", ch);
    else buf[o++] = (char)ch;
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
  staged png, js;
  int rc, n = 0, loaded = 0;
  memset(&png, 0, sizeof png);
  memset(&js, 0, sizeof js);
  for (const pvhFlag *f = pvhSceneFlags; f->name; f++) allFlags[n++] = *f;
  for (const pvhFlag *f = renderFlags; f->name; f++) allFlags[n++] = *f;
  allFlags[n].name = NULL;
  if ((rc = pvhArgsParse(&a, argc, argv, allFlags, 0, "render"))) goto err;
  if (pvhArgHas(&a, "help")) { usage(); return PV_OK; }
  if ((rc = pvhConfigFromArgs(&c, &a))) goto err;
  const char *out = pvhArg(&a, "out") ? pvhArg(&a, "out") : "render.png";
  const char *stats = pvhArg(&a, "stats");
  if (stats && !strcmp(stats, out)) {
    rc = pvErrSet(PV_EUSAGE, "render: --out and --stats both name '%s': expected two different files", out);
    goto err;
  }
  if ((rc = stageOpen(&png, out))) goto err;
  if (stats && (rc = stageOpen(&js, stats))) goto err;
  if ((rc = pvhSceneLoad(&s, &c))) goto err;
  loaded = 1;
  if (!(im = pvImageNew(s.cam.width, s.cam.height))) { rc = PV_ERESOURCE; goto err; }
  if ((rc = pvRender(&s.sc, c.threads, im, &st))) goto err;
  if (st.pixels_covered == 0) {
    /* pvhSceneLoad refuses a view whose item buffer is empty; this is the same check after the fact */
    rc = pvErrSet(PV_ECONFIG, "%s: view sees no part of the grid: no pixel of the %d x %d image is covered: expected "
                  "[view] eye and center that look at the grid", c.path[0] ? c.path : "default view", s.cam.width,
                  s.cam.height);
    goto err;
  }
  printf("render: %s, %s, %d x %d, %d thread%s\n", s.source, c.function, s.cam.width, s.cam.height, st.threads, st.threads == 1 ? "" : "s");
  printf("  pixels covered %ld of %ld, walls per ray %.3f, intersections %ld, lost rays %ld\n",
         st.pixels_covered, st.pixels_total, st.walls_per_ray, st.intersections, st.lost_rays);
  printf("  elapsed %.6f s, cpu %.6f s, %.3f ns per intersection (item buffer %.6f s)\n",
         st.elapsed_s, st.cpu_s, st.ns_per_intersection, s.itembuf_s);
  {
    char extra[3 * PV_PATH_MAX], src[2 * PV_PATH_MAX];
    snprintf(extra, sizeof extra,
             "  \"source\": \"%s\",\n  \"synthetic\": %d,\n  \"function\": \"%s\",\n  \"weighting\": \"%s\",\n"
             "  \"width\": %d,\n  \"height\": %d,\n  \"itembuf_s\": %.6f",
             jsonText(s.source, src, sizeof src), s.synthetic, c.function, c.weighting == PV_WEIGHT_EQUAL ? "equal" : "distance",
             s.cam.width, s.cam.height, s.itembuf_s);
    /* regular files onto their temporaries, then devices, then the renames */
    for (int pass = 0; pass < 2; pass++) {
      errno = 0;
      if (png.direct == pass && (rc = pvImageWritePNG(im, stageTarget(&png)))) {
        rc = stageFail(&png, rc, errno);
        goto err;
      }
      errno = 0;
      if (stats && js.direct == pass && (rc = pvStatsWriteJSON(&st, stageTarget(&js), extra))) {
        rc = stageFail(&js, rc, errno);
        goto err;
      }
    }
  }
  if (stats && (rc = stageCommit(&js))) goto err;
  if ((rc = stageCommit(&png))) goto err;
  pvImageNix(im);
  pvhSceneNix(&s);
  return PV_OK;
err:
  stageAbort(&png);
  stageAbort(&js);
  pvImageNix(im);
  if (loaded) pvhSceneNix(&s);
  fprintf(stderr, "pvolvis: %s\n", pvErrMsg());
  return rc;
}
