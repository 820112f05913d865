/*
** testscene.h -- the scenes the tests build (testscene.c): the small
** synthetic blunt fin and twisted duct written as PLOT3D files, one grid
** and cut 2 x 2 x 2, with the config that reads them back; and a scene
** made by hand from a grid, a field and a view.
*/
#ifndef TESTSCENE_H
#define TESTSCENE_H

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

#endif
