/*
** cmd_bench.c -- `pvolvis bench`: the speed targets of the Table 1 view,
** measured in interleaved rounds (rounds.c) in the manner of STREAM and the
** NAS Parallel Benchmarks: the set-up printed first, min/median/max of each
** timing, the result verified (bitwise images, no lost ray, Embree), a
** missed target printed as a shortfall; and the cost growth against pixels
** covered x walls per ray.  The targets: docs/DESIGN.md, "harness/cli/cmd_bench.c".
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"
#include "mproc.h"
#include "pvref.h"

static const pvhFlag benchFlags[] = {
    {"reps", 1, "repetitions of each timing (default 5)"},
    {"out", 1, "folder for bench.csv, growth.csv and growth.png (default results/bench)"},
    {"quick", 0, "fewer sizes in the growth study"},
    {NULL, 0, NULL}};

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

/* A plain `pvolvis render` of the scene (the config and the scene flags
   given to bench, a), 1 thread, in its own process: its peak resident set
   (the render reports its VmHWM: exec resets it; the rusage of a child
   forked from this larger process would not be) and its phases (load_s,
   setup_s, itembuf_s, walk_s, frame_s, output_s). */
static long renderPeakRSSKiB(const pvhArgs *a, const char *dir, double phase[6]) {
  static const char *const names[6] = {"load_s", "setup_s", "itembuf_s", "walk_s", "frame_s", "output_s"};
  char stats[PV_PATH_MAX + 32], png[PV_PATH_MAX + 32], buf[8192], flag[PVH_MAXARGS][80];
  const char *argv[2 * PVH_MAXARGS + 16];
  int status, na = 0;
  snprintf(stats, sizeof stats, "%s/render_rss.json", dir);
  snprintf(png, sizeof png, "%s/render_rss.png", dir);
  for (int q = 0; q < 6; q++) phase[q] = -1;
  argv[na++] = "pvolvis";
  argv[na++] = "render";
  for (int q = 0; q < a->n; q++) {
    /* bench's own flags, and those the render is given below, stay here */
    static const char *const own[] = {"reps", "out", "quick", "threads", "stats", NULL};
    int mine = 0;
    for (int o = 0; own[o]; o++) mine |= !strcmp(a->name[q], own[o]);
    if (mine) continue;
    snprintf(flag[q], sizeof flag[q], "--%s", a->name[q]);
    argv[na++] = flag[q];
    if (a->value[q]) argv[na++] = a->value[q];
  }
  const char *tail[] = {"--threads", "1", "--out", png, "--stats", stats, NULL};
  for (int q = 0; q < 7; q++) argv[na++] = tail[q];
  fflush(stdout);
  fflush(stderr);
  pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    int fd = open("/dev/null", O_WRONLY);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    execv("/proc/self/exe", (char *const *)argv);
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
  if (fp) {
    if (fscanf(fp, "%ld %ld", &pages, &rss) != 2) rss = 0;
    fclose(fp);
  }
  return rss * 4;
}

/* Time `reps` renders with p threads; min and median elapsed; *st the last. */
static int timeRender(const pvContext *sc, int p, int reps, pvImage *im, double *tmin, double *tmed,
                      pvStats *st) {
  double t[64] = {0};
  if (reps > 64) reps = 64;
  for (int r = 0; r < reps; r++) {
    int rc = pvRender(sc, p, im, st);
    if (rc) return rc;
    t[r] = st->elapsed_s;
  }
  const pvhSpread sp = pvhSpreadOf(t, reps);
  *tmin = sp.min;
  *tmed = sp.median;
  return PV_OK;
}

/* The Embree all-hits path over the whole image, m_fork over scanlines. */
typedef struct {
  const pvContext *sc;
  const pvrFaceBVH *ref;
  int failed;
} embreeJob;

static void embreeLoop(embreeJob *job) {
  pvrPath path;
  unsigned y;
  const pvCamera *cam = job->sc->frame.cam;
  pvrPathInit(&path);
  while ((y = m_next()) < (unsigned)cam->height)
    for (int x = 0; x < cam->width; x++) {
      double dir[3], rgb[3], alpha;
      pvCameraRay(cam, x + 0.5, y + 0.5, dir);
      if (pvrTraceRay(job->ref, cam->eye, dir, &path)) {
        job->failed = 1;
        continue;
      }
      pvrShadePath(job->sc, &path, cam->eye, dir, rgb, &alpha);
    }
  pvrPathFree(&path);
}

static int timeEmbree(const pvContext *sc, const pvrFaceBVH *ref, int p, int reps, double *tmin,
                      double *tmed) {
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
  const pvhSpread sp = pvhSpreadOf(t, reps);
  *tmin = sp.min;
  *tmed = sp.median;
  return PV_OK;
}

/* Least-squares line y = a x + b and its R^2. */
static void fitLine(const double *x, const double *y, int n, double *a, double *b, double *r2) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (int q = 0; q < n; q++) {
    sx += x[q];
    sy += y[q];
    sxx += x[q] * x[q];
    sxy += x[q] * y[q];
    syy += y[q] * y[q];
  }
  double d = n * sxx - sx * sx;
  *a = d != 0 ? (n * sxy - sx * sy) / d : 0;
  *b = (sy - *a * sx) / n;
  double ssr = 0, sst = 0, my = sy / n;
  for (int q = 0; q < n; q++) {
    double e = y[q] - (*a * x[q] + *b);
    ssr += e * e;
    sst += (y[q] - my) * (y[q] - my);
  }
  *r2 = sst > 0 ? 1 - ssr / sst : 1;
}

static const char *verdict(int ok) { return ok ? "met" : "NOT MET"; }

/* One bench run's state: the scene, the rounds' timings and what they give. */
enum { N1, NP, NE, NC, NWHO };
typedef struct {
  pvhArgs a;
  pvhConfig c;
  pvhScene s;
  int reps, cores, quick, loaded;
  const char *out;
  long rss0, peak, rssRender;
  size_t gridBytes, fieldBytes, planeBytes, dataKiB;
  pvImage *im1, *imp, *imc;
  pvStats st1, stp, stc;
  pvrFaceBVH *ref;
  pvrFaceBVHInfo info;
  pvrReport rep;
  /* the rounds: frames at 1 thread (N1) and p (NP), Embree (NE), a frame
     reusing its item buffer (NC) */
  double T[NWHO][64], IB[2][64], WK[2][64], ibShare[2][64], effR[64], effW[64], embR[64], oth[64];
  int cachedOK, identical, validated;
  pvhSpread s1, sp, se, scached, sEff, sEffW, sEmb, sOth, ib1, ibp, wk1, wkp, ibs1, ibsp;
  double isects, ns1, ns1med, nsf, nsfmed, eff, effWalk;
  double phase[6];
  /* the cost growth */
  int np;
  double X[16], Y[16];
  char kind[16][16];
  int param[16];
  double fa, fb, r2;
} benchCtx;

/* The flags and the config (the table1 view by default). */
static int benchParse(benchCtx *x, int argc, char **argv) {
  pvhFlag flags[64];
  int rc;
  pvhFlagsJoin(flags, 64, pvhSceneFlags, benchFlags, NULL);
  if ((rc = pvhArgsParse(&x->a, argc, argv, flags, 0, "bench"))) return rc;
  if ((rc = pvhArgInt(&x->a, "reps", 1, 64, &x->reps))) return rc;
  if (!pvhArgHas(&x->a, "config") && x->a.n < PVH_MAXARGS) { /* the table1 view by default */
    x->a.name[x->a.n] = "config";
    x->a.value[x->a.n++] = "configs/table1.ini";
  }
  if ((rc = pvhConfigFromArgs(&x->c, &x->a))) return rc;
  x->out = pvhArg(&x->a, "out") ? pvhArg(&x->a, "out") : "results/bench";
  x->cores = pvhCores();
  x->quick = pvhArgHas(&x->a, "quick");
  return PV_OK;
}

/* The scene loaded (one grid or several blocks), its images, and the
   set-up printed before any timing. */
static int benchLoad(benchCtx *x) {
  pvhScene *s = &x->s;
  const pvhConfig *c = &x->c;
  int rc;
  x->rss0 = currentRSSKiB();
  if ((rc = pvhSceneLoad(s, &x->c))) return rc;
  x->loaded = 1;
  /* every block's grid, field and stored face planes */
  for (int b = 0; b < pvhSceneBlockCount(s); b++) {
    const pvGrid *g = s->sc.data->mb ? s->sc.data->mb->blk[b].grid : s->grid;
    const pvFacePlanes *fp = s->sc.data->mb ? s->sc.data->mb->blk[b].planes : s->planes;
    for (int f = 0; f < 3 && fp && !fp->computed; f++) x->planeBytes += fp->count[f] * sizeof(pvPlane);
    x->gridBytes += pvGridPoints(g) * 3 * sizeof(float);
    x->fieldBytes += pvGridPoints(g) * sizeof(float);
  }
  printf("pvolvis bench\n");
  printf("  build       pvolvis %s, commit %s, %s, %s\n", pvVersion(), pvVersionCommit(), pvVersionCompiler(),
         pvVersionFlags());
  printf("  data        %s%s\n", s->source, /* a multi-block scene's says its blocks */
         s->synthetic ? "  (SYNTHETIC: the real blunt fin was not found)" : "");
  printf("  view        %s (%s), %d x %d, %s, %s weighting\n", c->path[0] ? c->path : "framed", c->name,
         s->cam.width, s->cam.height, c->function, c->weighting == PV_WEIGHT_EQUAL ? "equal" : "distance");
  printf("  machine     %d cores; repetitions %d; timings: whole frames (item buffer + walk, monotonic) and "
         "their phases\n",
         x->cores, x->reps);
  printf("  bytes       grid %zu + field %zu + face planes %zu = %zu\n", x->gridBytes, x->fieldBytes,
         x->planeBytes, x->gridBytes + x->fieldBytes + x->planeBytes);
  pvImageNew(s->cam.width, s->cam.height, &x->im1);
  pvImageNew(s->cam.width, s->cam.height, &x->imp);
  pvImageNew(s->cam.width, s->cam.height, &x->imc);
  if (!x->im1 || !x->imp || !x->imc) return PV_ERESOURCE;
  return PV_OK;
}

/* Interleaved rounds (rounds.c): our frame at 1 thread and at p = cores,
   each drawing its item buffer (the cache emptied first), our frame at p
   reusing the item buffer of the frame before, Embree's all-hits path at
   p = cores, once each per round in a shuffled order, at PV_BENCH_NICE and
   under SCHED_FIFO (PV_BENCH_REALTIME) with idle cores held; efficiencies
   and the Embree ratio are paired within each round. */
static int benchRounds(benchCtx *x) {
  pvhScene *s = &x->s;
  const int cores = x->cores, reps = x->reps;
  double temed = 0;
  int rc = PV_OK;
  if ((rc = pvhSceneReference(s, x->c.diagonal, &x->ref))) return rc;
  pvrFaceBVHInfoGet(x->ref, &x->info);
  x->cachedOK = 1;
  unsigned long long rng = PV_ROUNDS_SEED;
  int poolRt = 0;
  pvhPriority prio;
  pvhPriorityRaise(&prio);
  m_kill_procs();                       /* the threads started anew, at the raised priority */
  pvhSceneFrame(s, 1, x->im1, &x->st1); /* warm-up, untimed */
  for (int r = 0; r < reps; r++) {
    int order[NWHO] = {N1, NP, NE, NC};
    pvhLoadMarks m0, m1;
    pvhShuffle(order, NWHO, &rng);
    pvhLoadMark(&m0);
    for (int k = 0; k < NWHO; k++) {
      const int who = order[k], p = who == N1 ? 1 : cores;
      /* a reused item buffer is the one of a frame just made, untimed */
      if (who == NC)
        rc = pvhSceneFrame(s, p, x->imc, &x->stc);
      else if (who != NE)
        pvhSceneFlushItemBuffers(s);
      if (rc) break;
      const int rt = PV_BENCH_REALTIME && pvhRealtimeEnter();
      if (rt != poolRt) {
        m_kill_procs();
        poolRt = rt;
      } /* threads that inherit the policy */
      if (PV_BENCH_RESERVE && p < cores) pvhReserveStart(cores - p);
      if (who == NE) {
        rc = timeEmbree(&s->sc, x->ref, p, 1, &x->T[NE][r], &temed);
      } else {
        pvStats *st = who == N1 ? &x->st1 : who == NP ? &x->stp : &x->stc;
        rc = pvhSceneFrame(s, p, who == N1 ? x->im1 : who == NP ? x->imp : x->imc, st);
        x->T[who][r] = st->frame_s;
        if (who != NC) {
          x->IB[who][r] = st->itembuf_s;
          x->WK[who][r] = st->walk_s;
          x->ibShare[who][r] = st->frame_s > 0 ? st->itembuf_s / st->frame_s : 0;
        }
        if (who == NC)
          x->cachedOK &= st->itembufCached == 1;
        else
          x->cachedOK &= st->itembufCached == 0;
      }
      pvhReserveStop();
      if (rt) pvhRealtimeLeave();
      if (rc) break;
    }
    if (rc) {
      pvhPriorityRestore(&prio);
      return rc;
    }
    pvhLoadMark(&m1);
    x->oth[r] = pvhLoadSince(&m0, &m1).other;
    x->effR[r] = x->T[N1][r] / (cores * x->T[NP][r]);
    x->effW[r] = x->WK[N1][r] / (cores * x->WK[NP][r]);
    x->embR[r] = x->T[NE][r] / x->T[NP][r];
  }
  m_kill_procs();
  pvhPriorityRestore(&prio);
  return PV_OK;
}

/* The rounds' spreads and ratios; the images compared, the traversal
   validated against Embree. */
static int benchVerify(benchCtx *x) {
  const int reps = x->reps;
  int rc;
  x->s1 = pvhSpreadOf(x->T[N1], reps);
  x->sp = pvhSpreadOf(x->T[NP], reps);
  x->se = pvhSpreadOf(x->T[NE], reps);
  x->scached = pvhSpreadOf(x->T[NC], reps);
  x->sEff = pvhSpreadOf(x->effR, reps);
  x->sEffW = pvhSpreadOf(x->effW, reps);
  x->sEmb = pvhSpreadOf(x->embR, reps);
  x->sOth = pvhSpreadOf(x->oth, reps);
  x->ib1 = pvhSpreadOf(x->IB[N1], reps);
  x->ibp = pvhSpreadOf(x->IB[NP], reps);
  x->ibs1 = pvhSpreadOf(x->ibShare[N1], reps);
  x->ibsp = pvhSpreadOf(x->ibShare[NP], reps);
  x->wk1 = pvhSpreadOf(x->WK[N1], reps);
  x->wkp = pvhSpreadOf(x->WK[NP], reps);
  x->isects = (double)x->st1.intersections;
  x->ns1 = 1e9 * x->wk1.min / x->isects;
  x->ns1med = 1e9 * x->wk1.median / x->isects;
  x->nsf = 1e9 * x->s1.min / x->isects;
  x->nsfmed = 1e9 * x->s1.median / x->isects;
  x->eff = x->sEff.median;
  x->effWalk = x->sEffW.median;
  const size_t imBytes = (size_t)4 * x->s.cam.width * x->s.cam.height * sizeof(float);
  x->identical = !memcmp(x->im1->rgba, x->imp->rgba, imBytes) && !memcmp(x->im1->rgba, x->imc->rgba, imBytes);
  x->peak = pvhPeakRSSKiB();
  if (!x->s.ib && (rc = pvhSceneItemBuffer(&x->s))) return rc;
  if ((rc = pvrValidate(&x->s.sc, x->ref, x->cores, &x->rep, NULL, NULL, NULL))) return rc;
  pvrFaceBVHNix(x->ref);
  x->ref = NULL;
  return PV_OK;
}

/* The measures against their targets, the peak resident set of a plain
   render, and the verification. */
static int benchPrintMeasures(benchCtx *x) {
  const pvhScene *s = &x->s;
  int rc;
  printf("\n%-44s %12s %12s %10s %8s\n", "measure", "min", "median", "target", "");
  printf("%-44s %12.3f %12.3f %10s %8s\n", "ns per intersection, 1 thread, whole frame", x->nsf, x->nsfmed,
         "<= 8", verdict(x->nsf <= 8));
  printf("%-44s %12.3f %12.3f %10s %8s\n", "ns per intersection, 1 thread, walk", x->ns1, x->ns1med, "<= 6",
         verdict(x->ns1 <= 6));
  printf("%-44s %12.4f %12.4f %10s\n", "  frame, 1 thread (s)", x->s1.min, x->s1.median, "");
  printf("%-44s %12.4f %12.4f %10s\n", "    item buffer, 1 thread (s)", x->ib1.min, x->ib1.median, "");
  printf("%-44s %11.1f%% %11.1f%% %10s %8s\n", "    item buffer's share of that frame", 100 * x->ibs1.min,
         100 * x->ibs1.median, "<= 10%", verdict(x->ibs1.median <= 0.10));
  printf("%-44s %12.4f %12.4f %10s\n", "    walk, 1 thread (s)", x->wk1.min, x->wk1.median, "");
  printf("%-44s %12.4f %12.4f %10s %8s\n", "  frame, p = cores (s)", x->sp.min, x->sp.median, "<= 0.050",
         verdict(x->sp.median <= 0.050));
  printf("%-44s %12.4f %12.4f %10s\n", "    item buffer, p = cores (s)", x->ibp.min, x->ibp.median, "");
  printf("%-44s %11.1f%% %11.1f%% %10s %8s\n", "    item buffer's share of that frame", 100 * x->ibsp.min,
         100 * x->ibsp.median, "<= 10%", verdict(x->ibsp.median <= 0.10));
  printf("%-44s %12.4f %12.4f %10s\n", "    walk, p = cores (s)", x->wkp.min, x->wkp.median, "");
  printf("%-44s %12.4f %12.4f %10s\n", "  frame reusing its item buffer, p (s)", x->scached.min,
         x->scached.median, "");
  printf("%-44s %12s %12.4f %10s %8s\n", "efficiency at p = cores, frame (paired)", "", x->eff, ">= 0.95",
         verdict(x->eff >= 0.95));
  printf("%-44s %12.4f %12.4f %10s\n", "  its min and max over the rounds", x->sEff.min, x->sEff.max, "");
  printf("%-44s %12s %12.4f %10s %8s\n", "efficiency at p = cores, walk (paired)", "", x->effWalk, ">= 0.97",
         verdict(x->effWalk >= 0.97));
  printf("%-44s %12.3f %12.3f %10s\n", "  spread (max/min): frame at 1 thread, p", x->s1.spread, x->sp.spread,
         "");
  printf("%-44s %12s %12.1f%% %9s\n", "  other work during the rounds (median)", "", 100 * x->sOth.median,
         "");
  printf("%-44s %12.4f %12.4f %10s\n", "  Embree all-hits path, p = cores (s)", x->se.min, x->se.median, "");
  printf("%-44s %12.2f %12.2f %10s %8s\n", "speed against Embree (Embree / our frame)", x->sEmb.min,
         x->sEmb.median, ">= 5x", verdict(x->sEmb.median >= 5));
  printf("%-44s %12s %12.3f\n", "  Embree scene build (s, not in the ratio)", "", x->info.build_s);
  printf("%-44s %12s %12.4f\n", "  set-up of this scene: load (s)", "", s->load_s);
  printf("%-44s %12s %12.4f\n", "  set-up of this scene: setup (s)", "", s->setup_s);
  x->dataKiB = (x->gridBytes + x->fieldBytes + x->planeBytes) / 1024;
  if ((rc = pvhMakeDirs(x->out))) return rc;
  x->rssRender = renderPeakRSSKiB(&x->a, x->out, x->phase);
  printf("%-44s %12ld %12s %10zu %8s\n", "peak resident set, pvolvis render (KiB)", x->rssRender, "",
         3 * x->dataKiB, verdict(x->rssRender > 0 && x->rssRender <= (long)(3 * x->dataKiB)));
  printf("%-44s %12.2f %12s %10s\n", "  over grid+field+planes", (double)x->rssRender / x->dataKiB, "",
         "<= 3");
  printf("%-44s %12ld %12s %10s\n", "  this bench process, peak (KiB)", x->peak, "", "");
  printf("%-44s %12ld %12s %10s\n", "  this bench process, growth after start-up", x->peak - x->rss0, "", "");
  printf("%-44s load %.4f, setup %.4f, item buffer %.4f, walk %.4f, frame %.4f, output %.4f\n",
         "  that render's phases, one run (s)", x->phase[0], x->phase[1], x->phase[2], x->phase[3],
         x->phase[4], x->phase[5]);

  /* ---- verification */
  int okIdent = x->identical, okLost = x->st1.lostRays == 0, okEmbree = pvrReportPasses(&x->rep);
  x->validated = okIdent && okLost && okEmbree && x->cachedOK;
  printf("\nverification\n");
  printf("  image bitwise identical, 1 and %d threads,\n    item buffer drawn or reused               %s\n",
         x->cores, okIdent ? "yes" : "NO");
  printf("  frames said whether they reused it         %s\n", x->cachedOK ? "yes" : "NO");
  printf("  lost rays                                 %ld %s\n", x->st1.lostRays,
         okLost ? "" : "(expected 0)");
  printf("  agreement with Embree                     %.6f of %ld covered rays, %ld lost  %s\n",
         x->rep.agreement, x->rep.rays_covered, x->rep.lostRays,
         okEmbree ? "" : "(expected >= 0.9999, 0 lost)");
  return PV_OK;
}

/* One point of the cost growth: scene s rendered (the median of x->reps
   at x->cores threads), its covered pixels x walls per ray and time kept
   as study kind (param), and printed (size: param as the table shows it). */
static int growthPoint(benchCtx *x, const pvhScene *s, const char *kind, int param, const char *size) {
  pvImage *im = NULL;
  pvImageNew(s->cam.width, s->cam.height, &im);
  pvStats st;
  double tmin, tmed;
  const int rc = im ? timeRender(&s->sc, x->cores, x->reps, im, &tmin, &tmed, &st) : PV_ERESOURCE;
  pvImageNix(im);
  if (rc) return rc;
  x->X[x->np] = (double)st.pixelsCovered * st.wallsPerRay;
  x->Y[x->np] = tmed;
  snprintf(x->kind[x->np], sizeof x->kind[x->np], "%s", kind);
  x->param[x->np] = param;
  printf("  %-8s %s %12ld %10.3f %14.0f %10.5f\n", kind, size, st.pixelsCovered, st.wallsPerRay, x->X[x->np],
         x->Y[x->np]);
  x->np++;
  return PV_OK;
}

/* The cost growth: time against pixels covered x walls per ray over image
   sizes and synthetic grids, and its linear fit. */
static int benchGrowth(benchCtx *x) {
  static const int sizes[] = {125, 251, 501, 1001, 2001}, grids[] = {20, 40, 80, 160};
  const pvhConfig *c = &x->c;
  const int cores = x->cores, reps = x->reps;
  int nsz = x->quick ? 3 : 5, ngr = x->quick ? 2 : 4, rc;
  x->np = 0;
  printf("\ncost growth: time against pixels covered x walls per ray (%d threads, median of %d)\n", cores,
         reps);
  printf("  %-8s %6s %12s %10s %14s %10s\n", "study", "size", "covered", "walls/ray", "covered*walls",
         "time (s)");
  for (int q = 0; q < nsz; q++) {
    pvView v = x->s.view;
    v.width = v.height = sizes[q];
    if ((rc = pvhSceneSetView(&x->s, &v))) return rc;
    char size[16];
    snprintf(size, sizeof size, "%6d", sizes[q]);
    if ((rc = growthPoint(x, &x->s, "image", sizes[q], size))) return rc;
  }
  for (int q = 0; q < ngr; q++) {
    pvhConfig cg;
    pvhScene sg;
    pvhConfigDefaults(&cg);
    cg.dims[0] = cg.dims[1] = cg.dims[2] = grids[q];
    cg.threads = cores;
    cg.intersect = c->intersect; /* the benchmarked view's modes (the paper's) */
    cg.sampling = c->sampling;
    cg.step = c->step;
    cg.rays = c->rays;
    cg.weighting = c->weighting;
    if ((rc = pvhSceneLoad(&sg, &cg))) return rc;
    char size[16];
    snprintf(size, sizeof size, "%5d^3", grids[q]);
    rc = growthPoint(x, &sg, "grid", grids[q], size);
    pvhSceneNix(&sg);
    if (rc) return rc;
  }
  fitLine(x->X, x->Y, x->np, &x->fa, &x->fb, &x->r2);
  printf("  linear fit: time = %.4g s x covered*walls + %.4g s, R^2 = %.5f (%d points)\n", x->fa, x->fb,
         x->r2, x->np);
  return PV_OK;
}

/* bench.csv, growth.csv, growth.gp and growth.png in x->out, each atomic. */
static int benchWrite(const benchCtx *x) {
  const int cores = x->cores;
  const double isects = x->isects;
  pvOut o;
  int rc;
  if ((rc = pvhMakeDirs(x->out))) return rc;
  if ((rc = pvOutOpenIn(&o, x->out, "growth.csv"))) return rc;
  fprintf(o.fp, "study,size,covered_x_walls,time_s,fit_time_s\n");
  for (int q = 0; q < x->np; q++)
    fprintf(o.fp, "%s,%d,%.0f,%.6f,%.6f\n", x->kind[q], x->param[q], x->X[q], x->Y[q],
            x->fa * x->X[q] + x->fb);
  if ((rc = pvOutCommit(&o))) return rc;
  if ((rc = pvOutOpenIn(&o, x->out, "bench.csv"))) return rc;
  fprintf(o.fp, "measure,min,median,target,met,max,spread\n");
  fprintf(o.fp, "ns_per_intersection_frame_1thread,%.4f,%.4f,8,%d,%.4f,%.4f\n", x->nsf, x->nsfmed,
          x->nsf <= 8, 1e9 * x->s1.max / isects, x->s1.spread);
  fprintf(o.fp, "ns_per_intersection_1thread,%.4f,%.4f,6,%d,%.4f,%.4f\n", x->ns1, x->ns1med, x->ns1 <= 6,
          1e9 * x->wk1.max / isects, x->wk1.spread);
  fprintf(o.fp, "frame_s_1thread,%.6f,%.6f,,,%.6f,%.4f\n", x->s1.min, x->s1.median, x->s1.max, x->s1.spread);
  fprintf(o.fp, "frame_s_p%d,%.6f,%.6f,0.05,%d,%.6f,%.4f\n", cores, x->sp.min, x->sp.median,
          x->sp.median <= 0.05, x->sp.max, x->sp.spread);
  fprintf(o.fp, "frame_cached_s_p%d,%.6f,%.6f,,,%.6f,%.4f\n", cores, x->scached.min, x->scached.median,
          x->scached.max, x->scached.spread);
  fprintf(o.fp, "itembuf_s_1thread,%.6f,%.6f,,,%.6f,%.4f\n", x->ib1.min, x->ib1.median, x->ib1.max,
          x->ib1.spread);
  fprintf(o.fp, "itembuf_s_p%d,%.6f,%.6f,,,%.6f,%.4f\n", cores, x->ibp.min, x->ibp.median, x->ibp.max,
          x->ibp.spread);
  fprintf(o.fp, "itembuf_share_1thread,%.4f,%.4f,0.10,%d,%.4f,%.4f\n", x->ibs1.min, x->ibs1.median,
          x->ibs1.median <= 0.10, x->ibs1.max, x->ibs1.spread);
  fprintf(o.fp, "itembuf_share_p%d,%.4f,%.4f,0.10,%d,%.4f,%.4f\n", cores, x->ibsp.min, x->ibsp.median,
          x->ibsp.median <= 0.10, x->ibsp.max, x->ibsp.spread);
  fprintf(o.fp, "walk_s_1thread,%.6f,%.6f,,,%.6f,%.4f\n", x->wk1.min, x->wk1.median, x->wk1.max,
          x->wk1.spread);
  fprintf(o.fp, "walk_s_p%d,%.6f,%.6f,,,%.6f,%.4f\n", cores, x->wkp.min, x->wkp.median, x->wkp.max,
          x->wkp.spread);
  fprintf(o.fp, "efficiency_frame_p%d,%.4f,%.4f,0.95,%d,%.4f,%.4f\n", cores, x->sEff.min, x->eff,
          x->eff >= 0.95, x->sEff.max, x->sEff.spread);
  fprintf(o.fp, "efficiency_p%d,%.4f,%.4f,0.97,%d,%.4f,%.4f\n", cores, x->sEffW.min, x->effWalk,
          x->effWalk >= 0.97, x->sEffW.max, x->sEffW.spread);
  fprintf(o.fp, "load_s,,%.6f,,,,\nsetup_s,,%.6f,,,,\n", x->s.load_s, x->s.setup_s);
  fprintf(o.fp,
          "render_1thread_load_s,,%.6f,,,,\nrender_1thread_setup_s,,%.6f,,,,\nrender_1thread_itembuf_s,,%.6f,"
          ",,,\n"
          "render_1thread_walk_s,,%.6f,,,,\nrender_1thread_frame_s,,%.6f,,,,\nrender_1thread_output_s,,%.6f,,"
          ",,\n",
          x->phase[0], x->phase[1], x->phase[2], x->phase[3], x->phase[4], x->phase[5]);
  fprintf(o.fp, "embree_over_ours,%.3f,%.3f,5,%d,%.3f,%.4f\n", x->sEmb.min, x->sEmb.median,
          x->sEmb.median >= 5, x->sEmb.max, x->sEmb.spread);
  fprintf(o.fp, "render_peak_rss_kib,%ld,,%zu,%d,,\n", x->rssRender, 3 * x->dataKiB,
          x->rssRender > 0 && x->rssRender <= (long)(3 * x->dataKiB));
  fprintf(o.fp, "data_kib,%zu,,,,,\n", x->dataKiB);
  fprintf(o.fp, "growth_fit_r2,,%.6f,,,,\n", x->r2);
  fprintf(o.fp, "other_work_during_rounds,%.4f,%.4f,,,%.4f,\n", x->sOth.min, x->sOth.median, x->sOth.max);
  fprintf(o.fp, "validated,,%d,1,%d,,\n", x->validated, x->validated);
  if ((rc = pvOutCommit(&o))) return rc;
  if ((rc = pvOutOpenIn(&o, x->out, "growth.gp"))) return rc;
  fprintf(
      o.fp,
      "set terminal pngcairo size 800,560\nset output outfile\nset datafile separator ','\n"
      "set title 'Cost growth: time against pixels covered x walls per ray (%d threads)'\n"
      "set xlabel 'pixels covered x walls per ray'\nset ylabel 'seconds (median of %d)'\nset key left top\n"
      "set logscale xy\n"
      "f(x) = %.6g*x + %.6g\n"
      "plot 'growth.csv' using (strcol(1) eq 'image' ? $3 : 1/0):4 every ::1 with points pt 7 ps 1.5 title "
      "'image sizes 125..2001', \\\n"
      "     'growth.csv' using (strcol(1) eq 'grid' ? $3 : 1/0):4 every ::1 with points pt 5 ps 1.5 title "
      "'synthetic grids 20^3..160^3', \\\n"
      "     f(x) with lines lw 2 title sprintf('linear fit, R^2 = %.4f')\n",
      cores, x->reps, x->fa, x->fb, x->r2);
  if ((rc = pvOutCommit(&o))) return rc;
  if ((rc = pvhGnuplotRun(x->out, "growth.gp", "growth.png"))) return rc;
  printf("  wrote %s/bench.csv, %s/growth.csv, %s/growth.png\n", x->out, x->out, x->out);
  return PV_OK;
}

int pvhCmdBench(int argc, char **argv) {
  benchCtx *x = calloc(1, sizeof *x);
  int rc;
  if (!x) {
    fprintf(stderr, "pvolvis: bench: out of memory\n");
    return PV_ERESOURCE;
  }
  x->reps = 5;
  rc = benchParse(x, argc, argv);
  if (!rc) rc = benchLoad(x);
  if (!rc) rc = benchRounds(x);
  if (!rc) rc = benchVerify(x);
  if (!rc) rc = benchPrintMeasures(x);
  if (!rc) rc = benchGrowth(x);
  if (!rc) rc = benchWrite(x);
  if (rc)
    fprintf(stderr, "pvolvis: %s\n", pvErrMsg());
  else {
    printf("\n%s\n", x->validated ? "VALIDATED" : "NOT VALIDATED");
    rc = x->validated ? PV_OK : PV_EVALIDATE;
  }
  pvrFaceBVHNix(x->ref);
  pvImageNix(x->im1);
  pvImageNix(x->imp);
  pvImageNix(x->imc);
  if (x->loaded) pvhSceneNix(&x->s);
  free(x);
  return rc;
}
