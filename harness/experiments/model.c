/*
** model.c -- the scaling model of `pvolvis model` (harness/cli/cmd_model.c prints
** it): the image distribution's schedules over measured scanline costs
** (m_next, the static interleave and their MPI versions), and the
** data-parallel walk's rounds over a trace of every ray's walk through the
** k-layers of cells, with its forwarding cost from a measured ping-pong and
** its set-up and memory against replicating the grid, for grids scaled
** from the measured one.  The rules: docs/GUIDE.md, "The scaling model".
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "experiments.h"

/* ------------------------------------------- the image distribution */

double pvhModelDynamic(const double *c, int H, int p, const double *take, double *fin) {
  for (int w = 0; w < p; w++) fin[w] = 0;
  for (int y = 0; y < H; y++) {
    int best = 0;
    for (int w = 1; w < p; w++)
      if (fin[w] < fin[best]) best = w;
    fin[best] += take[best] + c[y];
  }
  double t = 0;
  for (int w = 0; w < p; w++) {
    fin[w] += take[w]; /* the take that finds no line */
    if (fin[w] > t) t = fin[w];
  }
  return t;
}

double pvhModelStatic(const double *c, int H, int p, double *fin) {
  for (int w = 0; w < p; w++) fin[w] = 0;
  for (int y = 0; y < H; y++) fin[y % p] += c[y];
  double t = 0;
  for (int w = 0; w < p; w++)
    if (fin[w] > t) t = fin[w];
  return t;
}

double pvhModelGather(long remoteLines, int p, int W, double rtt, double bw) {
  if (p < 2) return 0;
  double bytes = (double)remoteLines * ((double)W * 16 + PV_MODEL_ROW_OVERHEAD);
  return bytes / bw + (p - 1) * rtt;
}

double pvhModelMpiDynamic(const double *c, int H, int W, int p, double mnext, double rtt, double bw,
                          double *fin) {
  long remote = 0;
  for (int w = 0; w < p; w++) fin[w] = 0;
  for (int y = 0; y < H; y++) {
    int best = 0;
    for (int w = 1; w < p; w++)
      if (fin[w] < fin[best]) best = w;
    fin[best] += (best == 0 ? mnext : rtt) + c[y];
    if (best) remote++;
  }
  double t = 0;
  for (int w = 0; w < p; w++) {
    fin[w] += w == 0 ? mnext : rtt;
    if (fin[w] > t) t = fin[w];
  }
  return t + pvhModelGather(remote, p, W, rtt, bw);
}

double pvhModelMpiStatic(const double *c, int H, int W, int p, double rtt, double bw, double *fin) {
  double t = pvhModelStatic(c, H, p, fin);
  long remote = 0;
  for (int y = 0; y < H; y++) remote += y % p != 0;
  return t + pvhModelGather(remote, p, W, rtt, bw);
}

/* ------------------------------------------------ the ray trace */

/* Append a piece to the trace, growing it. */
static int tracePush(pvhDpTrace *tr, long *cap, int k, int entry) {
  if (tr->npiece == *cap) {
    long nc = *cap ? 2 * *cap : 4096;
    pvhDpPiece *q = realloc(tr->piece, (size_t)nc * sizeof *q);
    if (!q) return pvErrSet(PV_ERESOURCE, "model: out of memory for %ld trace pieces", nc);
    tr->piece = q;
    *cap = nc;
  }
  tr->piece[tr->npiece].k = k;
  tr->piece[tr->npiece].walls = 0;
  tr->piece[tr->npiece].entry = entry;
  tr->npiece++;
  return PV_OK;
}

/* Pixel (x, y)'s centre ray by the paper's walk (pvWalkPixel's, whatever
   sc's mode): the scalar engine's, the lane core's one lane in the
   paper's mode (pvSimdScalarRay, pvWalkPixel's bits; paper: sc in that
   mode), its crossings recorded (at most cap). */
static void paperRay(const pvContext *paper, int x, int y, pvWalkResult *ray, pvCrossing *rec, long cap,
                     long *nrec) {
  const pvItemBuffer *ib = paper->frame.ib;
  double dir[3];
  pvCameraRay(paper->frame.cam, x + 0.5, y + 0.5, dir);
  pvSimdScalarRay(paper, NULL, ib, (size_t)y * ib->width + x, paper->frame.cam->eye, dir, ray, rec, cap,
                  nrec);
}

int pvhDpTraceBuild(const pvContext *sc, pvhDpTrace *tr) {
  memset(tr, 0, sizeof *tr);
  if (sc->data->mb)
    return pvErrSet(
        PV_EUSAGE,
        "model: the data-parallel walk has one grid: expected one block, found a multi-block scene");
  const pvItemBuffer *ib = sc->frame.ib;
  const int W = ib->width, H = ib->height;
  const int ci = sc->data->grid->ni - 1, cj = sc->data->grid->nj - 1, ck = sc->data->grid->nk - 1;
  const size_t layer = (size_t)ci * cj;
  long cap = 0, rcap = 1024, scap = 1024;
  int rc = PV_OK;
  pvCrossing *rec = pvMalloc((size_t)rcap, sizeof *rec, "walk records");
  tr->start = pvMalloc((size_t)scap, sizeof *tr->start, "trace");
  if (!rec || !tr->start) {
    free(rec);
    free(tr->start);
    tr->start = NULL;
    return PV_ERESOURCE;
  }
  tr->ck = ck;
  tr->start[0] = 0;
  if (!(tr->cutWalls = pvCalloc((size_t)(ck > 0 ? ck : 1), sizeof(long), "trace"))) {
    free(rec);
    free(tr->start);
    tr->start = NULL;
    return PV_ERESOURCE;
  }
  pvContext paper = *sc; /* (the paper's walk: its mode) */
  paper.mode.intersect = PV_ISECT_PLANE;
  paper.mode.sampling = PV_SAMPLE_FACE;
  for (int y = 0; y < H && !rc; y++)
    for (int x = 0; x < W && !rc; x++) {
      pvWalkResult ray;
      long nrec = 0;
      paperRay(&paper, x, y, &ray, rec, rcap, &nrec);
      if (!ray.covered) continue;
      if (ray.walls > rcap) { /* the records did not hold them all: again, with room */
        free(rec);
        rcap = ray.walls;
        if (!(rec = pvMalloc((size_t)rcap, sizeof *rec, "walk records"))) {
          rc = PV_ERESOURCE;
          break;
        }
        paperRay(&paper, x, y, &ray, rec, rcap, &nrec);
      }
      if (tr->rays + 2 > scap) {
        long *q = realloc(tr->start, (size_t)(scap *= 2) * sizeof *q);
        if (!q) {
          rc = pvErrSet(PV_ERESOURCE, "model: out of memory for the trace");
          break;
        }
        tr->start = q;
      }
      /* where the ray is after each record: the cell entered (an entry;
         the next record, its exit, names the same cell), or across the
         face left (an exit; out of the grid at its boundary); a record
         whose cell is not where the ray is, is an entry.  A piece begins
         wherever the k-layer changes. */
      long cell = -1; /* the ray's cell, -1 out of the grid */
      for (long r = 0; r < nrec && !rc; r++) {
        const long c = (long)rec[r].cell;
        const int isEntry = r == 0 || cell < 0 || c != cell;
        const int kc = (int)((size_t)c / layer);
        if (isEntry) {
          if (tr->npiece == tr->start[tr->rays] || tr->piece[tr->npiece - 1].k != kc)
            rc = tracePush(tr, &cap, kc, 1);
          cell = c;
        }
        if (rc) break;
        tr->piece[tr->npiece - 1].walls++;
        tr->walls++;
        if (x % PVH_DP_CUT_STRIDE == 0 && y % PVH_DP_CUT_STRIDE == 0) tr->cutWalls[kc]++;
        if (isEntry) continue;
        /* an exit of `cell` through rec.face: the neighbour, or out */
        int i = (int)((size_t)c % ci), j = (int)((size_t)c / ci % cj), k = kc;
        if (pvCellAcross(rec[r].face, ci, cj, ck, &i, &j, &k)) {
          cell = -1;
          continue;
        }
        cell = (long)((size_t)i + (size_t)ci * ((size_t)j + (size_t)cj * k));
        if (k != kc) rc = tracePush(tr, &cap, k, 0);
      }
      if (rc) break;
      tr->lost += ray.lost;
      tr->stuck += ray.stuck;
      tr->start[++tr->rays] = tr->npiece;
    }
  free(rec);
  if (rc) {
    pvhDpTraceNix(tr);
    return rc;
  }
  return PV_OK;
}

void pvhDpTraceNix(pvhDpTrace *tr) {
  free(tr->cutWalls);
  free(tr->start);
  free(tr->piece);
  memset(tr, 0, sizeof *tr);
}

/* ------------------------------------------------------ the rounds */

int pvhDpSlabK0(int r, int ranks, int ck) { return (int)((long)r * ck / ranks); }

/* ceil(log2 p): the steps of a binomial-tree collective. */
static int treeSteps(int p) {
  int s = 0;
  while ((1 << s) < p) s++;
  return s;
}

int pvhDpSimulate(const pvhDpTrace *tr, int P, const pvhDpCosts *k, const int *cut, pvhDpSim *out) {
  memset(out, 0, sizeof *out);
  if (P < 1 || P > PV_MAX_PROCS || P > tr->ck)
    return pvErrSet(PV_EUSAGE, "model: %d ranks for a grid of %d cells in k: expected 1 to %d", P, tr->ck,
                    tr->ck < PV_MAX_PROCS ? tr->ck : PV_MAX_PROCS);
  int *owner = pvMalloc((size_t)tr->ck, sizeof(int), "slab owners");
  if (!owner) return PV_ERESOURCE;
  if (cut)
    memcpy(out->cut, cut, (size_t)(P + 1) * sizeof *cut);
  else if (P > 1 && tr->cutWalls)
    pvhDpCutWalls(tr->cutWalls, tr->ck, P, out->cut);
  else
    pvhDpCutEqual(tr->ck, P, out->cut);
  for (int r = 0; r < P; r++) {
    for (int q = out->cut[r]; q < out->cut[r + 1]; q++) owner[q] = r;
    if (out->cut[r + 1] - out->cut[r] > out->maxSlab) out->maxSlab = out->cut[r + 1] - out->cut[r];
  }
  /* the rounds: a ray starts in the round its slab's rank takes it up
     (PVH_DP_START_PER_THREAD new rays a round, in scan order, one thread a
     rank), and its n-th segment (its walk in one slab between two
     forwards) is walked n rounds later */
  long R = 1, *begin = pvCalloc((size_t)(tr->rays ? tr->rays : 1), sizeof(long), "ray starts"),
       *started = pvCalloc((size_t)P, sizeof(long), "ray starts");
  if (!begin || !started) {
    free(owner);
    free(begin);
    free(started);
    return PV_ERESOURCE;
  }
  for (long ray = 0; ray < tr->rays; ray++) {
    if (tr->start[ray] == tr->start[ray + 1]) continue;
    const int first = owner[tr->piece[tr->start[ray]].k];
    begin[ray] = started[first]++ / PVH_DP_START_PER_THREAD;
    long seg = 1;
    for (long q = tr->start[ray] + 1; q < tr->start[ray + 1]; q++)
      seg += owner[tr->piece[q].k] != owner[tr->piece[q - 1].k];
    if (begin[ray] + seg > R) R = begin[ray] + seg;
  }
  free(started);
  long *walls = pvCalloc((size_t)R * P, sizeof(long), "round work");
  long *sent = pvCalloc((size_t)R * P, sizeof(long), "round batches");
  unsigned char *pair = pvCalloc((size_t)R * P * P, 1, "round batches");
  long *finished = pvCalloc((size_t)P, sizeof(long), "finished rays");
  int rc = PV_ERESOURCE;
  if (!walls || !sent || !pair || !finished) goto done;
  for (long ray = 0; ray < tr->rays; ray++) {
    long round = begin[ray];
    long q0 = tr->start[ray], q1 = tr->start[ray + 1];
    if (q0 == q1) continue;
    int at = owner[tr->piece[q0].k];
    for (long q = q0; q < q1; q++) {
      const pvhDpPiece *pc = &tr->piece[q];
      const int o = owner[pc->k];
      if (o != at) {
        /* forwarded from `at` at the end of this round to o */
        out->forwarded++;
        if (pc->entry)
          out->reentries++;
        else
          out->crossings[o < at ? o : at]++;
        sent[round * P + at]++;
        pair[(round * P + at) * P + o] = 1;
        round++;
        at = o;
      }
      walls[round * P + at] += pc->walls;
    }
    finished[at]++;
  }
  const double lat = 0.5 * k->rtt * treeSteps(P);
  for (long r = 0; r < R; r++) {
    long most = 0, mostSent = 0;
    for (int a = 0; a < P; a++) {
      if (walls[r * P + a] > most) most = walls[r * P + a];
      if (sent[r * P + a] > mostSent) mostSent = sent[r * P + a];
      for (int b = 0; b < P; b++) out->batches += pair[(r * P + a) * P + b];
    }
    out->work_s += (double)most * k->wall_s;
    out->maxWalls += most;
    /* every round ends with its exchange: the counts (all-to-all), the
       rays left (all-reduce) and the batches (all-to-all-v) */
    out->exchange_s += 3 * lat + (double)mostSent * k->stateBytes / k->bw;
  }
  for (int a = 0; a < P; a++)
    for (long r = 0; r < R; r++) out->totalWalls += walls[r * P + a];
  out->rounds = R;
  out->ranks = P;
  out->stateBytes = out->forwarded * (long)k->stateBytes;
  /* the gather on rank 0: counters, then the finished pixels of the others */
  long remote = 0;
  for (int a = 1; a < P; a++) remote += finished[a];
  out->gather_s = P > 1 ? 3 * lat + (double)remote * k->pixelBytes / k->bw : 0;
  out->walk_s = out->work_s + out->exchange_s + out->gather_s;
  out->balance = out->maxWalls ? (double)out->totalWalls / ((double)P * out->maxWalls) : 1;
  rc = PV_OK;
done:
  free(owner);
  free(begin);
  free(walls);
  free(sent);
  free(pair);
  free(finished);
  return rc;
}

/* -------------------------------------------- fits and predictions */

double pvhFitLine(const double *x, const double *y, int n, double *a, double *b) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int q = 0; q < n; q++) {
    sx += x[q];
    sy += y[q];
    sxx += x[q] * x[q];
    sxy += x[q] * y[q];
  }
  const double d = n * sxx - sx * sx;
  if (n < 2 || !(fabs(d) > 1e-12 * (sxx * n + 1))) {
    *a = *b = NAN;
    return NAN;
  }
  *b = (n * sxy - sx * sy) / d;
  *a = (sy - *b * sx) / n;
  double worst = 0;
  for (int q = 0; q < n; q++) {
    double f = *a + *b * x[q], e = y[q] != 0 ? fabs(f - y[q]) / fabs(y[q]) : fabs(f);
    if (e > worst) worst = e;
  }
  return worst;
}

void pvhDpScaleDims(const int dims[3], double s, double out[3]) {
  for (int a = 0; a < 3; a++) out[a] = (dims[a] - 1) * s + 1;
}

void pvhDpPredict(const pvhDpInputs *in, const pvhDpSim *sim, double s, double repWalk_s, pvhDpPoint *pt) {
  double d[3];
  const int P = sim->ranks;
  pvhDpScaleDims(in->dims, s, d);
  const double N = d[0] * d[1] * d[2], layer = d[0] * d[1];
  const double cellsK = d[2] - 1;
  /* the largest slab: ceil of its cells, and its shared layer of points */
  const double held = P > 1 ? layer * (ceil(cellsK * sim->maxSlab / (in->dims[2] - 1)) + 1) : N;
  const double faces = in->faces * s * s, s2 = s * s;
  const int steps = treeSteps(P);
  memset(pt, 0, sizeof *pt);
  pt->scale = s;
  pt->ranks = P;
  pt->points = N;
  pt->heldPoints = held;
  /* the data distribution: its slab read and set up, every rank's
     boundary faces to every other, the item buffer of all of them */
  pt->dataSetup_s =
      in->setupPerPoint_s * held + in->itembuf_s * s2 +
      (P > 1 ? faces * in->faceBytes * (double)(P - 1) / P / in->bw + steps * 0.5 * in->rtt : 0);
  pt->dataWalk_s = s * sim->work_s + sim->exchange_s + sim->gather_s;
  pt->data_s = pt->dataSetup_s + pt->dataWalk_s;
  /* replicating: every rank the whole grid, rank 0's read broadcast */
  pt->repSetup_s = in->setupPerPoint_s * N + in->itembuf_s * s2 +
                   (P > 1 ? N * in->bcastBytes * steps / in->bw + steps * 0.5 * in->rtt : 0);
  pt->repWalk_s = repWalk_s;
  pt->rep_s = pt->repSetup_s + pt->repWalk_s;
  /* memory: the fitted rank (fixed + per point held) and the faces beyond
     the measured grid's (every rank holds them all) */
  const double extraFaces = in->faces * (s2 - 1) * in->faceBytes / 1024.0;
  pt->dataMem_kib = in->memFixed_kib + in->memPerPoint_kib * held + extraFaces;
  pt->repMem_kib = in->memFixed_kib + in->memPerPoint_kib * N + extraFaces;
  pt->dataFits = pt->dataMem_kib <= in->machine_kib;
  pt->repFits = pt->repMem_kib <= in->machine_kib;
}

int pvhDpRanksToFit(const pvhDpInputs *in, double s, int maxRanks) {
  double d[3];
  pvhDpScaleDims(in->dims, s, d);
  const double N = d[0] * d[1] * d[2], layer = d[0] * d[1], cellsK = d[2] - 1;
  const double extraFaces = in->faces * (s * s - 1) * in->faceBytes / 1024.0;
  for (int P = 1; P <= maxRanks && P <= cellsK; P++) {
    /* the largest slab the walls' cut may make (its cap) */
    const double held = P > 1 ? layer * (ceil(PVH_DP_CUT_LAYERS_MAX * cellsK / P) + 1) : N;
    if (in->memFixed_kib + in->memPerPoint_kib * held + extraFaces <= in->machine_kib) return P;
  }
  return -1;
}
