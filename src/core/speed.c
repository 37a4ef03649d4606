/* SPDX-License-Identifier: MIT */
/* Gait and stride period for a body speed by dynamic similarity (speed.h). */
#include "ambler/speed.h"

#include "ambler/motion.h"

#include <errno.h>
#include <math.h>

double amb_hip_height(const struct amb_shape *s)
{
	return (s->leg[AMB_LEG_LH][1].y - s->leg[AMB_LEG_LH][AMB_LEG_POINTS - 1].y +
		s->leg[AMB_LEG_RH][1].y - s->leg[AMB_LEG_RH][AMB_LEG_POINTS - 1].y) /
	       2.0;
}

double amb_froude(double speed_m_s, double hip_m)
{
	return speed_m_s * speed_m_s / (AMB_GRAVITY_M_S2 * hip_m);
}

int amb_froude_gait(double fr, int g)
{
	if (g < 0 || g >= AMB_GAITS)
		g = AMB_WALK;
	/* up through the gaits as far as the speed goes, then down as far */
	if (g == AMB_WALK && fr >= AMB_FR_TROT_UP)
		g = AMB_TROT;
	if (g == AMB_TROT && fr >= AMB_FR_RUN_UP)
		g = AMB_RUN;
	if (g == AMB_RUN && fr < AMB_FR_RUN_DOWN)
		g = AMB_TROT;
	if (g == AMB_TROT && fr < AMB_FR_TROT_DOWN)
		g = AMB_WALK;
	return g;
}

int amb_speed_gait(double speed_m_s, double hip_m, int from, int *gait, double *period_s)
{
	double fr;
	if (!(speed_m_s > 0 && speed_m_s <= AMB_SPEED_MAX_M_S) || !(hip_m > 0 && isfinite(hip_m))) {
		errno = EINVAL;
		return -1;
	}
	fr = amb_froude(speed_m_s, hip_m);
	*gait = amb_froude_gait(fr, from);
	/* stride length 2.3 h Fr^0.3 (Alexander 1984), covered at the speed */
	*period_s = 2.3 * hip_m * pow(fr, 0.3) / speed_m_s;
	if (!(*period_s >= AMB_PERIOD_MIN_S && *period_s <= AMB_PERIOD_MAX_S)) {
		errno = ERANGE;
		return -1;
	}
	return 0;
}
