/*
** sceneframe.c -- a frame of a loaded scene: pvRenderFrame with the
** scene's item buffer cache and thread count, its statistics completed
** with the set-up phases the scene timed (load_s, setup_s), and the
** cache emptied on request, so a benchmark can time frames that draw
** their item buffer as well as frames that reuse it.
*/
#include "scene.h"

int pvhSceneFrame(pvhScene *s, int threads, pvImage *im, pvStats *st) {
  int rc = pvRenderFrame(&s->sc, &s->ibc, threads, im, st);
  if (rc) return rc;
  s->ib = (pvItemBuffer *)s->sc.ib; /* the cache's, for this view */
  st->load_s = s->load_s;
  st->setup_s = s->setup_s;
  return PV_OK;
}

void pvhSceneFlushItemBuffers(pvhScene *s) {
  pvItemCacheFlush(&s->ibc);
  s->ib = NULL;
  s->sc.ib = NULL;
  s->sc.ibs = NULL;
}
