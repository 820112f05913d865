/*
** cmd_sweep.c -- `pvolvis sweep CONFIG [--procs LIST] [--reps N]
** [--out DIR]`: the paper's experiment.  The scene is loaded once; then for
** each processor count p the same image is rendered `reps` times with p
** threads (pvRender times the image computation alone: elapsed monotonic
** seconds and the cpu seconds of all threads).  Repetitions are summarised
** by their minimum and median; speed-up is T(1, elapsed) / T(p, elapsed)
** on the medians, as the paper's tables compute it, and efficiency is
** speed-up / p.  Every image is compared bitwise with the first
** 1-processor image: a sweep whose images differ fails (PV_EVALIDATE) and
** writes nothing.  Counts above the machine's cores are run and marked
** oversubscribed.
**
** Outputs in DIR (default results/<config name>/), each written atomically:
** sweep.csv, table.md (paper.c), speedup.png and efficiency.png with their
** .dat and .gp files (plot.c), image.png (the 1-processor image) and
** env.json (envinfo.c).
*/
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "mproc.h"
#include "sweep.h"

/* Other work is measured over this window before a sweep and warned about
   above this busy fraction of the machine's CPUs. */
#define PVH_BUSY_WINDOW_S 0.5
#define PVH_BUSY_WARN     0.10

static const pvhFlag sweepFlags[] = {
  {"procs", 1, "processor counts, like 1-8, 1,2,4 or 1-4,8,16 (overrides [sweep] procs)"},
  {"reps", 1, "repetitions per count (overrides [sweep] reps)"},
  {"out", 1, "output folder (default results/<config name>/)"},
  {"help", 0, "this list"},
  {NULL, 0, NULL}
};

/* The sweep's flags and the scene flags but --config (CONFIG is the
   argument) and --threads (the sweep sets the threads). */
static pvhFlag allFlags[64];

static void usage(void) {
  printf("usage: pvolvis sweep CONFIG [flags]\n");
  pvhFlagsPrint(allFlags, 10);
}

static int cmpDouble(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

static int cmpInt(const void *a, const void *b) {
  int x = *(const int *)a, y = *(const int *)b;
  return x < y ? -1 : x > y;
}

double pvhMedian(double *v, int n) {
  if (n <= 0) return NAN;
  qsort(v, (size_t)n, sizeof *v, cmpDouble);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* mkdir -p (harness.h) */
int pvhMakeDirs(const char *dir) {
  char buf[PV_PATH_MAX];
  struct stat sb;
  if (strlen(dir) >= sizeof buf) return pvErrSet(PV_EOUTPUT, "output folder '%.64s...' is too long", dir);
  strcpy(buf, dir);
  for (char *p = buf + 1;; p++) {
    if (*p == '/' || *p == 0) {
      char c = *p;
      *p = 0;
      if (mkdir(buf, 0755) != 0 && errno != EEXIST)
        return pvErrSet(PV_EOUTPUT, "cannot create output folder '%s': %s", buf, strerror(errno));
      *p = c;
      if (!c) break;
    }
  }
  if (stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode))
    return pvErrSet(PV_EOUTPUT, "output folder '%s' is not a folder", dir);
  return PV_OK;
}

static int writeCSV(const pvhSweep *sw, const char *path) {
  pvOut o;
  int rc = pvOutOpen(&o, path);
  if (rc) return rc;
  fprintf(o.fp, "p,oversubscribed,reps,elapsed_min,elapsed_median,cpu_min,cpu_median,speedup,efficiency,"
          "pixels_covered,walls_per_ray,intersections,s_per_intersection,messages,bytes\n");
  for (int q = 0; q < sw->n; q++) {
    const pvhSweepRow *r = &sw->rows[q];
    fprintf(o.fp, "%d,%d,%d,%.9f,%.9f,%.9f,%.9f,%.6f,%.6f,%ld,%.6f,%ld,%.6e,%ld,%ld\n", r->p, r->oversubscribed,
            r->reps, r->elapsed_min, r->elapsed_median, r->cpu_min, r->cpu_median, r->speedup,
            r->efficiency, r->pixels_covered, r->walls_per_ray, r->intersections, r->s_per_intersection,
            r->messages, r->bytes);
  }
  return pvOutCommit(&o);
}

/* The first pixel where two images differ, and the largest difference. */
static void firstDifference(const pvImage *a, const pvImage *b, long *pix, double *maxd) {
  size_t n = (size_t)a->width * a->height * 4;
  *pix = -1;
  *maxd = 0;
  for (size_t q = 0; q < n; q++) {
    if (memcmp(&a->rgba[q], &b->rgba[q], sizeof(float)) == 0) continue;
    if (*pix < 0) *pix = (long)(q / 4);
    double d = fabs((double)a->rgba[q] - b->rgba[q]);
    if (!(d <= *maxd)) *maxd = d;
  }
}

int pvhCmdSweep(int argc, char **argv) {
  pvhArgs a;
  pvhConfig c;
  pvhScene s;
  pvhSweep sw;
  pvImage *im1 = NULL, *im = NULL;
  pvhSweepRow *rows = NULL;
  double *el = NULL, *cpu = NULL;
  int procs[PV_MAX_PROCS], np, rc, n = 0, loaded = 0, cores = pvhCores();
  char dir[PV_PATH_MAX], path[PV_PATH_MAX + 32], gnuplot[PV_PATH_MAX];
  const char *procStr;
  const int tty = isatty(2);
  int lineOpen = 0; /* a progress line awaits its newline */

  for (const pvhFlag *f = sweepFlags; f->name; f++) allFlags[n++] = *f;
  for (const pvhFlag *f = pvhSceneFlags; f->name; f++)
    if (strcmp(f->name, "config") && strcmp(f->name, "threads")) allFlags[n++] = *f;
  allFlags[n].name = NULL;
  memset(&s, 0, sizeof s);
  if ((rc = pvhArgsParse(&a, argc, argv, allFlags, 1, "sweep"))) goto err;
  if (pvhArgHas(&a, "help")) { usage(); return PV_OK; }
  if (a.npos != 1) { rc = pvErrSet(PV_EUSAGE, "sweep: expected a config file (pvolvis sweep CONFIG), found none"); goto err; }
  if (a.n >= PVH_MAXARGS) { rc = pvErrSet(PV_EUSAGE, "sweep: too many flags"); goto err; }
  a.name[a.n] = "config";  /* CONFIG is --config to the shared set-up */
  a.value[a.n++] = a.pos[0];
  if ((rc = pvhConfigFromArgs(&c, &a))) goto err;

  /* the processor list, the repetitions, the backend */
  if ((procStr = pvhArg(&a, "procs"))) {
    if ((np = pvhParseProcs(procStr, procs, PV_MAX_PROCS, "flag '--procs'")) < 0) { rc = PV_EUSAGE; goto err; }
  } else {
    procStr = c.procs;
    if ((np = pvhParseProcs(procStr, procs, PV_MAX_PROCS, c.path)) < 0) { rc = PV_ECONFIG; goto err; }
  }
  qsort(procs, (size_t)np, sizeof procs[0], cmpInt);
  for (int q = 1; q < np; q++)
    if (procs[q] == procs[q - 1]) {
      rc = pvErrSet(pvhArg(&a, "procs") ? PV_EUSAGE : PV_ECONFIG,
                    "%s: processor list '%s' names %d twice: expected each count once",
                    pvhArg(&a, "procs") ? "flag '--procs'" : c.path, procStr, procs[q]);
      goto err;
    }
  if (procs[0] != 1) {
    rc = pvErrSet(pvhArg(&a, "procs") ? PV_EUSAGE : PV_ECONFIG,
                  "%s: processor list '%s' has no 1: expected 1 among the counts (speed-up and the "
                  "image check are against the 1-processor run)",
                  pvhArg(&a, "procs") ? "flag '--procs'" : c.path, procStr);
    goto err;
  }
  if ((rc = pvhArgInt(&a, "reps", 1, 1000, &c.reps))) goto err;
  const int mpi = !strcmp(c.backend, "mpi"); /* ranks of build/pvolvis-mpi under mpirun */
  /* the figures need gnuplot: fail before the sweep, not after */
  if ((rc = pvhGnuplotFind(gnuplot, sizeof gnuplot))) goto err;
  if (pvhArg(&a, "out")) snprintf(dir, sizeof dir, "%s", pvhArg(&a, "out"));
  else snprintf(dir, sizeof dir, "results/%s", c.name);
  {
    size_t l = strlen(dir);
    while (l > 1 && dir[l - 1] == '/') dir[--l] = 0;
    if (!l) { rc = pvErrSet(PV_EUSAGE, "flag '--out': expected a folder, found ''"); goto err; }
  }

  /* load once */
  if ((rc = pvhSceneLoad(&s, &c))) goto err;
  loaded = 1;
  if (s.synthetic) fprintf(stderr, "pvolvis: sweeping the synthetic blunt-fin grid (%s)\n", s.source);
  if (!(im1 = pvImageNew(s.cam.width, s.cam.height)) || !(im = pvImageNew(s.cam.width, s.cam.height)) ||
      !(rows = pvCalloc((size_t)np, sizeof *rows, "sweep rows")) ||
      !(el = pvCalloc((size_t)c.reps, sizeof *el, "sweep timings")) ||
      !(cpu = pvCalloc((size_t)c.reps, sizeof *cpu, "sweep timings"))) {
    rc = PV_ERESOURCE;
    goto err;
  }

  /* other work on the machine, measured while we sleep */
  const double busyBefore = pvhCpuBusy(PVH_BUSY_WINDOW_S);
  if (busyBefore > PVH_BUSY_WARN)
    pvWarn("the machine's CPUs were %.0f%% busy with other work just before the sweep: its timings "
           "will be noisy", 100 * busyBefore);

  /* the sweep, after one untimed 1-processor render: the images' pages
     are touched and the scene is in the caches before the first timing */
  const size_t imageBytes = (size_t)s.cam.width * s.cam.height * 4 * sizeof(float);
  int renders = 0, differ = 0;
  /* for the tests alone: PVOLVIS_TEST_CORRUPT_P=N flips one bit of every
     image rendered with N threads, so that the bitwise check must fail */
  const char *corrupt = getenv("PVOLVIS_TEST_CORRUPT_P");
  const int corruptP = corrupt ? atoi(corrupt) : 0;
  pvStats first;
  memset(&first, 0, sizeof first);
  memset(im->rgba, 0, imageBytes);
  if (tty) {
    fprintf(stderr, "\rsweep %s: warm-up render ...\033[K", c.name);
    lineOpen = 1;
  }
  if ((rc = pvRender(&s.sc, 1, im1, &first))) goto err;
  for (int q = 0; q < np; q++) {
    pvhSweepRow *r = &rows[q];
    r->p = procs[q];
    r->oversubscribed = r->p > cores;
    r->reps = c.reps;
    r->identical = 1;
    for (int k = 0; k < c.reps; k++) {
      pvStats st;
      /* threads: the first render is the reference; mpi: the threaded
         warm-up is, so every rank count is checked against it */
      pvImage *target = renders == 0 && !mpi ? im1 : im;
      if (tty) {
        fprintf(stderr, "\rsweep %s: %d of %d counts, p = %d%s, rep %d of %d ...\033[K", c.name, q + 1, np,
                r->p, r->oversubscribed ? " (oversubscribed)" : "", k + 1, c.reps);
        lineOpen = 1;
      }
      if (mpi) {
        pvhMpiJob job;
        pvhMpiResult res;
        memset(&job, 0, sizeof job);
        job.ranks = r->p;
        job.threads = 1;
        job.distribution = c.distribution;
        job.scene = &a; /* --config CONFIG and the scene flags */
        job.wantImage = 1;
        if ((rc = pvhMpiRender(&job, &res))) goto err;
        st = res.st;
        memcpy(target->rgba, res.image->rgba, imageBytes);
        pvImageNix(res.image);
        r->messages = res.messages;
        r->bytes = res.bytes;
      } else if ((rc = pvRender(&s.sc, r->p, target, &st))) goto err;
      if (corruptP == r->p && target == im) ((unsigned char *)im->rgba)[imageBytes / 2] ^= 1;
      renders++;
      el[k] = st.elapsed_s;
      cpu[k] = st.cpu_s;
      if (renders == 1 && !mpi) {
        first = st;
        if (st.pixels_covered == 0) pvWarn("the view sees no part of the grid: every pixel is background");
      } else {
        if (memcmp(im->rgba, im1->rgba, imageBytes) != 0) {
          long pix;
          double maxd;
          firstDifference(im1, im, &pix, &maxd);
          if (r->identical) {
            if (lineOpen) fputc('\n', stderr);
            lineOpen = 0;
            fprintf(stderr, "pvolvis: sweep: p = %d rep %d: image differs from the 1-processor image, first at "
                    "pixel (%ld, %ld), largest difference %.9g\n", r->p, k + 1, pix % s.cam.width,
                    pix / s.cam.width, maxd);
          }
          r->identical = 0;
        }
        if (st.pixels_covered != first.pixels_covered || st.walls != first.walls ||
            st.pixels_total != first.pixels_total) {
          if (lineOpen) fputc('\n', stderr);
          lineOpen = 0;
          fprintf(stderr, "pvolvis: sweep: p = %d rep %d: counts differ from the 1-processor run "
                  "(covered %ld vs %ld, walls %ld vs %ld)\n", r->p, k + 1, st.pixels_covered,
                  first.pixels_covered, st.walls, first.walls);
          r->identical = 0;
        }
      }
      r->pixels_total = st.pixels_total;
      r->pixels_covered = st.pixels_covered;
      r->intersections = st.intersections;
      r->walls_per_ray = st.walls_per_ray;
    }
    if (!r->identical) differ++;
    r->elapsed_median = pvhMedian(el, c.reps); /* sorts: el[0] is the least */
    r->elapsed_min = el[0];
    r->cpu_median = pvhMedian(cpu, c.reps);
    r->cpu_min = cpu[0];
    r->speedup = rows[0].elapsed_median / r->elapsed_median;
    r->efficiency = r->speedup / r->p;
    r->s_per_intersection = r->intersections ? r->elapsed_median / r->intersections : 0;
    if (!tty)
      fprintf(stderr, "sweep %s: p = %d done: elapsed median %.6f s (min %.6f), cpu median %.6f s, "
              "speed-up %.3f, efficiency %.3f%s%s\n", c.name, r->p, r->elapsed_median, r->elapsed_min,
              r->cpu_median, r->speedup, r->efficiency, r->oversubscribed ? ", oversubscribed" : "",
              r->identical ? "" : ", IMAGE DIFFERS");
  }
  if (tty) fprintf(stderr, "\rsweep %s: %d counts x %d reps done\033[K\n", c.name, np, c.reps);
  lineOpen = 0;
  m_kill_procs(); /* no idle threads while gnuplot and git are forked */
  if (differ) {
    rc = pvErrSet(PV_EVALIDATE, "sweep %s: the image of %d processor count%s differs from the 1-processor "
                  "image (bitwise): no results written", c.name, differ, differ == 1 ? "" : "s");
    goto err;
  }

  /* the outputs */
  memset(&sw, 0, sizeof sw);
  sw.name = c.name;
  sw.configPath = c.path;
  sw.source = s.source;
  sw.function = c.function;
  sw.weighting = c.weighting == PV_WEIGHT_EQUAL ? "equal" : "distance";
  sw.procs = procStr;
  sw.width = s.cam.width;
  sw.height = s.cam.height;
  sw.cores = cores;
  sw.reps = c.reps;
  sw.table = c.table;
  sw.synthetic = s.synthetic;
  sw.renders = renders;
  sw.backend = c.backend;
  sw.distribution = c.distribution;
  sw.busyBefore = busyBefore;
  sw.n = np;
  sw.rows = rows;
  if ((rc = pvhMakeDirs(dir))) goto err;
  snprintf(path, sizeof path, "%s/sweep.csv", dir);
  if ((rc = writeCSV(&sw, path))) goto err;
  snprintf(path, sizeof path, "%s/table.md", dir);
  if ((rc = pvhTableWrite(&sw, path))) goto err;
  if ((rc = pvhPlotWrite(&sw, dir))) goto err;
  snprintf(path, sizeof path, "%s/image.png", dir);
  if ((rc = pvImageWritePNG(im1, path))) goto err;
  snprintf(path, sizeof path, "%s/env.json", dir);
  if ((rc = pvhEnvWrite(&sw, path))) goto err;

  printf("sweep %s: %s, %s, %d x %d, procs %s, %d reps, %d core%s\n", c.name, s.source, c.function,
         s.cam.width, s.cam.height, procStr, c.reps, cores, cores == 1 ? "" : "s");
  printf("  pixels covered %ld of %ld, walls per ray %.3f, intersections %ld\n", rows[0].pixels_covered,
         rows[0].pixels_total, rows[0].walls_per_ray, rows[0].intersections);
  printf("  %5s %12s %12s %8s %10s\n", "procs", "elapsed s", "cpu s", "speedup", "efficiency");
  for (int q = 0; q < np; q++) {
    printf("  %5d %12.6f %12.6f %8.3f %10.3f%s", rows[q].p, rows[q].elapsed_median, rows[q].cpu_median,
           rows[q].speedup, rows[q].efficiency, rows[q].oversubscribed ? "  oversubscribed" : "");
    if (mpi) printf("  %ld messages, %ld bytes per image", rows[q].messages, rows[q].bytes);
    printf("\n");
  }
  printf("  images: all %d renders bitwise identical to the %s image\n", renders,
         mpi ? "threaded 1-processor" : "1-processor");
  printf("  wrote %s/{sweep.csv,table.md,speedup.png,efficiency.png,image.png,env.json}\n", dir);

  free(el); free(cpu); free(rows);
  pvImageNix(im); pvImageNix(im1);
  pvhSceneNix(&s);
  return PV_OK;
err:
  if (lineOpen) fprintf(stderr, "\n");
  fprintf(stderr, "pvolvis: %s\n", pvErrMsg());
  free(el); free(cpu); free(rows);
  pvImageNix(im); pvImageNix(im1);
  if (loaded) pvhSceneNix(&s);
  return rc;
}
