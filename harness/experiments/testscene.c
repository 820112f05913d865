/*
** testscene.c -- the scenes the tests build (testscene.h): the synthetic
** blunt fin and twisted duct as PLOT3D files, one grid and 2 x 2 x 2
** blocks, the config that loads them, the hand-made scene of a grid, a
** field and a view, and the hard cases' way of walking one.
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testscene.h"

int pvhTestSceneWrite(const char *dir, const char *name, int model) {
  static const int one[3] = {1, 1, 1}, cut[3] = {2, 2, 2};
  pvGrid *g = NULL;
  pvSolution *s = NULL;
  int rc = model ? pvSynthTwisted(9, 7, 8, &g, &s) : pvSynthBluntFin(10, 8, 8, &g, &s);
  for (int b = 0; b < 2 && rc == PV_OK; b++) {
    char xyz[PV_PATH_MAX], q[PV_PATH_MAX];
    pvDataset *d = NULL;
    snprintf(xyz, sizeof xyz, "%s/%s%d.xyz", dir, name, b);
    snprintf(q, sizeof q, "%s/%s%d.q", dir, name, b);
    rc = pvSplitGrid(g, s, b ? cut : one, &d);
    if (rc == PV_OK) rc = pvDatasetWritePlot3d(xyz, q, d, NULL);
    pvDatasetNix(d);
  }
  pvGridNix(g);
  pvSolutionNix(s);
  return rc;
}

void pvhTestSceneConfig(pvhConfig *c, const char *dir, const char *name, int blocks, int width, int height) {
  pvhConfigDefaults(c);
  c->view.width = width;
  c->view.height = height;
  snprintf(c->xyz, sizeof c->xyz, "%s/%s%d.xyz", dir, name, blocks > 1);
  snprintf(c->q, sizeof c->q, "%s/%s%d.q", dir, name, blocks > 1);
  snprintf(c->blocks, sizeof c->blocks, "%s", blocks > 1 ? "all" : "");
  snprintf(c->function, sizeof c->function, "mach");
}

int pvhTestTableConfig(pvhConfig *c, int table) {
  char path[64];
  pvhConfigDefaults(c);
  snprintf(path, sizeof path, "configs/table%d.ini", table);
  return pvhConfigLoad(c, path);
}

void pvhTestTwistedConfig(pvhConfig *c) {
  pvhConfigDefaults(c);
  c->model = 1;
  c->dims[0] = 14;
  c->dims[1] = 12;
  c->dims[2] = 16;
}

int pvhHandSceneMake(pvhHandScene *h, pvGrid *g, pvField *f, const pvView *v) {
  int rc;
  memset(h, 0, sizeof *h);
  h->g = g;
  h->f = f;
  pvGridBounds(g);
  pvFieldRange(f);
  if ((rc = pvFacePlanesNew(g, &h->fp)) != PV_OK) return rc;
  if ((rc = pvCameraSet(&h->cam, v)) != PV_OK) return rc;
  /* (no face model: pvItemBufferNew's buffer) */
  if ((rc = pvItemBufferBuild(g, h->fp, NULL, &h->cam, 1, 0, &h->ib)) != PV_OK) return rc;
  pvTransferDefault(&h->tf, f->vmin, f->vmax);
  pvContextDefaults(&h->sc);
  h->sc.data = &h->sd;
  h->sd.grid = g;
  h->sd.field = f;
  h->sd.planes = h->fp;
  h->sc.frame.ib = h->ib;
  h->sc.frame.cam = &h->cam;
  h->sc.tf = &h->tf;
  return PV_OK;
}

void pvhHandSceneNix(pvhHandScene *h) {
  pvItemBufferNix(h->ib);
  pvFacePlanesNix(h->fp);
  pvFieldNix(h->f);
  pvGridNix(h->g);
}

/* The unit-spaced n^3 Cartesian grid and an empty field of it. */
static int cartesian(int n, pvGrid **g, pvField **f) {
  static const double o[3] = {0, 0, 0}, hs[3] = {1, 1, 1};
  *f = NULL;
  *g = pvSynthCartesian(n, n, n, o, hs, NULL);
  if (!*g) return pvErrSet(PV_ERESOURCE, "test scene: no memory for a %d^3 grid", n);
  const int rc = pvFieldNew(n, n, n, f);
  if (rc != PV_OK) {
    pvGridNix(*g);
    *g = NULL;
  }
  return rc;
}

int pvhTestMirroredGrid(int n, int width, int height, pvGrid **g, pvField **f, pvView *v) {
  const pvView view = {{6, -8, 12}, {-3, 3, 3}, {0, 0, 1}, 45, width, height};
  const int rc = cartesian(n, g, f);
  if (rc != PV_OK) return rc;
  for (size_t p = 0; p < pvGridPoints(*g); p++) {
    float *P = (*g)->xyz + 3 * p;
    P[0] = -P[0] + 0.15f * P[1] * P[2] / n;
  }
  for (size_t p = 0; p < pvGridPoints(*g); p++)
    (*f)->v[p] = 0.3f * (*g)->xyz[3 * p + 1] + 0.2f * (*g)->xyz[3 * p + 2] - 0.1f * (*g)->xyz[3 * p];
  *v = view;
  return PV_OK;
}

int pvhTestNonfiniteGrid(int n, int width, int height, pvGrid **g, pvField **f, pvView *v) {
  const pvView view = {{-9, -6, 14}, {3.5, 3.5, 3.5}, {0, 0, 1}, 40, width, height};
  const int rc = cartesian(n, g, f);
  if (rc != PV_OK) return rc;
  for (int k = 2; k < 6; k += 3)
    for (int j = 2; j < 6; j += 3) {
      float *P = (*g)->xyz + 3 * PV_PIDX(*g, 4, j, k);
      P[0] = P[1] = P[2] = NAN;
    }
  for (size_t p = 0; p < pvGridPoints(*g); p++) (*f)->v[p] = (*g)->xyz[3 * p] + 0.5f * (*g)->xyz[3 * p + 2];
  *v = view;
  return PV_OK;
}

int pvhHardSceneMake(pvhHardScene *h, const pvGrid *g, const pvField *f, const pvView *v, int isect) {
  pvView local;
  int rc;
  memset(h, 0, sizeof *h);
  if ((rc = pvFacePlanesNew(g, &h->fp)) != PV_OK) return rc;
  if (isect == PV_ISECT_WATERTIGHT && (rc = pvFaceModelNew(g, PV_FACE_PLANAR_TOL, &h->fm)) != PV_OK)
    return rc;
  pvViewToGrid(v, g, &local);
  if ((rc = pvCameraSet(&h->cam, &local)) != PV_OK) return rc;
  if ((rc = pvItemBufferBuild(g, h->fp, h->fm, &h->cam, 1, 0, &h->ib)) != PV_OK) return rc;
  if (g->iblank && (rc = pvCellBlankNew(g, &h->blank)) != PV_OK) return rc;
  if ((rc = pvhHardCaseTransfer(&h->tf)) != PV_OK) return rc;
  pvPreintBuild(&h->pi, &h->tf);
  pvhHardCaseContext(&h->sc, &h->sd, g, f, h->fp, h->ib, &h->cam, &h->tf, h->blank, h->fm);
  h->sc.preint = &h->pi;
  h->sc.mode.intersect = isect;
  return PV_OK;
}

void pvhHardSceneNix(pvhHardScene *h) {
  pvItemBufferNix(h->ib);
  pvFaceModelNix(h->fm);
  pvFacePlanesNix(h->fp);
  free(h->blank);
}
