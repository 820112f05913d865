/*
** harness.h -- the experiment harness behind build/pvolvis's subcommands:
** configs, flags, scene set-up, and one entry point per subcommand.
** Prototypes are grouped by the file that defines them.
*/
#ifndef HARNESS_H
#define HARNESS_H

#include "pvolvis.h"

/* ---------------------------------------------------------------- config.c */

/* Everything a config file (INI) can say; flags override it. */
typedef struct {
  char path[PV_PATH_MAX];  /* the config file ("" for none) */
  char name[128];          /* its base name without .ini ("default") */
  /* [grid] */
  char xyz[PV_PATH_MAX], q[PV_PATH_MAX]; /* resolved paths ("" = synthetic) */
  char file[PV_PATH_MAX];  /* one file with geometry and solution (CGNS,
                              .vts, .vtm; format from its content), or "" */
  char blocks[256];        /* "all" or a list like 0,2,4-6 ("" = block) */
  char array[PV_NAME_MAX]; /* a stored point scalar by name ("" = function) */
  char function[32];       /* derived field name */
  double gamma;
  int block;               /* 0-based block of a multi-grid file */
  int fallback;            /* 1: missing files fall back to the synthetic grid */
  int model;               /* the synthetic grid: 0 blunt fin, 1 twisted duct */
  int dims[3];             /* synthetic grid dimensions */
  /* [view] */
  int hasEye;              /* eye, center, up given (else framed) */
  pvView view;
  /* [transfer] */
  char colour[4096], opacity[4096];
  /* [render] */
  int weighting;           /* pvWeighting */
  double unit;             /* opacity unit length; <= 0: default */
  int threads;             /* 0: the machine's cores */
  int intersect, sampling, rays; /* accuracy modes (pvIntersect, pvSampling, rays per pixel; 0: 1) */
  double step;             /* trilinear sample step; <= 0: default */
  /* [sweep] */
  char procs[256];         /* processor-count list, like 1-8 or 1,2,4 */
  int reps;
  char backend[16];        /* threads | mpi */
  char distribution[16];   /* dynamic | static (mpi) */
  int table;               /* the paper's table to compare with (0: none) */
  /* [validate] */
  int diagonal;            /* Embree triangulation: 0 a-c, 1 b-d */
} pvhConfig;

void pvhConfigDefaults(pvhConfig *c);
/* Read an INI file over the defaults.  Unknown sections or keys, values of
   the wrong type or out of range are errors (PV_ECONFIG) naming the file,
   line, section and key. */
int pvhConfigLoad(pvhConfig *c, const char *path);
/* Set n keys, each "section.key" (names[q]) to values[q], over c, every
   value checked as a config file's line is (the same messages, with `what`
   where a file gives FILE:LINE), then the whole config as pvhConfigLoad
   checks it (eye and center may come one at a time over a config that has
   both).  allowPaths = 0 refuses the data-file keys ([grid] xyz, q). */
int pvhConfigApply(pvhConfig *c, int n, const char *const *names, const char *const *values, const char *what,
                   int allowPaths);
/* Write c as an INI file that pvhConfigLoad reads back to the same
   settings (numbers to 17 digits; unset keys left out). */
int pvhConfigWrite(const pvhConfig *c, FILE *fp);
/* Parse a processor list like "1-8", "1,2,4" or "1-4,8,16" into out (at
   most max values, increasing or not); returns the count or -1. */
int pvhParseProcs(const char *s, int *out, int max, const char *what);

/* The blocks a [grid] blocks value selects of nb ("all", or indices and
   ranges like 0,2,4-6, each once): their count into out (at most max),
   or -1 with a PV_ECONFIG message naming what. */
int pvhParseBlocks(const char *s, int nb, int *out, int max, const char *what);

/* Parse "NIxNJxNK" with each in [lo, hi]; 0 or -1. */
int pvhParseDims(const char *v, int lo, int hi, int out[3]);

/* ---------------------------------------------------------------- args.c */

/* A command line: flags of the form --name value or --name. */
typedef struct {
  const char *name;   /* without the dashes */
  int hasValue;
  const char *help;
} pvhFlag;

#define PVH_MAXARGS 64
typedef struct {
  int n;
  const char *name[PVH_MAXARGS];
  const char *value[PVH_MAXARGS];
  int npos;
  const char *pos[PVH_MAXARGS];
} pvhArgs;

/* Parse argv (after the subcommand) against the allowed flags; unknown
   flags, missing values and stray arguments (beyond maxPos positional) are
   PV_EUSAGE errors naming the flag. */
int pvhArgsParse(pvhArgs *a, int argc, char **argv, const pvhFlag *allowed, int maxPos,
                 const char *cmd);
/* Print a flag list for --help: one line each, names padded to width. */
void pvhFlagsPrint(const pvhFlag *flags, int width);
/* The value of flag `name` or NULL. */
const char *pvhArg(const pvhArgs *a, const char *name);
int pvhArgHas(const pvhArgs *a, const char *name);
int pvhArgInt(const pvhArgs *a, const char *name, int lo, int hi, int *out);
int pvhArgDouble(const pvhArgs *a, const char *name, double lo, double hi, double *out);
/* The flags every rendering command shares (config, data, view, shading). */
extern const pvhFlag pvhSceneFlags[];
/* Load --config (if any) and apply the shared flags over it. */
int pvhConfigFromArgs(pvhConfig *c, const pvhArgs *a);
/* The machine's online processors. */
int pvhCores(void);
/* This process's peak resident set (VmHWM, which exec resets, unlike
   getrusage's ru_maxrss), KiB; -1 if unknown. */
long pvhPeakRSSKiB(void);

/* ---------------------------------------------------------------- setup.c */

/* A loaded scene: data, field, face planes, and a view with its item
   buffer. */
typedef struct {
  pvGrid *grid;
  pvSolution *sol;
  pvField *field;
  pvFacePlanes *planes;
  uint8_t *blank;
  pvItemBuffer *ib;
  pvView view;
  pvCamera cam;
  pvTransfer tf;
  pvScene sc;
  int synthetic;         /* 1: the synthetic blunt-fin grid */
  char source[2 * PV_PATH_MAX + 64];
  double setup_s, itembuf_s;
  /* set-up's phases, seconds (setup.c): the data read, the field derived,
     the face planes and blanking built, the mode's own data (modes.c) */
  double read_s, field_s, planes_s, modes_s;
  struct pvhModes *modes; /* the accuracy modes' extra state (modes.c) */
} pvhScene;

/* Load the data and field named by the config (or the synthetic grid),
   the face planes, the transfer functions, the view and its item buffer. */
int pvhSceneLoad(pvhScene *s, const pvhConfig *c);
/* Read a grid and solution pair (xyz may be NULL), refusing non-finite
   values and dimensions that disagree. */
int pvhReadPlot3d(const char *xyz, const char *q, int block, pvGrid **g, pvSolution **s);
/* Point the scene's pvScene at its grid, field, face planes, transfer
   functions and IBLANK flags, every other setting at its default. */
void pvhSceneWire(pvhScene *s);
/* Bring scene s, loaded from config `from`, to config `to`, rebuilding
   only what changed (the whole scene when a [grid] key did); the image is
   then the one pvhSceneLoad(to) would give.  On failure s is unloaded
   (*loaded = 0) and the caller loads it again. */
int pvhSceneUpdate(pvhScene *s, const pvhConfig *from, const pvhConfig *to, int *loaded);
/* 1 if a and b give the same grid and field ([grid] keys alike). */
int pvhConfigSameGrid(const pvhConfig *a, const pvhConfig *b);
/* Replace the view (and item buffer) of a loaded scene. */
int pvhSceneSetView(pvhScene *s, const pvView *v);
void pvhSceneNix(pvhScene *s);

/* ----------------------------------------------------------------- modes.c */

/* Set the scene's accuracy modes (intersect, sampling, step, rays:
   pvScene's meaning) and build what they need: double face planes, an
   item buffer per stratum for the current view, the Embree path source.
   Called by pvhSceneLoad with the config's; again to change them. */
int pvhSceneModes(pvhScene *s, int intersect, int sampling, double step, int rays);
/* Rebuild the strata's item buffers after a view change (setup.c). */
int pvhSceneModesView(pvhScene *s);
/* (Re)build the scene's item buffer for its camera, with the face model
   of its intersection mode (the watertight walk's) or the paper's rule. */
int pvhSceneItemBuffer(pvhScene *s);
void pvhSceneModesNix(pvhScene *s);
/* -------------------------------------------------------------- hardcase.c */

/* A hard case of the traversal and its expected outcome: at most maxLost
   lost, maxStuck stuck, maxDisagree rays whose crossings differ from
   Embree's (other than by an edge tie) and maxColour rays whose colour
   differs from the case's analytic truth if it has one, else from
   Embree's (-1: any number), at least minCovered rays covered, a finite
   image. */
typedef struct {
  const char *name, *what, *expect;
  long maxLost, maxStuck, maxDisagree, maxColour, minCovered;
  long maxLostPatch;  /* lost allowed to the patch walk (-2: maxLost) */
  /* the watertight walk (the default mode): rays disagreeing with Embree
     allowed, as a fraction of the covered rays (-1: reported only, where
     Embree is not the reference); it may lose none, except where maxLost
     is -1 (bad coordinates) */
  double wtDisagree;
} pvhHardCase;

typedef struct {
  const char *name;
  long rays, covered, lost, stuck, ties, disagree, colourMismatch;
  double maxColourDiff;
  int hasTruth;                /* the case has an analytic truth ... */
  long truthMismatch;          /* ... rays whose colour differs from it */
  double maxTruthDiff;
  int imageFinite, pass;
  int firstX, firstY;          /* the first disagreeing ray */
  long maxLost, maxDisagree;   /* the bounds judged by (-1: any) */
  const char *firstClass;
} pvhHardResult;

int pvhHardCaseCount(void);
const pvhHardCase *pvhHardCaseGet(int q);
/* The case's grid, field and view (free with pvGridNix, pvFieldNix). */
int pvhHardCaseBuild(int q, pvGrid **g, pvField **f, pvView *v);
/* Walk every ray of case q with face intersection `intersect` (face
   sampling, one ray per pixel), trace it with Embree, judge. */
int pvhHardCaseRun(int q, int intersect, pvhHardResult *r);

/* -------------------------------------------------------------- fuzzcase.c */

/* A traversal case made from bytes (the walk's fuzz target and seeded
   driver): a mode, a perturbed box grid, its field and a view, wired into
   s as pvhSceneLoad wires a scene. */
typedef struct {
  pvhScene s;
  int intersect, sampling, rays, weighting; /* pvScene's meanings */
  int threads;       /* the second render's thread count (2 or 3) */
  int nanPoints;     /* 1: some coordinate is not finite (or beyond
                        PVR_MAX_COORD, Embree's range) */
  int nanData;       /* 1: some data value is not finite */
  long inverted;     /* inverted or folded cells (-1: not counted) */
  int blanked;       /* 1: some points are IBLANK = 0 */
  int sound;         /* finite points, no inverted or folded cell */
  char what[256];    /* how it was made: perturbations, view */
} pvhFuzzCase;

/* What the renders of a case showed. */
typedef struct {
  long rays, covered, lost, stuck; /* the 1-thread render's counts */
  long badPixels;    /* channels not finite or outside [0, 1] */
  long threadsDiffer; /* pixels not bitwise the same with fc->threads */
  long lostRef;      /* centre rays lost where Embree keeps them inside
                        the grid (-1: not compared), of the rays whose
                        reference path is consistent (pvrPath) */
  long refInconsistent; /* rays whose reference path is not */
  long stuckRef;     /* centre rays at the step bound, of those whose
                        reference path is consistent (-1: not compared) */
  long firstBad, firstLost, firstStuck; /* first pixels (y*W + x), or -1 */
} pvhFuzzResult;

/* The intersect and sampling modes the build names (pvIntersectName,
   pvSamplingName up to the first "?"). */
int pvhFuzzIntersectCount(void);
int pvhFuzzSamplingCount(void);
/* Build the case of bytes d[0..n) (intersect, sampling >= 0 override the
   bytes' mode).  Free with pvhFuzzCaseNix (not after a failure). */
int pvhFuzzCaseBuild(const uint8_t *d, size_t n, int intersect, int sampling, pvhFuzzCase *fc);
void pvhFuzzCaseNix(pvhFuzzCase *fc);
/* Render the case with 1 and fc->threads threads and, if againstReference
   and the grid is sound, compare every centre ray with Embree's path. */
int pvhFuzzCaseCheck(pvhFuzzCase *fc, int againstReference, pvhFuzzResult *r);
/* The first property the result breaks, or NULL: a pixel not finite or
   outside [0, 1], images differing between thread counts, and with exits
   set the two properties of the walk's exits: no walk at the step bound on
   a sound grid (of the centre rays whose reference path is consistent,
   when compared), no ray lost against the reference. */
const char *pvhFuzzCaseViolation(const pvhFuzzCase *fc, const pvhFuzzResult *r, int exits);

/* -------------------------------------------------------------- accuracy.c */

/* A mode measured by `pvolvis accuracy`. */
typedef struct {
  const char *label, *file;
  int intersect, sampling;  /* pvIntersect, pvSampling */
  double stepFrac;          /* trilinear step / opacity unit (0: face) */
  int rays, weighting;      /* rays per pixel, pvWeighting */
  int paper;                /* 1: the paper's (the faithful default) */
} pvhAccMode;

typedef struct {
  double time_s, ns_per_ray;  /* the fastest of the repetitions */
  long rays, walls, lost, stuck; /* rays: covered pixels x rays per pixel */
} pvhAccTiming;

typedef struct {
  double rmse_rgb, max_rgb, rmse_alpha, max_alpha, psnr_db;
} pvhImgErr;

int pvhAccModeCount(void);
const pvhAccMode *pvhAccModeGet(int q);
/* Render scene s under mode m (reps times, the fastest kept) into im. */
int pvhAccRender(pvhScene *s, const pvhAccMode *m, int threads, int reps, pvImage *im, pvhAccTiming *tm);
/* Errors of image a against ref (colour over the 3 channels, PSNR of the
   colour RMSE with peak 1). */
void pvhImageError(const pvImage *a, const pvImage *ref, pvhImgErr *e);
/* front[q] = 1 if no other point is at least as fast and as accurate and
   better in one. */
void pvhPareto(const double *time, const double *err, int n, int *front);
/* |a - ref| per colour channel times scale, clamped, as an 8-bit PNG. */
int pvhDiffPNG(const pvImage *a, const pvImage *ref, double scale, const char *path);

/* The Embree reference as a path source (embreepath.c). */
int pvhPathSourceNew(const pvGrid *g, int diagonal, pvPathSource **out);
void pvhPathSourceNix(pvPathSource *ps);

/* ---------------------------------------------------------------- rounds.c */

/* The benchmarks' interleaved rounds: a seeded shuffle, the host's load
   around each run, and the spread of repeated measurements. */
#define PVH_QUIET_WINDOW_S 1.0  /* pvhQuietWait's sampling window */

/* splitmix64: the next number of the sequence started at *state. */
unsigned long long pvhRandNext(unsigned long long *state);
/* Fisher-Yates shuffle of v[0..n-1] drawn from *state. */
void pvhShuffle(int *v, int n, unsigned long long *state);
/* The machine's CPU jiffies (/proc/stat) and this process's and its waited
   children's cpu seconds at one instant. */
typedef struct {
  unsigned long long busy, steal, total;
  double own_s;
  int ok;
} pvhLoadMarks;
void pvhLoadMark(pvhLoadMarks *m);
/* Between two marks: other work (busy CPU time that was not ours, steal
   included) and steal time, as fractions of all CPUs' time; -1 unknown. */
typedef struct {
  double other, steal;
  double span_s;             /* all CPUs' seconds between the marks */
} pvhLoad;
pvhLoad pvhLoadSince(const pvhLoadMarks *a, const pvhLoadMarks *b);
/* Sleeps in windows of PVH_QUIET_WINDOW_S until the machine's busy fraction
   is at most maxLoad or budget_s is spent; returns the last busy fraction
   and the seconds waited. */
double pvhQuietWait(double maxLoad, double budget_s, double *waited_s);
/* Timed work at PV_BENCH_NICE: this thread (and the threads and processes
   it starts later) and, on Linux with autogroups, this session's group, so
   that other work on the machine takes its share from elsewhere.  Returns
   1 if the thread's nice value was set (root, or CAP_SYS_NICE);
   pvhPriorityRestore puts back what was changed. */
typedef struct {
  int nice, autogroup;       /* before */
  int gotNice, gotAutogroup; /* what was changed */
} pvhPriority;
int pvhPriorityRaise(pvhPriority *pr);
void pvhPriorityRestore(const pvhPriority *pr);
/* Hold `cpus` CPUs with spinning threads (a pause loop, no memory
   traffic) until pvhReserveStop: a run of fewer threads than cores then
   has the machine to itself, as a run of all the cores has at
   PV_BENCH_NICE.  Returns the threads started. */
int pvhReserveStart(int cpus);
void pvhReserveStop(void);
/* A timed run of at most as many threads as cores under SCHED_FIFO
   (PV_BENCH_REALTIME): this thread, and the threads it starts until
   pvhRealtimeLeave, which puts it back under SCHED_OTHER and rests
   PV_BENCH_RT_REST_S so that the kernel's real-time budget (95% of each
   second) is never spent inside a timing.  Returns 1 if granted. */
int pvhRealtimeEnter(void);
void pvhRealtimeLeave(void);
/* min, median, max and spread = max / min of v[0..n-1] (v is not changed). */
typedef struct {
  double min, median, max, spread;
} pvhSpread;
pvhSpread pvhSpreadOf(const double *v, int n);

/* ------------------------------------------------------------- mpisweep.c */

/* One run of build/pvolvis-mpi render under mpirun (--oversubscribe
   --bind-to none, --allow-run-as-root as root). */
typedef struct {
  int ranks;                /* mpirun -np */
  int threads;              /* threads per rank (0: 1) */
  const char *distribution; /* "dynamic" | "static" (NULL: the config's) */
  int chunk;                /* scanlines per request, dynamic (0: 1) */
  const char *config;       /* --config FILE (NULL: none, or in scene) */
  const pvhArgs *scene;     /* scene flags to pass on (NULL: none; --threads is never passed) */
  const char *png;          /* keep the PNG here (NULL: not kept) */
  int wantImage;            /* 1: the float image comes back in image */
  double limit_s;           /* wall bound on the whole mpirun (0: 600 s) */
  double timeout_s;         /* pvolvis-mpi --timeout (0: its 120 s) */
} pvhMpiJob;

typedef struct {
  pvStats st;               /* pvolvis render's: elapsed_s (image + gather, measured inside), cpu_s, counts */
  int ranks, threads;       /* threads per rank */
  long messages, bytes;     /* moved for the image (heartbeats included) */
  long heartbeats, setup_messages, setup_bytes, lines_served;
  double render_s_max;      /* the slowest rank's rendering */
  double wall_s;            /* mpirun from start to exit, seen from here */
  pvImage *image;           /* if wantImage: free with pvImageNix */
} pvhMpiResult;

/* Run one image; PV_EMPI (with mpirun's words) if a rank dies, a host
   cannot start or the bound passes; the program's own failures keep their
   status. */
int pvhMpiRender(const pvhMpiJob *job, pvhMpiResult *res);
/* Round trip of a 4-byte message and bandwidth of a large one, ranks 0-1. */
int pvhMpiPingPong(double *rtt_s, double *bw_Bps, double limit_s);
/* mpirun (PVOLVIS_MPIRUN or PATH) and pvolvis-mpi (PVOLVIS_MPI or beside
   the running program). */
int pvhMpirunFind(char *buf, size_t n);
int pvhMpiExe(char *buf, size_t n);

/* ---------------------------------------------------------------- stage.c */

/* An output reserved before the work and renamed with the others at the
   end: all of a command's outputs appear, or none. */
typedef struct {
  pvOut o;
  int open;   /* reserved, not yet committed or aborted */
  int direct; /* a device: written in place at commit time */
} pvhStaged;

/* Reserve path (its temporary is made now). */
int pvhStageOpen(pvhStaged *st, const char *path);
/* Where a writer writes: the temporary (or the device itself). */
const char *pvhStageTarget(const pvhStaged *st);
/* Rename the written temporary to its final name. */
int pvhStageCommit(pvhStaged *st);
/* A writer failed on the temporary: restate its message with the final
   name (and errno e's reason for libpng's "Write Error"); returns rc. */
int pvhStageFail(const pvhStaged *st, int rc, int e);
/* Drop a reservation (removes the temporary). */
void pvhStageAbort(pvhStaged *st);

/* ------------------------------------------------- cmd_sweep.c, plot.c */

/* mkdir -p: every folder of dir, PV_EOUTPUT naming the one that failed. */
int pvhMakeDirs(const char *dir);
/* Run gnuplot on script gp in folder dir, its output named by the variable
   outfile (a temporary), renamed to png when gnuplot succeeded; names are
   relative to dir.  PV_EOUTPUT with gnuplot's status otherwise. */
int pvhGnuplotRun(const char *dir, const char *gp, const char *png);

/* ------------------------------------------------------ subcommands */

/* Each takes argc/argv after the subcommand name and returns an exit
   status (pvStatus), having printed the error message if any. */
int pvhCmdRender(int argc, char **argv);   /* cmd_render.c */
int pvhCmdField(int argc, char **argv);    /* cmd_field.c */
int pvhCmdGen(int argc, char **argv);      /* cmd_gen.c */
int pvhCmdSweep(int argc, char **argv);    /* cmd_sweep.c */
int pvhCmdCalibrate(int argc, char **argv); /* cmd_calibrate.c */
int pvhCmdModel(int argc, char **argv);    /* cmd_model.c */
int pvhCmdBench(int argc, char **argv);     /* cmd_bench.c */
int pvhCmdValidate(int argc, char **argv);  /* cmd_validate.c */
int pvhCmdHardcases(int argc, char **argv); /* cmd_hardcases.c */
int pvhCmdAccuracy(int argc, char **argv);  /* cmd_accuracy.c */
int pvhCmdConvert(int argc, char **argv);   /* cmd_convert.c */
/* The format an output file name asks for (.cgns, .vts, .vtm). */
int pvhFormatFromName(const char *path, pvFormat *f); /* cmd_convert.c */
int pvhCmdServe(int argc, char **argv);     /* cmd_serve.c */

#endif
