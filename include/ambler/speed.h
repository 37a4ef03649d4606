/* SPDX-License-Identifier: MIT */
/**
 * @file speed.h
 * @brief Gait and stride period for a body speed, from the creature's size,
 *        by dynamic similarity.
 *
 * Animals of different sizes move alike at equal Froude number
 * Fr = v² / (g·h), h the hip height (Alexander & Jayes 1983, "A dynamic
 * similarity hypothesis for the gaits of quadrupedal mammals", J. Zool.
 * Lond. 201:135–152): they change from walk to trot near Fr 0.5 and from
 * trot to gallop near Fr 2.5, and their relative stride length is
 * λ / h ≈ 2.3·Fr^0.3 (Alexander 1976, Nature 261:129–130; Alexander 1984,
 * "The gaits of bipedal and quadrupedal animals", Int. J. Robotics Research
 * 3(2):49–59). Sources and thresholds: docs/motion-data.md. The stride period is
 * then λ / v = 2.3·sqrt(h/g)·Fr^-0.2: at one Froude number it scales with
 * sqrt(h). The gait changes with hysteresis (thresholds below), so a speed
 * near a threshold does not flip the gait back and forth.
 */
#ifndef AMBLER_SPEED_H
#define AMBLER_SPEED_H

#include "ambler/shape.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AMB_GRAVITY_M_S2 9.81
/** Walk -> trot when the Froude number reaches this while speeding up ... */
#define AMB_FR_TROT_UP 0.5
/** ... and trot -> walk only once it falls below this. */
#define AMB_FR_TROT_DOWN 0.4
/** Trot -> gallop (the synthesizer's "run") at this, speeding up ... */
#define AMB_FR_RUN_UP 2.5
/** ... and back to trot only below this. */
#define AMB_FR_RUN_DOWN 2.0
/** Fastest body speed accepted, m/s (a cheetah's is about 30). */
#define AMB_SPEED_MAX_M_S 100.0

/**
 * Hip height of a shape: the mean height of the hind legs' hip joints
 * (point 1) above their toes, metres.
 */
AMB_API double amb_hip_height(const struct amb_shape *s);

/** Froude number v² / (g·h). */
AMB_API double amb_froude(double speed_m_s, double hip_m);

/**
 * Gait (AMB_WALK, AMB_TROT, AMB_RUN) at Froude number fr, coming from gait
 * from (< 0: from a standstill, so the speeding-up thresholds decide).
 */
AMB_API int amb_froude_gait(double fr, int from);

/**
 * Gait and stride period for a body speed on a creature of hip height hip_m,
 * coming from gait from (as amb_froude_gait()).
 * @return 0, or -1 with errno EINVAL when speed is not in (0, AMB_SPEED_MAX_M_S]
 * or hip_m is not positive, ERANGE when the period falls outside
 * AMB_PERIOD_MIN_S .. AMB_PERIOD_MAX_S (*period_s is set even then).
 */
AMB_API int amb_speed_gait(double speed_m_s, double hip_m, int from, int *gait, double *period_s);

#ifdef __cplusplus
}
#endif

#endif
