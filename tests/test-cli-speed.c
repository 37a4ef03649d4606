/* SPDX-License-Identifier: MIT */
/* --speed-mps end to end: gait and stride period from the creature's size. */
#include "testutil.h"

#include "ambler/motion.h"
#include "ambler/speed.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char pony[512];

static int setup(void **state)
{
	(void)state;
	snprintf(pony, sizeof pony, "%s/pony.shape", tu_tmpdir());
	if (tu_run(NULL, NULL, "%s shape scale horse --factor 0.55 -o %s", AMBLER_TEST_BINARY, pony) != 0)
		fail_msg("shape scale");
	return 0;
}

/* Gait and stride period in analyze's first line. */
static void analyze(const char *args, double *gait, double *period)
{
	char *out = NULL, *err = NULL, *line;
	if (tu_run(&out, &err, "%s analyze %s", AMBLER_TEST_BINARY, args) != 0)
		fail_msg("analyze %s: %s", args, err);
	line = strstr(out, ", gait ");
	assert_non_null(line);
	assert_int_equal(sscanf(line, ", gait %lf, stride period %lf s", gait, period), 2);
	free(out);
	free(err);
}

/* Hip heights: the presets' hip joints over their toes. */
static const struct {
	const char *shape;
	double hip_m;
} creatures[] = { { "horse", 1.271 }, { "lion", 0.800 }, { "fantasy", 1.017 }, { NULL, 0.55 * 1.271 } };

static void test_same_froude_same_gait(void **state)
{
	static const double fr[] = { 0.2, 1.0, 4.0 };
	(void)state;
	for (size_t i = 0; i < 3; i++) {
		double g0 = -1, p0 = 0;
		for (size_t k = 0; k < 4; k++) {
			char args[700];
			double h = creatures[k].hip_m, v = sqrt(fr[i] * AMB_GRAVITY_M_S2 * h), g, p;
			snprintf(args, sizeof args, "--shape %s --speed-mps %.9g", creatures[k].shape ? creatures[k].shape : pony,
				 v);
			analyze(args, &g, &p);
			/* the period printed to the ms: 2.3 sqrt(h/g) Fr^-0.2 */
			if (fabs(p - 2.3 * sqrt(h / AMB_GRAVITY_M_S2) * pow(fr[i], -0.2)) > 0.0006)
				fail_msg("%s: period %g", args, p);
			if (k == 0)
				g0 = g, p0 = p;
			assert_true(g == g0);
			if (fabs(p / p0 - sqrt(h / creatures[0].hip_m)) > 0.002)
				fail_msg("%s: period %g, %g times the horse's; sqrt of the hip heights' ratio %g", args, p,
					 p / p0, sqrt(h / creatures[0].hip_m));
		}
		assert_true(g0 == (fr[i] < 0.5 ? 0 : fr[i] < 2.5 ? 1 : 2));
	}
}

/* Live: the speed changes through --change, gait and period ramp, with hysteresis. */
static void test_speed_changes(void **state)
{
	double g, p, h = creatures[0].hip_m;
	(void)state;
	/* 1.5 m/s walk, then 9 m/s: a gallop once the ramp is over */
	analyze("--speed-mps 1.5 --change 1:speed-mps=9 --at 2", &g, &p);
	assert_true(g == 2);
	assert_true(fabs(p - 2.3 * h * pow(81 / (AMB_GRAVITY_M_S2 * h), 0.3) / 9) < 0.0006);
	/* the brief's spelling is taken too */
	analyze("--speed-mps 1.5 --change 1:speed_mps=9 --at 2", &g, &p);
	assert_true(g == 2);
	/* Fr 0.45 (2.48 m/s on the horse) walks from rest, but a trot slowing to it trots on */
	analyze("--speed-mps 2.48", &g, &p);
	assert_true(g == 0);
	analyze("--speed-mps 3 --change 1:speed-mps=2.48 --at 2", &g, &p);
	assert_true(g == 1);
	analyze("--speed-mps 3 --change 1:speed-mps=2.48 --change 3:speed-mps=2.2 --at 4", &g, &p);
	assert_true(g == 0); /* Fr 0.39: below the down threshold */
	/* a gait given with it is the speed's to choose */
	analyze("--gait run --speed-multiplier 1 --speed-mps 1.5", &g, &p);
	assert_true(g == 0);
}

/* The speed ramps: no step in the joint angles, however fine the time step. */
static double worst_step(double step)
{
	char *out = NULL, *save = NULL, *line;
	double prev[AMB_JOINTS], worst = 0;
	int rows = 0;
	assert_int_equal(tu_run(&out, NULL, "%s angles --shape lion --speed-mps 1 --change 0.5:speed-mps=8 "
				"--change 1.5:speed-mps=2 --from 0 --to 2.5 --step %g", AMBLER_TEST_BINARY, step), 0);
	line = strtok_r(out, "\n", &save); /* header */
	while ((line = strtok_r(NULL, "\n", &save)) != NULL) {
		char *e;
		strtod(line, &e);
		for (int j = 0; j < AMB_JOINTS; j++) {
			double v = strtod(e + 1, &e);
			if (rows && fabs(v - prev[j]) > worst)
				worst = fabs(v - prev[j]);
			prev[j] = v;
		}
		rows++;
	}
	free(out);
	return worst;
}

static void test_speed_change_is_smooth(void **state)
{
	double coarse = worst_step(0.002), fine = worst_step(0.001);
	(void)state;
	print_message("largest step through two speed changes: %.3f deg in 2 ms, %.3f deg in 1 ms\n", coarse, fine);
	assert_true(fine < 0.6 * coarse);
}

static void refused(const char *cmd, const char *args, const char *message)
{
	char *out = NULL, *err = NULL;
	assert_int_equal(tu_run(&out, &err, "%s %s %s </dev/null", AMBLER_TEST_BINARY, cmd, args), 2);
	if (!strstr(err, message))
		fail_msg("ambler %s %s: expected '%s', got '%s'", cmd, args, message, err);
	assert_non_null(strstr(err, "--help"));
	assert_string_equal(out, "");
	free(out);
	free(err);
}

static void test_bad_values(void **state)
{
	(void)state;
	refused("analyze", "--speed-mps 0", "ambler analyze: speed-mps: '0': expected a body speed in m/s, above 0 and at most 100");
	refused("analyze", "--speed-mps -2", "'-2': expected a body speed in m/s");
	refused("analyze", "--speed-mps fast", "'fast': expected a body speed in m/s");
	refused("analyze", "--speed-mps 101", "'101': expected a body speed in m/s, above 0 and at most 100");
	refused("render", "--speed-mps nan -o x.svg", "'nan': expected a body speed");
	refused("analyze", "--speed-mps 1e-6",
		"speed-mps: 1e-6 m/s needs a stride period of 344 s for a hip height of 1.271 m, outside 0.05..60 s");
	refused("analyze", "--change 1:speed-mps=0", "speed-mps: '0': expected a body speed");
	/* without a shape there is no size to go by */
	refused("angles", "--speed-mps 2", "speed-mps: the gait for a speed depends on the creature's size: give --shape");
	refused("angles", "--change 1:speed-mps=2", "give --shape NAME|FILE");
	refused("angles", "--shape unicorn --speed-mps 2", "unknown shape preset 'unicorn'");
	refused("angles", "--shape '' --speed-mps 2", "--shape: expected a shape preset or file");
}

/* run takes --shape for it (a puppet file names no shape). */
static void test_run(void **state)
{
	char puppet[512], args[700], *err = NULL;
	(void)state;
	snprintf(puppet, sizeof puppet, "%s/config/horse.yaml", AMBLER_TEST_SOURCE_DIR);
	snprintf(args, sizeof args, "--speed-mps 3 --no-realtime --quiet --duration 1 %s", puppet);
	refused("run", args, "give --shape");
	assert_int_equal(tu_run(NULL, &err, "%s run %s --shape horse --speed-mps 3 --change 2:speed-mps=1.2 "
				"--no-realtime --quiet --duration 4 </dev/null", AMBLER_TEST_BINARY, puppet), 0);
	free(err);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_same_froude_same_gait),
		cmocka_unit_test(test_speed_changes),
		cmocka_unit_test(test_speed_change_is_smooth),
		cmocka_unit_test(test_bad_values),
		cmocka_unit_test(test_run),
	};
	return cmocka_run_group_tests(tests, setup, NULL);
}
