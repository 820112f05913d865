/*
** output.c -- atomic output files: written under a temporary name beside
** the final one and renamed only when complete, so a failed or interrupted
** run never leaves a partial file under the final name.
*/
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "pvolvis.h"

int pvOutOpen(pvOut *o, const char *path) {
  int fd;
  memset(o, 0, sizeof *o);
  if (!path || !*path) return pvErrSet(PV_EOUTPUT, "output path is empty: expected a file name");
  if (strlen(path) + 16 >= sizeof o->path)
    return pvErrSet(PV_EOUTPUT, "output path '%.64s...' is too long (at most %d characters)", path, PV_PATH_MAX - 16);
  strcpy(o->path, path);
  snprintf(o->tmp, sizeof o->tmp, "%s.tmpXXXXXX", path);
  fd = mkstemp(o->tmp);
  if (fd < 0)
    return pvErrSet(PV_EOUTPUT, "cannot create output '%s': %s", path, strerror(errno));
  o->fp = fdopen(fd, "wb");
  if (!o->fp) {
    int e = errno;
    close(fd); unlink(o->tmp);
    return pvErrSet(PV_EOUTPUT, "cannot open output '%s': %s", path, strerror(e));
  }
  return PV_OK;
}

int pvOutCommit(pvOut *o) {
  int bad = ferror(o->fp);
  if (fflush(o->fp) != 0) bad = 1;
  if (fsync(fileno(o->fp)) != 0 && errno != EINVAL) bad = 1;
  if (fclose(o->fp) != 0) bad = 1;
  o->fp = NULL;
  if (bad) {
    int e = errno;
    unlink(o->tmp);
    return pvErrSet(PV_EOUTPUT, "cannot write output '%s': %s", o->path, strerror(e ? e : EIO));
  }
  if (rename(o->tmp, o->path) != 0) {
    int e = errno;
    unlink(o->tmp);
    return pvErrSet(PV_EOUTPUT, "cannot rename output into '%s': %s", o->path, strerror(e));
  }
  /* mkstemp makes 0600; outputs are ordinary files */
  chmod(o->path, 0644);
  return PV_OK;
}

void pvOutAbort(pvOut *o) {
  if (o->fp) fclose(o->fp);
  o->fp = NULL;
  if (o->tmp[0]) unlink(o->tmp);
}

int pvOutWriteAll(const char *path, const void *buf, size_t n) {
  pvOut o;
  int rc = pvOutOpen(&o, path);
  if (rc) return rc;
  if (n && fwrite(buf, 1, n, o.fp) != n) {
    pvOutAbort(&o);
    return pvErrSet(PV_EOUTPUT, "cannot write %zu bytes to '%s'", n, path);
  }
  return pvOutCommit(&o);
}
