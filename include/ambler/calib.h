/* SPDX-License-Identifier: MIT */
/**
 * @file calib.h
 * @brief Calibration tables: joint angle in degrees <-> servo position in ticks.
 *
 * A table is a list of (angle_deg, ticks) pairs measured on the real puppet
 * and mapped piecewise-linearly. Angles are strictly monotonic as listed and
 * so are ticks, in either direction (a servo mounted mirrored counts down
 * while the joint angle goes up). Outside the measured angles the table never
 * extrapolates: it holds the end value, so no command can leave the range that
 * was actually measured. Pure functions: no allocation, no I/O.
 */
#ifndef AMBLER_CALIB_H
#define AMBLER_CALIB_H

#include "ambler/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Joint and servo angles lie within one turn either way, degrees. */
#define AMB_ANGLE_MAX_DEG 360.0

/** Most points one calibration table may hold. */
#define AMB_CALIB_MAX_POINTS 32

/** One measured point. */
struct amb_calib_point {
	double angle_deg;
	double ticks;
};

/** A calibration table. Plain data. */
struct amb_calib {
	int n; /**< points in use, 2..AMB_CALIB_MAX_POINTS */
	struct amb_calib_point pt[AMB_CALIB_MAX_POINTS];
};

/**
 * Check a table: 2..AMB_CALIB_MAX_POINTS finite points, angles within
 * +-AMB_ANGLE_MAX_DEG and strictly monotonic, ticks strictly monotonic
 * (either direction), every tick value inside [lo_ticks, hi_ticks] (the
 * servo model's position range).
 * @param bad set to the index of the first offending point (or -1 for the
 *            table as a whole) when the check fails; may be NULL.
 * @param why set to a static reason when the check fails; may be NULL.
 * @return 0, or -1 with errno AMB_EINCONSISTENT (shape) or AMB_ERANGE (ticks, angles).
 */
AMB_API int amb_calib_check(const struct amb_calib *c, double lo_ticks, double hi_ticks, int *bad,
			    const char **why);

/** Smallest and largest angle the table covers. */
AMB_API void amb_calib_angle_span(const struct amb_calib *c, double *lo_deg, double *hi_deg);

/**
 * Map an angle to ticks (not rounded). Angles beyond the table hold the end
 * value. NaN maps to NaN (the safety limiter turns that into a hold).
 */
AMB_API double amb_calib_ticks(const struct amb_calib *c, double angle_deg);

/** Map ticks back to an angle; beyond the table it holds the end angle. */
AMB_API double amb_calib_angle(const struct amb_calib *c, double ticks);

/**
 * Smallest |d ticks / d angle| over the table's segments: converting a joint
 * speed limit to ticks with it is conservative on every segment.
 */
AMB_API double amb_calib_min_slope(const struct amb_calib *c);

#ifdef __cplusplus
}
#endif

#endif
