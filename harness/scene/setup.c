/*
** setup.c -- from a config to a scene ready to render: the library's
** scene (pvSceneNew: the data, its field, face planes, IBLANK cells and
** grid check, one block or several joined), then the transfer functions,
** the modes, the view and its item buffer.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "mproc.h"
#include "scene.h"

/* 1 if the opacity is zero over the whole field range (sigma is piecewise
   linear: zero at both ends and at every point inside means zero). */
static int opacityZeroOver(const pvTransfer *tf, double lo, double hi) {
  double rgb[3], sig;
  pvTransferEval(tf, lo, rgb, &sig);
  if (sig > 0) return 0;
  pvTransferEval(tf, hi, rgb, &sig);
  if (sig > 0) return 0;
  for (int q = 0; q < tf->na; q++)
    if (tf->av[q] > lo && tf->av[q] < hi && tf->aa[q] > 0) return 0;
  return 1;
}

static int setView(pvhScene *s, const pvView *v, int warn);

/* The transfer functions, weighting and opacity unit of config c. */
int pvhSceneShading(pvhScene *s, const pvhConfig *c) {
  int rc;
  memset(&s->tf, 0, sizeof s->tf);
  if ((rc = pvTransferParse(&s->tf, c->colour, c->opacity, c->path[0] ? c->path : "config"))) return rc;
  double vlo, vhi;
  pvhSceneRange(s, &vlo, &vhi);
  pvTransferDefault(&s->tf, vlo, vhi);
  if (opacityZeroOver(&s->tf, vlo, vhi))
    return pvErrSet(PV_ECONFIG,
                    "%s: [transfer] opacity is zero over the whole range of the %s field, [%g, %g]: the "
                    "image would be black: "
                    "expected an opacity above 0 somewhere in that range",
                    c->path[0] ? c->path : "config", c->array[0] ? c->array : c->function, vlo, vhi);
  s->sc.mode.weighting = (pvWeighting)c->weighting;
  pvhSceneModesTransfer(s); /* what the modes derive from the transfer function */
  {
    double diag = 0;
    const pvGrid *bx = pvhSceneFrameGrid(s);
    for (int a = 0; a < 3; a++) diag += (bx->bmax[a] - bx->bmin[a]) * (bx->bmax[a] - bx->bmin[a]);
    diag = sqrt(diag);
    s->sc.mode.unit = c->unit > 0 ? c->unit : (diag > 0 ? PV_UNIT_FRACTION * diag : 1);
  }
  return PV_OK;
}

/* A view the grid is seen in (the item buffer has a fragment). */
static int viewSees(const pvhScene *s, const pvhConfig *c) {
  if (s->ib->nfrag > 0) return PV_OK;
  /* a render would silently write a black image */
  return pvErrSet(PV_ECONFIG,
                  "%s: view sees no part of the grid: no ray of the %d x %d image enters it (eye %g %g %g, "
                  "center %g %g %g, "
                  "fov %g): expected [view] eye and center that look at the grid (or neither, to frame it)",
                  c->path[0] ? c->path : "default view", s->view.width, s->view.height, s->view.eye[0],
                  s->view.eye[1], s->view.eye[2], s->view.center[0], s->view.center[1], s->view.center[2],
                  s->view.fov);
}

/* The library scene's block 0 as the scene's grid, field, planes, blank. */
static void borrow(pvhScene *s) {
  s->grid = (pvGrid *)pvSceneGrid(s->scene);
  s->field = (pvField *)pvSceneField(s->scene);
  s->planes = (pvFacePlanes *)pvSceneFacePlanes(s->scene);
  s->blank = (uint8_t *)pvSceneCellBlank(s->scene);
}

int pvhSceneAdopt(pvhScene *s, int planes, int check) {
  pvGrid *g = s->grid;
  pvField *f = s->field;
  int rc;
  s->grid = NULL; /* the scene's now, or freed */
  s->field = NULL;
  if ((rc = pvSceneAdopt(g, f, (pvPlaneStore)planes, check, s->source, &s->scene))) return rc;
  borrow(s);
  return PV_OK;
}

/* The scene spec of config c (its strings c's; blockWhat into bw of n). */
static void sceneSpec(const pvhConfig *c, pvFunction fn, int useFiles, char *bw, size_t n, pvSceneSpec *sp) {
  snprintf(bw, n, "--block or [grid] block%s%s", c->path[0] ? " in " : "", c->path);
  memset(sp, 0, sizeof *sp);
  sp->path = c->path;
  sp->xyz = useFiles ? c->xyz : NULL;
  sp->q = useFiles ? c->q : NULL;
  sp->file = c->file;
  sp->files = c->files;
  sp->timestep = c->timestep;
  sp->blocks = c->blocks;
  sp->block = c->block;
  sp->blockWhat = bw;
  sp->array = c->array;
  sp->function = fn;
  sp->gamma = c->gamma;
  sp->model = c->model;
  memcpy(sp->dims, c->dims, sizeof sp->dims);
  sp->planes = (pvPlaneStore)c->planes;
  sp->faceModel = c->intersect == PV_ISECT_WATERTIGHT;
}

int pvhSceneLoad(pvhScene *s, const pvhConfig *c) {
  int rc;
  pvFunction fn;
  double t0 = pvClockWall();
  const double c0 = pvClockCPU();
  memset(s, 0, sizeof *s);
  s->threads = c->threads > 0 ? c->threads : 1;
  if ((rc = pvFunctionParse(c->function, &fn))) return rc;
  /* the set-up's parallel loops (parfor.c) run on the render's threads;
     while another thread's m_fork runs (a render in pvolvis serve) the
     count stays as it is and the loops run on this thread */
  if (c->threads >= 1) (void)m_set_procs(c->threads);
  int useFiles = c->xyz[0] != 0;
  if (useFiles && c->fallback && (access(c->xyz, R_OK) != 0 || access(c->q, R_OK) != 0)) {
    pvWarn("%s: %s not found: falling back to the synthetic blunt-fin grid (%dx%dx%d)",
           c->path[0] ? c->path : "flags", access(c->xyz, R_OK) ? c->xyz : c->q, c->dims[0], c->dims[1],
           c->dims[2]);
    useFiles = 0;
  }
  {
    char bw[PV_PATH_MAX + 64];
    pvSceneSpec spec;
    sceneSpec(c, fn, useFiles, bw, sizeof bw, &spec);
    if ((rc = pvSceneNew(&spec, &s->scene))) goto fail;
    if ((rc = pvSceneCheck(s->scene))) goto fail;
    pvSceneTimes tm = pvSceneTimesOf(s->scene);
    borrow(s);
    s->synthetic = pvSceneSynthetic(s->scene);
    snprintf(s->source, sizeof s->source, "%s", pvSceneSource(s->scene));
    s->read_s = tm.read_s;
    s->load_s = pvClockWall() - t0 - tm.field_s - tm.planes_s - tm.check_s;
    s->load_cpu_s = pvClockCPU() - c0 - tm.check_cpu_s;
    s->field_s = tm.field_s;
    s->planes_s = tm.planes_s;
    s->fieldAsRead = pvSceneFieldAsRead(s->scene);
  }
  pvhSceneWire(s);
  if ((rc = pvhSceneCheck(s))) goto fail;
  if ((rc = pvhSceneShading(s, c))) goto fail;
  {
    long cells = pvhSceneCells(s);
    s->sc.stepBound =
        PV_WALK_STEP_FACTOR * cells > PV_WALK_STEP_FLOOR ? PV_WALK_STEP_FACTOR * cells : PV_WALK_STEP_FLOOR;
  }
  s->view = c->view;
  if (!c->hasEye) pvViewFrame(&s->view, pvhSceneFrameGrid(s));
  /* the modes before the view, so the view's item buffers are drawn once,
     with the mode's face model */
  double t1 = pvClockWall();
  if ((rc = pvhSceneModes(s, c->intersect, c->sampling, c->step, c->rays))) goto fail;
  s->modes_s = pvClockWall() - t1;
  s->sc.mode.engine = c->engine;
  s->sc.mode.simdPath = c->simdPath;
  s->setup_s = pvClockWall() - t0 - s->load_s;
  s->setup_cpu_s = pvClockCPU() - c0 - s->load_cpu_s;
  if ((rc = setView(s, &s->view, 0))) goto fail;
  if ((rc = viewSees(s, c))) goto fail;
  if (s->ib->skippedFaces)
    pvWarn("view: %ld boundary faces lie behind the eye (or are not finite) and were not drawn",
           s->ib->skippedFaces);
  return PV_OK;
fail:
  pvhSceneNix(s);
  return rc;
}

static int sameView(const pvView *a, const pvView *b) {
  return !memcmp(a->eye, b->eye, sizeof a->eye) && !memcmp(a->center, b->center, sizeof a->center) &&
         !memcmp(a->up, b->up, sizeof a->up) && a->fov == b->fov && a->width == b->width &&
         a->height == b->height;
}

int pvhConfigSameGrid(const pvhConfig *a, const pvhConfig *b) {
  return !strcmp(a->xyz, b->xyz) && !strcmp(a->q, b->q) && a->block == b->block &&
         a->fallback == b->fallback && !memcmp(a->dims, b->dims, sizeof b->dims) &&
         !strcmp(a->function, b->function) && a->gamma == b->gamma && !strcmp(a->file, b->file) &&
         !strcmp(a->files, b->files) && a->timestep == b->timestep && !strcmp(a->blocks, b->blocks) &&
         a->planes == b->planes;
}

int pvhSceneUpdate(pvhScene *s, const pvhConfig *from, const pvhConfig *to, int *loaded) {
  int rc;
  pvView v = to->view;
  if (!pvhConfigSameGrid(from, to)) {
    pvhSceneNix(s);
    *loaded = 0;
    if ((rc = pvhSceneLoad(s, to))) return rc;
    *loaded = 1;
    return PV_OK;
  }
  if (strcmp(from->colour, to->colour) || strcmp(from->opacity, to->opacity) ||
      from->weighting != to->weighting || from->unit != to->unit) {
    if ((rc = pvhSceneShading(s, to))) goto fail;
  }
  if (!to->hasEye) pvViewFrame(&v, pvhSceneFrameGrid(s));
  if (from->intersect != to->intersect || from->sampling != to->sampling || from->step != to->step ||
      from->rays != to->rays || from->unit != to->unit) {
    if ((rc = pvhSceneModes(s, to->intersect, to->sampling, to->step, to->rays))) goto fail;
  }
  if (!sameView(&v, &s->view)) {
    if ((rc = setView(s, &v, 0))) goto fail;
    if ((rc = viewSees(s, to))) goto fail;
  }
  s->sc.mode.engine = to->engine;
  s->sc.mode.simdPath = to->simdPath;
  return PV_OK;
fail:
  pvhSceneNix(s);
  *loaded = 0;
  return rc;
}

void pvhSceneWire(pvhScene *s) {
  pvContextDefaults(&s->sc);
  s->sc.data = pvSceneDataOf(s->scene); /* the library scene's, kept up by it */
  s->sc.tf = &s->tf;
}

int pvhSceneSetView(pvhScene *s, const pvView *v) { return setView(s, v, 1); }

static int setView(pvhScene *s, const pvView *v, int warn) {
  int rc;
  double t0 = pvClockWall();
  const double c0 = pvClockCPU();
  pvView view;
  pvViewToGrid(v, s->grid, &view);
  if ((rc = pvCameraSet(&s->cam, &view))) return rc;
  s->view = *v;
  if ((rc = pvhSceneItemBuffer(s))) return rc;
  if (warn && s->ib->skippedFaces)
    pvWarn("view: %ld boundary faces lie behind the eye (or are not finite) and were not drawn",
           s->ib->skippedFaces);
  s->sc.frame.ib = s->ib;
  s->sc.frame.cam = &s->cam;
  if (s->modes && (rc = pvhSceneModesView(s))) return rc;
  s->itembuf_s = pvClockWall() - t0;
  s->itembuf_cpu_s = pvClockCPU() - c0;
  return PV_OK;
}

void pvhSceneNix(pvhScene *s) {
  pvhSceneModesNix(s);
  pvItemBufferNix(s->ibBlocks); /* a multi-block scene's own */
  s->ibBlocks = NULL;
  pvItemCacheFlush(&s->ibc);
  if (s->scene) {
    pvSceneNix(s->scene); /* grid, field, planes and blank were its */
  } else {
    /* a scene being built by hand, not yet adopted */
    pvFacePlanesNix(s->planes);
    pvFieldNix(s->field);
    pvGridNix(s->grid);
    free(s->blank);
  }
  pvSolutionNix(s->sol);
  memset(s, 0, sizeof *s);
}
