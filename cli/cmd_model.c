/*
** cmd_model.c -- `pvolvis model [--config FILE] [--procs 1-36] [--reps N]
** [--out DIR]`: a scaling model of PVOLVIS built from measured costs.
**
** Inputs, all measured here at p = 1: the cost of every scanline (each line
** of the image rendered alone with pvRenderScanline between two pvClockWall
** readings, the whole image `reps` times after one untimed pass; the median
** per line), the cost of one m_next call (a loop of calls, and the same
** under contention by all the machine's cores), and for the MPI variant the
** round trip of a small message and the bandwidth of a large one
** (`mpirun -np 2 pvolvis-mpi pingpong`; if that cannot run, stated
** assumed values).
**
** The schedules, simulated for every p:
**   dynamic  p threads; a free thread takes the next scanline (one m_next
**            call, then the line's cost); the earliest free thread goes
**            first, ties to the lower thread; each thread ends with one more
**            m_next that finds no line.
**   static   thread r takes lines r, r+p, ...: the largest such sum.
**   mpi-dyn  p ranks of one rendering thread; rank 0 takes lines with
**            m_next, a worker pays one round trip per line (no overlap
**            credited, although pvolvis-mpi asks ahead), then every
**            worker's rows go to rank 0 one after another at the measured
**            bandwidth, plus one round trip each.
**   mpi-st   the static interleave over ranks, then the same gather.
** Speed-up is T(1)/T(p) of the same variant (as the paper's tables:
** the parallel program on one processor), efficiency speed-up / p.
** Not modelled: memory-bus and cache contention, the operating system,
** hardware threads; each thread has a processor of its own.
**
** Outputs in DIR (default results/model/), atomic: model.csv, lines.csv
** (the per-line costs), efficiency.png (gnuplot, pngcairo: the model's
** curves over the paper's Tables 1-3 and any measured results/<name>/
** sweep.csv) with its efficiency.gp, paper.dat and measured.dat.
*/
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mproc.h"
#include "sweep.h"

#define MODEL_MAXP          PV_MAX_PROCS
#define MODEL_MNEXT_CALLS   10000000L
#define MODEL_ASSUMED_RTT   5e-6   /* s: a shared-memory MPI round trip */
#define MODEL_ASSUMED_BW    5e9    /* bytes/s: shared-memory MPI bandwidth */
#define MODEL_ROW_OVERHEAD  4      /* bytes per line: the line list */

static const pvhFlag modelFlags[] = {
  {"procs", 1, "processor counts to model (default 1-36)"},
  {"reps", 1, "timed renders of every scanline (default 5)"},
  {"out", 1, "output folder (default results/model/)"},
  {"no-mpi", 0, "do not run the MPI ping-pong: use the assumed round trip and bandwidth"},
  {"help", 0, "this list"},
  {NULL, 0, NULL}
};
static pvhFlag allFlags[64];

static void usage(void) {
  printf("usage: pvolvis model [flags]\n");
  pvhFlagsPrint(allFlags, 10);
}

static int cmpInt(const void *a, const void *b) {
  int x = *(const int *)a, y = *(const int *)b;
  return x < y ? -1 : x > y;
}

static int cmpD(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* ---------------------------------------------------------- simulation */

/* Dynamic: the free worker with the earliest time takes the next line,
   paying take[w] first.  Returns the finishing time of the last. */
static double simDynamic(const double *c, int H, int p, const double *take, double *fin) {
  for (int w = 0; w < p; w++) fin[w] = 0;
  for (int y = 0; y < H; y++) {
    int best = 0;
    for (int w = 1; w < p; w++)
      if (fin[w] < fin[best]) best = w;
    fin[best] += take[best] + c[y];
  }
  double t = 0;
  for (int w = 0; w < p; w++) {
    fin[w] += take[w]; /* the take that finds no line */
    if (fin[w] > t) t = fin[w];
  }
  return t;
}

static double simStatic(const double *c, int H, int p, double *fin) {
  for (int w = 0; w < p; w++) fin[w] = 0;
  for (int y = 0; y < H; y++) fin[y % p] += c[y];
  double t = 0;
  for (int w = 0; w < p; w++)
    if (fin[w] > t) t = fin[w];
  return t;
}

/* The gather after an MPI schedule: lines per worker known from the
   schedule (counted again here). */
static double gatherTime(long remoteLines, int p, int W, double rtt, double bw) {
  if (p < 2) return 0;
  double bytes = (double)remoteLines * ((double)W * 16 + MODEL_ROW_OVERHEAD);
  return bytes / bw + (p - 1) * rtt;
}

static double simMpiDynamic(const double *c, int H, int W, int p, double mnext, double rtt, double bw, double *fin) {
  long remote = 0;
  for (int w = 0; w < p; w++) fin[w] = 0;
  for (int y = 0; y < H; y++) {
    int best = 0;
    for (int w = 1; w < p; w++)
      if (fin[w] < fin[best]) best = w;
    fin[best] += (best == 0 ? mnext : rtt) + c[y];
    if (best) remote++;
  }
  double t = 0;
  for (int w = 0; w < p; w++) {
    fin[w] += w == 0 ? mnext : rtt;
    if (fin[w] > t) t = fin[w];
  }
  return t + gatherTime(remote, p, W, rtt, bw);
}

static double simMpiStatic(const double *c, int H, int W, int p, double rtt, double bw, double *fin) {
  double t = simStatic(c, H, p, fin);
  long remote = 0;
  for (int y = 0; y < H; y++) remote += y % p != 0;
  return t + gatherTime(remote, p, W, rtt, bw);
}

/* --------------------------------------------------------- measurements */

static double mnextCost(void) {
  volatile unsigned sink = 0;
  double t0 = pvClockWall();
  for (long q = 0; q < MODEL_MNEXT_CALLS; q++) sink += m_next();
  (void)sink;
  return (pvClockWall() - t0) / MODEL_MNEXT_CALLS;
}

static double contendedTotal;
static void hammer(void) {
  unsigned n = 0;
  long calls = MODEL_MNEXT_CALLS / m_get_numprocs();
  for (long q = 0; q < calls; q++) n += m_next();
  (void)n;
}

/* Per call, with every core calling at once (wall time / calls). */
static double mnextContended(int threads) {
  if (threads < 2 || m_set_procs(threads) != 0) return NAN;
  double t0 = pvClockWall();
  if (m_fork(hammer) != 0) return NAN;
  contendedTotal = pvClockWall() - t0;
  long calls = MODEL_MNEXT_CALLS / threads * threads;
  return contendedTotal / calls;
}

/* ---------------------------------------------------------------- output */

static int writeFile(const char *dir, const char *name, const char *text) {
  char path[PV_PATH_MAX + 64];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return pvOutWriteAll(path, text, strlen(text));
}

/* A growing text buffer. */
typedef struct {
  char *s;
  size_t n, cap;
} textBuf;

static void tb(textBuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void tb(textBuf *b, const char *fmt, ...) {
  va_list ap;
  for (;;) {
    va_start(ap, fmt);
    int k = vsnprintf(b->s ? b->s + b->n : NULL, b->s ? b->cap - b->n : 0, fmt, ap);
    va_end(ap);
    if (k < 0) return;
    if (b->s && b->n + (size_t)k < b->cap) { b->n += (size_t)k; return; }
    size_t cap = (b->cap ? 2 * b->cap : 4096) + (size_t)k;
    char *s = realloc(b->s, cap);
    if (!s) return;
    b->s = s;
    b->cap = cap;
  }
}

/* results/<name>/sweep.csv files: p and efficiency columns by the header,
   into measured.dat (one block per sweep, named); returns the count. */
static int measuredSweeps(textBuf *dat, char titles[][128], int max, const char *skipDir) {
  DIR *d = opendir("results");
  struct dirent *e;
  int n = 0;
  if (!d) return 0;
  char names[64][128];
  int nn = 0;
  while ((e = readdir(d)) && nn < 64) {
    if (e->d_name[0] == '.' || strlen(e->d_name) >= sizeof names[0]) continue;
    snprintf(names[nn++], sizeof names[0], "%.127s", e->d_name);
  }
  closedir(d);
  qsort(names, (size_t)nn, sizeof names[0], (int (*)(const void *, const void *))strcmp);
  for (int q = 0; q < nn && n < max; q++) {
    char path[PV_PATH_MAX + 16], dirp[PV_PATH_MAX];
    snprintf(dirp, sizeof dirp, "results/%.127s", names[q]);
    if (skipDir && !strcmp(dirp, skipDir)) continue;
    snprintf(path, sizeof path, "%s/sweep.csv", dirp);
    FILE *fp = fopen(path, "r");
    if (!fp) continue;
    char line[4096];
    int pc = -1, ec = -1, rows = 0;
    if (fgets(line, sizeof line, fp)) {
      int col = 0;
      for (char *tok = strtok(line, ",\r\n"); tok; tok = strtok(NULL, ",\r\n"), col++) {
        if (!strcmp(tok, "p") || !strcmp(tok, "procs")) pc = col;
        if (!strcmp(tok, "efficiency")) ec = col;
      }
    }
    if (pc < 0 || ec < 0) { fclose(fp); continue; }
    textBuf block = {0};
    while (fgets(line, sizeof line, fp)) {
      double pv = NAN, ev = NAN;
      int col = 0;
      for (char *tok = strtok(line, ",\r\n"); tok; tok = strtok(NULL, ",\r\n"), col++) {
        if (col == pc) pv = strtod(tok, NULL);
        if (col == ec) ev = strtod(tok, NULL);
      }
      if (isfinite(pv) && isfinite(ev)) { tb(&block, "%g,%.6f\n", pv, ev); rows++; }
    }
    fclose(fp);
    if (rows) {
      tb(dat, "# %s\n%s\n\n", path, block.s);
      snprintf(titles[n++], 128, "measured here (%d cores), %.80s", pvhCores(), names[q]);
    }
    free(block.s);
  }
  return n;
}

/* ------------------------------------------------------------------ main */

int pvhCmdModel(int argc, char **argv) {
  pvhArgs a;
  pvhConfig c;
  pvhScene s;
  int rc, n = 0, reps = 5, loaded = 0;
  int procs[MODEL_MAXP], np;
  double *cost = NULL, *med = NULL, *all = NULL, *fin = NULL, *take = NULL;
  char dir[PV_PATH_MAX];
  textBuf csv = {0}, lines = {0}, paper = {0}, meas = {0}, gp = {0};
  for (const pvhFlag *f = pvhSceneFlags; f->name; f++)
    if (strcmp(f->name, "threads")) allFlags[n++] = *f;
  for (const pvhFlag *f = modelFlags; f->name; f++) allFlags[n++] = *f;
  allFlags[n].name = NULL;
  memset(&s, 0, sizeof s);
  if ((rc = pvhArgsParse(&a, argc, argv, allFlags, 0, "model"))) goto err;
  if (pvhArgHas(&a, "help")) { usage(); return PV_OK; }
  if ((rc = pvhConfigFromArgs(&c, &a))) goto err;
  if ((rc = pvhArgInt(&a, "reps", 1, 1000, &reps))) goto err;
  {
    const char *ps = pvhArg(&a, "procs") ? pvhArg(&a, "procs") : "1-36";
    if ((np = pvhParseProcs(ps, procs, MODEL_MAXP, "flag '--procs'")) < 0) { rc = PV_EUSAGE; goto err; }
    qsort(procs, (size_t)np, sizeof procs[0], cmpInt);
  }
  snprintf(dir, sizeof dir, "%s", pvhArg(&a, "out") ? pvhArg(&a, "out") : "results/model");
  {
    size_t l = strlen(dir);
    while (l > 1 && dir[l - 1] == '/') dir[--l] = 0;
  }
  {
    char g[PV_PATH_MAX];
    if ((rc = pvhGnuplotFind(g, sizeof g))) goto err; /* before the work, not after */
  }
  if ((rc = pvhSceneLoad(&s, &c))) goto err;
  loaded = 1;
  const int W = s.cam.width, H = s.cam.height;
  float *row = pvMalloc((size_t)W * 4, sizeof(float), "scanline");
  cost = pvMalloc((size_t)reps * H, sizeof(double), "scanline costs");
  med = pvMalloc((size_t)H, sizeof(double), "scanline costs");
  all = pvMalloc((size_t)reps, sizeof(double), "scanline costs");
  fin = pvMalloc(MODEL_MAXP, sizeof(double), "model");
  take = pvMalloc(MODEL_MAXP, sizeof(double), "model");
  if (!row || !cost || !med || !all || !fin || !take) { free(row); rc = PV_ERESOURCE; goto err; }

  /* per-scanline costs: one untimed pass, then reps timed ones */
  pvStats st;
  memset(&st, 0, sizeof st);
  for (int y = 0; y < H; y++) pvRenderScanline(&s.sc, y, row, &st);
  st.walls_per_ray = st.pixels_covered ? (double)st.walls / st.pixels_covered : 0;
  /* each pass in its own shuffled order, so that other work on the machine,
     which comes and goes in time, does not fall on the same lines in
     every pass */
  int *order = pvMalloc((size_t)H, sizeof(int), "scanline order");
  if (!order) { free(row); rc = PV_ERESOURCE; goto err; }
  uint64_t rng = 0x9e3779b97f4a7c15ULL;
  for (int k = 0; k < reps; k++) {
    for (int y = 0; y < H; y++) order[y] = y;
    for (int y = H - 1; y > 0; y--) {
      rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
      int z = (int)(rng % (uint64_t)(y + 1)), t = order[y];
      order[y] = order[z]; order[z] = t;
    }
    for (int q = 0; q < H; q++) {
      int y = order[q];
      pvStats dummy;
      memset(&dummy, 0, sizeof dummy);
      double t0 = pvClockWall();
      pvRenderScanline(&s.sc, y, row, &dummy);
      cost[(size_t)k * H + y] = pvClockWall() - t0;
    }
  }
  free(order);
  free(row);
  double total = 0, lmin = HUGE_VAL, lmax = 0;
  for (int y = 0; y < H; y++) {
    for (int k = 0; k < reps; k++) all[k] = cost[(size_t)k * H + y];
    qsort(all, (size_t)reps, sizeof *all, cmpD);
    med[y] = reps % 2 ? all[reps / 2] : 0.5 * (all[reps / 2 - 1] + all[reps / 2]);
    total += med[y];
    if (med[y] < lmin) lmin = med[y];
    if (med[y] > lmax) lmax = med[y];
  }
  double clk0 = pvClockWall(), clkOver;
  for (int q = 0; q < 100000; q++) (void)pvClockWall();
  clkOver = (pvClockWall() - clk0) / 100000;

  const double busy = pvhCpuBusy(0.5); /* other work, while we sleep */
  /* m_next, and the messages */
  double mnext = mnextCost();
  int cores = pvhCores();
  double mnextC = mnextContended(cores);
  m_kill_procs();
  double rtt = MODEL_ASSUMED_RTT, bw = MODEL_ASSUMED_BW;
  int measured = 0;
  char why[PV_ERR_MAX] = "";
  if (!pvhArgHas(&a, "no-mpi")) {
    double r2, b2;
    if (pvhMpiPingPong(&r2, &b2, 120) == PV_OK && r2 > 0 && b2 > 0) { rtt = r2; bw = b2; measured = 1; }
    else snprintf(why, sizeof why, "%s", pvErrMsg());
  } else snprintf(why, sizeof why, "--no-mpi");

  /* inputs and assumptions first */
  printf("model: %s, %s, %d x %d: pixels covered %ld of %ld, walls per ray %.3f\n", s.source, c.function, W, H,
         st.pixels_covered, st.pixels_total, st.walls_per_ray);
  printf("inputs (measured at p = 1 on this machine, %d core%s; other work kept its CPUs %.0f%% busy just after):\n",
         cores, cores == 1 ? "" : "s", 100 * busy);
  printf("  scanline cost: median of %d timed renders of each of the %d lines (pvRenderScanline, pvClockWall),\n"
         "    each pass in its own shuffled line order, after one untimed pass: sum %.6f s, per line min %.3g s, mean %.3g s, max %.3g s\n", reps, H, total, lmin,
         total / H, lmax);
  printf("  clock reading: %.1f ns (inside each line's time, not removed)\n", 1e9 * clkOver);
  printf("  m_next: %.2f ns per call (%ld calls, one thread)", 1e9 * mnext, MODEL_MNEXT_CALLS);
  if (isfinite(mnextC)) printf("; %.2f ns per call with %d threads calling at once (not used: lines are far apart)", 1e9 * mnextC, cores);
  printf("\n  MPI round trip: %.3f us, bandwidth %.3f GB/s: %s\n", 1e6 * rtt, 1e-9 * bw,
         measured ? "measured (mpirun -np 2 pvolvis-mpi pingpong)" : "ASSUMED");
  if (!measured) printf("    (no ping-pong: %s)\n", why);
  printf("assumptions: every thread or rank has a processor of its own; no memory-bus, cache or OS effects;\n"
         "  dynamic: a free thread takes the next line, paying one m_next; static: thread r does lines r, r+p, ...;\n"
         "  mpi: rank 0 takes lines with m_next, a worker pays one round trip per line (no overlap credited),\n"
         "  then the workers' rows (%d bytes a line) reach rank 0 one after another at the bandwidth, plus a round trip each;\n"
         "  speed-up T(1)/T(p) of the same variant, efficiency speed-up / p.\n", W * 16 + MODEL_ROW_OVERHEAD);

  /* the schedules */
  tb(&csv, "p,dynamic_s,dynamic_speedup,dynamic_efficiency,static_s,static_speedup,static_efficiency,"
           "mpi_dynamic_s,mpi_dynamic_speedup,mpi_dynamic_efficiency,mpi_static_s,mpi_static_speedup,mpi_static_efficiency\n");
  double one[4];
  for (int w = 0; w < MODEL_MAXP; w++) take[w] = mnext;
  one[0] = simDynamic(med, H, 1, take, fin);
  one[1] = simStatic(med, H, 1, fin);
  one[2] = simMpiDynamic(med, H, W, 1, mnext, rtt, bw, fin);
  one[3] = simMpiStatic(med, H, W, 1, rtt, bw, fin);
  printf("  %5s %10s %8s %8s %8s %8s\n", "p", "dynamic s", "dynamic", "static", "mpi-dyn", "mpi-st");
  printf("  %5s %10s %8s %8s %8s %8s\n", "", "", "eff", "eff", "eff", "eff");
  double effAt[MODEL_MAXP + 1][4];
  for (int q = 0; q <= MODEL_MAXP; q++) for (int v = 0; v < 4; v++) effAt[q][v] = NAN;
  for (int q = 0; q < np; q++) {
    int p = procs[q];
    double t[4];
    t[0] = simDynamic(med, H, p, take, fin);
    t[1] = simStatic(med, H, p, fin);
    t[2] = simMpiDynamic(med, H, W, p, mnext, rtt, bw, fin);
    t[3] = simMpiStatic(med, H, W, p, rtt, bw, fin);
    tb(&csv, "%d", p);
    for (int v = 0; v < 4; v++) {
      double sp = one[v] / t[v];
      effAt[p][v] = sp / p;
      tb(&csv, ",%.9f,%.6f,%.6f", t[v], sp, sp / p);
    }
    tb(&csv, "\n");
    printf("  %5d %10.6f %8.4f %8.4f %8.4f %8.4f\n", p, t[0], effAt[p][0], effAt[p][1], effAt[p][2], effAt[p][3]);
  }
  /* against the paper */
  static const struct { int table, p; } cmp[] = {{1, 8}, {3, 8}, {3, 16}, {3, 19}};
  printf("model vs the paper (efficiency):\n");
  for (size_t k = 0; k < sizeof cmp / sizeof cmp[0]; k++) {
    const pvhPaperTable *pt = pvhPaperTableGet(cmp[k].table);
    const pvhPaperRow *pr = pvhPaperRowFor(pt, cmp[k].p);
    if (!pr || cmp[k].p > MODEL_MAXP || isnan(effAt[cmp[k].p][0])) continue;
    printf("  p = %2d: paper Table %d (%s) %.3f; model dynamic %.4f, static %.4f, mpi-dyn %.4f\n", cmp[k].p, pt->table,
           pt->machine, pvhPaperEfficiency(pt, pr), effAt[cmp[k].p][0], effAt[cmp[k].p][1], effAt[cmp[k].p][2]);
  }

  /* the files */
  tb(&lines, "y,median_s,min_s,max_s\n");
  for (int y = 0; y < H; y++) {
    double lo = HUGE_VAL, hi = 0;
    for (int k = 0; k < reps; k++) {
      double v = cost[(size_t)k * H + y];
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    tb(&lines, "%d,%.9e,%.9e,%.9e\n", y, med[y], lo, hi);
  }
  tb(&paper, "# paper.dat -- the paper's Tables 1-3: p, efficiency (printed, or T1/Tp/p where it prints none);\n"
             "# one block per table\n");
  for (int t = 1; t <= 3; t++) {
    const pvhPaperTable *pt = pvhPaperTableGet(t);
    if (!pt) continue;
    tb(&paper, "# Table %d, %s, %s\n", t, pt->machine, pt->cpu);
    for (int q = 0; q < pt->nrows; q++) tb(&paper, "%d,%.4f\n", pt->rows[q].procs, pvhPaperEfficiency(pt, &pt->rows[q]));
    tb(&paper, "\n\n");
  }
  char titles[16][128];
  int nm = measuredSweeps(&meas, titles, 16, dir);
  if (!meas.s) tb(&meas, "# no results/*/sweep.csv\n");
  int maxp = 1;
  for (int q = 0; q < np; q++) if (procs[q] > maxp) maxp = procs[q];
  tb(&gp, "# efficiency.gp -- pvolvis model: the model's efficiency over the paper's Tables 1-3\n"
          "# and the measured sweeps.  Redraw here with: gnuplot efficiency.gp\n"
          "if (!exists(\"outfile\")) outfile = 'efficiency.png'\n"
          "set terminal pngcairo size 1100,600 font 'sans,10'\n"
          "set output outfile\n"
          "set datafile separator ','\n"
          "set title 'PVOLVIS efficiency: scaling model (%s, %d x %d) and the paper' noenhanced\n"
          "set xlabel 'processors'\nset ylabel 'efficiency (speed-up / p)'\n"
          "set xrange [0.5:%d.5]\nset yrange [0:1.1]\nset grid\nset key outside right top\n"
          "plot 'model.csv' using 1:4 every ::1 with lines lw 2 lc rgb '#1b9e77' title 'model, dynamic (m\\_next)', \\\n"
          "     'model.csv' using 1:7 every ::1 with lines lw 2 dt 2 lc rgb '#7570b3' title 'model, static interleave', \\\n"
          "     'model.csv' using 1:10 every ::1 with lines lw 2 dt 3 lc rgb '#e7298a' title 'model, MPI dynamic'",
     c.name, W, H, maxp);
  static const char *marks[3] = {"pt 7 ps 1.3 lc rgb '#d95f02'", "pt 5 ps 1.3 lc rgb '#66a61e'", "pt 9 ps 1.5 lc rgb '#e6ab02'"};
  for (int t = 1; t <= 3; t++) {
    const pvhPaperTable *pt = pvhPaperTableGet(t);
    if (pt)
      tb(&gp, ", \\\n     'paper.dat' index %d using 1:2 with linespoints %s title 'paper Table %d (%s)' noenhanced",
         t - 1, marks[t - 1], t, pt->machine);
  }
  for (int k = 0; k < nm; k++)
    tb(&gp, ", \\\n     'measured.dat' index %d using 1:2 with points pt %d ps 1 title '%s' noenhanced", k, 1 + k % 4, titles[k]);
  tb(&gp, "\n");
  if ((rc = pvhMakeDirs(dir))) goto err;
  if ((rc = writeFile(dir, "model.csv", csv.s)) || (rc = writeFile(dir, "lines.csv", lines.s)) ||
      (rc = writeFile(dir, "paper.dat", paper.s)) || (rc = writeFile(dir, "measured.dat", meas.s)) ||
      (rc = writeFile(dir, "efficiency.gp", gp.s)))
    goto err;
  if ((rc = pvhGnuplotRun(dir, "efficiency.gp", "efficiency.png"))) goto err;
  printf("  wrote %s/{model.csv,lines.csv,efficiency.png,efficiency.gp,paper.dat,measured.dat}\n", dir);
  free(csv.s); free(lines.s); free(paper.s); free(meas.s); free(gp.s);
  free(cost); free(med); free(all); free(fin); free(take);
  pvhSceneNix(&s);
  return PV_OK;
err:
  fprintf(stderr, "pvolvis: %s\n", pvErrMsg());
  free(csv.s); free(lines.s); free(paper.s); free(meas.s); free(gp.s);
  free(cost); free(med); free(all); free(fin); free(take);
  if (loaded) pvhSceneNix(&s);
  return rc;
}
