/*
** cmd_sweep.c -- `pvolvis sweep CONFIG [--procs LIST] [--reps N] [--seed S]
** [--out DIR]`: the paper's experiment, in interleaved rounds (rounds.c).
** The scene is loaded once; each round renders the image once with every
** processor count, in a shuffled order; a count keeps `reps` rounds free of
** other work, and one too noisy (spread) is re-run in added rounds.
** Speed-up is T(1)/T(p) of one round, its median over the kept rounds
** (paired), efficiency speed-up / p.  Every image is compared bitwise with
** the 1-processor warm-up image: a sweep whose images differ fails
** (PV_EVALIDATE) and writes nothing.  Counts above the cores are run and
** marked oversubscribed.  Outputs in DIR (default results/<config name>/),
** each atomic: sweep.csv, rounds.csv, table.md (paper.c), speedup.png and
** efficiency.png with .dat and .gp (plot.c), image.png, env.json.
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
  {"reps", 1, "rounds kept per count (overrides [sweep] reps)"},
  {"wait", 1, "most seconds to wait, in all, for other work to end before re-run rounds (default 150)"},
  {"seed", 1, "seed of the rounds' shuffled order (default PV_ROUNDS_SEED, renderer/pvconf.h)"},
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

static int cmpInt(const void *a, const void *b) {
  int x = *(const int *)a, y = *(const int *)b;
  return x < y ? -1 : x > y;
}

static int writeCSV(const pvhSweep *sw, const char *path) {
  pvOut o;
  int rc = pvOutOpen(&o, path);
  if (rc) return rc;
  fprintf(o.fp, "p,oversubscribed,reps,elapsed_min,elapsed_median,cpu_min,cpu_median,speedup,efficiency,"
          "pixels_covered,walls_per_ray,intersections,s_per_intersection,messages,bytes,"
          "elapsed_max,elapsed_spread,speedup_min,speedup_max,speedup_spread,efficiency_min,efficiency_max,"
          "rounds_run,other_median,other_max,steal_max,noisy\n");
  for (int q = 0; q < sw->n; q++) {
    const pvhSweepRow *r = &sw->rows[q];
    fprintf(o.fp, "%d,%d,%d,%.9f,%.9f,%.9f,%.9f,%.6f,%.6f,%ld,%.6f,%ld,%.6e,%ld,%ld,"
            "%.9f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.4f,%.4f,%.4f,%d\n", r->p, r->oversubscribed,
            r->reps, r->elapsed_min, r->elapsed_median, r->cpu_min, r->cpu_median, r->speedup,
            r->efficiency, r->pixels_covered, r->walls_per_ray, r->intersections, r->s_per_intersection,
            r->messages, r->bytes, r->elapsed_max, r->elapsed_spread, r->speedup_min, r->speedup_max,
            r->speedup_spread, r->speedup_min / r->p, r->speedup_max / r->p, r->rounds_run, r->other_median,
            r->other_max, r->steal_max, r->noisy);
  }
  return pvOutCommit(&o);
}

/* A JSON list's "a, b, c" as "a b c" (one CSV field). */
static void listSpaces(char *s) {
  char *w = s;
  for (const char *r = s; *r; r++)
    if (*r != ',') *w++ = *r;
  *w = 0;
}

/* The data distribution's traffic per rank count: rays forwarded, of them
   across each slab boundary (inside the grid) and to an entry in another
   slab (re-entries), messages, bytes and each rank's peak resident set. */
static int writeDataCSV(const pvhSweep *sw, const char *path) {
  pvOut o;
  int rc = pvOutOpen(&o, path);
  if (rc) return rc;
  fprintf(o.fp, "p,rounds,rays_forwarded,boundary_crossings,reentries_forwarded,crossings_per_boundary,"
                "messages,bytes,bytes_per_forward,peak_rss_kib_max,rank_peak_rss_kib\n");
  for (int q = 0; q < sw->n; q++) {
    const pvhSweepRow *r = &sw->rows[q];
    fprintf(o.fp, "%d,%ld,%ld,%ld,%ld,%s,%ld,%ld,%.3f,%ld,%s\n", r->p, r->rounds, r->forwarded, r->forwarded - r->reentries,
            r->reentries, r->crossings[0] ? r->crossings : "-", r->messages, r->bytes,
            r->forwarded ? (double)r->bytes / r->forwarded : 0.0, r->peakMaxKiB, r->rankPeaks);
  }
  return pvOutCommit(&o);
}

/* One timed render of a round, and a round. */
typedef struct {
  int round, pos, q;         /* q: index into the sorted counts */
  double el, cpu;
  pvhLoad load;              /* during this render */
} sweepRun;
typedef struct {
  int n, loaded;             /* loaded: contention above PV_ROUNDS_LOAD_MAX */
  pvhLoad load;              /* over the whole round */
  double contention;         /* other work beyond the CPUs its runs left idle */
} sweepRound;

static const sweepRun *findRun(const sweepRun *runs, int n, int round, int q) {
  for (int i = 0; i < n; i++)
    if (runs[i].round == round && runs[i].q == q) return &runs[i];
  return NULL;
}

/* A round is clean for count q when other work stayed within
   PV_ROUNDS_LOAD_MAX during both renders of its pair: q's and p = 1's of
   the same round (runs[0 .. nruns-1]; -1 when q did not run in it); its
   load, the larger of the two. */
static double pairLoad(int q, int round, const sweepRun *runs, int nruns) {
  const sweepRun *u = findRun(runs, nruns, round, q), *one = findRun(runs, nruns, round, 0);
  if (!u || !one) return -1;
  double a = u->load.other > 0 ? u->load.other : 0, b = one->load.other > 0 ? one->load.other : 0;
  return a > b ? a : b;
}

/* The rounds count q keeps, into kept[] in the order they ran: the last
   `want` rounds clean for it; short of those, the least loaded of the
   others fill up (*loaded says how many).  Returns how many. */
static int keptRounds(int q, const sweepRun *runs, int nruns, const sweepRound *rounds, int want, int *loaded,
                      int *kept) {
  int n = 0, nl = 0;
  (void)rounds;
  for (int i = nruns - 1; i >= 0 && n < want; i--)
    if (runs[i].q == q && pairLoad(q, runs[i].round, runs, nruns) <= PV_ROUNDS_LOAD_MAX) kept[n++] = runs[i].round;
  while (n < want) { /* the least loaded round not yet taken */
    int best = -1;
    double bestLoad = 0;
    for (int i = 0; i < nruns; i++) {
      if (runs[i].q != q) continue;
      const double l = pairLoad(q, runs[i].round, runs, nruns);
      if (l <= PV_ROUNDS_LOAD_MAX) continue;
      int taken = 0;
      for (int k = 0; k < n; k++) taken |= kept[k] == runs[i].round;
      if (!taken && (best < 0 || l < bestLoad)) { best = runs[i].round; bestLoad = l; }
    }
    if (best < 0) break;
    kept[n++] = best;
    nl++;
  }
  if (loaded) *loaded = nl;
  qsort(kept, (size_t)n, sizeof *kept, cmpInt);
  return n;
}

/* How many rounds are clean for count q. */
static int cleanRounds(int q, const sweepRun *runs, int nruns, const sweepRound *rounds) {
  int n = 0;
  (void)rounds;
  for (int i = 0; i < nruns; i++) n += runs[i].q == q && pairLoad(q, runs[i].round, runs, nruns) <= PV_ROUNDS_LOAD_MAX;
  return n;
}

/* The elapsed spread (max / min) of count q's kept rounds. */
static double keptSpread(int q, const sweepRun *runs, int nruns, const sweepRound *rounds, int want, int *kept) {
  int n = keptRounds(q, runs, nruns, rounds, want, NULL, kept);
  double lo = INFINITY, hi = 0;
  for (int k = 0; k < n; k++) {
    double t = findRun(runs, nruns, kept[k], q)->el;
    if (t < lo) lo = t;
    if (t > hi) hi = t;
  }
  return n && lo > 0 ? hi / lo : 1;
}

/* rounds.csv: every timed render, in the order run, with its load and
   whether its count kept its round. */
static int writeRounds(const pvhSweep *sw, const sweepRun *runs, int nruns, const sweepRound *rounds,
                       int *kept, const char *path) {
  pvOut o;
  int rc = pvOutOpen(&o, path);
  if (rc) return rc;
  fprintf(o.fp, "round,position,p,elapsed,cpu,other,steal,round_other,round_contention,round_loaded,kept\n");
  for (int i = 0; i < nruns; i++) {
    const sweepRun *u = &runs[i];
    int n = keptRounds(u->q, runs, nruns, rounds, sw->reps, NULL, kept), isKept = 0;
    for (int k = 0; k < n; k++) isKept |= kept[k] == u->round;
    fprintf(o.fp, "%d,%d,%d,%.9f,%.9f,%.4f,%.4f,%.4f,%.4f,%d,%d\n", u->round + 1, u->pos + 1, sw->rows[u->q].p,
            u->el, u->cpu, u->load.other, u->load.steal, rounds[u->round].load.other, rounds[u->round].contention,
            rounds[u->round].loaded, isKept);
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
  sweepRun *runs = NULL;
  sweepRound *rounds = NULL;
  int *keptBuf = NULL;
  unsigned long long seed = PV_ROUNDS_SEED;
  int prioRaised = 0;
  double waitMax = PV_ROUNDS_QUIET_WAIT_S;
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
  {
    int sd = PV_ROUNDS_SEED;
    if ((rc = pvhArgInt(&a, "seed", 0, 2147483647, &sd))) goto err;
    seed = (unsigned long long)sd;
  }
  if ((rc = pvhArgDouble(&a, "wait", 0, 86400, &waitMax))) goto err;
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
      !(runs = pvCalloc((size_t)(c.reps + PV_ROUNDS_EXTRA_MAX) * np, sizeof *runs, "sweep timings")) ||
      !(rounds = pvCalloc((size_t)(c.reps + PV_ROUNDS_EXTRA_MAX), sizeof *rounds, "sweep rounds")) ||
      !(keptBuf = pvCalloc((size_t)(c.reps + PV_ROUNDS_EXTRA_MAX), sizeof *keptBuf, "sweep rounds"))) {
    rc = PV_ERESOURCE;
    goto err;
  }

  /* other work on the machine, measured while we sleep */
  const double busyBefore = pvhCpuBusy(PVH_BUSY_WINDOW_S);
  if (busyBefore > PVH_BUSY_WARN)
    pvWarn("the machine's CPUs were %.0f%% busy with other work just before the sweep: its timings "
           "will be noisy", 100 * busyBefore);

  /* timed at PV_BENCH_NICE where allowed; the threads are started anew
     so that they run at it too */
  pvhPriority prio;
  pvhPriorityRaise(&prio);
  prioRaised = 1;
  const int reserve = PV_BENCH_RESERVE;
  m_kill_procs();

  /* the sweep, after one untimed 1-processor render: the images' pages
     are touched and the scene is in the caches before the first timing,
     and that render is the image every timed one must equal */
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
  if (first.pixels_covered == 0) pvWarn("the view sees no part of the grid: every pixel is background");
  for (int q = 0; q < np; q++) {
    rows[q].p = procs[q];
    rows[q].oversubscribed = procs[q] > cores;
    rows[q].identical = 1;
  }

  /* the rounds: all counts in each of the first `reps`; then, while a
     count has fewer than `reps` clean rounds or too wide a spread, rounds
     of those counts and p = 1 (its pair), after waiting for other work */
  const int maxRounds = c.reps + PV_ROUNDS_EXTRA_MAX;
  int nruns = 0, nrounds = 0, loadedRounds = 0, poolRt = 0, realtimeRuns = 0;
  double waited = 0;
  unsigned long long rng = seed;
  for (;;) {
    int list[PV_MAX_PROCS], nl = 0;
    if (nrounds < c.reps) {
      for (int q = 0; q < np; q++) list[nl++] = q;
    } else {
      if (nrounds >= maxRounds) break;
      for (int q = 0; q < np; q++) {
        if (cleanRounds(q, runs, nruns, rounds) < c.reps ||
            keptSpread(q, runs, nruns, rounds, c.reps, keptBuf) > PV_ROUNDS_SPREAD_MAX)
          list[nl++] = q;
      }
      if (!nl) break;
      if (list[0] != 0) { memmove(list + 1, list, (size_t)nl * sizeof *list); list[0] = 0; nl++; }
      int lastLoaded = 0; /* a render within the cores had other work beside it last round */
      for (int i = nruns - 1; i >= 0 && runs[i].round == nrounds - 1; i--)
        lastLoaded |= rows[runs[i].q].p <= cores && runs[i].load.other > PV_ROUNDS_LOAD_MAX;
      if (nrounds > 0 && lastLoaded && waited + PVH_QUIET_WINDOW_S <= waitMax) {
        double w, busy;
        if (lineOpen) fputc('\n', stderr);
        lineOpen = 0;
        fprintf(stderr, "sweep %s: round %d: other work took %.0f%% of the CPUs' time it needed: waiting for "
                "it to end\n", c.name, nrounds, 100 * rounds[nrounds - 1].contention);
        /* the machine quiet enough for the widest count of the next round */
        const int widest = procs[list[nl - 1]] < cores ? procs[list[nl - 1]] : cores;
        busy = pvhQuietWait(PV_ROUNDS_LOAD_MAX + (reserve ? 0 : (double)(cores - widest) / cores), waitMax - waited,
                            &w);
        waited += w;
        fprintf(stderr, "sweep %s: waited %.0f s (%.0f s in all); the CPUs are now %.0f%% busy\n", c.name, w,
                waited, 100 * busy);
      }
    }
    pvhShuffle(list, nl, &rng);
    sweepRound *rd = &rounds[nrounds];
    pvhLoadMarks r0, r1;
    rd->n = nl;
    pvhLoadMark(&r0);
    for (int k = 0; k < nl; k++) {
      const int q = list[k];
      pvhSweepRow *r = &rows[q];
      sweepRun *ru = &runs[nruns];
      pvStats st;
      pvhLoadMarks m0, m1;
      if (tty) {
        fprintf(stderr, "\rsweep %s: round %d, %d of %d, p = %d%s ...\033[K", c.name, nrounds + 1, k + 1, nl,
                r->p, r->oversubscribed ? " (oversubscribed)" : "");
        lineOpen = 1;
      }
      /* real time for counts within the cores; the pool is started anew
         whenever the policy changes, so that its threads inherit it */
      const int wantRt = PV_BENCH_REALTIME && !mpi && r->p <= cores;
      int rt = 0;
      if (wantRt) rt = pvhRealtimeEnter();
      if (rt != poolRt) { m_kill_procs(); poolRt = rt; }
      realtimeRuns += rt;
      if (reserve && r->p < cores) pvhReserveStart(cores - r->p);
      pvhLoadMark(&m0);
      if (mpi) {
        pvhMpiJob job;
        pvhMpiResult res;
        memset(&job, 0, sizeof job);
        job.ranks = r->p;
        job.threads = 1;
        job.distribution = c.distribution;
        job.distribute = c.distribute;
        job.scene = &a; /* --config CONFIG and the scene flags */
        job.wantImage = 1;
        if ((rc = pvhMpiRender(&job, &res))) goto err;
        st = res.st;
        memcpy(im->rgba, res.image->rgba, imageBytes);
        pvImageNix(res.image);
        r->messages = res.messages;
        r->bytes = res.bytes;
        r->rounds = res.rounds;
        r->forwarded = res.forwarded;
        r->reentries = res.reentries;
        r->peakMaxKiB = res.peakMaxKiB;
        snprintf(r->crossings, sizeof r->crossings, "%s", res.crossings);
        snprintf(r->rankPeaks, sizeof r->rankPeaks, "%s", res.rankPeaks);
        listSpaces(r->crossings);
        listSpaces(r->rankPeaks);
      } else if ((rc = pvRender(&s.sc, r->p, im, &st))) goto err;
      pvhLoadMark(&m1);
      pvhReserveStop();
      if (rt) pvhRealtimeLeave();
      if (corruptP == r->p) ((unsigned char *)im->rgba)[imageBytes / 2] ^= 1;
      renders++;
      ru->round = nrounds;
      ru->pos = k;
      ru->q = q;
      ru->el = st.elapsed_s;
      ru->cpu = st.cpu_s;
      ru->load = pvhLoadSince(&m0, &m1);
      nruns++;
      r->rounds_run++;
      if (memcmp(im->rgba, im1->rgba, imageBytes) != 0) {
        long pix;
        double maxd;
        firstDifference(im1, im, &pix, &maxd);
        if (r->identical) {
          if (lineOpen) fputc('\n', stderr);
          lineOpen = 0;
          fprintf(stderr, "pvolvis: sweep: p = %d round %d: image differs from the 1-processor image, first at "
                  "pixel (%ld, %ld), largest difference %.9g\n", r->p, nrounds + 1, pix % s.cam.width,
                  pix / s.cam.width, maxd);
        }
        r->identical = 0;
      }
      if (st.pixels_covered != first.pixels_covered || st.walls != first.walls ||
          st.pixels_total != first.pixels_total) {
        if (lineOpen) fputc('\n', stderr);
        lineOpen = 0;
        fprintf(stderr, "pvolvis: sweep: p = %d round %d: counts differ from the 1-processor run "
                "(covered %ld vs %ld, walls %ld vs %ld)\n", r->p, nrounds + 1, st.pixels_covered,
                first.pixels_covered, st.walls, first.walls);
        r->identical = 0;
      }
      r->pixels_total = st.pixels_total;
      r->pixels_covered = st.pixels_covered;
      r->intersections = st.intersections;
      r->walls_per_ray = st.walls_per_ray;
    }
    pvhLoadMark(&r1);
    rd->load = pvhLoadSince(&r0, &r1);
    {
      /* contention: other work beyond the CPUs each run left idle (cores
         less threads), weighted by the runs' lengths */
      double num = 0, den = 0;
      for (int i = nruns - nl; i < nruns; i++) {
        const sweepRun *u = &runs[i];
        const int busyCpus = rows[u->q].p < cores ? rows[u->q].p : cores;
        const double idle = reserve ? 0 : (double)(cores - busyCpus) / cores; /* held by the reserve */
        if (u->load.other < 0) continue;
        num += (u->load.other > idle ? u->load.other - idle : 0) * u->load.span_s;
        den += u->load.span_s;
      }
      rd->contention = den > 0 ? num / den : 0;
    }
    rd->loaded = rd->contention > PV_ROUNDS_LOAD_MAX;
    loadedRounds += rd->loaded;
    nrounds++;
    /* images that differ: no need for more rounds */
    for (int q = 0; q < np; q++)
      if (!rows[q].identical) goto summary;
  }
summary:
  for (int q = 0; q < np; q++) {
    pvhSweepRow *r = &rows[q];
    int nloaded = 0, *kept = keptBuf;
    int nk = keptRounds(q, runs, nruns, rounds, c.reps, &nloaded, kept);
    double *el = pvCalloc((size_t)nk + 1, 4 * sizeof(double), "sweep summary");
    if (!el) { rc = PV_ERESOURCE; goto err; }
    double *cpu = el + nk, *su = cpu + nk, *oth = su + nk;
    int nko = 0;
    r->steal_max = 0;
    for (int k = 0; k < nk; k++) {
      const sweepRun *u = findRun(runs, nruns, kept[k], q), *one = findRun(runs, nruns, kept[k], 0);
      el[k] = u->el;
      cpu[k] = u->cpu;
      su[k] = one->el / u->el;
      if (u->load.other >= 0) oth[nko++] = u->load.other; /* known: the render spanned a clock tick */
      if (u->load.steal > r->steal_max) r->steal_max = u->load.steal;
    }
    pvhSpread e = pvhSpreadOf(el, nk), cp = pvhSpreadOf(cpu, nk), sp = pvhSpreadOf(su, nk),
              ot = pvhSpreadOf(oth, nko);
    free(el);
    r->reps = nk;
    r->elapsed_min = e.min;
    r->elapsed_median = e.median;
    r->elapsed_max = e.max;
    r->elapsed_spread = e.spread;
    r->cpu_min = cp.min;
    r->cpu_median = cp.median;
    r->speedup = q == 0 ? 1 : sp.median;
    r->speedup_min = q == 0 ? 1 : sp.min;
    r->speedup_max = q == 0 ? 1 : sp.max;
    r->speedup_spread = q == 0 ? 1 : sp.spread;
    r->efficiency = r->speedup / r->p;
    r->other_median = nko ? ot.median : -1;
    r->other_max = nko ? ot.max : -1;
    r->noisy = (e.spread > PV_ROUNDS_SPREAD_MAX ? 1 : 0) | (nloaded ? 2 : 0);
    r->s_per_intersection = r->intersections ? r->elapsed_median / r->intersections : 0;
    if (!r->identical) differ++;
    if (!tty)
      fprintf(stderr, "sweep %s: p = %d done: elapsed median %.6f s (min %.6f, spread %.3f), cpu median %.6f s, "
              "speed-up %.3f (%.3f-%.3f), efficiency %.3f, other work %.1f%% (steal %.1f%%), %d of %d rounds "
              "kept%s%s%s\n", c.name, r->p, r->elapsed_median, r->elapsed_min, r->elapsed_spread, r->cpu_median,
              r->speedup, r->speedup_min, r->speedup_max, r->efficiency, 100 * r->other_median,
              100 * r->steal_max, r->reps, r->rounds_run, r->oversubscribed ? ", oversubscribed" : "",
              r->noisy ? ", NOISY" : "", r->identical ? "" : ", IMAGE DIFFERS");
  }
  if (tty) fprintf(stderr, "\rsweep %s: %d counts, %d rounds done\033[K\n", c.name, np, nrounds);
  lineOpen = 0;
  m_kill_procs(); /* no idle threads while gnuplot and git are forked */
  pvhPriorityRestore(&prio);
  prioRaised = 0;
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
  sw.seed = seed;
  sw.rounds = nrounds;
  sw.roundsLoaded = loadedRounds;
  sw.waited_s = waited;
  sw.realtimeRuns = realtimeRuns;
  sw.nice = prio.gotNice ? PV_BENCH_NICE : prio.nice;
  sw.autogroupNice = prio.gotAutogroup ? PV_BENCH_NICE : prio.autogroup;
  sw.n = np;
  sw.rows = rows;
  if ((rc = pvhMakeDirs(dir))) goto err;
  snprintf(path, sizeof path, "%s/sweep.csv", dir);
  if ((rc = writeCSV(&sw, path))) goto err;
  const int dataDist = mpi && !strcmp(c.distribute, "data");
  sw.distribute = mpi ? c.distribute : NULL;
  if (dataDist) {
    snprintf(path, sizeof path, "%s/mpidata.csv", dir);
    if ((rc = writeDataCSV(&sw, path))) goto err;
  }
  snprintf(path, sizeof path, "%s/rounds.csv", dir);
  if ((rc = writeRounds(&sw, runs, nruns, rounds, keptBuf, path))) goto err;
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
  printf("  %d rounds (seed %llu, nice %d, %d renders under SCHED_FIFO, %d with other work above %.0f%% of the CPUs it needed, %.0f s waited "
         "for it to end)\n", nrounds, seed, sw.nice, realtimeRuns, loadedRounds, 100 * PV_ROUNDS_LOAD_MAX, waited);
  printf("  %5s %10s %7s %10s %8s %13s %10s %6s %6s\n", "procs", "elapsed s", "spread", "cpu s", "speedup",
         "(min-max)", "efficiency", "other", "steal");
  for (int q = 0; q < np; q++) {
    const pvhSweepRow *r = &rows[q];
    printf("  %5d %10.6f %7.3f %10.6f %8.3f %6.3f-%-6.3f %10.3f %5.1f%% %5.1f%%%s%s", r->p, r->elapsed_median,
           r->elapsed_spread, r->cpu_median, r->speedup, r->speedup_min, r->speedup_max, r->efficiency,
           100 * r->other_median, 100 * r->steal_max, r->oversubscribed ? "  oversubscribed" : "",
           r->noisy & 1 ? "  noisy" : r->noisy & 2 ? "  loaded" : "");
    if (mpi) printf("  %ld messages, %ld bytes per image", r->messages, r->bytes);
    if (dataDist) printf(", %ld rays forwarded, peak RSS %ld KiB", r->forwarded, r->peakMaxKiB);
    printf("\n");
  }
  printf("  images: all %d renders bitwise identical to the %s image\n", renders,
         mpi ? "threaded 1-processor" : "1-processor");
  printf("  wrote %s/{sweep.csv,%srounds.csv,table.md,speedup.png,efficiency.png,image.png,env.json}\n", dir,
         dataDist ? "mpidata.csv," : "");

  free(runs); free(rounds); free(keptBuf); free(rows);
  pvImageNix(im); pvImageNix(im1);
  pvhSceneNix(&s);
  return PV_OK;
err:
  pvhReserveStop();
  pvhRealtimeLeave();
  if (prioRaised) pvhPriorityRestore(&prio);
  if (lineOpen) fprintf(stderr, "\n");
  fprintf(stderr, "pvolvis: %s\n", pvErrMsg());
  free(runs); free(rounds); free(keptBuf); free(rows);
  pvImageNix(im); pvImageNix(im1);
  if (loaded) pvhSceneNix(&s);
  return rc;
}
