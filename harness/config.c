/*
** config.c -- the INI config files (read with inih): one table of every
** section and key, its type, its range and where it goes.  Unknown
** sections or keys, and values of the wrong type or out of range, are
** errors naming the file, section and key, what was expected and what
** was found.  Relative data paths are taken from the config's folder.
*/
#include <ctype.h>
#include <errno.h>
#include <ini.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"

typedef enum { K_STR, K_PATH, K_INT, K_DOUBLE, K_VEC3, K_WEIGHT, K_FUNC, K_DIMS, K_CHOICE } kType;

typedef struct {
  const char *section, *key;
  kType type;
  size_t off, size;   /* where in pvhConfig, and its size (strings) */
  double lo, hi;      /* range for numbers */
  const char *choices; /* K_CHOICE: '|'-separated */
} kDef;

#define F(m) offsetof(pvhConfig, m), sizeof(((pvhConfig *)0)->m)
static const kDef keys[] = {
  {"grid", "xyz", K_PATH, F(xyz), 0, 0, NULL},
  {"grid", "q", K_PATH, F(q), 0, 0, NULL},
  {"grid", "function", K_FUNC, F(function), 0, 0, NULL},
  {"grid", "gamma", K_DOUBLE, F(gamma), 1.0000001, 3, NULL},
  {"grid", "block", K_INT, F(block), 0, 1e6, NULL},
  {"grid", "fallback", K_CHOICE, F(fallback), 0, 0, "none|synthetic"},
  {"grid", "dims", K_DIMS, F(dims), 0, 0, NULL},
  {"view", "eye", K_VEC3, F(view.eye), 0, 0, NULL},
  {"view", "center", K_VEC3, F(view.center), 0, 0, NULL},
  {"view", "up", K_VEC3, F(view.up), 0, 0, NULL},
  {"view", "fov", K_DOUBLE, F(view.fov), 1e-3, 179, NULL},
  {"view", "width", K_INT, F(view.width), 1, 16384, NULL},
  {"view", "height", K_INT, F(view.height), 1, 16384, NULL},
  {"transfer", "colour", K_STR, F(colour), 0, 0, NULL},
  {"transfer", "opacity", K_STR, F(opacity), 0, 0, NULL},
  {"render", "weighting", K_WEIGHT, F(weighting), 0, 0, NULL},
  {"render", "unit", K_DOUBLE, F(unit), 1e-12, 1e12, NULL},
  {"render", "threads", K_INT, F(threads), 1, PV_MAX_PROCS, NULL},
  {"sweep", "procs", K_STR, F(procs), 0, 0, NULL},
  {"sweep", "reps", K_INT, F(reps), 1, 1000, NULL},
  {"sweep", "backend", K_CHOICE, F(backend), 0, 0, "threads|mpi"},
  {"sweep", "distribution", K_CHOICE, F(distribution), 0, 0, "dynamic|static"},
  {"sweep", "table", K_INT, F(table), 0, 3, NULL},
  {"validate", "diagonal", K_CHOICE, F(diagonal), 0, 0, "ac|bd"},
};
#undef F

void pvhConfigDefaults(pvhConfig *c) {
  memset(c, 0, sizeof *c);
  strcpy(c->name, "default");
  strcpy(c->function, "mach");
  c->gamma = PV_GAMMA_DEFAULT;
  c->dims[0] = 40; c->dims[1] = 32; c->dims[2] = 32;
  c->view.fov = PV_FOV_DEFAULT;
  c->view.width = PV_WIDTH_DEFAULT;
  c->view.height = PV_HEIGHT_DEFAULT;
  c->view.up[2] = 1;
  c->weighting = PV_WEIGHT_DISTANCE;
  strcpy(c->procs, "1-2");
  c->reps = 3;
  strcpy(c->backend, "threads");
  strcpy(c->distribution, "dynamic");
}

typedef struct {
  pvhConfig *c;
  const char *path;
  char dir[PV_PATH_MAX];
  int rc;
  int eye, center, up;
} loadCtx;

static int parseDoubles(const char *v, double *out, int n) {
  const char *p = v;
  for (int q = 0; q < n; q++) {
    char *end;
    errno = 0;
    out[q] = strtod(p, &end);
    if (end == p || errno || !isfinite(out[q])) return -1;
    p = end;
    while (isspace((unsigned char)*p) || *p == ',') p++;
  }
  return *p ? -1 : 0;
}

static int handler(void *user, const char *section, const char *name, const char *value) {
  loadCtx *L = user;
  const kDef *d = NULL;
  int sectionKnown = 0;
  for (size_t q = 0; q < sizeof keys / sizeof keys[0]; q++) {
    if (!strcmp(keys[q].section, section)) {
      sectionKnown = 1;
      if (name && !strcmp(keys[q].key, name)) d = &keys[q];
    }
  }
  if (!sectionKnown) {
    L->rc = pvErrSet(PV_ECONFIG, "%s: unknown section [%s]: expected one of [grid] [view] [transfer] [render] [sweep] [validate]",
                     L->path, section);
    return 0;
  }
  if (!name) return 1; /* a section header alone */
  if (!d) {
    char known[512] = "";
    for (size_t q = 0; q < sizeof keys / sizeof keys[0]; q++)
      if (!strcmp(keys[q].section, section)) { strcat(known, " "); strcat(known, keys[q].key); }
    L->rc = pvErrSet(PV_ECONFIG, "%s: [%s] unknown key '%s': expected one of%s", L->path, section, name, known);
    return 0;
  }
  char *dst = (char *)L->c + d->off;
  switch (d->type) {
  case K_STR:
    if (strlen(value) >= d->size) goto toolong;
    strcpy(dst, value);
    break;
  case K_PATH:
    if (!*value) { dst[0] = 0; break; }
    if (value[0] == '/' || !L->dir[0]) {
      if (strlen(value) >= d->size) goto toolong;
      strcpy(dst, value);
    } else {
      if (strlen(L->dir) + strlen(value) + 2 >= d->size) goto toolong;
      sprintf(dst, "%s/%s", L->dir, value);
    }
    break;
  case K_FUNC: {
    pvFunction f;
    if (pvFunctionParse(value, &f) != PV_OK) {
      L->rc = pvErrSet(PV_ECONFIG, "%s: [%s] %s: %s", L->path, section, name, pvErrMsg());
      return 0;
    }
    if (strlen(value) >= d->size) goto toolong;
    strcpy(dst, value);
    break;
  }
  case K_INT: {
    char *end;
    errno = 0;
    long v = strtol(value, &end, 10);
    if (end == value || *end || errno) {
      L->rc = pvErrSet(PV_ECONFIG, "%s: [%s] %s: expected an integer, found '%s'", L->path, section, name, value);
      return 0;
    }
    if (v < d->lo || v > d->hi) {
      L->rc = pvErrSet(PV_ECONFIG, "%s: [%s] %s: %ld out of range: expected %g to %g", L->path, section, name, v, d->lo, d->hi);
      return 0;
    }
    *(int *)dst = (int)v;
    break;
  }
  case K_DOUBLE: {
    double v;
    if (parseDoubles(value, &v, 1)) {
      L->rc = pvErrSet(PV_ECONFIG, "%s: [%s] %s: expected a number, found '%s'", L->path, section, name, value);
      return 0;
    }
    if (v < d->lo || v > d->hi) {
      L->rc = pvErrSet(PV_ECONFIG, "%s: [%s] %s: %g out of range: expected %g to %g", L->path, section, name, v, d->lo, d->hi);
      return 0;
    }
    *(double *)dst = v;
    break;
  }
  case K_VEC3:
    if (parseDoubles(value, (double *)dst, 3)) {
      L->rc = pvErrSet(PV_ECONFIG, "%s: [%s] %s: expected three numbers, found '%s'", L->path, section, name, value);
      return 0;
    }
    if (!strcmp(name, "eye")) L->eye = 1;
    if (!strcmp(name, "center")) L->center = 1;
    if (!strcmp(name, "up")) L->up = 1;
    break;
  case K_DIMS: {
    int *o = (int *)dst;
    if (sscanf(value, "%dx%dx%d", &o[0], &o[1], &o[2]) != 3 || o[0] < 2 || o[1] < 2 || o[2] < 2 || o[0] > 4096 || o[1] > 4096 || o[2] > 4096) {
      L->rc = pvErrSet(PV_ECONFIG, "%s: [%s] %s: expected NIxNJxNK with each 2 to 4096, found '%s'", L->path, section, name, value);
      return 0;
    }
    break;
  }
  case K_WEIGHT:
    if (!strcmp(value, "distance")) *(int *)dst = PV_WEIGHT_DISTANCE;
    else if (!strcmp(value, "equal")) *(int *)dst = PV_WEIGHT_EQUAL;
    else {
      L->rc = pvErrSet(PV_ECONFIG, "%s: [%s] %s: expected 'distance' or 'equal', found '%s'", L->path, section, name, value);
      return 0;
    }
    break;
  case K_CHOICE: {
    /* the index of the choice, or the string itself for string fields */
    const char *p = d->choices;
    int idx = 0, found = -1;
    size_t vl = strlen(value);
    while (p && *p) {
      const char *bar = strchr(p, '|');
      size_t l = bar ? (size_t)(bar - p) : strlen(p);
      if (l == vl && !strncmp(p, value, l)) found = idx;
      idx++;
      p = bar ? bar + 1 : NULL;
    }
    if (found < 0) {
      L->rc = pvErrSet(PV_ECONFIG, "%s: [%s] %s: expected one of '%s', found '%s'", L->path, section, name, d->choices, value);
      return 0;
    }
    if (d->size == sizeof(int)) *(int *)dst = found;
    else {
      if (vl >= d->size) goto toolong;
      strcpy(dst, value);
    }
    break;
  }
  }
  return 1;
toolong:
  L->rc = pvErrSet(PV_ECONFIG, "%s: [%s] %s: value too long (at most %zu characters)", L->path, section, name, d->size - 1);
  return 0;
}

int pvhConfigLoad(pvhConfig *c, const char *path) {
  loadCtx L;
  memset(&L, 0, sizeof L);
  L.c = c;
  L.path = path;
  if (strlen(path) >= sizeof c->path) return pvErrSet(PV_ECONFIG, "config path too long");
  if (access(path, R_OK) != 0)
    return pvErrSet(PV_EFILE, "%s: cannot read config: %s", path, strerror(errno));
  {
    const char *slash = strrchr(path, '/');
    if (slash) { memcpy(L.dir, path, (size_t)(slash - path)); L.dir[slash - path] = 0; }
    else strcpy(L.dir, ".");
    const char *base = slash ? slash + 1 : path;
    snprintf(c->name, sizeof c->name, "%s", base);
    char *dot = strrchr(c->name, '.');
    if (dot && !strcmp(dot, ".ini")) *dot = 0;
  }
  strcpy(c->path, path);
  int r = ini_parse(path, handler, &L);
  if (L.rc) return L.rc;
  if (r == -1) return pvErrSet(PV_EFILE, "%s: cannot open config", path);
  if (r == -2) return pvErrSet(PV_ERESOURCE, "%s: out of memory reading config", path);
  if (r > 0) return pvErrSet(PV_ECONFIG, "%s:%d: malformed line: expected [section] or key = value", path, r);
  if (L.eye || L.center) {
    if (!(L.eye && L.center))
      return pvErrSet(PV_ECONFIG, "%s: [view] gives %s without %s: expected both eye and center (or neither, to frame the grid)",
                      path, L.eye ? "eye" : "center", L.eye ? "center" : "eye");
    c->hasEye = 1;
  }
  if ((c->xyz[0] != 0) != (c->q[0] != 0))
    return pvErrSet(PV_ECONFIG, "%s: [grid] gives %s without %s: expected both xyz and q (or neither, for the synthetic grid)",
                    path, c->xyz[0] ? "xyz" : "q", c->xyz[0] ? "q" : "xyz");
  {
    int tmp[1024];
    if (pvhParseProcs(c->procs, tmp, 1024, path) < 0) return PV_ECONFIG;
  }
  return PV_OK;
}

int pvhParseProcs(const char *s, int *out, int max, const char *what) {
  int n = 0;
  const char *p = s;
  if (!s || !*s) { pvErrSet(PV_ECONFIG, "%s: processor list is empty: expected e.g. 1-8 or 1,2,4", what); return -1; }
  while (*p) {
    char *end;
    long a = strtol(p, &end, 10), b;
    if (end == p) goto bad;
    p = end;
    b = a;
    if (*p == '-') {
      p++;
      b = strtol(p, &end, 10);
      if (end == p) goto bad;
      p = end;
    }
    if (a < 1 || b < a || b > PV_MAX_PROCS) {
      pvErrSet(PV_ECONFIG, "%s: processor list '%s': range %ld-%ld: expected counts 1 to %d, low to high", what, s, a, b, PV_MAX_PROCS);
      return -1;
    }
    for (long v = a; v <= b; v++) {
      if (n == max) { pvErrSet(PV_ECONFIG, "%s: processor list '%s': more than %d counts", what, s, max); return -1; }
      out[n++] = (int)v;
    }
    if (*p == ',') p++;
    else if (*p) goto bad;
  }
  return n;
bad:
  pvErrSet(PV_ECONFIG, "%s: processor list '%s': expected counts and ranges like 1-4,8,16, found '%s'", what, s, p);
  return -1;
}
