/*
** args.c -- command-line flags: --name value pairs checked against each
** subcommand's list, with one message per mistake naming the flag.
*/
#include <errno.h>
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scene.h"

const pvhFlag pvhSceneFlags[] = {
    {"config", 1, "INI file (configs/*.ini)"},
    {"xyz", 1, "PLOT3D grid file"},
    {"q", 1, "PLOT3D solution file"},
    {"file", 1, "one CGNS, .vts, .vtm or .p3d file (geometry and solution; format from its content)"},
    {"files", 1, "several data files as one multi-block scene: A, B, ... (a PLOT3D pair as GRID + SOLUTION)"},
    {"timestep", 1, "time step of a .p3d meta file (0-based, by time; default 0)"},
    {"block", 1, "block of a multi-grid file (0-based)"},
    {"blocks", 1, "all | a list like 0,2,4-6 ([grid] blocks)"},
    {"function", 1, "density|pressure|mach|velocity|energy"},
    {"array", 1, "a stored point scalar by name instead of --function"},
    {"gamma", 1, "ratio of specific heats"},
    {"width", 1, "image width"},
    {"height", 1, "image height"},
    {"weighting", 1, "distance|equal"},
    {"threads", 1, "threads (default: the machine's cores)"},
    {"intersect", 1, "plane|plane-double|patch|embree|watertight (default: the config's, else watertight)"},
    {"sampling", 1, "face|trilinear|preintegrated (default: the config's, else preintegrated)"},
    {"planes", 1,
     "auto|stored|computed: the face planes' store ([grid] planes; default: the config's, else auto)"},
    {"engine", 1,
     "scalar|simd|simd-float|auto: the walk engine; simd-float: the paper's planes (intersect = plane, any "
     "sampling) or the watertight walk (intersect = watertight, any sampling) in 8 float lanes; auto: "
     "the fastest with the scalar walk's bits (simd in the watertight modes where it walks, else scalar); an "
     "engine that cannot walk the scene is refused "
     "(default: the config's, else auto)"},
    {"simd", 1,
     "auto|avx2|sse|scalar|avx512: the SIMD engine's instruction set; simd-float: auto with FMA where there "
     "is, avx2 without, sse|scalar refused; in the default mode auto is AVX-512 where there is, else AVX2 "
     "(the same bits) (default: the config's, else auto)"},
    {NULL, 0, NULL}};

static const pvhFlag *findFlag(const pvhFlag *allowed, const char *name) {
  for (const pvhFlag *f = allowed; f && f->name; f++)
    if (!strcmp(f->name, name)) return f;
  if (allowed != pvhSceneFlags) return NULL;
  return NULL;
}

int pvhArgsParse(pvhArgs *a, int argc, char **argv, const pvhFlag *allowed, int maxPos, const char *cmd) {
  memset(a, 0, sizeof *a);
  for (int q = 0; q < argc; q++) {
    const char *s = argv[q];
    if (s[0] == '-' && s[1] == '-' && s[2]) {
      const char *name = s + 2;
      const pvhFlag *f = findFlag(allowed, name);
      if (!f) {
        const char *eq = strchr(name, '=');
        if (eq) {
          char base[64];
          snprintf(base, sizeof base, "%.*s", (int)(eq - name) < 60 ? (int)(eq - name) : 60, name);
          if (findFlag(allowed, base))
            return pvErrSet(PV_EUSAGE,
                            "%s: flag '%s': expected the value after a space ('--%s %s'), found '='", cmd, s,
                            base, eq + 1);
        }
        return pvErrSet(PV_EUSAGE, "%s: unknown flag '%s' (see 'pvolvis %s --help')", cmd, s, cmd);
      }
      for (int p = 0; p < a->n; p++)
        if (!strcmp(a->name[p], f->name))
          return pvErrSet(PV_EUSAGE, "%s: flag '%s' given twice: expected each flag once", cmd, s);
      if (a->n == PVH_MAXARGS)
        return pvErrSet(PV_EUSAGE, "%s: too many flags: expected at most %d", cmd, PVH_MAXARGS);
      a->name[a->n] = f->name;
      a->value[a->n] = NULL;
      if (f->hasValue) {
        if (q + 1 >= argc)
          return pvErrSet(PV_EUSAGE, "%s: flag '%s' needs a value (%s), found nothing", cmd, s, f->help);
        if (argv[q + 1][0] == '-' && argv[q + 1][1] == '-' && argv[q + 1][2])
          return pvErrSet(PV_EUSAGE, "%s: flag '%s' needs a value (%s), found the flag '%s'", cmd, s, f->help,
                          argv[q + 1]);
        if (!argv[q + 1][0])
          return pvErrSet(PV_EUSAGE, "%s: flag '%s' needs a value (%s), found an empty string", cmd, s,
                          f->help);
        a->value[a->n] = argv[++q];
      }
      a->n++;
    } else if (s[0] == '-' && s[1]) {
      return pvErrSet(PV_EUSAGE, "%s: unknown flag '%s': flags are written --name", cmd, s);
    } else {
      if (a->npos >= maxPos)
        return pvErrSet(PV_EUSAGE, "%s: unexpected argument '%s': expected %s", cmd, s,
                        maxPos ? "fewer arguments" : "only --flags (see --help)");
      a->pos[a->npos++] = s;
    }
  }
  return PV_OK;
}

void pvhFlagsPrint(const pvhFlag *flags, int width) {
  for (const pvhFlag *f = flags; f && f->name; f++)
    printf("  --%-*s %s %s\n", width, f->name, f->hasValue ? "V" : " ", f->help);
}

/* 1 if name is a word of the space-separated list. */
static int inList(const char *list, const char *name) {
  const size_t n = strlen(name);
  for (const char *p = list; p && *p;) {
    while (*p == ' ') p++;
    const size_t w = strcspn(p, " ");
    if (w == n && !strncmp(p, name, n)) return 1;
    p += w;
  }
  return 0;
}

void pvhFlagsJoin(pvhFlag *out, int max, const pvhFlag *a, const pvhFlag *b, const char *except) {
  int n = 0;
  for (const pvhFlag *f = a; f && f->name && n < max - 1; f++)
    if (!inList(except, f->name)) out[n++] = *f;
  for (const pvhFlag *f = b; f && f->name && n < max - 1; f++)
    if (!inList(except, f->name)) out[n++] = *f;
  out[n].name = NULL;
}

const char *pvhArg(const pvhArgs *a, const char *name) {
  const char *v = NULL;
  for (int q = 0; q < a->n; q++)
    if (!strcmp(a->name[q], name)) v = a->value[q] ? a->value[q] : "";
  return v;
}

int pvhArgHas(const pvhArgs *a, const char *name) { return pvhArg(a, name) != NULL; }

int pvhArgInt(const pvhArgs *a, const char *name, int lo, int hi, int *out) {
  const char *v = pvhArg(a, name);
  char *end;
  long x;
  if (!v) return PV_OK;
  errno = 0;
  x = strtol(v, &end, 10);
  if (end == v || *end || errno)
    return pvErrSet(PV_EUSAGE, "flag '--%s': expected an integer, found '%s'", name, v);
  if (x < lo || x > hi)
    return pvErrSet(PV_EUSAGE, "flag '--%s': %ld out of range: expected %d to %d", name, x, lo, hi);
  *out = (int)x;
  return PV_OK;
}

int pvhArgDouble(const pvhArgs *a, const char *name, double lo, double hi, double *out) {
  const char *v = pvhArg(a, name);
  char *end;
  double x;
  if (!v) return PV_OK;
  errno = 0;
  x = strtod(v, &end);
  if (end == v || *end || errno || !isfinite(x))
    return pvErrSet(PV_EUSAGE, "flag '--%s': expected a number, found '%s'", name, v);
  if (x < lo || x > hi)
    return pvErrSet(PV_EUSAGE, "flag '--%s': %g out of range: expected %g to %g", name, x, lo, hi);
  *out = x;
  return PV_OK;
}

long pvhPeakRSSKiB(void) {
  FILE *fp = fopen("/proc/self/status", "r");
  char line[256];
  long kib = -1;
  if (!fp) return -1;
  while (fgets(line, sizeof line, fp))
    if (!strncmp(line, "VmHWM:", 6)) {
      kib = strtol(line + 6, NULL, 10);
      break;
    }
  fclose(fp);
  return kib;
}

int pvhCores(void) {
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n < 1 ? 1 : n > PV_MAX_PROCS ? PV_MAX_PROCS : (int)n;
}

/* Mode flag `flag` by its name parser (-1: not a name it knows) into
   *out; a name it does not know is a usage error listing the expected. */
static int argMode(const pvhArgs *a, const char *flag, int (*parse)(const char *), const char *expected,
                   int *out) {
  const char *v = pvhArg(a, flag);
  if (!v) return PV_OK;
  int m = parse(v);
  if (m < 0) return pvErrSet(PV_EUSAGE, "flag '--%s': expected %s, found '%s'", flag, expected, v);
  *out = m;
  return PV_OK;
}

int pvhConfigFromArgs(pvhConfig *c, const pvhArgs *a) {
  const char *v;
  int rc;
  pvhConfigDefaults(c);
  if ((v = pvhArg(a, "config")) && (rc = pvhConfigLoad(c, v))) return rc;
  if ((v = pvhArg(a, "xyz"))) snprintf(c->xyz, sizeof c->xyz, "%s", v), c->fallback = 0;
  if ((v = pvhArg(a, "q"))) snprintf(c->q, sizeof c->q, "%s", v), c->fallback = 0;
  if ((v = pvhArg(a, "file")))
    snprintf(c->file, sizeof c->file, "%s", v), c->fallback = 0, c->xyz[0] = c->q[0] = 0;
  if ((v = pvhArg(a, "files"))) {
    if (pvhArg(a, "file") || pvhArg(a, "xyz"))
      return pvErrSet(PV_EUSAGE, "flags: --files and --%s both name data: expected one of them",
                      pvhArg(a, "file") ? "file" : "xyz");
    if (strlen(v) >= sizeof c->files)
      return pvErrSet(PV_EUSAGE, "flag '--files': longer than %zu characters", sizeof c->files - 1);
    snprintf(c->files, sizeof c->files, "%s", v), c->fallback = 0, c->xyz[0] = c->q[0] = c->file[0] = 0;
  } else if (pvhArg(a, "file") || pvhArg(a, "xyz")) {
    c->files[0] = 0; /* the flags' data replace the config's files */
  }
  if ((c->xyz[0] != 0) != (c->q[0] != 0))
    return pvErrSet(PV_EUSAGE, "flags: --xyz and --q go together: found only %s",
                    c->xyz[0] ? "the grid (xyz)" : "the solution (q)");
  if (pvhArg(a, "file") && pvhArg(a, "xyz"))
    return pvErrSet(PV_EUSAGE, "flags: --file and --xyz/--q both name data: expected one of them");
  if ((pvhArg(a, "xyz")) && c->file[0])
    c->file[0] = 0; /* the flags' PLOT3D pair replaces the config's file */
  if ((v = pvhArg(a, "blocks"))) {
    int tmp[1];
    if (pvBlockListParse(v, PV_MAX_BLOCKS, tmp, 0, "flag '--blocks'") < 0)
      return pvErrSet(PV_EUSAGE, "%s", pvErrMsg());
    snprintf(c->blocks, sizeof c->blocks, "%s", v);
  }
  if ((v = pvhArg(a, "array"))) {
    if (!*v || strlen(v) >= sizeof c->array)
      return pvErrSet(PV_EUSAGE, "flag '--array': expected an array name of 1 to %zu characters, found '%s'",
                      sizeof c->array - 1, v);
    snprintf(c->array, sizeof c->array, "%s", v);
  }
  /* the inputs: no output of the command may overwrite them */
  pvOutProtect(c->path);
  pvOutProtect(c->xyz);
  pvOutProtect(c->q);
  pvOutProtect(c->file);
  if ((v = pvhArg(a, "function"))) {
    pvFunction f;
    if (pvFunctionParse(v, &f)) return pvErrSet(PV_EUSAGE, "flag '--function': %s", pvErrMsg());
    snprintf(c->function, sizeof c->function, "%s", v);
  }
  if ((rc = pvhArgInt(a, "block", 0, 1000000, &c->block))) return rc;
  if ((rc = pvhArgInt(a, "timestep", 0, 1000000, &c->timestep))) return rc;
  if ((rc = pvhArgDouble(a, "gamma", 1.0000001, 3, &c->gamma))) return rc;
  if ((rc = pvhArgInt(a, "width", 1, 16384, &c->view.width))) return rc;
  if ((rc = pvhArgInt(a, "height", 1, 16384, &c->view.height))) return rc;
  if ((rc = pvhArgInt(a, "threads", 1, PV_MAX_PROCS, &c->threads))) return rc;
  if ((v = pvhArg(a, "weighting"))) {
    if (!strcmp(v, "distance"))
      c->weighting = PV_WEIGHT_DISTANCE;
    else if (!strcmp(v, "equal"))
      c->weighting = PV_WEIGHT_EQUAL;
    else
      return pvErrSet(PV_EUSAGE, "flag '--weighting': expected 'distance' or 'equal', found '%s'", v);
  }
  if ((rc = argMode(a, "intersect", pvIntersectParse, "plane, plane-double, patch, embree or watertight",
                    &c->intersect)) ||
      (rc = argMode(a, "sampling", pvSamplingParse, "face, trilinear or preintegrated", &c->sampling)) ||
      (rc = argMode(a, "planes", pvPlaneStoreParse, "auto, stored or computed", &c->planes)) ||
      (rc = argMode(a, "engine", pvEngineParse, "scalar, simd, simd-float or auto", &c->engine)) ||
      (rc = argMode(a, "simd", pvSimdPathParse, "auto, avx2, sse, scalar or avx512", &c->simdPath)))
    return rc;
  if (c->threads == 0) c->threads = pvhCores();
  return PV_OK;
}
