/*
** cmd_bench.c -- `pvolvis bench`: the speed targets, measured in the manner
** of STREAM and the NAS Parallel Benchmarks: the set-up is printed before
** any timing, every timing is repeated in interleaved rounds (rounds.c:
** our frame at 1 thread and at p = cores, each drawing its item buffer,
** our frame at p reusing it, and Embree, shuffled in each round; ratios
** paired within a round) and summarised (min, median, max), the
** result is verified independently (the image bitwise identical across
** thread counts, no lost ray, the traversal against Embree), and the run
** exits non-zero when it did not validate.  A target missed is printed as
** a shortfall, not an error: benchmarks measure, they do not decide tests.
**
**   targets (table1 view, 501 x 501, local Mach number):
**     ns per intersection, 1 thread, walk    <= 6
**     ns per intersection, 1 thread, frame   <= 8
**     frame at p = cores                     <= 50 ms
**     efficiency at p = cores, walk          >= 0.97
**     efficiency at p = cores, frame         >= 0.95
**     speed against Embree's all-hits path   >= 5x (same view, threads;
**                                            our whole frame)
**     peak resident set of a render          <= 3 x (grid + field + planes)
**   and the cost growth: time against pixels covered x walls per ray over
**   image sizes 125..2001 and synthetic grids 20^3..160^3, with its linear
**   fit and R^2, drawn by gnuplot.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"
#include "mproc.h"
#include "pvref.h"

static const pvhFlag benchFlags[] = {
  {"reps", 1, "repetitions of each timing (default 5)"},
  {"out", 1, "folder for bench.csv, growth.csv and growth.png (default results/bench)"},
  {"quick", 0, "fewer sizes in the growth study"},
  {NULL, 0, NULL}
};

static int cmpd(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}
static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmpd);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
static double minOf(const double *v, int n) {
  double m = n > 0 ? v[0] : 0;
  for (int q = 1; q < n; q++) if (v[q] < m) m = v[q];
  return m;
}
static long peakRSSKiB(void) {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss;
}
/* The number after "key": in JSON text buf (-1 if absent or null). */
static double jsonNumber(const char *buf, const char *key) {
  char k[64];
  snprintf(k, sizeof k, "\"%s\":", key);
  const char *p = strstr(buf, k);
  if (!p) return -1;
  p += strlen(k);
  while (*p == ' ') p++;
  return *p == 'n' ? -1 : strtod(p, NULL);
}

/* A plain `pvolvis render` of the config, 1 thread, in its own process:
   its peak resident set (the render reports its VmHWM: exec resets it; the
   rusage of a child forked from this larger process would not be) and its
   phases (load_s, setup_s, itembuf_s, walk_s, frame_s, output_s). */
static long renderPeakRSSKiB(const char *config, const char *dir, double phase[6]) {
  static const char *const names[6] = {"load_s", "setup_s", "itembuf_s", "walk_s", "frame_s", "output_s"};
  char stats[PV_PATH_MAX + 32], png[PV_PATH_MAX + 32], buf[8192];
  int status;
  snprintf(stats, sizeof stats, "%s/render_rss.json", dir);
  snprintf(png, sizeof png, "%s/render_rss.png", dir);
  for (int q = 0; q < 6; q++) phase[q] = -1;
  fflush(stdout);
  fflush(stderr);
  pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    int fd = open("/dev/null", O_WRONLY);
    if (fd >= 0) { dup2(fd, 1); dup2(fd, 2); }
    execl("/proc/self/exe", "pvolvis", "render", "--config", config, "--threads", "1", "--out", png,
          "--stats", stats, (char *)NULL);
    _exit(127);
  }
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
  FILE *fp = fopen(stats, "r");
  long kib = -1;
  if (!fp) return -1;
  size_t n = fread(buf, 1, sizeof buf - 1, fp);
  fclose(fp);
  unlink(stats);
  unlink(png);
  buf[n] = 0;
  const char *k = strstr(buf, "\"peak_rss_kib\":");
  if (k) kib = strtol(k + strlen("\"peak_rss_kib\":"), NULL, 10);
  for (int q = 0; q < 6; q++) phase[q] = jsonNumber(buf, names[q]);
  return kib;
}

static long currentRSSKiB(void) {
  FILE *fp = fopen("/proc/self/statm", "r");
  long pages = 0, rss = 0;
  if (fp) { if (fscanf(fp, "%ld %ld", &pages, &rss) != 2) rss = 0; fclose(fp); }
  return rss * 4;
}

/* Time `reps` renders with p threads; min and median elapsed; *st the last. */
static int timeRender(const pvScene *sc, int p, int reps, pvImage *im, double *tmin, double *tmed, pvStats *st) {
  double t[64] = {0};
  if (reps > 64) reps = 64;
  for (int r = 0; r < reps; r++) {
    int rc = pvRender(sc, p, im, st);
    if (rc) return rc;
    t[r] = st->elapsed_s;
  }
  *tmin = minOf(t, reps);
  *tmed = median(t, reps);
  return PV_OK;
}

/* The Embree all-hits path over the whole image, m_fork over scanlines. */
typedef struct {
  const pvScene *sc;
  const pvrScene *ref;
  int failed;
} embreeJob;

static void embreeLoop(embreeJob *job) {
  pvrPath path;
  unsigned y;
  const pvCamera *cam = job->sc->cam;
  pvrPathInit(&path);
  while ((y = m_next()) < (unsigned)cam->height)
    for (int x = 0; x < cam->width; x++) {
      double dir[3], rgb[3], alpha;
      pvCameraRay(cam, x + 0.5, y + 0.5, dir);
      if (pvrTraceRay(job->ref, cam->eye, dir, &path)) { job->failed = 1; continue; }
      pvrShadePath(job->sc, &path, cam->eye, dir, rgb, &alpha);
    }
  pvrPathFree(&path);
}

static int timeEmbree(const pvScene *sc, const pvrScene *ref, int p, int reps, double *tmin, double *tmed) {
  double t[64] = {0};
  embreeJob job = {sc, ref, 0};
  if (reps > 64) reps = 64;
  for (int r = 0; r < reps; r++) {
    if (m_set_procs(p)) return PV_ERESOURCE;
    double t0 = pvClockWall();
    if (m_fork(embreeLoop, &job)) return PV_ERESOURCE;
    t[r] = pvClockWall() - t0;
  }
  if (job.failed) return pvErrSet(PV_ERESOURCE, "bench: the Embree path ran out of memory");
  *tmin = minOf(t, reps);
  *tmed = median(t, reps);
  return PV_OK;
}

/* Least-squares line y = a x + b and its R^2. */
static void fitLine(const double *x, const double *y, int n, double *a, double *b, double *r2) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (int q = 0; q < n; q++) { sx += x[q]; sy += y[q]; sxx += x[q] * x[q]; sxy += x[q] * y[q]; syy += y[q] * y[q]; }
  double d = n * sxx - sx * sx;
  *a = d != 0 ? (n * sxy - sx * sy) / d : 0;
  *b = (sy - *a * sx) / n;
  double ssr = 0, sst = 0, my = sy / n;
  for (int q = 0; q < n; q++) { double e = y[q] - (*a * x[q] + *b); ssr += e * e; sst += (y[q] - my) * (y[q] - my); }
  *r2 = sst > 0 ? 1 - ssr / sst : 1;
}

static const char *verdict(int ok) { return ok ? "met" : "NOT MET"; }

int pvhCmdBench(int argc, char **argv) {
  pvhArgs a;
  pvhConfig c;
  pvhScene s;
  pvhFlag flags[64];
  int n = 0, rc, reps = 5, validated = 1;
  for (const pvhFlag *f = pvhSceneFlags; f->name; f++) flags[n++] = *f;
  for (const pvhFlag *f = benchFlags; f->name; f++) flags[n++] = *f;
  flags[n].name = NULL;
  if ((rc = pvhArgsParse(&a, argc, argv, flags, 0, "bench"))) goto err;
  if ((rc = pvhArgInt(&a, "reps", 1, 64, &reps))) goto err;
  if (!pvhArgHas(&a, "config") && a.n < PVH_MAXARGS) { /* the table1 view by default */
    a.name[a.n] = "config";
    a.value[a.n++] = "configs/table1.ini";
  }
  if ((rc = pvhConfigFromArgs(&c, &a))) goto err;
  const char *out = pvhArg(&a, "out") ? pvhArg(&a, "out") : "results/bench";
  int cores = pvhCores(), quick = pvhArgHas(&a, "quick");
  long rss0 = currentRSSKiB();
  if ((rc = pvhSceneLoad(&s, &c))) goto err;
  if ((rc = pvhSceneOneBlock(&s, "bench (the Embree reference traces one grid)"))) { pvhSceneNix(&s); goto err; }

  /* ---- set-up, printed before any timing */
  size_t planeBytes = 0;
  for (int f = 0; f < 3 && !s.planes->computed; f++) planeBytes += s.planes->count[f] * sizeof(pvPlane);
  size_t gridBytes = pvGridPoints(s.grid) * 3 * sizeof(float);
  size_t fieldBytes = pvGridPoints(s.grid) * sizeof(float);
  printf("pvolvis bench\n");
  printf("  build       pvolvis %s, commit %s, %s, %s\n", pvVersion(), pvVersionCommit(), pvVersionCompiler(),
         pvVersionFlags());
  printf("  data        %s%s\n", s.source, s.synthetic ? "  (SYNTHETIC: the real blunt fin was not found)" : "");
  printf("  view        %s (%s), %d x %d, %s, %s weighting\n", c.path[0] ? c.path : "framed", c.name, s.cam.width,
         s.cam.height, c.function, c.weighting == PV_WEIGHT_EQUAL ? "equal" : "distance");
  printf("  machine     %d cores; repetitions %d; timings: whole frames (item buffer + walk, monotonic) and their phases\n", cores, reps);
  printf("  bytes       grid %zu + field %zu + face planes %zu = %zu\n", gridBytes, fieldBytes, planeBytes,
         gridBytes + fieldBytes + planeBytes);

  pvImage *im1 = pvImageNew(s.cam.width, s.cam.height), *imp = pvImageNew(s.cam.width, s.cam.height),
          *imc = pvImageNew(s.cam.width, s.cam.height);
  if (!im1 || !imp || !imc) { rc = PV_ERESOURCE; goto errs; }
  pvStats st1, stp, stc;
  /* ---- interleaved rounds (rounds.c): our frame at 1 thread and at p =
     cores, each drawing its item buffer (the cache emptied first), our
     frame at p reusing the item buffer of the frame before, Embree's
     all-hits path at p = cores, once each per round in a shuffled order, at
     PV_BENCH_NICE and under SCHED_FIFO (PV_BENCH_REALTIME) with idle cores
     held; efficiencies and the Embree ratio are paired within each round */
  enum { N1, NP, NE, NC, NWHO };
  pvrScene *ref = NULL;
  pvrSceneInfo info;
  pvrReport rep;
  memset(&rep, 0, sizeof rep);
  if ((rc = pvrSceneNew(s.grid, (pvrDiagonal)c.diagonal, &ref))) goto errs;
  pvrSceneInfoGet(ref, &info);
  double T[NWHO][64], IB[2][64], WK[2][64], effR[64], effW[64], embR[64], oth[64], temed = 0;
  int cachedOK = 1;
  unsigned long long rng = PV_ROUNDS_SEED;
  int poolRt = 0;
  pvhPriority prio;
  pvhPriorityRaise(&prio);
  m_kill_procs(); /* the threads started anew, at the raised priority */
  pvhSceneFrame(&s, 1, im1, &st1); /* warm-up, untimed */
  for (int r = 0; r < reps; r++) {
    int order[NWHO] = {N1, NP, NE, NC};
    pvhLoadMarks m0, m1;
    pvhShuffle(order, NWHO, &rng);
    pvhLoadMark(&m0);
    for (int k = 0; k < NWHO; k++) {
      const int who = order[k], p = who == N1 ? 1 : cores;
      /* a reused item buffer is the one of a frame just made, untimed */
      if (who == NC) rc = pvhSceneFrame(&s, p, imc, &stc);
      else if (who != NE) pvhSceneFlushItemBuffers(&s);
      if (rc) break;
      const int rt = PV_BENCH_REALTIME && pvhRealtimeEnter();
      if (rt != poolRt) { m_kill_procs(); poolRt = rt; } /* threads that inherit the policy */
      if (PV_BENCH_RESERVE && p < cores) pvhReserveStart(cores - p);
      if (who == NE) {
        rc = timeEmbree(&s.sc, ref, p, 1, &T[NE][r], &temed);
      } else {
        pvStats *st = who == N1 ? &st1 : who == NP ? &stp : &stc;
        rc = pvhSceneFrame(&s, p, who == N1 ? im1 : who == NP ? imp : imc, st);
        T[who][r] = st->frame_s;
        if (who != NC) { IB[who][r] = st->itembuf_s; WK[who][r] = st->walk_s; }
        if (who == NC) cachedOK &= st->itembuf_cached == 1;
        else cachedOK &= st->itembuf_cached == 0;
      }
      pvhReserveStop();
      if (rt) pvhRealtimeLeave();
      if (rc) break;
    }
    if (rc) { pvhPriorityRestore(&prio); pvrSceneNix(ref); goto errs; }
    pvhLoadMark(&m1);
    oth[r] = pvhLoadSince(&m0, &m1).other;
    effR[r] = T[N1][r] / (cores * T[NP][r]);
    effW[r] = WK[N1][r] / (cores * WK[NP][r]);
    embR[r] = T[NE][r] / T[NP][r];
  }
  m_kill_procs();
  pvhPriorityRestore(&prio);
  const pvhSpread s1 = pvhSpreadOf(T[N1], reps), sp = pvhSpreadOf(T[NP], reps), se = pvhSpreadOf(T[NE], reps),
                  scached = pvhSpreadOf(T[NC], reps), sEff = pvhSpreadOf(effR, reps), sEffW = pvhSpreadOf(effW, reps),
                  sEmb = pvhSpreadOf(embR, reps), sOth = pvhSpreadOf(oth, reps), ib1 = pvhSpreadOf(IB[N1], reps),
                  ibp = pvhSpreadOf(IB[NP], reps), wk1 = pvhSpreadOf(WK[N1], reps), wkp = pvhSpreadOf(WK[NP], reps);
  const double isects = (double)st1.intersections;
  double ns1 = 1e9 * wk1.min / isects, ns1med = 1e9 * wk1.median / isects;
  double nsf = 1e9 * s1.min / isects, nsfmed = 1e9 * s1.median / isects;
  double eff = sEff.median, effWalk = sEffW.median;
  const size_t imBytes = (size_t)4 * s.cam.width * s.cam.height * sizeof(float);
  int identical = !memcmp(im1->rgba, imp->rgba, imBytes) && !memcmp(im1->rgba, imc->rgba, imBytes);
  long peak = peakRSSKiB();
  if (!s.ib && (rc = pvhSceneItemBuffer(&s))) { pvrSceneNix(ref); goto errs; }
  if ((rc = pvrValidate(&s.sc, ref, cores, &rep, NULL, NULL, NULL))) { pvrSceneNix(ref); goto errs; }
  pvrSceneNix(ref);

  printf("\n%-44s %12s %12s %10s %8s\n", "measure", "min", "median", "target", "");
  printf("%-44s %12.3f %12.3f %10s %8s\n", "ns per intersection, 1 thread, whole frame", nsf, nsfmed, "<= 8",
         verdict(nsf <= 8));
  printf("%-44s %12.3f %12.3f %10s %8s\n", "ns per intersection, 1 thread, walk", ns1, ns1med, "<= 6", verdict(ns1 <= 6));
  printf("%-44s %12.4f %12.4f %10s\n", "  frame, 1 thread (s)", s1.min, s1.median, "");
  printf("%-44s %12.4f %12.4f %10s\n", "    item buffer, 1 thread (s)", ib1.min, ib1.median, "");
  printf("%-44s %12.4f %12.4f %10s\n", "    walk, 1 thread (s)", wk1.min, wk1.median, "");
  printf("%-44s %12.4f %12.4f %10s %8s\n", "  frame, p = cores (s)", sp.min, sp.median, "<= 0.050",
         verdict(sp.median <= 0.050));
  printf("%-44s %12.4f %12.4f %10s\n", "    item buffer, p = cores (s)", ibp.min, ibp.median, "");
  printf("%-44s %12.4f %12.4f %10s\n", "    walk, p = cores (s)", wkp.min, wkp.median, "");
  printf("%-44s %12.4f %12.4f %10s\n", "  frame reusing its item buffer, p (s)", scached.min, scached.median, "");
  printf("%-44s %12s %12.4f %10s %8s\n", "efficiency at p = cores, frame (paired)", "", eff, ">= 0.95", verdict(eff >= 0.95));
  printf("%-44s %12.4f %12.4f %10s\n", "  its min and max over the rounds", sEff.min, sEff.max, "");
  printf("%-44s %12s %12.4f %10s %8s\n", "efficiency at p = cores, walk (paired)", "", effWalk, ">= 0.97",
         verdict(effWalk >= 0.97));
  printf("%-44s %12.3f %12.3f %10s\n", "  spread (max/min): frame at 1 thread, p", s1.spread, sp.spread, "");
  printf("%-44s %12s %12.1f%% %9s\n", "  other work during the rounds (median)", "", 100 * sOth.median, "");
  printf("%-44s %12.4f %12.4f %10s\n", "  Embree all-hits path, p = cores (s)", se.min, se.median, "");
  printf("%-44s %12.2f %12.2f %10s %8s\n", "speed against Embree (Embree / our frame)", sEmb.min, sEmb.median,
         ">= 5x", verdict(sEmb.median >= 5));
  printf("%-44s %12s %12.3f\n", "  Embree scene build (s, not in the ratio)", "", info.build_s);
  printf("%-44s %12s %12.4f\n", "  set-up of this scene: load (s)", "", s.load_s);
  printf("%-44s %12s %12.4f\n", "  set-up of this scene: setup (s)", "", s.setup_s);
  size_t dataKiB = (gridBytes + fieldBytes + planeBytes) / 1024;
  if ((rc = pvhMakeDirs(out))) goto errs;
  double phase[6];
  long rssRender = renderPeakRSSKiB(c.path, out, phase);
  printf("%-44s %12ld %12s %10zu %8s\n", "peak resident set, pvolvis render (KiB)", rssRender, "", 3 * dataKiB,
         verdict(rssRender > 0 && rssRender <= (long)(3 * dataKiB)));
  printf("%-44s %12.2f %12s %10s\n", "  over grid+field+planes", (double)rssRender / dataKiB, "", "<= 3");
  printf("%-44s %12ld %12s %10s\n", "  this bench process, peak (KiB)", peak, "", "");
  printf("%-44s %12ld %12s %10s\n", "  this bench process, growth after start-up", peak - rss0, "", "");
  printf("%-44s load %.4f, setup %.4f, item buffer %.4f, walk %.4f, frame %.4f, output %.4f\n",
         "  that render's phases, one run (s)", phase[0], phase[1], phase[2], phase[3], phase[4], phase[5]);

  /* ---- verification */
  int okIdent = identical, okLost = st1.lost_rays == 0, okEmbree = pvrReportPasses(&rep);
  validated = okIdent && okLost && okEmbree && cachedOK;
  printf("\nverification\n");
  printf("  image bitwise identical, 1 and %d threads,\n    item buffer drawn or reused               %s\n", cores,
         okIdent ? "yes" : "NO");
  printf("  frames said whether they reused it         %s\n", cachedOK ? "yes" : "NO");
  printf("  lost rays                                 %ld %s\n", st1.lost_rays, okLost ? "" : "(expected 0)");
  printf("  agreement with Embree                     %.6f of %ld covered rays, %ld lost  %s\n", rep.agreement,
         rep.rays_covered, rep.lost_rays, okEmbree ? "" : "(expected >= 0.9999, 0 lost)");

  /* ---- cost growth */
  {
    static const int sizes[] = {125, 251, 501, 1001, 2001}, grids[] = {20, 40, 80, 160};
    int nsz = quick ? 3 : 5, ngr = quick ? 2 : 4, np = 0;
    double X[16], Y[16];
    char kind[16][16];
    int param[16];
    printf("\ncost growth: time against pixels covered x walls per ray (%d threads, median of %d)\n", cores, reps);
    printf("  %-8s %6s %12s %10s %14s %10s\n", "study", "size", "covered", "walls/ray", "covered*walls", "time (s)");
    for (int q = 0; q < nsz; q++) {
      pvView v = s.view;
      v.width = v.height = sizes[q];
      if ((rc = pvhSceneSetView(&s, &v))) goto errs;
      pvImage *im = pvImageNew(v.width, v.height);
      pvStats st;
      double tmin, tmed;
      if (!im) { rc = PV_ERESOURCE; goto errs; }
      rc = timeRender(&s.sc, cores, reps, im, &tmin, &tmed, &st);
      pvImageNix(im);
      if (rc) goto errs;
      X[np] = (double)st.pixels_covered * st.walls_per_ray; Y[np] = tmed;
      strcpy(kind[np], "image"); param[np] = sizes[q];
      printf("  %-8s %6d %12ld %10.3f %14.0f %10.5f\n", "image", sizes[q], st.pixels_covered, st.walls_per_ray, X[np], Y[np]);
      np++;
    }
    for (int q = 0; q < ngr; q++) {
      pvhConfig cg;
      pvhScene sg;
      pvhConfigDefaults(&cg);
      cg.dims[0] = cg.dims[1] = cg.dims[2] = grids[q];
      cg.threads = cores;
      cg.intersect = c.intersect; /* the benchmarked view's modes (the paper's) */
      cg.sampling = c.sampling;
      cg.step = c.step;
      cg.rays = c.rays;
      cg.weighting = c.weighting;
      if ((rc = pvhSceneLoad(&sg, &cg))) goto errs;
      pvImage *im = pvImageNew(sg.cam.width, sg.cam.height);
      pvStats st;
      double tmin, tmed;
      rc = im ? timeRender(&sg.sc, cores, reps, im, &tmin, &tmed, &st) : PV_ERESOURCE;
      pvImageNix(im);
      pvhSceneNix(&sg);
      if (rc) goto errs;
      X[np] = (double)st.pixels_covered * st.walls_per_ray; Y[np] = tmed;
      strcpy(kind[np], "grid"); param[np] = grids[q];
      printf("  %-8s %5d^3 %12ld %10.3f %14.0f %10.5f\n", "grid", grids[q], st.pixels_covered, st.walls_per_ray, X[np], Y[np]);
      np++;
    }
    double fa, fb, r2;
    fitLine(X, Y, np, &fa, &fb, &r2);
    printf("  linear fit: time = %.4g s x covered*walls + %.4g s, R^2 = %.5f (%d points)\n", fa, fb, r2, np);

    /* bench.csv, growth.csv, growth.png */
    char path[PV_PATH_MAX];
    pvOut o;
    if ((rc = pvhMakeDirs(out))) goto errs;
    snprintf(path, sizeof path, "%s/growth.csv", out);
    if ((rc = pvOutOpen(&o, path))) goto errs;
    fprintf(o.fp, "study,size,covered_x_walls,time_s,fit_time_s\n");
    for (int q = 0; q < np; q++) fprintf(o.fp, "%s,%d,%.0f,%.6f,%.6f\n", kind[q], param[q], X[q], Y[q], fa * X[q] + fb);
    if ((rc = pvOutCommit(&o))) goto errs;
    snprintf(path, sizeof path, "%s/bench.csv", out);
    if ((rc = pvOutOpen(&o, path))) goto errs;
    fprintf(o.fp, "measure,min,median,target,met,max,spread\n");
    fprintf(o.fp, "ns_per_intersection_frame_1thread,%.4f,%.4f,8,%d,%.4f,%.4f\n", nsf, nsfmed, nsf <= 8,
            1e9 * s1.max / isects, s1.spread);
    fprintf(o.fp, "ns_per_intersection_1thread,%.4f,%.4f,6,%d,%.4f,%.4f\n", ns1, ns1med, ns1 <= 6, 1e9 * wk1.max / isects,
            wk1.spread);
    fprintf(o.fp, "frame_s_1thread,%.6f,%.6f,,,%.6f,%.4f\n", s1.min, s1.median, s1.max, s1.spread);
    fprintf(o.fp, "frame_s_p%d,%.6f,%.6f,0.05,%d,%.6f,%.4f\n", cores, sp.min, sp.median, sp.median <= 0.05, sp.max,
            sp.spread);
    fprintf(o.fp, "frame_cached_s_p%d,%.6f,%.6f,,,%.6f,%.4f\n", cores, scached.min, scached.median, scached.max, scached.spread);
    fprintf(o.fp, "itembuf_s_1thread,%.6f,%.6f,,,%.6f,%.4f\n", ib1.min, ib1.median, ib1.max, ib1.spread);
    fprintf(o.fp, "itembuf_s_p%d,%.6f,%.6f,,,%.6f,%.4f\n", cores, ibp.min, ibp.median, ibp.max, ibp.spread);
    fprintf(o.fp, "walk_s_1thread,%.6f,%.6f,,,%.6f,%.4f\n", wk1.min, wk1.median, wk1.max, wk1.spread);
    fprintf(o.fp, "walk_s_p%d,%.6f,%.6f,,,%.6f,%.4f\n", cores, wkp.min, wkp.median, wkp.max, wkp.spread);
    fprintf(o.fp, "efficiency_frame_p%d,%.4f,%.4f,0.95,%d,%.4f,%.4f\n", cores, sEff.min, eff, eff >= 0.95, sEff.max,
            sEff.spread);
    fprintf(o.fp, "efficiency_p%d,%.4f,%.4f,0.97,%d,%.4f,%.4f\n", cores, sEffW.min, effWalk, effWalk >= 0.97,
            sEffW.max, sEffW.spread);
    fprintf(o.fp, "load_s,,%.6f,,,,\nsetup_s,,%.6f,,,,\n", s.load_s, s.setup_s);
    fprintf(o.fp, "render_1thread_load_s,,%.6f,,,,\nrender_1thread_setup_s,,%.6f,,,,\nrender_1thread_itembuf_s,,%.6f,,,,\n"
            "render_1thread_walk_s,,%.6f,,,,\nrender_1thread_frame_s,,%.6f,,,,\nrender_1thread_output_s,,%.6f,,,,\n",
            phase[0], phase[1], phase[2], phase[3], phase[4], phase[5]);
    fprintf(o.fp, "embree_over_ours,%.3f,%.3f,5,%d,%.3f,%.4f\n", sEmb.min, sEmb.median, sEmb.median >= 5, sEmb.max,
            sEmb.spread);
    fprintf(o.fp, "render_peak_rss_kib,%ld,,%zu,%d,,\n", rssRender, 3 * dataKiB,
            rssRender > 0 && rssRender <= (long)(3 * dataKiB));
    fprintf(o.fp, "data_kib,%zu,,,,,\n", dataKiB);
    fprintf(o.fp, "growth_fit_r2,,%.6f,,,,\n", r2);
    fprintf(o.fp, "other_work_during_rounds,%.4f,%.4f,,,%.4f,\n", sOth.min, sOth.median, sOth.max);
    fprintf(o.fp, "validated,,%d,1,%d,,\n", validated, validated);
    if ((rc = pvOutCommit(&o))) goto errs;
    snprintf(path, sizeof path, "%s/growth.gp", out);
    if ((rc = pvOutOpen(&o, path))) goto errs;
    fprintf(o.fp,
            "set terminal pngcairo size 800,560\nset output outfile\nset datafile separator ','\n"
            "set title 'Cost growth: time against pixels covered x walls per ray (%d threads)'\n"
            "set xlabel 'pixels covered x walls per ray'\nset ylabel 'seconds (median of %d)'\nset key left top\n"
            "set logscale xy\n"
            "f(x) = %.6g*x + %.6g\n"
            "plot 'growth.csv' using (strcol(1) eq 'image' ? $3 : 1/0):4 every ::1 with points pt 7 ps 1.5 title 'image sizes 125..2001', \\\n"
            "     'growth.csv' using (strcol(1) eq 'grid' ? $3 : 1/0):4 every ::1 with points pt 5 ps 1.5 title 'synthetic grids 20^3..160^3', \\\n"
            "     f(x) with lines lw 2 title sprintf('linear fit, R^2 = %.4f')\n",
            cores, reps, fa, fb, r2);
    if ((rc = pvOutCommit(&o))) goto errs;
    if ((rc = pvhGnuplotRun(out, "growth.gp", "growth.png"))) goto errs;
    printf("  wrote %s/bench.csv, %s/growth.csv, %s/growth.png\n", out, out, out);
  }
  printf("\n%s\n", validated ? "VALIDATED" : "NOT VALIDATED");
  pvImageNix(im1); pvImageNix(imp); pvImageNix(imc);
  pvhSceneNix(&s);
  return validated ? PV_OK : PV_EVALIDATE;
errs:
  pvhSceneNix(&s);
err:
  fprintf(stderr, "pvolvis: %s\n", pvErrMsg());
  return rc;
}
