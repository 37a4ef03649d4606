/* SPDX-License-Identifier: MIT */
/* Speed by size: gait and stride period from the Froude number. */
#include "testutil.h"

#include "ambler/motion.h"
#include "ambler/speed.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>

/* cmocka's assert_float_equal compares floats: too coarse here */
#define assert_near(a, b, eps) assert_true(fabs((a) - (b)) <= (eps))

static void test_hip_height(void **state)
{
	struct amb_shape horse, pony;
	(void)state;
	tu_load_shape("horse", &horse);
	/* the preset's hip joints stand 1.271 m over its toes (y = 0) */
	assert_near(amb_hip_height(&horse), 1.271, 1e-9);
	pony = horse;
	assert_int_equal(amb_shape_scale(&pony, 0.6), 0);
	assert_near(amb_hip_height(&pony), 0.6 * 1.271, 1e-9);
	assert_near(amb_froude(2.0, 1.0), 4.0 / 9.81, 1e-12);
}

/* At one Froude number a lion, a pony and a horse take the same gait, with
 * stride periods in proportion to sqrt(hip height). */
static void test_same_froude_same_gait(void **state)
{
	struct amb_shape horse, lion, pony;
	double fr[] = { 0.1, 0.3, 0.45, 0.6, 1.0, 2.4, 3.0, 6.0 };
	(void)state;
	tu_load_shape("horse", &horse);
	tu_load_shape("lion", &lion);
	pony = horse;
	assert_int_equal(amb_shape_scale(&pony, 0.55), 0);
	for (size_t i = 0; i < sizeof fr / sizeof fr[0]; i++) {
		const struct amb_shape *sh[3] = { &horse, &lion, &pony };
		int gait[3];
		double period[3], h[3];
		for (int k = 0; k < 3; k++) {
			double v;
			h[k] = amb_hip_height(sh[k]);
			v = sqrt(fr[i] * AMB_GRAVITY_M_S2 * h[k]);
			assert_int_equal(amb_speed_gait(v, h[k], -1, &gait[k], &period[k]), 0);
			/* stride length 2.3 h Fr^0.3 covered at v */
			assert_near(period[k] * v, 2.3 * h[k] * pow(fr[i], 0.3), 1e-9);
		}
		for (int k = 1; k < 3; k++) {
			assert_int_equal(gait[k], gait[0]);
			assert_near(period[k] / period[0], sqrt(h[k] / h[0]), 1e-9);
		}
		assert_int_equal(gait[0], fr[i] < 0.5 ? AMB_WALK : fr[i] < 2.5 ? AMB_TROT : AMB_RUN);
	}
	/* a horse at 1.6 m/s walks with a stride of about 1.1 s, trots at 4 m/s
	 * (0.7-0.8 s) and gallops at 9 m/s (cited 0.45-0.55 s) */
	{
		double h = amb_hip_height(&horse), p;
		int g;
		assert_int_equal(amb_speed_gait(1.6, h, -1, &g, &p), 0);
		assert_int_equal(g, AMB_WALK);
		assert_true(p > 1.0 && p < 1.2);
		assert_int_equal(amb_speed_gait(4.0, h, -1, &g, &p), 0);
		assert_int_equal(g, AMB_TROT);
		assert_true(p > 0.7 && p < 0.8);
		assert_int_equal(amb_speed_gait(9.0, h, -1, &g, &p), 0);
		assert_int_equal(g, AMB_RUN);
		assert_true(p > 0.5 && p < 0.6);
	}
}

static void test_hysteresis(void **state)
{
	(void)state;
	/* speeding up: the up thresholds */
	assert_int_equal(amb_froude_gait(0.49, -1), AMB_WALK);
	assert_int_equal(amb_froude_gait(0.5, -1), AMB_TROT);
	assert_int_equal(amb_froude_gait(2.49, AMB_WALK), AMB_TROT);
	assert_int_equal(amb_froude_gait(2.5, AMB_WALK), AMB_RUN);
	/* between the thresholds the gait stays what it was */
	assert_int_equal(amb_froude_gait(0.45, AMB_WALK), AMB_WALK);
	assert_int_equal(amb_froude_gait(0.45, AMB_TROT), AMB_TROT);
	assert_int_equal(amb_froude_gait(2.2, AMB_TROT), AMB_TROT);
	assert_int_equal(amb_froude_gait(2.2, AMB_RUN), AMB_RUN);
	/* slowing down: the down thresholds, through trot if need be */
	assert_int_equal(amb_froude_gait(1.99, AMB_RUN), AMB_TROT);
	assert_int_equal(amb_froude_gait(0.39, AMB_TROT), AMB_WALK);
	assert_int_equal(amb_froude_gait(0.3, AMB_RUN), AMB_WALK);
	assert_int_equal(amb_froude_gait(0.4, AMB_TROT), AMB_TROT);
	/* a speed wavering about the threshold changes the gait once each way: up
	 * to Fr 0.6, wavering 0.41..0.49 (trot throughout), then down to 0.3 */
	{
		int g = -1, changes = 0;
		double up_at = 0, down_at = 0;
		for (int i = 0; i <= 900; i++) {
			double fr;
			if (i < 300) /* up */
				fr = 0.3 + 0.3 * i / 300.0;
			else if (i < 310) /* back to the middle of the band */
				fr = 0.6 - 0.15 * (i - 300) / 10.0;
			else if (i < 600) /* wavering within it */
				fr = 0.45 + 0.04 * sin((i - 310) * 0.1);
			else /* down */
				fr = 0.45 - 0.15 * (i - 600) / 300.0;
			int n = amb_froude_gait(fr, g);
			if (g >= 0 && n != g) {
				changes++;
				if (n == AMB_TROT)
					up_at = fr;
				else
					down_at = fr;
			}
			g = n;
		}
		assert_int_equal(changes, 2);
		assert_true(up_at >= 0.5 && up_at < 0.502);
		assert_true(down_at < 0.4 && down_at > 0.398);
	}
}

static void test_bad_values(void **state)
{
	int g;
	double p;
	(void)state;
	errno = 0;
	assert_int_equal(amb_speed_gait(0, 1.0, -1, &g, &p), -1);
	assert_int_equal(errno, EINVAL);
	assert_int_equal(amb_speed_gait(-1, 1.0, -1, &g, &p), -1);
	assert_int_equal(amb_speed_gait(NAN, 1.0, -1, &g, &p), -1);
	assert_int_equal(amb_speed_gait(AMB_SPEED_MAX_M_S * 1.01, 1.0, -1, &g, &p), -1);
	assert_int_equal(amb_speed_gait(1, 0, -1, &g, &p), -1);
	assert_int_equal(amb_speed_gait(1, INFINITY, -1, &g, &p), -1);
	assert_int_equal(errno, EINVAL);
	/* a crawl would need a stride longer than the synthesizer's longest period */
	errno = 0;
	assert_int_equal(amb_speed_gait(1e-9, 1.0, -1, &g, &p), -1);
	assert_int_equal(errno, ERANGE);
	assert_true(p > AMB_PERIOD_MAX_S);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_hip_height),
		cmocka_unit_test(test_same_froude_same_gait),
		cmocka_unit_test(test_hysteresis),
		cmocka_unit_test(test_bad_values),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
