/* SPDX-License-Identifier: MIT */
/*
 * The checker passes a recording that keeps every rule, and fails, for the
 * right reason, each recording that was spoiled on purpose in one way.
 */
#include "testutil.h"

#include "ambler/check.h"
#include "ambler/options.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char puppet_yaml[] =
    "version: 1\n"
    "bus: {protocol: dxl2, port: sim}\n"
    "rate_hz: 100\n"
    "servo_defaults: {model: xl430, max_velocity_dps: 100, max_accel_dps2: 2000,\n"
    "                 limits_deg: [-60, 60], calibration: [[-90, 1024], [0, 2048], [90, 3072]]}\n"
    "servos:\n"
    "  - {id: 1, joint: lf.elbow}\n"
    "  - {id: 2, joint: rf.elbow}\n";

#define ROWS 400

/* A recording as numbers, spoiled by the tests, then written as text. */
struct sample {
	double t[ROWS];
	long goal[ROWS][2], present[ROWS][2];
	int present_ok[ROWS][2];
	char events[4096];
};

static struct amb_puppet puppet;

static void make_good(struct sample *s)
{
	memset(s, 0, sizeof *s);
	for (int k = 0; k < ROWS; k++) {
		double t = k * 0.01;
		s->t[k] = t + 0.0001 * ((k * 7) % 5); /* a little jitter */
		for (int i = 0; i < 2; i++) {
			/* 1 - cos: starts at rest; 0.5 Hz, 300 ticks: 942 ticks/s, 2961 ticks/s^2
			 */
			double g = 2048 + (i ? -1 : 1) * 300 * (1 - cos(2 * M_PI * 0.5 * t));
			s->goal[k][i] = lround(g);
			s->present[k][i] = s->goal[k > 2 ? k - 2 : 0][i] + (k % 3) - 1;
			s->present_ok[k][i] = 1;
		}
	}
	s->present[0][0] = 2048;
	s->present[0][1] = 2048;
	snprintf(s->events, sizeof s->events,
		 "t_s,servo_id,label,kind,value,detail\n"
		 "0.000000,-1,,start,100.000000,servos=2\n"
		 "0.000000,-1,,soft-start,0.000000,\n"
		 "0.000000,-1,,gait-start,0.000000,\n"
		 "1.500000,-1,,param,0.000000,gait=trot/0.5\n"
		 "3.990000,-1,,soft-stop,0.000000,\n");
}

static char *to_csv(const struct sample *s)
{
	size_t cap = ROWS * 64 + 128, n = 0;
	char *buf = malloc(cap);
	assert_non_null(buf);
	n +=
	    (size_t)snprintf(buf + n, cap - n,
			     "t_s,lf.elbow.goal,lf.elbow.present,rf.elbow.goal,rf.elbow.present\n");
	for (int k = 0; k < ROWS; k++) {
		n += (size_t)snprintf(buf + n, cap - n, "%.6f", s->t[k]);
		for (int i = 0; i < 2; i++) {
			n += (size_t)snprintf(buf + n, cap - n, ",%ld,", s->goal[k][i]);
			if (s->present_ok[k][i])
				n += (size_t)snprintf(buf + n, cap - n, "%ld", s->present[k][i]);
		}
		n += (size_t)snprintf(buf + n, cap - n, "\n");
	}
	return buf;
}

static int judge(const struct sample *s, const struct sample *ref, struct amb_check_report *r)
{
	struct amb_recording rec, rrec;
	struct amb_check_opts o;
	struct amb_diag d = {0};
	char *csv = to_csv(s), *rcsv = ref ? to_csv(ref) : NULL;
	int rc;
	amb_check_defaults(&o);
	o.tracking_ticks = 20;
	if (amb_recording_parse(&rec, csv, strlen(csv), "rec.csv", s->events, strlen(s->events),
				"rec.events.csv", &d) < 0)
		fail_msg("%s:%d: %s", d.file, d.line, d.msg);
	if (ref)
		assert_int_equal(amb_recording_parse(&rrec, rcsv, strlen(rcsv), "ref.csv",
						     ref->events, strlen(ref->events), "ref.events",
						     &d),
				 0);
	rc = amb_check_run(&puppet, &rec, ref ? &rrec : NULL, &o, r, &d);
	amb_recording_release(&rec);
	if (ref)
		amb_recording_release(&rrec);
	free(csv);
	free(rcsv);
	return rc;
}

/* Only the named check fails. */
static void expect_only(const struct amb_check_report *r, int kind)
{
	for (int k = 0; k < AMB_CHECKS; k++)
		if (r->pass[k] != (k != kind))
			fail_msg("check %s: pass=%d (%s), expected only %s to fail",
				 amb_check_name(k), r->pass[k], r->note[k], amb_check_name(kind));
}

static int setup(void **state)
{
	struct amb_diag d = {0};
	(void)state;
	if (amb_puppet_parse(puppet_yaml, strlen(puppet_yaml), "p.yaml", &puppet, &d) < 0)
		fail_msg("%s:%d: %s", d.file, d.line, d.msg);
	return 0;
}

static struct sample s, ref;
static struct amb_check_report r;

static void good_recording_passes(void **state)
{
	(void)state;
	make_good(&s);
	make_good(&ref);
	assert_int_equal(judge(&s, &ref, &r), 0);
	for (int k = 0; k < AMB_CHECKS; k++)
		assert_true(r.pass[k]);
	assert_int_equal(r.lag_cycles, 2);
	assert_true(r.servo[0].track_max <= 1);
	assert_int_equal(r.param_changes, 1);
	assert_true(fabs(r.period_s - 0.01) < 1e-12);
	assert_true(r.period_err_max_s < 0.0005);
	assert_true(r.servo[0].ref_goal_dev == 0);
	/* 100 deg/s at 1024/90 ticks per degree: 11.4 ticks per cycle, plus one for rounding */
	assert_true(fabs(r.servo[0].step_limit - (100 * 1024.0 / 90 * 0.01 + 1)) < 1e-9);
}

static void goal_outside_range_fails(void **state)
{
	(void)state;
	make_good(&s);
	/* the top of the swing reaches 2648; the limit is 2048 + 60 deg = 2730.7 */
	for (int k = 0; k < ROWS; k++)
		s.goal[k][0] = 2048 + (s.goal[k][0] - 2048) * 7 / 5;
	for (int k = 0; k < ROWS; k++)
		s.present[k][0] = s.goal[k > 2 ? k - 2 : 0][0];
	s.present[0][0] = 2048;
	assert_int_equal(judge(&s, NULL, &r), 1);
	assert_false(r.pass[AMB_CHECK_RANGE]);
	assert_true(r.servo[0].out_of_range > 0);
	assert_int_equal(r.servo[1].out_of_range, 0);
}

static void velocity_step_fails(void **state)
{
	(void)state;
	make_good(&s);
	/* 13 ticks per cycle against 12.4 allowed, reached gently */
	for (int k = 0; k < ROWS; k++) {
		double t = k * 0.01;
		s.goal[k][1] = 2048 - lround(13.0 * 100 * (t > 0.5 ? t - 0.25 : t * t));
		s.present[k][1] = s.goal[k > 2 ? k - 2 : 0][1];
	}
	s.present[0][1] = 2048;
	for (int k = 0; k < ROWS; k++)
		if (s.goal[k][1] < 1400) {
			s.goal[k][1] = s.goal[k - 1][1];
			s.present[k][1] = s.goal[k - 2][1];
		}
	assert_int_equal(judge(&s, NULL, &r), 1);
	assert_false(r.pass[AMB_CHECK_VELOCITY]);
	assert_true(r.servo[1].step_violations > 0);
}

static void acceleration_kink_fails(void **state)
{
	(void)state;
	make_good(&s);
	/* a 6-tick kink: well within the step limit, beyond 4.3 ticks per cycle^2 */
	for (int k = 200; k < ROWS; k++)
		s.goal[k][0] += 6;
	for (int k = 0; k < ROWS; k++)
		s.present[k][0] = s.goal[k > 2 ? k - 2 : 0][0];
	s.present[0][0] = 2048;
	assert_int_equal(judge(&s, NULL, &r), 1);
	expect_only(&r, AMB_CHECK_ACCEL);
	assert_true(fabs(r.servo[0].first_violation_t - s.t[200]) < 1e-9);
}

static void late_cycles_fail_timing(void **state)
{
	(void)state;
	make_good(&s);
	/* one cycle 4 ms late (and the next early): the max shows it, p99 does not */
	s.t[100] += 0.004;
	assert_int_equal(judge(&s, NULL, &r), 0);
	assert_true(r.period_err_max_s > 0.0035);
	/* every 4th cycle late: p99 sees it */
	for (int k = 0; k < ROWS; k++)
		if (k % 4 == 1)
			s.t[k] += 0.004;
	assert_int_equal(judge(&s, NULL, &r), 1);
	expect_only(&r, AMB_CHECK_TIMING);
	assert_true(r.period_err_p99_s > 0.0035);
}

static void drift_fails_timing(void **state)
{
	(void)state;
	make_good(&s);
	/* 10.05 ms cycles: each on its own nearly right, together 20 ms late */
	for (int k = 0; k < ROWS; k++)
		s.t[k] = k * 0.01005;
	assert_int_equal(judge(&s, NULL, &r), 1);
	expect_only(&r, AMB_CHECK_TIMING);
	assert_true(r.drift_s > 0.015);
}

static void servo_not_following_fails_tracking(void **state)
{
	(void)state;
	make_good(&s);
	for (int k = 250; k < 300; k++)
		s.present[k][1] = 2048;
	assert_int_equal(judge(&s, NULL, &r), 1);
	expect_only(&r, AMB_CHECK_TRACKING);
	assert_true(r.servo[1].track_max > 100);
}

static void clamp_during_change_fails_continuity(void **state)
{
	(void)state;
	make_good(&s);
	strcat(s.events, "1.700000,1,lf.elbow,clamp-accel,0.000000,\n");
	assert_int_equal(judge(&s, NULL, &r), 1);
	expect_only(&r, AMB_CHECK_CONTINUITY);
	/* the same clamp away from any change is the limiter at work, not a jump */
	make_good(&s);
	strcat(s.events, "3.000000,1,lf.elbow,clamp-accel,0.000000,\n");
	assert_int_equal(judge(&s, NULL, &r), 0);
}

static void start_away_from_present_fails(void **state)
{
	(void)state;
	make_good(&s);
	s.present[0][1] = 1900; /* the servo was elsewhere, the first goal ignores it */
	assert_int_equal(judge(&s, NULL, &r), 1);
	expect_only(&r, AMB_CHECK_SOFT_START);
	make_good(&s);
	s.present_ok[0][0] = 0;
	assert_int_equal(judge(&s, NULL, &r), 1);
	assert_false(r.pass[AMB_CHECK_SOFT_START]);
	make_good(&s);
	memmove(strstr(s.events, "0.000000,-1,,soft-start"),
		strstr(s.events, "0.000000,-1,,gait-start"),
		strlen(strstr(s.events, "0.000000,-1,,gait-start")) + 1);
	assert_int_equal(judge(&s, NULL, &r), 1);
	expect_only(&r, AMB_CHECK_SOFT_START);
}

static void recorded_fault_fails(void **state)
{
	(void)state;
	make_good(&s);
	strcat(s.events, "2.500000,2,rf.elbow,fault-timeout,0.000000,no reply\n");
	assert_int_equal(judge(&s, NULL, &r), 1);
	expect_only(&r, AMB_CHECK_FAULTS);
}

static void deviation_from_reference_fails(void **state)
{
	(void)state;
	make_good(&s);
	make_good(&ref);
	for (int k = 100; k < 110; k++) /* a bump of up to 3 ticks */
		ref.goal[k][1] += k < 105 ? (k - 100) / 2 : (110 - k) / 2 + 1;
	assert_int_equal(judge(&s, &ref, &r), 1);
	expect_only(&r, AMB_CHECK_REFERENCE);
	assert_true(r.servo[1].ref_goal_dev == 3);
	assert_true(r.servo[0].ref_goal_dev == 0);
}

static void recording_reader_rejects_and_tolerates(void **state)
{
	struct amb_recording rec;
	struct amb_diag d = {0};
	const char *cut = "t_s,a.goal,a.present\n0.0,1,2\n0.01,2,";
	const char *bad_cell = "t_s,a.goal,a.present\n0.0,1,2\n0.01,x,3\n";
	const char *bad_header = "t_s,a.goal,b.present\n";
	const char *backwards = "t_s,a.goal,a.present\n0.02,1,2\n0.01,2,3\n";
	(void)state;
	assert_int_equal(amb_recording_parse(&rec, cut, strlen(cut), "c", NULL, 0, NULL, &d), 0);
	assert_int_equal(rec.n_rows, 1);
	assert_int_equal(rec.truncated, 1);
	amb_recording_release(&rec);
	assert_int_equal(
	    amb_recording_parse(&rec, bad_cell, strlen(bad_cell), "c", NULL, 0, NULL, &d), -1);
	assert_int_equal(d.line, 3);
	assert_non_null(strstr(d.msg, "a.goal"));
	assert_int_equal(
	    amb_recording_parse(&rec, bad_header, strlen(bad_header), "c", NULL, 0, NULL, &d), -1);
	assert_int_equal(d.line, 1);
	assert_int_equal(
	    amb_recording_parse(&rec, backwards, strlen(backwards), "c", NULL, 0, NULL, &d), -1);
	assert_int_equal(d.line, 3);
	assert_int_equal(amb_recording_parse(&rec, cut, strlen(cut), "c", "t_s,x\n", 6, "e", &d),
			 -1);
	assert_string_equal(d.file, "e");
}

static void cli_end_to_end(void **state)
{
	char dir[256], csv[300], ev[300], pp[300], bad[300], badev[300];
	char *out = NULL, *err = NULL, *text;
	FILE *f;
	(void)state;
	snprintf(dir, sizeof dir, "%s", tu_tmpdir());
	snprintf(csv, sizeof csv, "%s/run.csv", dir);
	snprintf(ev, sizeof ev, "%s/run.events.csv", dir);
	snprintf(bad, sizeof bad, "%s/bad.csv", dir);
	snprintf(badev, sizeof badev, "%s/bad.events.csv", dir);
	snprintf(pp, sizeof pp, "%s/p.yaml", dir);
	tu_write_file(pp, puppet_yaml);
	make_good(&s);
	text = to_csv(&s);
	tu_write_file(csv, text);
	free(text);
	tu_write_file(ev, s.events);
	assert_int_equal(tu_run(&out, &err, "%s check %s --puppet %s", AMBLER_TEST_BINARY, csv, pp),
			 0);
	assert_non_null(strstr(out, "check passed"));
	free(out);
	free(err);
	assert_int_equal(tu_run(&out, &err, "%s check %s --puppet %s --against %s --json",
				AMBLER_TEST_BINARY, csv, pp, csv),
			 0);
	assert_non_null(strstr(out, "\"pass\": true"));
	assert_non_null(strstr(out, "\"ref_goal_dev\": 0"));
	free(out);
	free(err);
	{
		char svg[320], *drawing;
		snprintf(svg, sizeof svg, "%s/run.svg", dir);
		assert_int_equal(tu_run(&out, &err,
					"%s check %s --puppet %s --plot %s --plot-servos rf.elbow",
					AMBLER_TEST_BINARY, csv, pp, svg),
				 0);
		free(out);
		free(err);
		drawing = tu_read_file(svg, NULL);
		assert_non_null(drawing);
		assert_non_null(strstr(drawing, "<svg"));
		assert_non_null(strstr(drawing, "rf.elbow goal"));
		assert_non_null(strstr(drawing, "rf.elbow present"));
		assert_null(strstr(drawing, "lf.elbow goal"));
		free(drawing);
		assert_int_equal(tu_run(&out, &err,
					"%s check %s --puppet %s --plot %s --plot-servos knee",
					AMBLER_TEST_BINARY, csv, pp, svg),
				 2); /* the command line's fault */
		assert_non_null(strstr(err, "no servo 'knee'"));
		free(out);
		free(err);
	}
	s.goal[300][0] += 40;
	text = to_csv(&s);
	tu_write_file(bad, text);
	free(text);
	f = fopen(badev, "w");
	fputs(s.events, f);
	fclose(f);
	assert_int_equal(
	    tu_run(&out, &err, "%s check %s --puppet %s --json", AMBLER_TEST_BINARY, bad, pp), 1);
	assert_non_null(strstr(out, "\"velocity\": {\"pass\": false"));
	free(out);
	free(err);
	assert_int_equal(tu_run(&out, &err, "%s check %s", AMBLER_TEST_BINARY, bad), 2);
	free(out);
	free(err);
	assert_int_equal(
	    tu_run(&out, &err, "%s check %s/none.csv --puppet %s", AMBLER_TEST_BINARY, dir, pp), 3);
	assert_non_null(strstr(err, "none.csv"));
	free(out);
	free(err);
	assert_int_equal(tu_run(&out, &err, "%s check --help", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(out, "usage: ambler check"));
	free(out);
	free(err);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(good_recording_passes),
	    cmocka_unit_test(goal_outside_range_fails),
	    cmocka_unit_test(velocity_step_fails),
	    cmocka_unit_test(acceleration_kink_fails),
	    cmocka_unit_test(late_cycles_fail_timing),
	    cmocka_unit_test(drift_fails_timing),
	    cmocka_unit_test(servo_not_following_fails_tracking),
	    cmocka_unit_test(clamp_during_change_fails_continuity),
	    cmocka_unit_test(start_away_from_present_fails),
	    cmocka_unit_test(recorded_fault_fails),
	    cmocka_unit_test(deviation_from_reference_fails),
	    cmocka_unit_test(recording_reader_rejects_and_tolerates),
	    cmocka_unit_test(cli_end_to_end),
	};
#if !AMBLER_HAVE_YAML
	(void)tests;
	(void)setup;
	puts("built without libyaml: nothing to test");
	return 0;
#endif
	return cmocka_run_group_tests(tests, setup, NULL);
}
