/*
** hardcaserun.c -- the runner of the hard cases (hardcase.c): it walks every
** ray of a case's view, traces it through Embree's triangles (harness/reference/),
** compares it with the case's analytic truth where it has one, and judges
** the outcome against the case's expectation.  What is counted:
** docs/DESIGN.md, "harness/experiments/hardcaserun.c".
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hardcase.h"
#include "pvref.h"

/* A colour (or opacity) difference from Embree's beyond this is a
   mismatch. */
#define PVH_HC_COLOUR_TOL 1e-3

/* ------------------------------------------------------------ truth */

/* The cell m of monotone table tab[0..n-1] holding c and the fraction fr
   along it; 0 if c is outside the table (beyond rounding). */
static int locate(const double *tab, int n, double c, int *m, double *fr) {
  double lo = fmin(tab[0], tab[n - 1]), hi = fmax(tab[0], tab[n - 1]);
  double tol = 1e-12 * (fabs(lo) + fabs(hi)) + 1e-12 * (hi - lo);
  if (!(c >= lo - tol && c <= hi + tol)) return 0;
  int q = 0;
  while (q < n - 2 && (tab[q + 1] - c) * (tab[q + 1] - tab[q]) < 0) q++;
  *m = q;
  *fr = (c - tab[q]) / (tab[q + 1] - tab[q]);
  if (*fr < 0) *fr = 0;
  if (*fr > 1) *fr = 1;
  return 1;
}

typedef struct {
  double t;
  int axis, plane;
} truthX;

static int truthCmp(const void *pa, const void *pb) {
  const truthX *a = pa, *b = pb;
  return a->t < b->t ? -1 : a->t > b->t;
}

/* The point's coordinates in the truth's tables. */
static void truthCoords(const built *b, const double E[3], const double D[3], double t, double c[3]) {
  if (b->truth == TRUTH_WORLD)
    for (int a = 0; a < 3; a++) c[a] = E[a] + t * D[a];
  else {
    c[0] = D[0] / D[2];
    c[1] = D[1] / D[2];
    c[2] = t * D[2];
  }
}

/* The composited colour of the ray E + t D by the faithful walk's rule
   (face crossings, each valued bilinearly on its face, weighted by the
   distance from the previous one; the entry weighs 0), from the crossings
   in closed form.  Returns 0 if the ray misses the grid. */
static int truthRay(const built *b, const pvContext *sc, const double E[3], const double D[3], double rgb[3],
                    double *alpha) {
  truthX x[3 * TRUTH_MAXN];
  int nx = 0;
  rgb[0] = rgb[1] = rgb[2] = 0;
  *alpha = 0;
  for (int a = 0; a < 3; a++) {
    if (b->truth == TRUTH_PROJ && a < 2) continue; /* X/Z and Y/Z are constant along the ray */
    double da = b->truth == TRUTH_WORLD ? D[a] : D[2], ea = b->truth == TRUTH_WORLD ? E[a] : 0;
    if (da == 0) continue;
    for (int q = 0; q < b->n[a]; q++) {
      double t = (b->tab[a][q] - ea) / da, c[3];
      int m, inside = 1;
      double fr;
      if (!(t > 0)) continue;
      truthCoords(b, E, D, t, c);
      for (int o = 0; o < 3; o++)
        if (o != a && !locate(b->tab[o], b->n[o], c[o], &m, &fr)) inside = 0;
      if (inside) {
        x[nx].t = t;
        x[nx].axis = a;
        x[nx].plane = q;
        nx++;
      }
    }
  }
  if (nx == 0) return 0;
  qsort(x, (size_t)nx, sizeof *x, truthCmp);
  const pvGrid *g = sc->data->grid;
  double T = 1;
  for (int q = 1; q < nx; q++) {
    double c[3], mid[3], fr[3];
    int m[3];
    truthCoords(b, E, D, 0.5 * (x[q - 1].t + x[q].t), mid);
    for (int a = 0; a < 3; a++)
      if (!locate(b->tab[a], b->n[a], mid[a], &m[a], &fr[a]))
        return 1; /* left the grid: cannot, it is convex */
    if (sc->data->cellBlank && sc->data->cellBlank[PV_CIDX(g, m[0], m[1], m[2])]) continue;
    /* the face crossed: on plane x[q].plane of x[q].axis */
    truthCoords(b, E, D, x[q].t, c);
    for (int a = 0; a < 3; a++) locate(b->tab[a], b->n[a], c[a], &m[a], &fr[a]);
    int A = x[q].axis, ua = A == 0 ? 1 : 0, va = A == 2 ? 1 : 2;
    int base[3] = {m[0], m[1], m[2]};
    base[A] = x[q].plane;
    double u = fr[ua], v = fr[va];
    int o[4][3];
    for (int r = 0; r < 4; r++) {
      o[r][0] = base[0];
      o[r][1] = base[1];
      o[r][2] = base[2];
      if (r == 1 || r == 2) o[r][ua]++;
      if (r >= 2) o[r][va]++;
    }
    const float *fv = sc->data->field->v;
    double val = (1 - u) * (1 - v) * fv[PV_PIDX(g, o[0][0], o[0][1], o[0][2])] +
                 u * (1 - v) * fv[PV_PIDX(g, o[1][0], o[1][1], o[1][2])] +
                 u * v * fv[PV_PIDX(g, o[2][0], o[2][1], o[2][2])] +
                 (1 - u) * v * fv[PV_PIDX(g, o[3][0], o[3][1], o[3][2])];
    double w = (x[q].t - x[q - 1].t) / sc->mode.unit, col[3], sigma;
    if (!(w > 0)) continue;
    pvTransferEval(sc->tf, val, col, &sigma);
    if (!(sigma > 0)) continue;
    double ta = T * -expm1(-sigma * w);
    for (int a = 0; a < 3; a++) rgb[a] += ta * col[a];
    T -= ta;
  }
  *alpha = 1 - T;
  return 1;
}

/* ------------------------------------------------------------ runner */

static int finite4(const double rgb[3], double a) {
  return isfinite(rgb[0]) && isfinite(rgb[1]) && isfinite(rgb[2]) && isfinite(a);
}

int pvhHardCaseTransfer(pvTransfer *tf) {
  memset(tf, 0, sizeof *tf);
  return pvTransferParse(tf, "0.5 0.1 0.2 1, 1.2 0.1 1 0.3, 2.1 1 0.3 0.1", "0.5 0.05, 1.5 0.4, 2.1 0.2",
                         "hard case");
}

void pvhHardCaseContext(pvContext *sc, pvSceneData *sd, const pvGrid *g, const pvField *f,
                        const pvFacePlanes *fp, const pvItemBuffer *ib, const pvCamera *cam,
                        const pvTransfer *tf, const uint8_t *blank, const pvFaceModel *fm) {
  double d = 0;
  pvContextDefaults(sc);
  memset(sd, 0, sizeof *sd);
  sd->grid = g;
  sd->field = f;
  sd->planes = fp;
  sd->cellBlank = blank;
  sd->model = fm;
  sc->data = sd;
  sc->frame.ib = ib;
  sc->frame.cam = cam;
  sc->tf = tf;
  for (int a = 0; a < 3; a++)
    if (g->bmax[a] > g->bmin[a]) d += (g->bmax[a] - g->bmin[a]) * (g->bmax[a] - g->bmin[a]);
  sc->mode.unit = d > 0 ? 0.05 * sqrt(d) : 1;
  const long cells = (long)pvGridCells(g);
  sc->stepBound =
      PV_WALK_STEP_FACTOR * cells > PV_WALK_STEP_FLOOR ? PV_WALK_STEP_FACTOR * cells : PV_WALK_STEP_FLOOR;
}

int pvhHardCaseRun(int q, int intersect, pvhHardResult *res) {
  return pvhHardCaseRunEngine(q, intersect, PV_ENGINE_SCALAR, res);
}

int pvhHardCaseRunEngine(int q, int intersect, int engine, pvhHardResult *res) {
  const pvhHardCase *hc = pvhHardCaseGet(q);
  pvGrid *g = NULL;
  pvField *f = NULL;
  pvFacePlanes *fp = NULL;
  pvFacePlanesD *fpd = NULL;
  pvFaceModel *fm = NULL;
  pvItemBuffer *ib = NULL;
  uint8_t *blank = NULL;
  pvrFaceBVH *ref = NULL;
  pvCrossing *rec = NULL;
  uint8_t *badRays = NULL;
  pvBadCells bad;
  pvCellQuality cq;
  pvrPath path;
  pvCamera cam;
  pvTransfer tf;
  pvPreint pi;
  pvContext sc;
  pvSceneData sd; /* what sc.data points at */
  pvView v;
  built b;
  int rc;
  long cap = 1 << 14;
  pvFwtFrame *fw = NULL;

  memset(res, 0, sizeof *res);
  memset(&bad, 0, sizeof bad);
  pvrPathInit(&path);
  if (!hc) return pvErrSet(PV_EINTERNAL, "hard case %d does not exist", q);
  if (engine != PV_ENGINE_SCALAR && (engine != PV_ENGINE_SIMD_FLOAT || intersect != PV_ISECT_WATERTIGHT))
    return pvErrSet(PV_EUSAGE,
                    "hard cases: engine %s with intersect %s: expected engine scalar, or simd-float with "
                    "intersect watertight (the default mode, pre-integrated)",
                    pvEngineName(engine), pvIntersectName((pvIntersect)intersect));
  res->name = hc->name;
  res->imageFinite = 1;
  if ((rc = pvhHardCaseBuildTruth(q, &b))) return rc;
  g = b.g;
  f = b.f;
  v = b.v;
  res->hasTruth = b.truth != TRUTH_NONE && engine == PV_ENGINE_SCALAR;
  if ((rc = pvFacePlanesNew(g, &fp))) goto out;
  if (intersect == PV_ISECT_PLANE_DOUBLE && (rc = pvFacePlanesDNew(g, &fpd))) goto out;
  if (intersect == PV_ISECT_WATERTIGHT && (rc = pvFaceModelNew(g, PV_FACE_PLANAR_TOL, &fm))) goto out;
  {
    pvView local;
    pvViewToGrid(&v, g, &local);
    if ((rc = pvCameraSet(&cam, &local))) goto out;
  }
  if ((rc = pvItemBufferBuild(g, fp, fm, &cam, 1, 0, &ib))) goto out;
  if (g->iblank && pvCellBlankNew(g, &blank)) {
    rc = PV_ERESOURCE;
    goto out;
  }
  /* the grid check, and the rays through its bad cells */
  if ((rc = pvCellQualityCheck(g, blank, 0, &cq, NULL))) goto out;
  res->bad = cq.bad;
  if (cq.bad &&
      ((rc = pvBadCellsAdd(&bad, g, blank, cq.hand)) || (rc = pvBadRaysNew(&bad, &cam, 1, &badRays))))
    goto out;
  if ((rc = pvrFaceBVHNew(g, PVR_DIAG_AC, &ref))) goto out;
  if (!(rec = pvMalloc((size_t)cap, sizeof *rec, "hard case crossings"))) {
    rc = PV_ERESOURCE;
    goto out;
  }
  if ((rc = pvhHardCaseTransfer(&tf))) goto out;
  pvhHardCaseContext(&sc, &sd, g, f, fp, ib, &cam, &tf, blank, fm);
  sd.planesD = fpd;
  sc.mode.intersect = (pvIntersect)intersect;
  if (engine == PV_ENGINE_SIMD_FLOAT) { /* the default mode, walked by the float engine (simdfwt.c) */
    pvPreintBuild(&pi, &tf);
    sc.preint = &pi;
    sc.mode.sampling = PV_SAMPLE_PREINT;
    sc.mode.engine = PV_ENGINE_SIMD_FLOAT;
  }
  if (engine == PV_ENGINE_SIMD_FLOAT && (rc = pvFwtFrameNew(&sc, PV_FWT_AUTO, &fw))) goto out;
  for (int y = 0; y < v.height; y++)
    for (int x = 0; x < v.width; x++) {
      pvWalkResult ray;
      long nrec;
      double dir[3], rgb[3], alpha;
      pvrRayCmp cmp;
      size_t p = (size_t)y * v.width + x;
      pvCameraRay(&cam, x + 0.5, y + 0.5, dir);
      if (fw)
        pvFwtPixelRecord(&sc, fw, x, y, &ray, rec, cap, &nrec);
      else if (pvSimdWalks(&sc)) /* the scalar engine's walk: the lane core's one lane */
        pvSimdScalarRay(&sc, NULL, ib, p, cam.eye, dir, &ray, rec, cap, &nrec);
      else if (pvContextFaithful(&sc))
        pvWalkPixel(&sc, x, y, &ray, rec, cap, &nrec);
      else
        pvWalkModesRay(&sc, ib, p, cam.eye, dir, &ray, rec, cap, &nrec);
      if ((rc = pvrTraceRay(ref, cam.eye, dir, &path))) goto out;
      pvrShadePath(&sc, &path, cam.eye, dir, rgb, &alpha);
      if (fw) { /* pre-integrated: the colour the scalar watertight walk's in the same mode (Embree's
                   path and the truth are composited face by face); the old walk, pvWalkModesRay, an
                   engine apart from the lanes (lanewt.h) the float engine and its hand-offs walk */
        pvWalkResult sr;
        pvWalkModesRay(&sc, ib, p, cam.eye, dir, &sr, NULL, 0, NULL);
        for (int a = 0; a < 3; a++) rgb[a] = sr.rgb[a];
        alpha = sr.alpha;
      }
      if ((rc = pvrCompareRay(g, &ray, rec, nrec < cap ? nrec : cap, &path, &cmp, NULL))) goto out;
      res->rays++;
      if (cmp.cls != PVR_UNCOVERED) {
        res->covered++;
        if (badRays && badRays[p])
          res->raysBad++;
        else {
          res->good++;
          res->goodDisagree += cmp.cls != PVR_MATCH && cmp.cls != PVR_TIE;
          res->goodLost += ray.lost || cmp.cls == PVR_LOST;
        }
      }
      if (ray.stuck) res->stuck++;
      if (ray.lost || cmp.cls == PVR_LOST) res->lost++;
      if (cmp.cls == PVR_TIE) res->ties++;
      if (cmp.cls != PVR_MATCH && cmp.cls != PVR_UNCOVERED && cmp.cls != PVR_TIE) {
        res->disagree++;
        if (res->firstX < 0 || res->disagree == 1) {
          res->firstX = x;
          res->firstY = y;
          res->firstClass = pvrClassName(cmp.cls);
        }
      }
      if (!finite4(ray.rgb, ray.alpha)) res->imageFinite = 0;
      double dmax = fabs(ray.alpha - alpha);
      for (int a = 0; a < 3; a++)
        if (fabs(ray.rgb[a] - rgb[a]) > dmax) dmax = fabs(ray.rgb[a] - rgb[a]);
      if (!(dmax <= PVH_HC_COLOUR_TOL) && finite4(rgb, alpha)) res->colourMismatch++;
      if (dmax > res->maxColourDiff && isfinite(dmax)) res->maxColourDiff = dmax;
      if (res->hasTruth) {
        double trgb[3], ta;
        truthRay(&b, &sc, cam.eye, dir, trgb, &ta);
        double e = fabs(ray.alpha - ta);
        for (int a = 0; a < 3; a++)
          if (fabs(ray.rgb[a] - trgb[a]) > e) e = fabs(ray.rgb[a] - trgb[a]);
        if (!(e <= PVH_HC_COLOUR_TOL)) res->truthMismatch++;
        if (!(e <= res->maxTruthDiff)) res->maxTruthDiff = e;
      }
    }
  long maxLost = intersect == PV_ISECT_PATCH && hc->maxLostPatch != -2 ? hc->maxLostPatch : hc->maxLost;
  long maxDisagree = hc->maxDisagree;
  if (maxLost == -2) maxLost = -1; /* the paper's walk: reported only */
  if (intersect == PV_ISECT_WATERTIGHT) {
    maxLost = hc->maxLost == -1 ? -1 : 0;
    maxDisagree = hc->wtDisagree < 0 ? -1 : (long)floor(hc->wtDisagree * res->covered);
  }
  res->goodAgreement = res->good ? 1.0 - (double)res->goodDisagree / res->good : 1.0;
  if (hc->goodAgree > 0) {
    /* a grid with bad cells: the check must name them; the watertight
       walk is judged on the rays that avoid them */
    const int wt = intersect == PV_ISECT_WATERTIGHT;
    res->maxLost = -1;
    res->maxDisagree = wt ? (long)floor((1 - hc->goodAgree) * res->good) : -1;
    res->pass = res->bad == hc->expectBad && (hc->maxStuck < 0 || res->stuck <= hc->maxStuck) &&
                res->imageFinite && res->covered >= hc->minCovered && res->good > 0 &&
                (!wt || (res->goodDisagree <= res->maxDisagree && res->goodLost == 0));
    goto out;
  }
  res->maxLost = maxLost;
  res->maxDisagree = maxDisagree;
  res->pass =
      (hc->expectBad < 0 || res->bad == hc->expectBad) && (maxLost < 0 || res->lost <= maxLost) &&
      (hc->maxStuck < 0 || res->stuck <= hc->maxStuck) && (maxDisagree < 0 || res->disagree <= maxDisagree) &&
      (hc->maxColour < 0 || (res->hasTruth ? res->truthMismatch : res->colourMismatch) <= hc->maxColour) &&
      res->imageFinite && res->covered >= hc->minCovered;
out:
  pvFwtFrameNix(fw);
  free(badRays);
  pvBadCellsFree(&bad);
  pvrPathFree(&path);
  free(rec);
  pvrFaceBVHNix(ref);
  free(blank);
  pvItemBufferNix(ib);
  pvFaceModelNix(fm);
  pvFacePlanesDNix(fpd);
  pvFacePlanesNix(fp);
  pvFieldNix(f);
  pvGridNix(g);
  return rc;
}
