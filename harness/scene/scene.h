/*
** scene.h -- the scene library (harness/scene/): a config read and checked, the
** command-line flags every command shares, and a loaded scene (data, field,
** face planes, modes, view and item buffer) ready for pvRender; staged
** outputs.  Linked by build/pvolvis and build/pvolvis-mpi.  Prototypes are
** grouped by the file that defines them.
*/
#ifndef SCENE_H
#define SCENE_H

#include "pvolvis.h"

/* ---------------------------------------------------------------- status.c */

/* The programs' statuses: the library's (pvStatus) and the harness's own. */
enum {
  PV_EUSAGE = PV_EARG,          /* a flag or command unknown, missing or malformed */
  PV_EVALIDATE = PV_STATUS_END, /* a validation, identity check or hard case did not pass */
  PV_EMPI                       /* a distributed run failed (a rank died or did not start) */
};
/* The exit status of pvolvis and pvolvis-mpi for a status (README, "Exit
   statuses": 0 success, 2 usage, 3 file, 4 format, 5 config, 6 output, 7
   resource, 8 validation, 9 MPI, 10 internal and any unknown code). */
int pvhExitStatus(int status);
/* The status an exit status stands for (-1: none of them), for a program
   that ran another (an MPI sweep). */
int pvhStatusOfExit(int code);

/* ---------------------------------------------------------------- config.c */

/* Everything a config file (INI) can say; flags override it. */
typedef struct {
  char path[PV_PATH_MAX]; /* the config file ("" for none) */
  char name[128];         /* its base name without .ini ("default") */
  /* [grid] */
  char xyz[PV_PATH_MAX], q[PV_PATH_MAX]; /* resolved paths ("" = synthetic) */
  char file[PV_PATH_MAX];                /* one file with geometry and solution (CGNS,
                              .vts, .vtm; format from its content), or "" */
  char files[4 * PV_PATH_MAX];           /* several files as one multi-block data set:
                              resolved paths separated by commas, a PLOT3D pair
                              as GRID + SOLUTION (pvDatasetReadList), or "" */
  int timestep;                          /* time step of a .p3d meta file (0: the earliest) */
  char blocks[256];                      /* "all" or a list like 0,2,4-6 ("" = block) */
  char array[PV_NAME_MAX];               /* a stored point scalar by name ("" = function) */
  char function[32];                     /* derived field name */
  double gamma;
  int block;    /* 0-based block of a multi-grid file */
  int fallback; /* 1: missing files fall back to the synthetic grid */
  int model;    /* the synthetic grid: 0 blunt fin, 1 twisted duct */
  int dims[3];  /* synthetic grid dimensions */
  int planes;   /* the face planes' store (pvPlaneStore: auto, stored, computed) */
  /* [view] */
  int hasEye; /* eye, center, up given (else framed) */
  pvView view;
  /* [transfer] */
  char colour[4096], opacity[4096];
  /* [render] */
  int weighting;                 /* pvWeighting */
  double unit;                   /* opacity unit length; <= 0: default */
  int threads;                   /* 0: the machine's cores */
  int intersect, sampling, rays; /* accuracy modes (pvIntersect, pvSampling, rays per pixel; 0: 1) */
  double step;                   /* trilinear sample step; <= 0: default */
  int engine, simdPath;          /* the paper's walk's engine and SIMD path (pvEngine, pvSimdPath) */
  /* [sweep] */
  char procs[256]; /* processor-count list, like 1-8 or 1,2,4 */
  int reps;
  char backend[16];      /* threads | mpi */
  char distribution[16]; /* dynamic | static (mpi) */
  char distribute[16];   /* image | data (mpi): scanlines to ranks, or a slab of the grid to each */
  int table;             /* the paper's table to compare with (0: none) */
  /* [validate] */
  int diagonal; /* Embree triangulation: 0 a-c, 1 b-d */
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
/* NULL where c's data is one block of a PLOT3D pair ([grid] xyz and q),
   else what it is instead ("[grid] file", "[grid] files", "[grid] array",
   "[grid] blocks" or "no xyz (the synthetic grid)"), for a message. */
const char *pvhConfigNotOnePair(const pvhConfig *c);
/* Parse a processor list like "1-8", "1,2,4" or "1-4,8,16" into out (at
   most max values, increasing or not); returns the count or -1. */
int pvhParseProcs(const char *s, int *out, int max, const char *what);

/* Parse "NIxNJxNK" with each in [lo, hi]; 0 or -1. */
int pvhParseDims(const char *v, int lo, int hi, int out[3]);

/* ---------------------------------------------------------------- args.c */

/* A command line: flags of the form --name value or --name. */
typedef struct {
  const char *name; /* without the dashes */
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
int pvhArgsParse(pvhArgs *a, int argc, char **argv, const pvhFlag *allowed, int maxPos, const char *cmd);
/* Print a flag list for --help: one line each, names padded to width. */
void pvhFlagsPrint(const pvhFlag *flags, int width);
/* A command's flag list into out (room for max, the last a NULL name): the
   flags of a then of b, less those named in `except` (a space-separated
   list, or NULL). */
void pvhFlagsJoin(pvhFlag *out, int max, const pvhFlag *a, const pvhFlag *b, const char *except);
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

/* A loaded scene: the library's scene, and a view with its item buffer,
   the modes and what the harness times.  grid, field, planes and blank
   are the library scene's block 0's, borrowed from `scene` (a scene built
   by hand sets grid and field, then pvhSceneAdopt gives them to one). */
typedef struct {
  pvScene *scene;
  pvGrid *grid;
  pvSolution *sol;
  pvField *field;
  pvFacePlanes *planes;
  uint8_t *blank;
  pvItemBuffer *ib;
  pvView view;
  pvCamera cam;
  pvTransfer tf;
  pvContext sc;
  int synthetic; /* 1: the synthetic blunt-fin grid */
  char source[2 * PV_PATH_MAX + 64];
  double load_s;    /* reading the data */
  double setup_s;   /* field, face planes, transfer functions, modes */
  double itembuf_s; /* the last view's item buffers */
  /* the process CPU (every thread's) of the same three: the load (up to
     the grid check), the set-up after it (the check, the modes) and the
     last view's item buffers */
  double load_cpu_s, setup_cpu_s, itembuf_cpu_s;
  int threads;            /* the item buffers are drawn with (>= 1) */
  pvItemCache ibc;        /* the item buffers (s->ib, sc.ibs point here) */
  pvItemBuffer *ibBlocks; /* a multi-block scene's item buffer (s->ib then), its own */
  /* set-up's phases, seconds (setup.c): the data read, the field derived,
     the face planes and blanking built, the mode's own data (modes.c) */
  double read_s, field_s, planes_s, modes_s;
  int fieldAsRead;        /* 1: the field was derived as the solution was read (in read_s, the load) */
  struct pvhModes *modes; /* the accuracy modes' extra state (modes.c) */
  /* the grid check's counts (the library scene's, gridcheck.c) and what
     it took (part of setup_s) */
  pvCellQuality cq;
  double check_s;
} pvhScene;

/* --------------------------------------------------------------- dpcut.c */

/* The data-parallel walk's slabs: its pre-pass walks one pixel in
   PVH_DP_CUT_STRIDE along x and along y; no slab has more than
   PVH_DP_CUT_LAYERS_MAX times the equal share of layers (its memory). */
#define PVH_DP_CUT_STRIDE     4
#define PVH_DP_CUT_LAYERS_MAX 1.10
/* A rank takes up at most this many new rays a round per thread (its ray
   states in memory stay bounded; the model's rounds do the same). */
#define PVH_DP_START_PER_THREAD 2048
/* The cut of ck layers of cells into `ranks` slabs: slab r holds layers
   cut[r] .. cut[r+1]-1 (cut[0] = 0, cut[ranks] = ck).  By equal k; or by
   walls[k], the walls walked in layer k: slab r ends where the walls so
   far first pass (r+1)/ranks of all, each slab one layer at least and
   PVH_DP_CUT_LAYERS_MAX times the equal share at most (equal k when no
   layer has a wall). */
void pvhDpCutEqual(int ck, int ranks, int *cut);
void pvhDpCutWalls(const long *walls, int ck, int ranks, int *cut);

/* ---------------------------------------------------------------- setup.c */

/* The transfer functions, weighting and opacity unit of config c over
   s->field's range and s->grid's bounds. */
int pvhSceneShading(pvhScene *s, const pvhConfig *c);

/* Load the data and field named by the config (or the synthetic grid),
   the face planes, the transfer functions, the view and its item buffer. */
int pvhSceneLoad(pvhScene *s, const pvhConfig *c);
/* Give the grid and field set in s (built by hand: a data-parallel slab,
   an MPI rank's copy of rank 0's, a generated case) to a library scene
   (pvSceneAdopt: face planes in store `planes`, IBLANK cells, the grid
   check when `check`); on failure they are freed. */
int pvhSceneAdopt(pvhScene *s, int planes, int check);
/* Point the scene's pvContext at its grid, field, face planes, transfer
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

/* --------------------------------------------------------------- blocks.c */

/* 1 if s is a multi-block scene (its library scene has several blocks). */
int pvhSceneMulti(const pvhScene *s);
/* The item buffer of every block (stratum q of n x n). */
int pvhBlocksItemBuffer(const pvhScene *s, int watertight, int n, int q, pvItemBuffer **ib);
/* The grid whose box and origin frame the view (every block's box), the
   field range over every block, and the cells of every block. */
const pvGrid *pvhSceneFrameGrid(const pvhScene *s);
void pvhSceneRange(const pvhScene *s, double *lo, double *hi);
long pvhSceneCells(const pvhScene *s);
/* The scene's blocks (1 for one grid) and block b's field (block 0's is
   s->field), and its grid and IBLANK cells. */
int pvhSceneBlockCount(const pvhScene *s);
const pvField *pvhSceneBlockField(const pvhScene *s, int b);
void pvhSceneBlock(const pvhScene *s, int b, const pvGrid **g, const uint8_t **blank);
/* PV_OK for a one-block scene, else PV_ECONFIG naming what cannot take
   several blocks. */
int pvhSceneOneBlock(const pvhScene *s, const char *what);
/* The Embree reference of the scene (harness/reference/): its grid's
   faces, or in a multi-block scene every block's (pvrFaceBVHNewBlocks);
   diagonal 0: a-c, 1: b-d (embreepath.c). */
struct pvrFaceBVH;
int pvhSceneReference(const pvhScene *s, int diagonal, struct pvrFaceBVH **out);

/* ------------------------------------------------------------- gridcheck.c */

/* The library scene's grid check (run by pvSceneNew, pvSceneAdopt): its
   counts into s->cq, its bad cells for the walk's stats (s->sc.data->bad). */
int pvhSceneCheck(pvhScene *s);
/* The check's summary line of the printed render summary ("  grid check:
   ...\n") into buf of n bytes. */
const char *pvhSceneCheckLine(const pvhScene *s, const pvStats *st, char *buf, size_t n);

/* ------------------------------------------------------------ sceneframe.c */

/* One frame of the loaded scene (pvRenderFrame with the scene's item
   buffer cache), its stats with the scene's load_s and setup_s; s->ib
   follows the frame's item buffer. */
int pvhSceneFrame(pvhScene *s, int threads, pvImage *im, pvStats *st);
/* Forget the scene's item buffers, so the next frame draws them. */
void pvhSceneFlushItemBuffers(pvhScene *s);

/* ----------------------------------------------------------------- modes.c */

/* Set the scene's accuracy modes (intersect, sampling, step, rays:
   pvContext's meaning) and build what they need: double face planes, an
   item buffer per stratum for the current view, the Embree path source.
   Called by pvhSceneLoad with the config's; again to change them. */
int pvhSceneModes(pvhScene *s, int intersect, int sampling, double step, int rays);
/* The modes' tables of the scene's transfer function (the pre-integration
   table) rebuilt: after every change of s->tf (pvhSceneShading calls it). */
void pvhSceneModesTransfer(pvhScene *s);
/* Rebuild the strata's item buffers after a view change (setup.c). */
int pvhSceneModesView(pvhScene *s);
/* (Re)build the scene's item buffer for its camera, with the face model
   of its intersection mode (the watertight walk's) or the paper's rule. */
int pvhSceneItemBuffer(pvhScene *s);
void pvhSceneModesNix(pvhScene *s);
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

/* ----------------------------------------------------------- embreepath.c */

/* The Embree reference as a path source (embreepath.c). */
int pvhPathSourceNew(const pvGrid *g, int diagonal, pvPathSource **out);
void pvhPathSourceNix(pvPathSource *ps);

#endif
