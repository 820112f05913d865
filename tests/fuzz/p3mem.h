/*
** p3mem.h -- what the fuzz targets and tests/test_badinput.c use of the
** PLOT3D reader: the in-memory readers, declared in pvolvis.h.
*/
#ifndef P3MEM_H
#define P3MEM_H

#include "pvolvis.h"

#endif
