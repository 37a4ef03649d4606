/* SPDX-License-Identifier: MIT */
/* Finding a shape from the command line: a shipped preset name or a file. */
#ifndef AMBLER_SHAPEOPT_H
#define AMBLER_SHAPEOPT_H

#include "ambler/shape.h"

/*
 * Load ARG: a path (contains '/' or ends in ".shape") or the name of a
 * shipped preset in data/shapes/. Returns 0 or a CLI exit code after
 * printing the reason.
 */
int shapeopt_load(const char *arg, struct amb_shape *s);

/*
 * Replace *lib by the library as it plays on shape `to`: every example that
 * names the shape it was made on (a preset name or a file) is retargeted
 * onto `to` (kept as it is when that shape is `to` itself, or when it names
 * none). Returns 0 or a CLI exit code after printing the reason.
 */
struct amb_motion_lib;
int shapeopt_retarget(struct amb_motion_lib **lib, const struct amb_shape *to);

/* Write s in the native format to path, atomically. Returns 0 or a CLI exit code. */
int shapeopt_save(const struct amb_shape *s, const char *path);

#endif
