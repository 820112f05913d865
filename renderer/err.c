/*
** err.c -- error messages, warnings and checked allocation.
**
** Every failing function of libpvolvis returns a pvStatus and leaves one
** message, naming the file, key or flag, what was expected and what was
** found, in a per-thread buffer that the caller reports.
*/
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "pvolvis.h"

static _Thread_local char errBuf[PV_ERR_MAX];
int pvWarnQuiet = 0;
int pvWarnCount = 0;

/* Formatted into a local buffer first: callers often wrap the previous
   message ("%s: %s", ..., pvErrMsg()), and vsnprintf from errBuf into
   errBuf would overlap (undefined; it garbled such messages). */
int pvErrSet(int code, const char *fmt, ...) {
  char tmp[PV_ERR_MAX];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(tmp, sizeof tmp, fmt, ap);
  va_end(ap);
  memcpy(errBuf, tmp, sizeof errBuf);
  return code;
}

const char *pvErrMsg(void) { return errBuf; }

void pvWarn(const char *fmt, ...) {
  va_list ap;
  __atomic_add_fetch(&pvWarnCount, 1, __ATOMIC_RELAXED);
  if (pvWarnQuiet) return;
  va_start(ap, fmt);
  fputs("pvolvis: warning: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

void *pvMalloc(size_t nmemb, size_t size, const char *what) {
  void *p;
  if (size && nmemb > (size_t)-1 / size) {
    pvErrSet(PV_ERESOURCE, "%s: %zu x %zu bytes overflows", what, nmemb, size);
    return NULL;
  }
  p = malloc((nmemb * size) != 0 ? nmemb * size : 1);
  if (!p) pvErrSet(PV_ERESOURCE, "%s: cannot allocate %zu bytes", what, nmemb * size);
  return p;
}

void *pvCalloc(size_t nmemb, size_t size, const char *what) {
  void *p = calloc(nmemb ? nmemb : 1, size ? size : 1);
  if (!p) pvErrSet(PV_ERESOURCE, "%s: cannot allocate %zu x %zu bytes", what, nmemb, size);
  return p;
}
