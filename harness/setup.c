/*
** setup.c -- from a config to a scene ready to render: the data (PLOT3D
** files, or the synthetic blunt-fin grid), the derived field, the face
** planes, the transfer functions, the view and its item buffer.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"

int pvhSceneLoad(pvhScene *s, const pvhConfig *c) {
  int rc;
  pvFunction fn;
  double t0 = pvClockWall();
  memset(s, 0, sizeof *s);
  if ((rc = pvFunctionParse(c->function, &fn))) return rc;
  int useFiles = c->xyz[0] != 0;
  if (useFiles && c->fallback && (access(c->xyz, R_OK) != 0 || access(c->q, R_OK) != 0)) {
    pvWarn("%s: %s not found: falling back to the synthetic blunt-fin grid (%dx%dx%d)",
           c->path[0] ? c->path : "flags", access(c->xyz, R_OK) ? c->xyz : c->q, c->dims[0], c->dims[1], c->dims[2]);
    useFiles = 0;
  }
  if (useFiles) {
    if ((rc = pvPlot3dReadGrid(c->xyz, c->block, &s->grid, NULL))) goto fail;
    if ((rc = pvPlot3dReadSolution(c->q, c->block, &s->sol, NULL))) goto fail;
    if (s->sol->ni != s->grid->ni || s->sol->nj != s->grid->nj || s->sol->nk != s->grid->nk) {
      rc = pvErrSet(PV_EFORMAT, "%s: solution is %d x %d x %d but the grid %s is %d x %d x %d: expected the same dimensions",
                    c->q, s->sol->ni, s->sol->nj, s->sol->nk, c->xyz, s->grid->ni, s->grid->nj, s->grid->nk);
      goto fail;
    }
    snprintf(s->source, sizeof s->source, "%s + %s", c->xyz, c->q);
  } else {
    if ((rc = pvSynthBluntFin(c->dims[0], c->dims[1], c->dims[2], &s->grid, &s->sol))) goto fail;
    s->synthetic = 1;
    snprintf(s->source, sizeof s->source, "synthetic blunt fin %dx%dx%d", c->dims[0], c->dims[1], c->dims[2]);
  }
  if ((rc = pvFieldDerive(s->sol, fn, c->gamma, &s->field))) goto fail;
  if ((rc = pvFacePlanesNew(s->grid, &s->planes))) goto fail;
  if (s->grid->iblank && !(s->blank = pvCellBlankNew(s->grid))) { rc = PV_ERESOURCE; goto fail; }
  memset(&s->tf, 0, sizeof s->tf);
  if ((rc = pvTransferParse(&s->tf, c->colour, c->opacity, c->path[0] ? c->path : "config"))) goto fail;
  pvTransferDefault(&s->tf, s->field->vmin, s->field->vmax);
  pvSceneDefaults(&s->sc);
  s->sc.grid = s->grid;
  s->sc.field = s->field;
  s->sc.planes = s->planes;
  s->sc.tf = &s->tf;
  s->sc.cellBlank = s->blank;
  s->sc.weighting = (pvWeighting)c->weighting;
  {
    double diag = 0;
    for (int a = 0; a < 3; a++) diag += (s->grid->bmax[a] - s->grid->bmin[a]) * (s->grid->bmax[a] - s->grid->bmin[a]);
    diag = sqrt(diag);
    s->sc.unit = c->unit > 0 ? c->unit : (diag > 0 ? PV_UNIT_FRACTION * diag : 1);
  }
  {
    long cells = (long)pvGridCells(s->grid);
    s->sc.stepBound = PV_WALK_STEP_FACTOR * cells > PV_WALK_STEP_FLOOR ? PV_WALK_STEP_FACTOR * cells : PV_WALK_STEP_FLOOR;
  }
  s->view = c->view;
  if (!c->hasEye) pvViewFrame(&s->view, s->grid);
  s->setup_s = pvClockWall() - t0;
  if ((rc = pvhSceneSetView(s, &s->view))) goto fail;
  return PV_OK;
fail:
  pvhSceneNix(s);
  return rc;
}

int pvhSceneSetView(pvhScene *s, const pvView *v) {
  int rc;
  double t0 = pvClockWall();
  pvView view = *v;
  pvItemBufferNix(s->ib);
  s->ib = NULL;
  if ((rc = pvCameraSet(&s->cam, &view))) return rc;
  s->view = view;
  if ((rc = pvItemBufferNew(s->grid, s->planes, &s->cam, &s->ib))) return rc;
  if (s->ib->skippedFaces)
    pvWarn("view: %ld boundary faces lie behind the eye (or are not finite) and were not drawn", s->ib->skippedFaces);
  s->sc.ib = s->ib;
  s->sc.cam = &s->cam;
  s->itembuf_s = pvClockWall() - t0;
  return PV_OK;
}

void pvhSceneNix(pvhScene *s) {
  pvItemBufferNix(s->ib);
  pvFacePlanesNix(s->planes);
  pvFieldNix(s->field);
  pvSolutionNix(s->sol);
  pvGridNix(s->grid);
  free(s->blank);
  memset(s, 0, sizeof *s);
}
