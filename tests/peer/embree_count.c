/*
** embree_count.c -- the plain Embree peer of `make bench-peer`: a config's
** grid as two triangles per face in an Embree BVH, every hit of every
** pixel's ray counted; one JSON line.  `embree_count CONFIG [THREADS]`;
** details: docs/DESIGN.md, "tests/peer/embree_count.c".
*/
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <embree3/rtcore.h>

#include "scene.h"

/* The intersection context with this ray's hit count. */
typedef struct {
  struct RTCIntersectContext ctx;
  long hits;
} countContext;

static void countHit(const struct RTCFilterFunctionNArguments *args) {
  countContext *cc = (countContext *)args->context;
  for (unsigned q = 0; q < args->N; q++)
    if (args->valid[q] == -1) {
      cc->hits++;
      args->valid[q] = 0; /* rejected: the ray goes on */
    }
}

typedef struct {
  RTCScene scene;
  const pvCamera *cam;
  int next;          /* the next row (atomic) */
  long hits;         /* all threads' (atomic) */
} traceJob;

static void *traceRows(void *arg) {
  traceJob *job = arg;
  const pvCamera *cam = job->cam;
  long hits = 0;
  int y;
  while ((y = __atomic_fetch_add(&job->next, 1, __ATOMIC_RELAXED)) < cam->height)
    for (int x = 0; x < cam->width; x++) {
      double dir[3];
      struct RTCRayHit rh;
      countContext cc;
      pvCameraRay(cam, x + 0.5, y + 0.5, dir);
      memset(&rh, 0, sizeof rh);
      rh.ray.org_x = (float)cam->eye[0]; rh.ray.org_y = (float)cam->eye[1]; rh.ray.org_z = (float)cam->eye[2];
      rh.ray.dir_x = (float)dir[0]; rh.ray.dir_y = (float)dir[1]; rh.ray.dir_z = (float)dir[2];
      rh.ray.tnear = 0;
      rh.ray.tfar = 1e30f;
      rh.ray.mask = 0xffffffffu;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcInitIntersectContext(&cc.ctx);
      cc.hits = 0;
      rtcIntersect1(job->scene, &cc.ctx, &rh);
      hits += cc.hits;
    }
  __atomic_fetch_add(&job->hits, hits, __ATOMIC_RELAXED);
  return NULL;
}

/* The four corner points of face (a fixed index along axis ax) of the
   quad at (i,j,k): point indices in the quad's order around it. */
static void quadOf(const pvGrid *g, int ax, int i, int j, int k, unsigned v[4]) {
  static const int step[3][2][3] = {{{0, 1, 0}, {0, 0, 1}}, {{1, 0, 0}, {0, 0, 1}}, {{1, 0, 0}, {0, 1, 0}}};
  const int *a = step[ax][0], *b = step[ax][1];
  v[0] = (unsigned)PV_PIDX(g, i, j, k);
  v[1] = (unsigned)PV_PIDX(g, i + a[0], j + a[1], k + a[2]);
  v[2] = (unsigned)PV_PIDX(g, i + a[0] + b[0], j + a[1] + b[1], k + a[2] + b[2]);
  v[3] = (unsigned)PV_PIDX(g, i + b[0], j + b[1], k + b[2]);
}

int main(int argc, char **argv) {
  pvhConfig c;
  pvGrid *g = NULL;
  pvCamera cam;
  pvView v, local;
  int threads = argc > 2 ? atoi(argv[2]) : 1;
  char cfg[32];
  if (argc < 2 || threads < 1 || threads > PV_MAX_PROCS) {
    fprintf(stderr, "usage: embree_count CONFIG [THREADS 1..%d]\n", PV_MAX_PROCS);
    return 2;
  }
  pvWarnQuiet = 1;
  double t0 = pvClockWall();
  pvhConfigDefaults(&c);
  if (pvhConfigLoad(&c, argv[1]) || !c.xyz[0] || pvPlot3dReadGrid(c.xyz, c.block, &g, NULL)) {
    fprintf(stderr, "embree_count: %s: %s\n", argv[1], c.xyz[0] ? pvErrMsg() : "expected a [grid] xyz file");
    return 1;
  }
  v = c.view;
  if (!c.hasEye) pvViewFrame(&v, g);
  pvViewToGrid(&v, g, &local);
  if (pvCameraSet(&cam, &local)) { fprintf(stderr, "embree_count: %s\n", pvErrMsg()); return 1; }
  const int ni = g->ni, nj = g->nj, nk = g->nk;
  const long quads = (long)ni * (nj - 1) * (nk - 1) + (long)(ni - 1) * nj * (nk - 1) + (long)(ni - 1) * (nj - 1) * nk;
  double t1 = pvClockWall();

  /* ---- the BVH over every face as two triangles */
  snprintf(cfg, sizeof cfg, "threads=%d", threads);
  RTCDevice dev = rtcNewDevice(cfg);
  if (!dev) { fprintf(stderr, "embree_count: rtcNewDevice failed\n"); return 1; }
  RTCScene scene = rtcNewScene(dev);
  RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  float *vb = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                      pvGridPoints(g));
  unsigned *ib = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                         (size_t)(2 * quads));
  if (!vb || !ib) { fprintf(stderr, "embree_count: out of memory for %ld triangles\n", 2 * quads); return 1; }
  memcpy(vb, g->xyz, 3 * sizeof(float) * pvGridPoints(g));
  long t = 0;
  for (int ax = 0; ax < 3; ax++)
    for (int k = 0; k < nk - (ax != 2); k++)
      for (int j = 0; j < nj - (ax != 1); j++)
        for (int i = 0; i < ni - (ax != 0); i++) {
          unsigned q[4];
          quadOf(g, ax, i, j, k, q);
          ib[3 * t + 0] = q[0]; ib[3 * t + 1] = q[1]; ib[3 * t + 2] = q[2]; t++;
          ib[3 * t + 0] = q[0]; ib[3 * t + 1] = q[2]; ib[3 * t + 2] = q[3]; t++;
        }
  rtcSetGeometryIntersectFilterFunction(geom, countHit);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);
  double t2 = pvClockWall();

  /* ---- every hit of every pixel's ray */
  traceJob job = {scene, &cam, 0, 0};
  pthread_t th[PV_MAX_PROCS];
  for (int q = 1; q < threads; q++) pthread_create(&th[q], NULL, traceRows, &job);
  traceRows(&job);
  for (int q = 1; q < threads; q++) pthread_join(th[q], NULL);
  double t3 = pvClockWall();
  printf("{\"load_s\": %.6f, \"bvh_s\": %.6f, \"trace_s\": %.6f, \"hits\": %ld, \"triangles\": %ld, \"threads\": %d, "
         "\"width\": %d, \"height\": %d, \"embree\": \"%d.%d.%d\"}\n", t1 - t0, t2 - t1, t3 - t2, job.hits, t,
         threads, cam.width, cam.height, RTC_VERSION_MAJOR, RTC_VERSION_MINOR, RTC_VERSION_PATCH);
  rtcReleaseScene(scene);
  rtcReleaseDevice(dev);
  pvGridNix(g);
  return 0;
}
