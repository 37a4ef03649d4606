/* SPDX-License-Identifier: MIT */
#include "testutil.h"

#include "ambler/events.h"
#include "ambler/safety.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#define EPS 1e-6

static uint64_t rng_state = 0x2545f4914f6cdd1dULL;

static double urand(void)
{
	rng_state ^= rng_state >> 12;
	rng_state ^= rng_state << 25;
	rng_state ^= rng_state >> 27;
	return (double)((rng_state * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

/* Feed targets and assert the three guarantees of safety.h on every step. */
struct watch {
	double prev, prev_step;
	int steps;
};

static void check_step(const struct amb_limiter *l, struct watch *w, double goal)
{
	double step = goal - w->prev;
	assert_true(goal >= l->lo && goal <= l->hi);
	assert_true(fabs(step) <= l->vmax * l->dt + EPS);
	assert_true(fabs(step - w->prev_step) <= l->amax * l->dt * l->dt + EPS);
	w->prev_step = step;
	w->prev = goal;
	w->steps++;
}

static void no_input_breaks_the_limits(void **state)
{
	struct amb_limiter l;
	struct watch w = {0};
	(void)state;
	assert_int_equal(amb_limiter_init(&l, 1000, 3000, 2000, 20000, 0.01, 2000), 0);
	w.prev = 2000;
	for (int i = 0; i < 200000; i++) {
		double r = urand(), target;
		unsigned f;
		if (r < 0.05)
			target = NAN;
		else if (r < 0.08)
			target = r < 0.065 ? INFINITY : -INFINITY;
		else if (r < 0.3)
			target = -1e9 + urand() * 2e9; /* wild */
		else if (r < 0.5)
			target = urand() < 0.5 ? 1000 : 3000; /* slam into the ends */
		else if (r < 0.55)
			target = w.prev; /* hold */
		else
			target = 900 + urand() * 2200; /* anywhere near the range */
		/* runs of the same target, so it gets to brake and arrive */
		int run = 1 + (int)(urand() * 40);
		for (int k = 0; k < run; k++)
			check_step(&l, &w, amb_limiter_step(&l, target, &f));
	}
	assert_true(w.steps > 200000);
}

static void passes_a_feasible_target_unchanged(void **state)
{
	struct amb_limiter l;
	unsigned f, all = 0;
	(void)state;
	/* a 1 Hz swing of 200 ticks from rest: peak 1257 ticks/s, 7896 ticks/s^2 */
	assert_int_equal(amb_limiter_init(&l, 0, 4095, 2000, 20000, 0.01, 2048), 0);
	for (int i = 0; i < 500; i++) {
		double target = 2048 + 200 * (1 - cos(2 * M_PI * i * 0.01));
		double g = amb_limiter_step(&l, target, &f);
		all |= f;
		assert_true(fabs(g - target) < 1e-9);
	}
	assert_int_equal(all, 0);
}

static void reports_each_limit(void **state)
{
	struct amb_limiter l;
	unsigned f;
	(void)state;
	assert_int_equal(amb_limiter_init(&l, 1000, 3000, 2000, 20000, 0.01, 2000), 0);
	amb_limiter_step(&l, 5000, &f);
	assert_true(f & AMB_CLAMP_POSITION);
	assert_true(f & AMB_CLAMP_ACCEL);
	for (int i = 0; i < 30; i++)
		amb_limiter_step(&l, 3000, &f);
	assert_true(f & AMB_CLAMP_VELOCITY);
	double held = amb_limiter_pos(&l);
	amb_limiter_step(&l, NAN, &f);
	assert_true(f & AMB_CLAMP_INVALID);
	/* a NaN target means hold: it brakes, never runs on */
	for (int i = 0; i < 100; i++)
		amb_limiter_step(&l, NAN, &f);
	assert_true(fabs(amb_limiter_pos(&l) - held) < 400);
	double p = amb_limiter_pos(&l);
	amb_limiter_step(&l, NAN, &f);
	assert_true(fabs(amb_limiter_pos(&l) - p) < EPS);
}

static void arrives_at_a_step_target_without_overshoot(void **state)
{
	struct amb_limiter l;
	unsigned f;
	double g = 0, maxg = 0;
	(void)state;
	assert_int_equal(amb_limiter_init(&l, 0, 4095, 1500, 10000, 0.005, 1000), 0);
	for (int i = 0; i < 1000; i++) {
		g = amb_limiter_step(&l, 2500, &f);
		if (g > maxg)
			maxg = g;
	}
	assert_true(fabs(g - 2500) < 1e-6);
	assert_true(maxg <= 2500 + 1e-6);
}

static void refuses_bad_setup(void **state)
{
	struct amb_limiter l;
	(void)state;
	assert_int_equal(amb_limiter_init(&l, 0, 4095, 0, 100, 0.01, 10), -1);
	assert_int_equal(errno, EINVAL);
	assert_int_equal(amb_limiter_init(&l, 0, 4095, NAN, 100, 0.01, 10), -1);
	assert_int_equal(amb_limiter_init(&l, 10, 10, 1, 100, 0.01, 10), -1);
	assert_int_equal(amb_limiter_init(&l, 0, 4095, 1, 100, 0.01, 5000), -1);
	assert_int_equal(errno, AMB_ERANGE);
	assert_int_equal(amb_limiter_init(&l, 0, 4095, 1, 100, 0.01, NAN), -1);
}

static void move_profile_and_duration(void **state)
{
	double d = 1000, vmax = 2000, amax = 20000, T;
	double peak_v = 0, peak_a = 0, prev = 0, prev_v = 0;
	int n = 100000;
	(void)state;
	assert_true(amb_move_profile(-1) == 0 && amb_move_profile(0) == 0);
	assert_true(amb_move_profile(1) == 1 && amb_move_profile(7) == 1);
	assert_true(amb_move_profile(NAN) == 0);
	assert_true(fabs(amb_move_profile(0.5) - 0.5) < 1e-12);
	T = amb_move_duration(d, vmax, amax, 0.5, 0.1);
	for (int i = 1; i <= n; i++) {
		double x = d * amb_move_profile((double)i / n);
		double v = (x - prev) / (T / n);
		double a = (v - prev_v) / (T / n);
		peak_v = fmax(peak_v, fabs(v));
		if (i > 1)
			peak_a = fmax(peak_a, fabs(a));
		prev = x;
		prev_v = v;
	}
	assert_true(peak_v <= 0.5 * vmax * 1.001);
	assert_true(peak_a <= 0.5 * amax * 1.001);
	/* one of the two limits is the binding one */
	assert_true(peak_v > 0.49 * vmax || peak_a > 0.49 * amax);
	assert_true(amb_move_duration(0, vmax, amax, 0.5, 0.25) == 0.25);
	assert_true(amb_move_duration(NAN, vmax, amax, 0.5, 0.25) == 0.25);
	/* limits that allow no finite move plan none, never the shortest one */
	assert_true(isinf(amb_move_duration(d, 0, amax, 0.5, 0.25)));
	assert_true(isinf(amb_move_duration(d, vmax, -1, 0.5, 0.25)));
	assert_true(isinf(amb_move_duration(d, vmax, NAN, 0.5, 0.25)));
	assert_true(isinf(amb_move_duration(d, 1e-320, amax, 0.5, 0.25)));
	/* a soft move is the same at half the limits */
	assert_true(amb_soft_move_s(d, vmax, amax) == amb_move_duration(d, vmax, amax, 0.5, AMB_SOFT_MIN_S));
	assert_true(amb_soft_move_s(d, vmax, 1e-29) > AMB_SOFT_MAX_S);
}

static void event_ring_keeps_order_and_counts_drops(void **state)
{
	struct amb_event_ring *r = amb_event_ring_new(3);
	struct amb_event ev;
	(void)state;
	assert_non_null(r);
	assert_int_equal(amb_event_push(r, 0.1, 4, AMB_EV_FAULT_TIMEOUT, 0, "no reply"), 0);
	assert_int_equal(amb_event_push(r, 0.2, 5, AMB_EV_CLAMP_ACCEL, 1, NULL), 0);
	assert_int_equal(amb_event_push(r, 0.3, -1, AMB_EV_PARAM, 0,
					"a detail far longer than the ring keeps for any record"),
			 0);
	assert_int_equal(amb_event_push(r, 0.4, 1, AMB_EV_RETRY, 2, NULL), -1);
	assert_int_equal(errno, ENOSPC);
	assert_int_equal(amb_event_ring_count(r), 3);
	assert_int_equal(amb_event_pop(r, &ev), 1);
	assert_int_equal(ev.servo_id, 4);
	assert_string_equal(ev.detail, "no reply");
	assert_string_equal(amb_event_kind_name(ev.kind), "fault-timeout");
	assert_int_equal(amb_event_push(r, 0.5, 2, AMB_EV_RETRY, 2, NULL), 0);
	assert_int_equal(amb_event_pop(r, &ev), 1);
	assert_true(ev.t_s == 0.2);
	assert_int_equal(amb_event_pop(r, &ev), 1);
	assert_int_equal(strlen(ev.detail), AMB_EVENT_DETAIL_MAX - 1);
	assert_int_equal(amb_event_pop(r, &ev), 1);
	assert_true(ev.t_s == 0.5);
	assert_int_equal(amb_event_pop(r, &ev), 0);
	assert_int_equal(amb_event_ring_take_dropped(r), 1);
	assert_int_equal(amb_event_ring_take_dropped(r), 0);
	for (int k = 0; k < AMB_EV_KINDS; k++)
		assert_int_equal(amb_event_kind_from_name(amb_event_kind_name(k)), k);
	assert_int_equal(amb_event_kind_from_name("nope"), -1);
	amb_event_ring_free(r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(no_input_breaks_the_limits),
	    cmocka_unit_test(passes_a_feasible_target_unchanged),
	    cmocka_unit_test(reports_each_limit),
	    cmocka_unit_test(arrives_at_a_step_target_without_overshoot),
	    cmocka_unit_test(refuses_bad_setup),
	    cmocka_unit_test(move_profile_and_duration),
	    cmocka_unit_test(event_ring_keeps_order_and_counts_drops),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
