/*
** scene.c -- the scene object: from a spec to one block's data (a PLOT3D
** pair, one CGNS, .vts, .vtm or .p3d file, a list of them, or the
** synthetic grid), its field (derived, or a stored array by name), its
** face planes and IBLANK cells, all owned by the scene and read-only once
** it is made.  The view, the modes and the frame are not the scene's.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pvgeom.h"
#include "pvscene.h"
#include "pvgeom.h"

static int given(const char *s) { return s && s[0]; }

/* What names the spec in messages. */
static const char *whereOf(const pvSceneSpec *sp) { return given(sp->path) ? sp->path : "flags"; }

/* rc with " (the block is BLOCKWHAT)" added to its message. */
static int blockNamed(const pvSceneSpec *sp, int rc) {
  char m[PV_ERR_MAX];
  if (!sp->blockWhat) return rc;
  snprintf(m, sizeof m, "%s", pvErrMsg());
  return pvErrSet(rc, "%s (the block is %s)", m, sp->blockWhat);
}

/* The one block the spec selects of nb: its block list (which must name
   one), else its block. */
static int pickBlock(const pvSceneSpec *sp, int nb, const char *src, int *block) {
  *block = sp->block;
  if (given(sp->blocks)) {
    int sel[2], n = pvBlockListParse(sp->blocks, nb, sel, 2, whereOf(sp));
    if (n < 0) return PV_ECONFIG;
    if (n != 1)
      return pvErrSet(PV_ECONFIG,
                      "%s: [grid] blocks '%s' selects %d of %s's %d blocks: expected one block (a scene "
                      "renders one block of a multi-block set)",
                      whereOf(sp), sp->blocks, n, src, nb);
    *block = sel[0];
  }
  if (*block >= nb) {
    pvErrSet(PV_EARG, "%s: block %d: expected 0 to %d (the file has %d block%s)", src, *block, nb - 1, nb,
             nb == 1 ? "" : "s");
    return blockNamed(sp, PV_EARG);
  }
  return PV_OK;
}

/* A stored array by name as the scene's field (block `block` of d, its
   grid the scene's). */
static int arrayField(pvScene *sc, const pvDataset *d, int block, const char *array, const char *src) {
  int rc = pvDatasetField(d, block, array, src, &sc->field);
  if (rc) return rc;
  for (size_t p = 0; p < pvGridPoints(sc->grid); p++)
    if (!isfinite(sc->field->v[p]))
      return pvErrSet(PV_EFORMAT,
                      "%s: array '%s' has a value that is not finite (point %zu, %g): expected finite values",
                      src, array, p, (double)sc->field->v[p]);
  return PV_OK;
}

/* Data from the spec's file or files: the selected block's grid, and its
   solution (for the function) or stored array. */
static int loadFile(pvScene *sc, const pvSceneSpec *sp, pvSolution **sol) {
  pvDataset *d = NULL;
  int rc, block, quiet = pvWarnQuiet;
  const char *src = given(sp->file) ? sp->file : sp->files;
  if ((rc = given(sp->files) ? pvDatasetReadList(sp->files, sp->timestep, &d)
                             : pvDatasetReadStep(sp->file, sp->timestep, &d)))
    return rc;
  for (int b = 0; b < d->nb; b++) pvOutProtect(d->block[b].file);
  if ((rc = pickBlock(sp, d->nb, src, &block))) goto done;
  {
    const pvGrid *g = d->block[block].grid;
    if ((rc = pvSceneMemoryCheck(g->ni, g->nj, g->nk, src))) goto done;
  }
  sc->grid = d->block[block].grid;
  d->block[block].grid = NULL;
  if ((rc = pvDataCheckFinite(sc->grid, NULL, 0, src, src))) goto done;
  d->block[block].grid = sc->grid; /* for the lookups below; taken back after */
  if (given(sp->array))
    rc = arrayField(sc, d, block, sp->array, src);
  else if (!(rc = pvDatasetSolution(d, block, src, sol)))
    rc = pvDataCheckFinite(NULL, *sol, 0, src, src);
  d->block[block].grid = NULL;
  if (!rc)
    snprintf(sc->source, sizeof sc->source, "%.4000s%s%.*s", src, d->nb > 1 ? " block " : "",
             d->nb > 1 ? 64 : 0, d->block[block].name);
done:
  pvWarnQuiet = quiet;
  pvDatasetNix(d);
  return rc;
}

/* The data of the spec: a file or files, a PLOT3D pair or the synthetic
   grid (the solution into *sol unless a stored array is the field). */
static int loadData(pvScene *sc, const pvSceneSpec *sp, pvSolution **sol) {
  int rc;
  if (given(sp->file) || given(sp->files)) return loadFile(sc, sp, sol);
  if (given(sp->xyz)) {
    int block = sp->block;
    if (given(sp->blocks)) {
      int dims[3];
      pvPlot3dLayout lay;
      if ((rc = pvPlot3dReadDims(sp->xyz, 0, 0, dims, &lay))) return rc;
      if ((rc = pickBlock(sp, lay.nblocks, sp->xyz, &block))) return rc;
    }
    if (given(sp->array))
      rc = pvPlot3dReadPair(sp->xyz, sp->q, block, &sc->grid, sol);
    else if (!(rc = pvPlot3dReadPairField(sp->xyz, sp->q, block, sp->function, sp->gamma, &sc->grid,
                                          &sc->field)))
      /* the field derived as the solution is read: its 20 bytes per point
         never held whole (the read's time includes the derivation) */
      sc->fieldAsRead = 1;
    if (rc) return rc == PV_EARG ? blockNamed(sp, rc) : rc;
    snprintf(sc->source, sizeof sc->source, "%s + %s", sp->xyz, sp->q);
    return PV_OK;
  }
  {
    char what[PV_PATH_MAX + 16];
    snprintf(what, sizeof what, "%s%s[grid] dims", given(sp->path) ? sp->path : "",
             given(sp->path) ? ": " : "");
    if ((rc = pvSceneMemoryCheck(sp->dims[0], sp->dims[1], sp->dims[2], what))) return rc;
  }
  if ((rc = (sp->model ? pvSynthTwisted : pvSynthBluntFin)(sp->dims[0], sp->dims[1], sp->dims[2], &sc->grid,
                                                           sol)))
    return rc;
  sc->synthetic = 1;
  snprintf(sc->source, sizeof sc->source, "synthetic %s %dx%dx%d", sp->model ? "twisted duct" : "blunt fin",
           sp->dims[0], sp->dims[1], sp->dims[2]);
  return PV_OK;
}

/* The field: the stored array (of a file, or of a PLOT3D pair's or the
   synthetic grid's conserved variables under their SIDS names), or the
   function of the solution. */
static int makeField(pvScene *sc, const pvSceneSpec *sp, const pvSolution *sol) {
  int rc;
  if (sc->field) return PV_OK; /* a file's stored array, or derived as read */
  if (given(sp->array)) {
    pvDataset *d = NULL;
    if (pvDatasetNew(1, &d)) return PV_ERESOURCE;
    d->block[0].grid = sc->grid;
    rc = pvDatasetAddSolution(d, 0, sol);
    if (!rc) rc = arrayField(sc, d, 0, sp->array, sc->source);
    d->block[0].grid = NULL;
    pvDatasetNix(d);
    return rc;
  }
  /* the file's ratio of specific heats where it gives one */
  return pvFieldDerive(sol, sp->function, sol->gamma > 0 ? sol->gamma : sp->gamma, &sc->field);
}

int pvSceneBlocksAlloc(pvScene *sc, int n) {
  sc->nb = n;
  sc->grids = pvCalloc((size_t)n, sizeof *sc->grids, "scene blocks");
  sc->fields = pvCalloc((size_t)n, sizeof *sc->fields, "scene blocks");
  sc->planesOf = pvCalloc((size_t)n, sizeof *sc->planesOf, "scene blocks");
  sc->blanks = pvCalloc((size_t)n, sizeof *sc->blanks, "scene blocks");
  sc->name = pvCalloc((size_t)n, sizeof *sc->name, "scene blocks");
  return sc->grids && sc->fields && sc->planesOf && sc->blanks && sc->name ? PV_OK : PV_ERESOURCE;
}

void pvSceneBlocksSum(pvScene *sc) {
  sc->grid = sc->grids[0];
  sc->field = sc->fields[0];
  sc->planes = sc->planesOf[0];
  sc->blank = sc->blanks[0];
  sc->box = *sc->grid;
  sc->vmin = sc->field->vmin;
  sc->vmax = sc->field->vmax;
  sc->cells = 0;
  for (int q = 0; q < sc->nb; q++) {
    for (int a = 0; a < 3; a++) {
      sc->box.bmin[a] = fmin(sc->box.bmin[a], sc->grids[q]->bmin[a]);
      sc->box.bmax[a] = fmax(sc->box.bmax[a], sc->grids[q]->bmax[a]);
    }
    sc->vmin = fmin(sc->vmin, sc->fields[q]->vmin);
    sc->vmax = fmax(sc->vmax, sc->fields[q]->vmax);
    sc->cells += (long)pvGridCells(sc->grids[q]);
  }
}

int pvSceneCheckGrids(int nb, const pvGrid *const *g, const uint8_t *const *blank, pvCellQuality *cq,
                      pvBadCells *bad) {
  int rc;
  memset(cq, 0, sizeof *cq);
  pvBadCellsFree(bad);
  for (int b = 0; b < nb; b++) {
    pvCellQuality q;
    if ((rc = pvCellQualityCheck(g[b], blank[b], b, &q, NULL))) return rc;
    pvCellQualityMerge(cq, &q);
    if (q.bad && (rc = pvBadCellsAdd(bad, g[b], blank[b], q.hand))) return rc;
  }
  return PV_OK;
}

/* The scene's data as the walks read it (pvSceneDataOf): block 0's parts,
   the blocks joined, the bad cells when there are any, what the modes'
   Make calls have made. */
static void fillData(pvScene *sc) {
  sc->data.grid = sc->grid;
  sc->data.field = sc->field;
  sc->data.planes = sc->planes;
  sc->data.cellBlank = sc->blank;
  sc->data.planesD = pvSceneFacePlanesD(sc, 0);
  sc->data.model = pvSceneFaceModel(sc, 0);
  sc->data.mb = sc->mb;
  sc->data.bad = pvSceneBadCells(sc);
}

/* The grid check of every block, its time, its one warning line; with
   faceModel, a scene of one block gets its face model in the check's pass
   (pvCellQualityCheckModel: pvSceneMakeFaceModels' model, the same bits,
   without a second pass over the cells). */
static int checkGrids(pvScene *sc, int faceModel) {
  const double t0 = pvClockWall(), c0 = pvClockCPU();
  int rc;
  if (faceModel && sc->nb == 1 && !sc->models) {
    pvCellQuality q;
    pvFaceModel *fm = NULL;
    memset(&sc->cq, 0, sizeof sc->cq);
    pvBadCellsFree(&sc->bad);
    if (!(sc->models = pvCalloc(1, sizeof *sc->models, "face models"))) return PV_ERESOURCE;
    if ((rc = pvCellQualityCheckModel(sc->grids[0], sc->blanks[0], 0, PV_FACE_PLANAR_TOL, &q, &fm)))
      return rc;
    sc->models[0] = fm;
    pvCellQualityMerge(&sc->cq, &q);
    if (q.bad && (rc = pvBadCellsAdd(&sc->bad, sc->grids[0], sc->blanks[0], q.hand))) return rc;
  } else if ((rc = pvSceneCheckGrids(sc->nb, (const pvGrid *const *)sc->grids,
                                     (const uint8_t *const *)sc->blanks, &sc->cq, &sc->bad)))
    return rc;
  sc->times.check_s = pvClockWall() - t0;
  sc->times.check_cpu_s = pvClockCPU() - c0;
  sc->cq.check_s = sc->times.check_s;
  pvCellQualityWarn(&sc->cq, sc->source);
  return PV_OK;
}

int pvSceneNew(const pvSceneSpec *spec, pvScene **out) {
  int rc, multi = 0;
  pvSolution *sol = NULL;
  double t0 = pvClockWall(), t1;
  const double c0 = pvClockCPU();
  pvScene *sc = pvCalloc(1, sizeof *sc, "scene");
  *out = NULL;
  if (!sc) return PV_ERESOURCE;
  if ((given(spec->file) || given(spec->files) || given(spec->xyz)) &&
      (rc = pvSceneLoadBlocks(sc, spec, &multi)))
    goto fail;
  if (multi) {
    /* every block read, with its field, planes and IBLANK */
    sc->times.read_s = pvClockWall() - t0;
  } else {
    if ((rc = pvSceneBlocksAlloc(sc, 1))) goto fail;
    if ((rc = loadData(sc, spec, &sol))) goto fail;
    sc->grids[0] = sc->grid;
    sc->times.read_s = pvClockWall() - t0;
    t1 = pvClockWall();
    rc = makeField(sc, spec, sol);
    sc->fields[0] = sc->field;
    /* the solution's part is done once the field is: nothing reads it */
    pvSolutionNix(sol);
    sol = NULL;
    if (rc) goto fail;
    sc->times.field_s = pvClockWall() - t1;
    t1 = pvClockWall();
    if ((rc = pvFacePlanesMake(sc->grid, spec->planes, &sc->planesOf[0]))) goto fail;
    if (sc->grid->iblank && pvCellBlankNew(sc->grid, &sc->blanks[0])) {
      rc = PV_ERESOURCE;
      goto fail;
    }
    snprintf(sc->name[0], PV_NAME_MAX, "0");
    pvSceneBlocksSum(sc);
    sc->times.planes_s = pvClockWall() - t1;
  }
  if ((rc = checkGrids(sc, spec->faceModel))) goto fail;
  fillData(sc);
  sc->times.cpu_s = pvClockCPU() - c0;
  *out = sc;
  return PV_OK;
fail:
  pvSolutionNix(sol);
  pvSceneNix(sc);
  return rc;
}

int pvSceneAdopt(pvGrid *g, pvField *f, pvPlaneStore store, int check, const char *source, pvScene **out) {
  int rc;
  pvScene *sc = pvCalloc(1, sizeof *sc, "scene");
  *out = NULL;
  if (!sc || (rc = pvSceneBlocksAlloc(sc, 1))) {
    pvSceneNix(sc);
    pvGridNix(g);
    pvFieldNix(f);
    return PV_ERESOURCE;
  }
  sc->grids[0] = g;
  sc->fields[0] = f;
  snprintf(sc->source, sizeof sc->source, "%s", source ? source : "");
  snprintf(sc->name[0], PV_NAME_MAX, "0");
  const double t0 = pvClockWall();
  if ((rc = pvFacePlanesMake(g, store, &sc->planesOf[0]))) goto fail;
  if (g->iblank && pvCellBlankNew(g, &sc->blanks[0])) {
    rc = PV_ERESOURCE;
    goto fail;
  }
  pvSceneBlocksSum(sc);
  sc->times.planes_s = pvClockWall() - t0;
  if (check && (rc = checkGrids(sc, 0))) goto fail;
  fillData(sc);
  *out = sc;
  return PV_OK;
fail:
  pvSceneNix(sc);
  return rc;
}

int pvSceneCheck(const pvScene *sc) {
  if (!sc || sc->nb < 1 || !sc->grids || !sc->grids[0] || sc->grid != sc->grids[0])
    return pvErrSet(PV_EINTERNAL, "scene: no grid");
  if ((sc->nb > 1) != (sc->mb != NULL))
    return pvErrSet(PV_EINTERNAL, "scene %s: %d blocks %s joined", sc->source, sc->nb,
                    sc->mb ? "but" : "not");
  for (int b = 0; b < sc->nb; b++) {
    const pvGrid *g = sc->grids[b];
    const pvField *f = sc->fields[b];
    if (!g) return pvErrSet(PV_EINTERNAL, "scene %s: block %d has no grid", sc->source, b);
    if (!f || f->ni != g->ni || f->nj != g->nj || f->nk != g->nk)
      return pvErrSet(PV_EINTERNAL, "scene %s: block %d: the field is not one value per grid point",
                      sc->source, b);
    if (!sc->planesOf[b] || sc->planesOf[b]->grid != g)
      return pvErrSet(PV_EINTERNAL, "scene %s: block %d: the face planes are not its grid's", sc->source, b);
    if (!g->iblank != !sc->blanks[b])
      return pvErrSet(PV_EINTERNAL, "scene %s: block %d: IBLANK cells %s where the grid has %s IBLANK",
                      sc->source, b, sc->blanks[b] ? "made" : "missing", g->iblank ? "an" : "no");
  }
  if (sc->field != sc->fields[0] || sc->planes != sc->planesOf[0] || sc->blank != sc->blanks[0])
    return pvErrSet(PV_EINTERNAL, "scene %s: its parts are not block 0's", sc->source);
  return PV_OK;
}

void pvSceneNix(pvScene *sc) {
  if (!sc) return;
  pvMultiBlockNix(sc->mb);
  for (int b = 0; b < sc->nb; b++) {
    if (sc->planesOf) pvFacePlanesNix(sc->planesOf[b]);
    if (sc->fields) pvFieldNix(sc->fields[b]);
    if (sc->grids) pvGridNix(sc->grids[b]);
    if (sc->blanks) free(sc->blanks[b]);
  }
  /* parts not yet in the block arrays (a load that failed) */
  if (!sc->grids || sc->grids[0] != sc->grid) pvGridNix(sc->grid);
  if (!sc->fields || sc->fields[0] != sc->field) pvFieldNix(sc->field);
  for (int b = 0; b < sc->nb; b++) {
    if (sc->models) pvFaceModelNix(sc->models[b]);
    if (sc->planesDs) pvFacePlanesDNix(sc->planesDs[b]);
  }
  free(sc->models);
  free(sc->planesDs);
  free(sc->grids);
  free(sc->fields);
  free(sc->planesOf);
  free(sc->blanks);
  free(sc->name);
  pvBadCellsFree(&sc->bad);
  free(sc);
}

const pvGrid *pvSceneGrid(const pvScene *sc) { return sc->grid; }
const pvField *pvSceneField(const pvScene *sc) { return sc->field; }
const pvFacePlanes *pvSceneFacePlanes(const pvScene *sc) { return sc->planes; }
const uint8_t *pvSceneCellBlank(const pvScene *sc) { return sc->blank; }
const char *pvSceneSource(const pvScene *sc) { return sc->source; }
int pvSceneSynthetic(const pvScene *sc) { return sc->synthetic; }
int pvSceneFieldAsRead(const pvScene *sc) { return sc->fieldAsRead; }
pvSceneTimes pvSceneTimesOf(const pvScene *sc) { return sc->times; }
int pvSceneBlockCount(const pvScene *sc) { return sc->nb; }
const pvGrid *pvSceneBlockGrid(const pvScene *sc, int b) { return sc->grids[b]; }
const pvField *pvSceneBlockField(const pvScene *sc, int b) { return sc->fields[b]; }
const uint8_t *pvSceneBlockBlank(const pvScene *sc, int b) { return sc->blanks[b]; }
const pvMultiBlock *pvSceneMultiBlock(const pvScene *sc) { return sc->mb; }
const pvGrid *pvSceneFrameGrid(const pvScene *sc) { return sc->nb > 1 ? &sc->box : sc->grid; }
void pvSceneRange(const pvScene *sc, double *lo, double *hi) {
  *lo = sc->vmin;
  *hi = sc->vmax;
}
long pvSceneCells(const pvScene *sc) { return sc->cells; }
const pvCellQuality *pvSceneQuality(const pvScene *sc) { return &sc->cq; }
const pvBadCells *pvSceneBadCells(const pvScene *sc) { return sc->bad.total ? &sc->bad : NULL; }
const pvSceneData *pvSceneDataOf(const pvScene *sc) { return &sc->data; }

int pvSceneMakeFaceModels(pvScene *sc) {
  int rc;
  if (!sc->models && !(sc->models = pvCalloc((size_t)sc->nb, sizeof *sc->models, "face models")))
    return PV_ERESOURCE;
  for (int b = 0; b < sc->nb; b++) {
    /* one grid: the handedness the grid check found (pvGridHand's value) */
    if (!sc->models[b] &&
        (rc = sc->nb == 1 && sc->cq.blocks == 1
                  ? pvFaceModelNewHand(sc->grids[b], PV_FACE_PLANAR_TOL, sc->cq.hand, &sc->models[b])
                  : pvFaceModelNew(sc->grids[b], PV_FACE_PLANAR_TOL, &sc->models[b])))
      return rc;
    if (sc->mb) sc->mb->blk[b].model = sc->models[b];
  }
  fillData(sc);
  return PV_OK;
}

int pvSceneMakeFacePlanesD(pvScene *sc) {
  int rc;
  if (!sc->planesDs && !(sc->planesDs = pvCalloc((size_t)sc->nb, sizeof *sc->planesDs, "double face planes")))
    return PV_ERESOURCE;
  for (int b = 0; b < sc->nb; b++) {
    if (!sc->planesDs[b] && (rc = pvFacePlanesDNew(sc->grids[b], &sc->planesDs[b]))) return rc;
    if (sc->mb) sc->mb->blk[b].planesD = sc->planesDs[b];
  }
  fillData(sc);
  return PV_OK;
}

const pvFaceModel *pvSceneFaceModel(const pvScene *sc, int b) { return sc->models ? sc->models[b] : NULL; }
const pvFacePlanesD *pvSceneFacePlanesD(const pvScene *sc, int b) {
  return sc->planesDs ? sc->planesDs[b] : NULL;
}
