/* SPDX-License-Identifier: MIT */
#include "ambler/calib.h"

#include <errno.h>
#include <math.h>

static int sign_of(double x)
{
	return (x > 0) - (x < 0);
}

static int fail(int err, int *bad, int index, const char **why, const char *reason)
{
	if (bad)
		*bad = index;
	if (why)
		*why = reason;
	errno = err;
	return -1;
}

int amb_calib_check(const struct amb_calib *c, double lo_ticks, double hi_ticks, int *bad,
		    const char **why)
{
	int da = 0, dt = 0;
	if (c->n < 2 || c->n > AMB_CALIB_MAX_POINTS)
		return fail(AMB_EINCONSISTENT, bad, -1, why, "a table needs 2 to 32 points");
	for (int i = 0; i < c->n; i++) {
		const struct amb_calib_point *p = &c->pt[i];
		if (!isfinite(p->angle_deg) || !isfinite(p->ticks))
			return fail(AMB_EINCONSISTENT, bad, i, why, "point is not a finite number");
		if (fabs(p->angle_deg) > AMB_ANGLE_MAX_DEG)
			return fail(AMB_ERANGE, bad, i, why,
				    "angle beyond one turn either way (+-360 deg)");
		if (p->ticks < lo_ticks || p->ticks > hi_ticks)
			return fail(AMB_ERANGE, bad, i, why,
				    "ticks outside the model's position range");
		if (i == 0)
			continue;
		int sa = sign_of(p->angle_deg - c->pt[i - 1].angle_deg);
		int st = sign_of(p->ticks - c->pt[i - 1].ticks);
		if (sa == 0 || (da && sa != da))
			return fail(AMB_EINCONSISTENT, bad, i, why,
				    "angles are not strictly monotonic");
		if (st == 0 || (dt && st != dt))
			return fail(AMB_EINCONSISTENT, bad, i, why,
				    "ticks are not strictly monotonic");
		da = sa;
		dt = st;
	}
	return 0;
}

void amb_calib_angle_span(const struct amb_calib *c, double *lo_deg, double *hi_deg)
{
	double a = c->pt[0].angle_deg, b = c->pt[c->n - 1].angle_deg;
	*lo_deg = a < b ? a : b;
	*hi_deg = a < b ? b : a;
}

/*
 * Interpolate y over x through the table; x0/y0 select the columns. Works for
 * either direction of x by comparing against the segment's own ends.
 */
static double interp(const struct amb_calib *c, double x, int from_ticks)
{
	const struct amb_calib_point *p = c->pt;
	int n = c->n;
#define X(i) (from_ticks ? p[i].ticks : p[i].angle_deg)
#define Y(i) (from_ticks ? p[i].angle_deg : p[i].ticks)
	if (isnan(x))
		return NAN;
	int up = X(n - 1) > X(0);
	if (up ? x <= X(0) : x >= X(0))
		return Y(0);
	if (up ? x >= X(n - 1) : x <= X(n - 1))
		return Y(n - 1);
	for (int i = 1; i < n; i++) {
		if (up ? x <= X(i) : x >= X(i)) {
			double u = (x - X(i - 1)) / (X(i) - X(i - 1));
			return Y(i - 1) + u * (Y(i) - Y(i - 1));
		}
	}
	return Y(n - 1);
#undef X
#undef Y
}

double amb_calib_ticks(const struct amb_calib *c, double angle_deg)
{
	return interp(c, angle_deg, 0);
}

double amb_calib_angle(const struct amb_calib *c, double ticks)
{
	return interp(c, ticks, 1);
}

double amb_calib_min_slope(const struct amb_calib *c)
{
	double m = INFINITY;
	for (int i = 1; i < c->n; i++) {
		double s = fabs((c->pt[i].ticks - c->pt[i - 1].ticks) /
				(c->pt[i].angle_deg - c->pt[i - 1].angle_deg));
		if (s < m)
			m = s;
	}
	return m;
}
