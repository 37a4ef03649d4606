/* SPDX-License-Identifier: MIT */
/**
 * @file safety.h
 * @brief The command limiter every servo goal passes through, and the
 *        smooth moves used for soft start, soft stop and going to rest.
 *
 * The limiter works in ticks (continuous; the caller rounds when it sends)
 * at a fixed cycle time dt. Whatever the target, NaN and infinities
 * included, its output always satisfies:
 *   - lo <= goal <= hi,
 *   - |goal[k] - goal[k-1]| <= vmax * dt,
 *   - |(goal[k] - goal[k-1]) - (goal[k-1] - goal[k-2])| <= amax * dt * dt,
 * and each limit that acted is reported as a flag so the caller records it.
 * It tracks a moving target with the target's own velocity and brakes in
 * time for a target it would otherwise overshoot and for the range ends.
 * Pure: no allocation, no I/O.
 */
#ifndef AMBLER_SAFETY_H
#define AMBLER_SAFETY_H

#include "ambler/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Flags of amb_limiter_step(): which limit acted. */
enum amb_clamp {
	AMB_CLAMP_POSITION = 1, /**< target outside [lo, hi] */
	AMB_CLAMP_VELOCITY = 2, /**< step cut to vmax * dt */
	AMB_CLAMP_ACCEL = 4,	/**< step change cut to amax * dt^2 */
	AMB_CLAMP_INVALID = 8,	/**< target was NaN: held */
};

/** Limiter state of one servo. Fields are private: use the functions. */
struct amb_limiter {
	double lo, hi, vmax, amax, dt;
	double pos, vel;    /**< last goal and its velocity, ticks and ticks/s */
	double last_target; /**< last (range-clamped) target, for its velocity */
	int has_target;
};

/**
 * Set up a limiter at rest at position pos.
 * @return 0; -1 with errno EINVAL when a limit is not finite and positive or
 * lo >= hi; -1 with AMB_ERANGE when pos is outside [lo, hi] (a servo found
 * outside its calibrated range is not moved by the loop).
 */
AMB_API int amb_limiter_init(struct amb_limiter *l, double lo, double hi, double vmax, double amax,
			     double dt, double pos);

/**
 * Advance one cycle towards target.
 * @param flags set to the enum amb_clamp flags that acted (0: passed as is).
 * @return the new goal in ticks.
 */
AMB_API double amb_limiter_step(struct amb_limiter *l, double target, unsigned *flags);

/** Last goal. */
AMB_API double amb_limiter_pos(const struct amb_limiter *l);

/**
 * Restart at rest at pos (clamped into range), e.g. after the servo was
 * moved by hand. Never fails.
 */
AMB_API void amb_limiter_reset(struct amb_limiter *l, double pos);

/**
 * Minimum-jerk move profile s(u) = 10u^3 - 15u^4 + 6u^5 on u in [0,1]
 * (clamped outside): starts and ends at rest with zero acceleration.
 */
AMB_API double amb_move_profile(double u);

/**
 * Duration of a minimum-jerk move over dist ticks whose peak velocity and
 * acceleration stay within fraction (0..1] of vmax and amax. Returns at least
 * min_s (also for a dist that is not a number), and INFINITY when vmax or
 * amax is not a finite positive number or the move would take forever.
 */
AMB_API double amb_move_duration(double dist, double vmax, double amax, double fraction,
				 double min_s);

/** Soft moves (start, stop) plan with this fraction of each servo's limits: a margin for its lag. */
#define AMB_SOFT_FRACTION 0.5
/** Shortest soft move, seconds. */
#define AMB_SOFT_MIN_S 0.3
/**
 * Longest soft move, seconds. A stop that was asked for (Ctrl-C, SIGTERM)
 * is over within this time, well inside the 90 s a service manager waits
 * before it kills; puppet files whose limits would need longer are refused.
 */
#define AMB_SOFT_MAX_S 30.0

/**
 * Duration of a soft move over dist ticks: amb_move_duration() at
 * AMB_SOFT_FRACTION of the limits, at least AMB_SOFT_MIN_S. It is not
 * capped: compare it with AMB_SOFT_MAX_S.
 */
AMB_API double amb_soft_move_s(double dist, double vmax, double amax);

#ifdef __cplusplus
}
#endif

#endif
