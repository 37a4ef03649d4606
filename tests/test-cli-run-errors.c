/* SPDX-License-Identifier: MIT */
/* `ambler run` and `ambler check` on bad input: the messages and exit codes an operator sees. */
#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char dir[256], puppet[512];

static int setup(void **state)
{
	(void)state;
	tu_dir_and_horse(dir, sizeof dir, puppet, sizeof puppet);
	return 0;
}

static void test_presets(void **state)
{
	char *err = NULL, bad[512], *text, *at;
	(void)state;
	assert_int_equal(tu_run(NULL, &err, "%s run %s --preset bogus --duration 1", AMBLER_TEST_BINARY, puppet), 2);
	assert_non_null(strstr(err, "no preset 'bogus' (the file's presets: walk, trot, run"));
	free(err);
	/* a bad value inside a preset is the file's fault: its line, exit 3 */
	text = tu_read_file(puppet, NULL);
	at = strstr(text, "walk: { gait: walk,");
	assert_non_null(at);
	memcpy(at, "walk: { gait: wxlk,", 19);
	snprintf(bad, sizeof bad, "%s/bad.yaml", dir);
	tu_write_file(bad, text);
	free(text);
	assert_int_equal(tu_run(NULL, &err, "%s run %s --preset walk --duration 1 --no-realtime", AMBLER_TEST_BINARY, bad),
			 3);
	assert_non_null(strstr(err, "bad.yaml:"));
	assert_non_null(strstr(err, ": preset walk: gait: 'wxlk': expected walk, trot, run"));
	free(err);
}

static void test_options_and_ports(void **state)
{
	char *err = NULL;
	(void)state;
	assert_int_equal(tu_run(NULL, &err, "%s run %s --duration 1e300", AMBLER_TEST_BINARY, puppet), 2);
	assert_non_null(strstr(err, "--duration: expected seconds in 0..3.2e7"));
	free(err);
	for (int i = 0; i < 3; i++) {
		static const char *const cmds[] = { "run", "check", "calibrate" };
		assert_int_equal(tu_run(NULL, &err, "%s %s --bogus", AMBLER_TEST_BINARY, cmds[i]), 2);
		assert_non_null(strstr(err, "unrecognized option '--bogus'"));
		assert_null(strstr(err, "unknown option"));
		assert_non_null(strstr(err, "--help'"));
		free(err);
	}
	assert_int_equal(tu_run(NULL, &err, "%s run %s --bus /dev/null --duration 1", AMBLER_TEST_BINARY, puppet), 4);
	assert_non_null(strstr(err, "/dev/null: cannot open the serial bus: not a serial port or terminal"));
	free(err);
}

static void test_check_gate(void **state)
{
	char *err = NULL, rec[512], empty[512], cmd[2200];
	(void)state;
	snprintf(rec, sizeof rec, "%s/r", dir); /* r.csv, with its events in r.events.csv */
	assert_int_equal(tu_run(NULL, NULL, "%s run %s --duration 0.5 --no-realtime --record %s.csv", AMBLER_TEST_BINARY,
				puppet, rec), 0);
	/* a recording with a header and no rows judges nothing: bad input, not a pass */
	snprintf(empty, sizeof empty, "%s/empty", dir);
	snprintf(cmd, sizeof cmd, "head -n 1 %s.csv > %s.csv && cp %s.events.csv %s.events.csv", rec, empty, rec, empty);
	assert_int_equal(system(cmd), 0);
	assert_int_equal(tu_run(NULL, &err, "%s check %s.csv --puppet %s", AMBLER_TEST_BINARY, empty, puppet), 3);
	assert_non_null(strstr(err, "empty.csv: no rows to judge"));
	free(err);
	/* without its events file the faults cannot be judged: refused unless asked */
	assert_int_equal(tu_run(NULL, NULL, "%s check %s.csv --puppet %s", AMBLER_TEST_BINARY, rec, puppet), 0);
	snprintf(cmd, sizeof cmd, "rm %s.events.csv", rec);
	assert_int_equal(system(cmd), 0);
	assert_int_equal(tu_run(NULL, &err, "%s check %s.csv --puppet %s", AMBLER_TEST_BINARY, rec, puppet), 3);
	assert_non_null(strstr(err, "no events file"));
	free(err);
	assert_int_not_equal(tu_run(NULL, NULL, "%s check %s.csv --puppet %s --no-events", AMBLER_TEST_BINARY, rec, puppet),
			     3);
}

/* The horse with one text replaced; written to dir/name. */
static void horse_with(const char *name, const char *what, const char *with, char *path, size_t cap)
{
	char *text = tu_read_file(puppet, NULL), *at = strstr(text, what), *out;
	size_t n = strlen(text) + strlen(with) + 1;
	assert_non_null(at);
	out = malloc(n);
	assert_non_null(out);
	snprintf(out, n, "%.*s%s%s", (int)(at - text), text, with, at + strlen(what));
	snprintf(path, cap, "%s/%s", dir, name);
	tu_write_file(path, out);
	free(out);
	free(text);
}

/* Numbers beyond physics or the servo tables, and unknown names, are refused at load. */
static void test_bounds_at_load(void **state)
{
	static const struct {
		const char *what, *with, *msg;
	} cases[] = {
	    {"max_accel_dps2: 6000", "max_accel_dps2: 1e-30",
	     "accel.yaml:47: servo 1: max_accel_dps2: 1e-30 is too small: a soft move across "
	     "limits_deg [-100, 30] would take"},
	    {"protocol: dxl2", "protocol: can",
	     "protocol.yaml:20: bus.protocol: 'can' is not one of dxl2, dxl1, scs, sts"},
	    {"baud: 1000000", "baud: 999999",
	     "baud.yaml:22: bus.baud: 999999 is not a baud rate of dxl2 servos (9600, 57600"},
	    {"  model: xl430", "  model: xl320",
	     "model.yaml:45: model: 'xl320' is not one of xl430, xm430, ax12, sts3215, scs0009"},
	    {"[[-110, 811], [-90, 1034]", "[[-1e308, 811], [-90, 1034]",
	     "table.yaml:52: servo 1: calibration point 1 (-1e+308 deg, 811 ticks): angle beyond "
	     "one turn either way"},
	    {"fault_policy: rest", "fault_policy: panic",
	     "policy.yaml:25: fault_policy: 'panic' is not one of hold, rest, torque-off"},
	    {"version: 1\n", "version: 1\nname2: [[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]\n",
	     "nested.yaml:18: nested deeper than 16 levels"},
	};
	static const char *const names[] = {"accel.yaml", "protocol.yaml", "baud.yaml", "model.yaml",
					    "table.yaml", "policy.yaml", "nested.yaml"};
	(void)state;
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		char path[600], *err = NULL;
		horse_with(names[i], cases[i].what, cases[i].with, path, sizeof path);
		if (tu_run(NULL, &err, "%s run %s --duration 1 --no-realtime", AMBLER_TEST_BINARY,
			   path) != 3 ||
		    !strstr(err, cases[i].msg))
			fail_msg("case %zu: %s", i, err);
		assert_non_null(strstr(err, "ambler run: "));
		free(err);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_presets),
		cmocka_unit_test(test_options_and_ports),
		cmocka_unit_test(test_check_gate),
		cmocka_unit_test(test_bounds_at_load),
	};
	return cmocka_run_group_tests(tests, setup, NULL);
}
