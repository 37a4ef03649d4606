/* SPDX-License-Identifier: MIT */
#include "ambler/safety.h"

#include <errno.h>
#include <math.h>

static int positive(double x)
{
	return isfinite(x) && x > 0;
}

int amb_limiter_init(struct amb_limiter *l, double lo, double hi, double vmax, double amax,
		     double dt, double pos)
{
	if (!isfinite(lo) || !isfinite(hi) || lo >= hi || !positive(vmax) || !positive(amax) ||
	    !positive(dt)) {
		errno = EINVAL;
		return -1;
	}
	if (!isfinite(pos) || pos < lo || pos > hi) {
		errno = AMB_ERANGE;
		return -1;
	}
	l->lo = lo;
	l->hi = hi;
	l->vmax = vmax;
	l->amax = amax;
	l->dt = dt;
	l->pos = pos;
	l->vel = 0;
	l->last_target = pos;
	l->has_target = 0;
	return 0;
}

void amb_limiter_reset(struct amb_limiter *l, double pos)
{
	if (!isfinite(pos))
		pos = l->pos;
	l->pos = fmin(fmax(pos, l->lo), l->hi);
	l->vel = 0;
	l->last_target = l->pos;
	l->has_target = 0;
}

double amb_limiter_pos(const struct amb_limiter *l)
{
	return l->pos;
}

/*
 * Fastest speed towards a point d ticks away from which braking at amax
 * (one velocity step of amax*dt per cycle) still stops in time. With the
 * speed m*a*dt, braking covers at most (m+1)^2/2 * a*dt^2; a move that
 * arrives within one cycle with a speed change of at most a*dt is also safe.
 */
static double stop_speed(const struct amb_limiter *l, double d)
{
	double adt = l->amax * l->dt;
	if (d <= 0)
		return 0;
	double m = sqrt(2 * d / (adt * l->dt)) - 1;
	double v = m > 0 ? m * adt : 0;
	double arrive = d / l->dt;
	if (arrive <= adt && arrive > v)
		v = arrive;
	return v;
}

double amb_limiter_step(struct amb_limiter *l, double target, unsigned *flags)
{
	unsigned f = 0;
	double dt = l->dt, v, vt;
	if (isnan(target)) {
		f |= AMB_CLAMP_INVALID;
		target = l->pos;
		l->has_target = 0;
	}
	if (target < l->lo || target > l->hi) {
		f |= AMB_CLAMP_POSITION;
		target = fmin(fmax(target, l->lo), l->hi);
	}
	/* The target's own velocity, so a moving target is followed, not chased. */
	vt = l->has_target ? (target - l->last_target) / dt : 0;
	l->last_target = target;
	l->has_target = !(f & AMB_CLAMP_INVALID);
	{
		double e = target - vt * dt - l->pos; /* error before the target moved */
		double close = fmin(fabs(e) / dt, stop_speed(l, fabs(e)));
		v = vt + copysign(close, e);
		if (fabs(e) / dt > close + 1e-9)
			f |= AMB_CLAMP_ACCEL; /* braking cut the approach */
	}
	/* Never run into the range ends faster than braking allows. */
	v = fmin(v, stop_speed(l, l->hi - l->pos));
	v = fmax(v, -stop_speed(l, l->pos - l->lo));
	if (v > l->vel + l->amax * dt) {
		v = l->vel + l->amax * dt;
		f |= AMB_CLAMP_ACCEL;
	} else if (v < l->vel - l->amax * dt) {
		v = l->vel - l->amax * dt;
		f |= AMB_CLAMP_ACCEL;
	}
	if (v > l->vmax) {
		v = l->vmax;
		f |= AMB_CLAMP_VELOCITY;
	} else if (v < -l->vmax) {
		v = -l->vmax;
		f |= AMB_CLAMP_VELOCITY;
	}
	{
		double p = fmin(fmax(l->pos + v * dt, l->lo), l->hi);
		l->vel = (p - l->pos) / dt;
		l->pos = p;
	}
	if (flags)
		*flags = f;
	return l->pos;
}

double amb_move_profile(double u)
{
	if (!(u > 0))
		return 0;
	if (u >= 1)
		return 1;
	return u * u * u * (10 + u * (-15 + 6 * u));
}

double amb_move_duration(double dist, double vmax, double amax, double fraction, double min_s)
{
	/* Peak velocity of the profile is 1.875 d/T, peak acceleration 5.7735 d/T^2. */
	double d = fabs(dist), t;
	if (!(fraction > 0) || fraction > 1)
		fraction = 1;
	if (!isfinite(d))
		return min_s;
	if (!positive(vmax) || !positive(amax))
		return INFINITY; /* no finite move: the caller must not plan one */
	t = fmax(1.875 * d / (fraction * vmax), sqrt(5.7735 * d / (fraction * amax)));
	if (isnan(t))
		return INFINITY;
	return t < min_s ? min_s : t;
}

double amb_soft_move_s(double dist, double vmax, double amax)
{
	return amb_move_duration(dist, vmax, amax, AMB_SOFT_FRACTION, AMB_SOFT_MIN_S);
}
