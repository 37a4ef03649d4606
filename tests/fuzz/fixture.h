/* SPDX-License-Identifier: MIT */
/* What the checker's fuzz targets share: the puppet and how an input splits. */
#ifndef AMBLER_FUZZ_FIXTURE_H
#define AMBLER_FUZZ_FIXTURE_H

#include "ambler/puppet.h"
#include "ambler/recording.h"

#include <stddef.h>
#include <stdint.h>

/*
 * n xl430 servos with ids 1..n, servo i driving joint i % AMB_JOINTS, the
 * same calibration, limits and ranges (0..4095 ticks), at 100 Hz reading
 * every cycle. label(s, i) names servo i before the puppet is finished.
 */
void fuzz_make_puppet(struct amb_puppet *p, int n, void (*label)(char *s, int i));

/* The recording and its events file, split at the first NUL byte (no NUL:
 * no events file); amb_recording_parse's result. */
int fuzz_parse_recording(struct amb_recording *rec, const uint8_t *data, size_t size,
			 struct amb_diag *d);

#endif
