/*
** testscene.h -- the scenes the tests build (testscene.c): the small
** synthetic blunt fin and twisted duct written as PLOT3D files, one grid
** and cut 2 x 2 x 2, with the config that reads them back; a scene made
** by hand from a grid, a field and a view; and a grid, field and view
** walked as the hard cases walk them.
*/
#ifndef TESTSCENE_H
#define TESTSCENE_H

#include <stdint.h>

#include "experiments.h"
#include "pvolvis.h"
#include "scene.h"

/* The synthetic scene `model` (0: the blunt fin, pvSynthBluntFin 10 x 8 x
   8; 1: the twisted duct, pvSynthTwisted 9 x 7 x 8) written as PLOT3D
   files DIR/NAME0.xyz and DIR/NAME0.q (one block) and DIR/NAME1.xyz and
   DIR/NAME1.q (cut into 2 x 2 x 2 blocks).  PV_OK or the failure's status
   (pvErrMsg says which). */
int pvhTestSceneWrite(const char *dir, const char *name, int model);

/* c from its defaults reading what pvhTestSceneWrite wrote of NAME in DIR
   (blocks > 1: the cut files, every block), a width x height image, the
   Mach number's field; the modes left at their defaults. */
void pvhTestSceneConfig(pvhConfig *c, const char *dir, const char *name, int blocks, int width, int height);

/* c from its defaults and configs/tableN.ini (the paper's Table N scene,
   the path from the repository's root, where the tests run): PV_OK or
   pvhConfigLoad's status. */
int pvhTestTableConfig(pvhConfig *c, int table);
/* c from its defaults with the synthetic twisted duct (model 1) of 14 x
   12 x 16 points. */
void pvhTestTwistedConfig(pvhConfig *c);

/* A scene made by hand: grid g and field f (the scene's: freed by
   pvhHandSceneNix), their face planes, an item buffer from view v, the
   default transfer function over the field's range, and sc from its
   defaults walking them (sc.data is &sd).  The opacity unit and the walk
   bound are pvContextDefaults' until the caller sets them. */
typedef struct {
  pvGrid *g;
  pvField *f;
  pvFacePlanes *fp;
  pvItemBuffer *ib;
  pvCamera cam;
  pvTransfer tf;
  pvContext sc;
  pvSceneData sd; /* what sc.data points at */
} pvhHandScene;

/* h from g, f and v (g's bounds and f's range set here).  PV_OK or the
   failure's status; h is to be freed by pvhHandSceneNix either way. */
int pvhHandSceneMake(pvhHandScene *h, pvGrid *g, pvField *f, const pvView *v);
void pvhHandSceneNix(pvhHandScene *h);

/* Two hand-made grids of n x n x n points (a unit-spaced Cartesian grid),
   each with its field and a width x height view of it; PV_OK or the
   failure's status, *g and *f the caller's.  Mirrored: mirrored in x
   and sheared (x' = -x + 0.15 y z / n), a left-handed grid; the field
   0.3 y + 0.2 z - 0.1 x.  Non-finite: the points (4, j, k), j and k 2 or
   5, not finite (faces without a plane); the field x + 0.5 z. */
int pvhTestMirroredGrid(int n, int width, int height, pvGrid **g, pvField **f, pvView *v);
int pvhTestNonfiniteGrid(int n, int width, int height, pvGrid **g, pvField **f, pvView *v);

/* Grid g with field f seen from view v (world coordinates) as the hard
   cases are walked, by face intersection isect: face planes, for the
   watertight walk the face model (PV_FACE_PLANAR_TOL; none on the paper's
   planes), the item buffer of both, blanked cells where g has iblank, the
   hard cases' transfer function and its pre-integration table, and sc
   from pvhHardCaseContext walking by isect with pi (the sampling left at
   its default).  g and f stay the caller's. */
typedef struct {
  pvFacePlanes *fp;
  pvFaceModel *fm;
  pvItemBuffer *ib;
  uint8_t *blank;
  pvCamera cam;
  pvTransfer tf;
  pvPreint pi;
  pvContext sc;
  pvSceneData sd; /* what sc.data points at */
} pvhHardScene;

/* PV_OK or the failure's status; h is to be freed by pvhHardSceneNix
   either way. */
int pvhHardSceneMake(pvhHardScene *h, const pvGrid *g, const pvField *f, const pvView *v, int isect);
void pvhHardSceneNix(pvhHardScene *h);

#endif
