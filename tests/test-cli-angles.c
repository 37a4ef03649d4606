/* SPDX-License-Identifier: MIT */
/* `ambler angles` end to end: output shape, changes, errors, help. */
#include "testutil.h"

#include "ambler/synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char libdir[256];

static int setup(void **state)
{
	struct amb_motion_lib *lib = tu_make_library();
	(void)state;
	snprintf(libdir, sizeof libdir, "%s", tu_tmpdir());
	for (int e = 0; e < amb_motion_lib_count(lib); e++) {
		char path[512];
		snprintf(path, sizeof path, "%s/ex%02d.motion", libdir, e);
		if (amb_example_save(amb_motion_lib_get(lib, e), path) < 0)
			fail_msg("save %s", path);
	}
	amb_motion_lib_free(lib);
	return 0;
}

/* Parse CSV rows into t[] and v[][16]; returns the row count. */
static int parse_rows(char *out, double *t, double (*v)[AMB_JOINTS], int max)
{
	char *save = NULL, *line = strtok_r(out, "\n", &save);
	int n = 0;
	assert_non_null(line); /* header */
	while ((line = strtok_r(NULL, "\n", &save)) != NULL && n < max) {
		char *e;
		t[n] = strtod(line, &e);
		for (int j = 0; j < AMB_JOINTS; j++) {
			assert_true(*e == ',');
			v[n][j] = strtod(e + 1, &e);
		}
		assert_true(*e == '\0');
		n++;
	}
	return n;
}

#define CHANGES "--change 1:gait=run/0.5 --change 2.5:weight=50/0 --change 3:speed-multiplier=2"

/* Largest step between rows at a time step, through three changes. */
static double worst_step(double step, double *last_elbow)
{
	static double t[4100], v[4100][AMB_JOINTS];
	char *out = NULL;
	double worst = 0;
	int n;
	assert_int_equal(tu_run(&out, NULL, "%s angles --motions %s --gait walk --from 0 --to 4 --step %g " CHANGES,
				AMBLER_TEST_BINARY, libdir, step), 0);
	n = parse_rows(out, t, v, 4100);
	assert_int_equal(n, (int)lround(4 / step) + 1);
	assert_float_equal(t[n - 1], 4.0, 1e-9);
	for (int i = 1; i < n; i++)
		for (int j = 0; j < AMB_JOINTS; j++)
			if (fabs(v[i][j] - v[i - 1][j]) > worst)
				worst = fabs(v[i][j] - v[i - 1][j]);
	*last_elbow = v[n - 1][AMB_LF_ELBOW];
	free(out);
	return worst;
}

static void test_change_is_smooth_and_applied(void **state)
{
	double e1, e2, coarse = worst_step(0.002, &e1), fine = worst_step(0.001, &e2);
	char *walk = NULL;
	(void)state;
	print_message("largest step through three changes: %.3f deg in 2 ms, %.3f deg in 1 ms\n", coarse, fine);
	/* continuous: halving the step halves the largest step */
	assert_true(fine < 0.6 * coarse);
	assert_float_equal(e1, e2, 1e-6); /* the same trajectory whatever the step */
	/* the changes took effect: the end differs from a plain walk */
	assert_int_equal(tu_run(&walk, NULL, "%s angles --motions %s --gait walk --from 4 --to 4", AMBLER_TEST_BINARY,
				libdir), 0);
	{
		char *row = strchr(walk, '\n') + 1, *e;
		double v[AMB_JOINTS];
		strtod(row, &e);
		for (int j = 0; j < AMB_JOINTS; j++)
			v[j] = strtod(e + 1, &e);
		assert_true(fabs(v[AMB_LF_ELBOW] - e1) > 0.5);
	}
	free(walk);
}

static void test_table_and_help(void **state)
{
	char *out = NULL, svg[512], *text;
	(void)state;
	snprintf(svg, sizeof svg, "%s/angles.svg", tu_tmpdir());
	assert_int_equal(tu_run(NULL, NULL, "%s angles --motions %s --to 2 --plot %s", AMBLER_TEST_BINARY, libdir, svg), 0);
	assert_int_equal(tu_run(NULL, NULL, "xmllint --noout %s", svg), 0);
	text = tu_read_file(svg, NULL);
	assert_non_null(text);
	for (int j = 0; j < AMB_JOINTS; j++)
		assert_non_null(strstr(text, amb_joint_name(j)));
	assert_non_null(strstr(text, "deg"));
	assert_int_equal(tu_run(NULL, NULL, "test $(grep -o \"<polyline\" %s | wc -l) -eq 16", svg), 0);
	free(text);
	assert_int_equal(tu_run(&out, NULL, "%s angles --motions %s --format table --to 0.1", AMBLER_TEST_BINARY, libdir), 0);
	assert_non_null(strstr(out, "      t_s lf.shoulder"));
	free(out);
	assert_int_equal(tu_run(&out, NULL, "%s angles --help", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(out, "--change T:NAME=VALUE"));
	free(out);
	assert_int_equal(tu_run(&out, NULL, "%s --help", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(out, "angles"));
	free(out);
	/* git-style: "ambler help angles" is "ambler angles --help" */
	assert_int_equal(tu_run(&out, NULL, "%s help angles", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(out, "usage: ambler angles [OPTIONS]"));
	free(out);
	assert_int_equal(tu_run(NULL, NULL, "%s help frobnicate", AMBLER_TEST_BINARY), 2);
}

/* Two changes of one parameter at one time apply in the order given. */
static void test_same_time_changes_in_order(void **state)
{
	char *both = NULL, *last = NULL;
	(void)state;
	assert_int_equal(tu_run(&both, NULL, "%s angles --motions %s --to 2 --step 0.1 --change 1:weight=50/0.2 "
				"--change 1:weight=-50/0.2", AMBLER_TEST_BINARY, libdir), 0);
	assert_int_equal(tu_run(&last, NULL, "%s angles --motions %s --to 2 --step 0.1 --change 1:weight=-50/0.2",
				AMBLER_TEST_BINARY, libdir), 0);
	assert_string_equal(both, last);
	free(both);
	free(last);
}

static void test_errors(void **state)
{
	char *err = NULL, bad[512];
	(void)state;
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions %s --weight 60", AMBLER_TEST_BINARY, libdir), 2);
	assert_non_null(strstr(err, "ambler angles: weight: 60 is outside -50..50"));
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions %s --change 1:danger=3", AMBLER_TEST_BINARY, libdir), 2);
	assert_non_null(strstr(err, "unknown gait parameter 'danger'"));
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions %s --change 1gait=3", AMBLER_TEST_BINARY, libdir), 2);
	assert_non_null(strstr(err, "expected T:NAME=VALUE"));
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s angles --bogus", AMBLER_TEST_BINARY), 2);
	assert_non_null(strstr(err, "try 'ambler angles --help'"));
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions /nonexistent", AMBLER_TEST_BINARY), 3);
	assert_non_null(strstr(err, "/nonexistent: cannot read directory"));
	free(err);
	snprintf(bad, sizeof bad, "%s/zz.motion", libdir);
	tu_write_file(bad, "ambler-motion 1\ngait walk\nperiod_s fast\n");
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions %s", AMBLER_TEST_BINARY, libdir), 3);
	assert_non_null(strstr(err, "zz.motion:3: period_s: 'fast' is not a finite number"));
	free(err);
	remove(bad);
	assert_int_equal(tu_run(NULL, &err, "%s frobnicate", AMBLER_TEST_BINARY), 2);
	assert_non_null(strstr(err, "unknown command 'frobnicate'"));
	free(err);
}

/* Word-valued parameters say which words they take; no value is silently cut short. */
static void test_parameter_words(void **state)
{
	char *err = NULL;
	(void)state;
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions %s --gait gallop", AMBLER_TEST_BINARY, libdir), 2);
	assert_non_null(strstr(err, "ambler angles: gait: 'gallop': expected walk, trot, run or a number in 0..2"));
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions %s --change 1:speed=fast", AMBLER_TEST_BINARY, libdir),
			 2);
	assert_non_null(strstr(err, "ambler angles: speed: 'fast': expected auto or locked"));
	free(err);
	/* every parameter is listed, the trait axes included */
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions %s --trait danger=3", AMBLER_TEST_BINARY, libdir), 2);
	assert_non_null(strstr(err, "unknown gait parameter 'danger' (this library's: gait, "));
	assert_non_null(strstr(err, ", weight, age)"));
	free(err);
	/* getopt's own message names the command, and is not followed by a wrong one */
	assert_int_equal(tu_run(NULL, &err, "%s angles --step", AMBLER_TEST_BINARY), 2);
	assert_string_equal(err, "ambler angles: option '--step' requires an argument\ntry 'ambler angles --help'\n");
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s shape scale --bogus", AMBLER_TEST_BINARY), 2);
	assert_string_equal(err, "ambler shape scale: unrecognized option '--bogus'\ntry 'ambler shape --help'\n");
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions ''", AMBLER_TEST_BINARY), 2);
	assert_non_null(strstr(err, "ambler angles: --motions: expected a directory"));
	free(err);
	/* times beyond 1e6 s are refused with the bound, in angles and analyze */
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions %s --from 1e300 --to 1e300", AMBLER_TEST_BINARY, libdir),
			 2);
	assert_non_null(strstr(err, "ambler angles: --from: expected seconds in 0 .. 1e6"));
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s analyze --motions %s --at 1e300", AMBLER_TEST_BINARY, libdir), 2);
	assert_non_null(strstr(err, "ambler analyze: --at: expected seconds in 0 .. 1e6"));
	free(err);
	/* 0.1 written with 34 digits: refused, not read as its first 31 characters (1.0) */
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions %s --period-walk 1.00000000000000000000000000000e-1",
				AMBLER_TEST_BINARY, libdir),
			 2);
	assert_non_null(strstr(err, "period-walk: value '1.00000000000000000000000000000e-1' is too long"));
	free(err);
}

/* A ramp shorter than the synthesizer's minimum is raised to it, and said so. */
static void test_short_ramp_notice(void **state)
{
	char *out = NULL, *err = NULL, *same = NULL;
	(void)state;
	assert_int_equal(tu_run(&out, &err, "%s angles --motions %s --to 4 --step 0.05 --change 3:gait=run/0",
				AMBLER_TEST_BINARY, libdir), 0);
	assert_string_equal(err, "ambler angles: --change '3:gait=run/0': ramp 0 s is raised to the minimum, 0.1 s\n");
	assert_int_equal(tu_run(&same, NULL, "%s angles --motions %s --to 4 --step 0.05 --change 3:gait=run/0.1",
				AMBLER_TEST_BINARY, libdir), 0);
	assert_string_equal(out, same);
	free(out), free(err), free(same);
	assert_int_equal(tu_run(&out, &err, "%s angles --motions %s --to 0 --ramp 0.04 --change 0:gait=1",
				AMBLER_TEST_BINARY, libdir), 0);
	assert_string_equal(err, "ambler angles: --ramp: ramp 0.04 s is raised to the minimum, 0.1 s\n");
	free(out), free(err);
	/* at the minimum or above: nothing said */
	assert_int_equal(tu_run(NULL, &err, "%s angles --motions %s --to 0 --ramp 0.1 --change 0:gait=1/0.1",
				AMBLER_TEST_BINARY, libdir), 0);
	assert_string_equal(err, "");
	free(err);
}

/* stride_m of each leg from analyze's table; returns how many rows were read. */
static int analyze_strides(const char *out, double stride[4], double duty[4])
{
	static const char *const legs[4] = { "\nlf ", "\nlh ", "\nrf ", "\nrh " };
	int n = 0;
	for (int leg = 0; leg < 4; leg++) {
		const char *row = strstr(out, legs[leg]);
		int contacts;
		double strike, lift;
		if (row && sscanf(row + 4, "%lf %lf %lf %d %lf", &duty[leg], &strike, &lift, &contacts, &stride[leg]) == 5)
			n++;
	}
	return n;
}

/* Inside a ramp, analyze --at gives the instantaneous gait's whole stride. */
static void test_analyze_inside_a_ramp(void **state)
{
	char *out = NULL, *err = NULL, *trot = NULL;
	double stride[4], duty[4], tstride[4], tduty[4];
	(void)state;
	/* walk -> run over the default 0.5 s from 1 s: at 1.25 s the gait is trot exactly */
	assert_int_equal(tu_run(&out, &err, "%s analyze --change 1:gait=run --at 1.25", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(err, "ambler analyze: note: the gait is changing at 1.25 s; this is the stride of "
				    "its parameters at that instant (gait 1.00, period 0.704 s), held"));
	assert_non_null(strstr(out, "gait 1.00, stride period 0.704 s"));
	assert_int_equal(tu_run(&trot, NULL, "%s analyze --gait trot --at 0.3", AMBLER_TEST_BINARY), 0);
	assert_int_equal(analyze_strides(out, stride, duty), 4);
	assert_int_equal(analyze_strides(trot, tstride, tduty), 4);
	for (int leg = 0; leg < 4; leg++) {
		assert_float_equal(stride[leg], tstride[leg], 0.01);
		assert_float_equal(duty[leg], tduty[leg], 0.01);
	}
	free(out), free(err), free(trot);
	/* anywhere in the ramp, and just before it: no leg strides backwards */
	for (int i = 0; i < 7; i++) {
		double at = 0.9 + 0.1 * i;
		assert_int_equal(tu_run(&out, &err, "%s analyze --change 1:gait=run --at %g", AMBLER_TEST_BINARY, at), 0);
		assert_non_null(strstr(err, "note: "));
		assert_int_equal(analyze_strides(out, stride, duty), 4);
		for (int leg = 0; leg < 4; leg++)
			if (!(stride[leg] > 0))
				fail_msg("analyze --at %g: leg %d stride %g m", at, leg, stride[leg]);
		free(out), free(err);
	}
	/* a change within the stride is named */
	assert_int_equal(tu_run(NULL, &err, "%s analyze --change 1:gait=run --at 0.9", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(err, "note: the change at 1 s (gait=run) falls within this stride and is left out"));
	free(err);
	/* after the ramp: the run, nothing said */
	assert_int_equal(tu_run(NULL, &err, "%s analyze --change 1:gait=run --at 1.6", AMBLER_TEST_BINARY), 0);
	assert_string_equal(err, "");
	free(err);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_change_is_smooth_and_applied),
		cmocka_unit_test(test_table_and_help),
		cmocka_unit_test(test_same_time_changes_in_order),
		cmocka_unit_test(test_errors),
		cmocka_unit_test(test_parameter_words),
		cmocka_unit_test(test_short_ramp_notice),
		cmocka_unit_test(test_analyze_inside_a_ramp),
	};
	return cmocka_run_group_tests(tests, setup, NULL);
}
