/*
** testdir.h -- a temporary folder for a test program's files: made by the
** group set-up, removed by the tear-down, and paths inside it.  Header-only,
** for the tests.
*/
#ifndef TESTDIR_H
#define TESTDIR_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pvolvis.h"

static char tmpDir[256];

/* name inside the folder (four results live at once). */
static inline const char *tmpPath(const char *name) {
  static char buf[4][512];
  static int next;
  char *p = buf[next++ & 3];
  snprintf(p, 512, "%s/%s", tmpDir, name);
  return p;
}

/* Make /tmp/pv_test_WHO_XXXXXX; warnings silenced for the tests. */
static int testDirMake(const char *who) {
  snprintf(tmpDir, sizeof tmpDir, "/tmp/pv_test_%s_XXXXXX", who);
  if (!mkdtemp(tmpDir)) return -1;
  pvWarnQuiet = 1;
  return 0;
}

static int teardownDir(void **state) {
  char cmd[512];
  (void)state;
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpDir);
  return system(cmd) == 0 ? 0 : -1;
}

#endif
