/* SPDX-License-Identifier: MIT */
/*
 * ambler calibrate against the simulated bus: the simulator's hand puts the
 * servo where the joint really is, the new table goes back into the file and
 * nothing else in the file changes.
 */
#include "testutil.h"

#include "ambler/options.h"
#include "ambler/puppet.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char dir[256];

static int setup(void **state)
{
	(void)state;
	snprintf(dir, sizeof dir, "%s", tu_tmpdir());
	return 0;
}

static void load(const char *path, struct amb_puppet *p)
{
	struct amb_diag d = {0};
	if (amb_puppet_load(path, p, &d) < 0)
		fail_msg("%s:%d: %s", d.file, d.line, d.msg);
}

/* Lines of a that differ from b's (both have the same number of lines). */
static int lines_changed(const char *a, const char *b)
{
	int n = 0;
	while (*a || *b) {
		const char *ea = strchr(a, '\n'), *eb = strchr(b, '\n');
		size_t la = ea ? (size_t)(ea - a) : strlen(a),
		       lb = eb ? (size_t)(eb - b) : strlen(b);
		n += la != lb || memcmp(a, b, la);
		a += la + (ea != NULL);
		b += lb + (eb != NULL);
	}
	return n;
}

static int count_lines(const char *s)
{
	int n = 0;
	for (; *s; s++)
		n += *s == '\n';
	return n;
}

static void remeasures_a_joint_and_keeps_the_file(void **state)
{
	static struct amb_puppet before, after;
	char path[400], src[400], *orig, *now, *out = NULL, *err = NULL;
	(void)state;
	snprintf(src, sizeof src, "%s/config/horse.yaml", AMBLER_TEST_SOURCE_DIR);
	snprintf(path, sizeof path, "%s/horse.yaml", dir);
	orig = tu_read_file(src, NULL);
	tu_write_file(path, orig);
	load(path, &before);
	assert_int_equal(
	    tu_run(&out, &err,
		   "yes '' | head -20 | %s calibrate %s --joint lf.elbow --sim-offset 40",
		   AMBLER_TEST_BINARY, path),
	    0);
	assert_non_null(strstr(out, "servo 2 (lf.elbow) calibration"));
	free(out);
	free(err);
	load(path, &after);
	/* the horn moved 40 ticks: every point of the new table shows it */
	assert_int_equal(after.servo[1].calib.n, before.servo[1].calib.n);
	for (int k = 0; k < after.servo[1].calib.n; k++) {
		assert_true(after.servo[1].calib.pt[k].angle_deg ==
			    before.servo[1].calib.pt[k].angle_deg);
		assert_true(after.servo[1].calib.pt[k].ticks ==
			    before.servo[1].calib.pt[k].ticks + 40);
	}
	/* one line changed, every comment and every other servo as it was */
	now = tu_read_file(path, NULL);
	assert_int_equal(count_lines(now), count_lines(orig));
	assert_int_equal(lines_changed(orig, now), 1);
	assert_memory_equal(&before.servo[2], &after.servo[2], sizeof before.servo[2]);
	free(orig);
	free(now);
}

static const char flow_puppet[] =
    "# a small puppet\n"
    "version: 1\n"
    "bus: {protocol: dxl2, port: sim}\n"
    "servo_defaults: {model: xl430, max_velocity_dps: 100, max_accel_dps2: 2000,\n"
    "                 limits_deg: [-60, 60], calibration: [[-90, 1024], [0, 2048], [90, 3072]]}\n"
    "servos:\n"
    "  - {id: 1, joint: lf.elbow}   # keeps its comment\n"
    "  - id: 2\n"
    "    joint: rf.elbow # block style, no table of its own\n"
    "  - id: 3\n"
    "    joint: lf.carpus\n"
    "    calibration:\n"
    "      - [-90, 1000]\n"
    "      - [90, 3100]\n"
    "    limits_deg: [-50, 50]\n";

static void adds_tables_where_the_servo_had_none(void **state)
{
	static struct amb_puppet p;
	char path[400], *text, *out = NULL, *err = NULL;
	(void)state;
	snprintf(path, sizeof path, "%s/small.yaml", dir);
	tu_write_file(path, flow_puppet);
	/* flow-style servo: new key inside its braces */
	assert_int_equal(tu_run(&out, &err,
				"yes '' | head -5 | %s calibrate %s --joint lf.elbow "
				"--angles -60,0,60 --sim-offset -10",
				AMBLER_TEST_BINARY, path),
			 0);
	free(out);
	free(err);
	/* block-style servo: a new line at its keys' indentation */
	assert_int_equal(tu_run(&out, &err,
				"yes '' | head -5 | %s calibrate %s --joint rf.elbow "
				"--angles -70,70",
				AMBLER_TEST_BINARY, path),
			 0);
	free(out);
	free(err);
	/* a block list replaced; the next key keeps its place */
	assert_int_equal(tu_run(&out, &err,
				"printf '\\ns\\n\\n' | %s calibrate %s --joint lf.carpus "
				"--angles -80,0,80 --sim-offset 5",
				AMBLER_TEST_BINARY, path),
			 0);
	free(out);
	free(err);
	load(path, &p);
	assert_int_equal(p.servo[0].calib.n, 3);
	assert_true(p.servo[0].calib.pt[0].angle_deg == -60);
	assert_true(fabs(p.servo[0].calib.pt[0].ticks - (2048 - 60 * 1024.0 / 90 - 10)) <= 0.5);
	assert_int_equal(p.servo[1].calib.n, 2);
	assert_true(fabs(p.servo[1].calib.pt[1].ticks - (2048 + 70 * 1024.0 / 90)) <= 0.5);
	assert_int_equal(p.servo[2].calib.n, 2); /* the 0 deg point was skipped */
	assert_true(p.servo[2].calib.pt[1].angle_deg == 80);
	assert_true(p.servo[2].min_deg == -50);
	text = tu_read_file(path, NULL);
	assert_non_null(strstr(text, "# a small puppet\n"));
	assert_non_null(strstr(text, "}   # keeps its comment\n"));
	assert_non_null(strstr(text, "  - id: 2\n    calibration: [[-70, "));
	assert_non_null(strstr(text, "\n    joint: rf.elbow # block style, no table of its own\n"));
	assert_non_null(strstr(text, "\n    limits_deg: [-50, 50]\n"));
	free(text);
}

static void refuses_what_does_not_check(void **state)
{
	char path[400], *before, *after, *out = NULL, *err = NULL;
	(void)state;
	snprintf(path, sizeof path, "%s/refuse.yaml", dir);
	tu_write_file(path, flow_puppet);
	before = tu_read_file(path, NULL);
	/* quit at the second angle */
	assert_int_equal(tu_run(&out, &err, "printf '\\nq\\n' | %s calibrate %s --joint lf.elbow",
				AMBLER_TEST_BINARY, path),
			 1);
	assert_non_null(strstr(err, "unchanged"));
	free(out);
	free(err);
	/* readings that leave the limits outside the table */
	assert_int_equal(tu_run(&out, &err,
				"yes '' | head -5 | %s calibrate %s --joint lf.elbow "
				"--angles -30,30",
				AMBLER_TEST_BINARY, path),
			 3);
	assert_non_null(strstr(err, "limits_deg"));
	free(out);
	free(err);
	/* end of input */
	assert_int_equal(tu_run(&out, &err, "%s calibrate %s --joint lf.elbow </dev/null",
				AMBLER_TEST_BINARY, path),
			 1);
	free(out);
	free(err);
	after = tu_read_file(path, NULL);
	assert_string_equal(before, after);
	free(before);
	free(after);
	assert_int_equal(tu_run(&out, &err, "%s calibrate %s --joint lf.knee </dev/null",
				AMBLER_TEST_BINARY, path),
			 2);
	free(out);
	free(err);
	assert_int_equal(tu_run(&out, &err, "%s calibrate --help", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(out, "usage: ambler calibrate"));
	free(out);
	free(err);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(remeasures_a_joint_and_keeps_the_file),
	    cmocka_unit_test(adds_tables_where_the_servo_had_none),
	    cmocka_unit_test(refuses_what_does_not_check),
	};
	return tu_run_yaml_tests(tests, setup, NULL);
}
