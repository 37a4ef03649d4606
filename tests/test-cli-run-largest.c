/* SPDX-License-Identifier: MIT */
/*
 * The largest puppet the format allows, end to end: 32 servos, every name
 * as long as a label can be, a 32-point calibration table, 16 presets, and
 * mixes that take in every joint. `run --record`, `check`, `calibrate`'s
 * rewrite of the file and the live status line on a terminal all take it
 * whole (in the sanitizer build, without a byte out of bounds).
 */
#include "testutil.h"

#include "ambler/puppet.h"
#include "ambler/recording.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const joints[] = {
    "lf.shoulder", "lf.elbow",	"lf.carpus", "lf.fetlock", "rf.shoulder", "rf.elbow",
    "rf.carpus",   "rf.fetlock", "lh.hip",	   "lh.stifle",	 "lh.hock",	"lh.fetlock",
    "rh.hip",	   "rh.stifle",	 "rh.hock",   "rh.fetlock",
};
#define N_JOINTS 16

static char dir[256], path[512];
static char names[AMB_PUPPET_MAX_SERVOS][AMB_LABEL_MAX];
static int ids[AMB_PUPPET_MAX_SERVOS];

/* A table of the most points: -155..155 degrees, 4096 ticks a turn. */
static void put_table(char *o, size_t cap)
{
	size_t k = (size_t)snprintf(o, cap, "[");
	for (int i = 0; i < AMB_CALIB_MAX_POINTS; i++) {
		int angle = -155 + 10 * i;
		k += (size_t)snprintf(o + k, cap - k, "%s[%d, %d]", i ? ", " : "", angle,
				      2048 + (int)(angle * 4096 / 360));
	}
	snprintf(o + k, cap - k, "]");
}

static int setup(void **state)
{
	static char text[32768], table[1024];
	size_t k = 0;
	(void)state;
	snprintf(dir, sizeof dir, "%s", tu_tmpdir());
	snprintf(path, sizeof path, "%s/largest.yaml", dir);
	put_table(table, sizeof table);
	k += (size_t)snprintf(text + k, sizeof text - k,
			      "version: 1\n"
			      "name: the largest puppet the format allows\n"
			      "bus: {protocol: dxl2, port: sim, baud: 1000000}\n"
			      "rate_hz: 100\n"
			      "fault_policy: rest\n"
			      "default_preset: p00-walk-slowly-and-far\n"
			      "presets:\n");
	for (int i = 0; i < AMB_PRESETS_MAX; i++)
		k += (size_t)snprintf(text + k, sizeof text - k,
				      "  p%02d-walk-slowly-and-far: {gait: walk, weight: %d, age: %d, "
				      "speed-multiplier: 0.3}\n",
				      i, i - 8, 8 - i);
	k += (size_t)snprintf(text + k, sizeof text - k,
			      "servo_defaults:\n"
			      "  model: xl430\n"
			      "  max_velocity_dps: 330\n"
			      "  max_accel_dps2: 6000\n"
			      "  limits_deg: [-150, 150]\n"
			      "  calibration: %s\n"
			      "servos:\n",
			      table);
	for (int i = 0; i < AMB_PUPPET_MAX_SERVOS; i++) {
		char joint[128];
		int j = i % N_JOINTS;
		/* ids at both ends of the range */
		ids[i] = i < N_JOINTS ? i + 1 : 252 - (AMB_PUPPET_MAX_SERVOS - 1 - i);
		if (i < N_JOINTS)
			snprintf(joint, sizeof joint, "%s", joints[j]);
		else /* a mix of four joints: together the mixes take in every joint */
			snprintf(joint, sizeof joint, "\"0.4*%s - 0.3*%s + 0.2*%s - 0.1*%s\"",
				 joints[j], joints[(j + 1) % N_JOINTS], joints[(j + 2) % N_JOINTS],
				 joints[(j + 3) % N_JOINTS]);
		/* as long as a label can be, all different */
		snprintf(names[i], sizeof names[i], "%02d-%s-", i, i < N_JOINTS ? joints[j] : "mix");
		memset(names[i] + strlen(names[i]), 'x', AMB_LABEL_MAX - 1 - strlen(names[i]));
		names[i][AMB_LABEL_MAX - 1] = '\0';
		if (i == AMB_PUPPET_MAX_SERVOS - 1) /* one with a table of its own */
			k += (size_t)snprintf(text + k, sizeof text - k,
					      "  - id: %d\n    joint: %s\n    name: %s\n"
					      "    calibration: %s\n",
					      ids[i], joint, names[i], table);
		else
			k += (size_t)snprintf(text + k, sizeof text - k,
					      "  - {id: %d, joint: %s, name: %s}\n", ids[i], joint,
					      names[i]);
	}
	assert_true(k < sizeof text - 1);
	tu_write_file(path, text);
	return 0;
}

static void loads_at_every_limit(void **state)
{
	static struct amb_puppet p;
	struct amb_diag d = {0};
	(void)state;
	if (amb_puppet_load(path, &p, &d) < 0)
		fail_msg("%s:%d: %s", d.file, d.line, d.msg);
	assert_int_equal(p.n_servos, AMB_PUPPET_MAX_SERVOS);
	assert_int_equal(p.n_presets, AMB_PRESETS_MAX);
	for (int i = 0; i < p.n_servos; i++) {
		assert_string_equal(p.servo[i].label, names[i]);
		assert_int_equal((int)strlen(p.servo[i].label), AMB_LABEL_MAX - 1);
		assert_int_equal(p.servo[i].calib.n, AMB_CALIB_MAX_POINTS);
	}
	assert_int_equal(p.servo[AMB_PUPPET_MAX_SERVOS - 1].n_terms, AMB_MIX_MAX);
	assert_int_equal(amb_puppet_unmapped(&p, (int[AMB_JOINTS]){0}), AMB_JOINTS - N_JOINTS);
}

static void records_and_checks(void **state)
{
	char rec[600], header[4096], *out = NULL, *err = NULL, *csv;
	struct amb_recording r;
	struct amb_diag d = {0};
	size_t k;
	int rc;
	(void)state;
	snprintf(rec, sizeof rec, "%s/largest.csv", dir);
	rc = tu_run(&out, &err, "%s run %s --no-realtime --duration 3 --record %s",
		    AMBLER_TEST_BINARY, path, rec);
	if (rc != 0)
		fail_msg("run exit %d:\n%s%s", rc, out, err);
	free(out);
	free(err);
	/* the header whole: every column, every name at its full length */
	k = (size_t)snprintf(header, sizeof header, "t_s");
	for (int i = 0; i < AMB_PUPPET_MAX_SERVOS; i++)
		k += (size_t)snprintf(header + k, sizeof header - k, ",%s.goal,%s.present", names[i],
				      names[i]);
	snprintf(header + k, sizeof header - k, "\n");
	csv = tu_read_file(rec, NULL);
	assert_non_null(csv);
	assert_true(!strncmp(csv, header, strlen(header)));
	free(csv);
	assert_int_equal(amb_recording_load(&r, rec, NULL, &d), 0);
	assert_int_equal(r.n_servos, AMB_PUPPET_MAX_SERVOS);
	assert_true(r.n_rows > 300);
	amb_recording_release(&r);
	rc = tu_run(&out, &err, "%s check %s --puppet %s", AMBLER_TEST_BINARY, rec, path);
	if (rc != 0)
		fail_msg("check exit %d:\n%s%s", rc, out, err);
	assert_non_null(strstr(out, names[AMB_PUPPET_MAX_SERVOS - 1]));
	free(out);
	free(err);
}

/* calibrate rewrites the file: the table of its own, and one from servo_defaults */
static void calibrates_and_rewrites_the_file(void **state)
{
	static struct amb_puppet before, after;
	struct amb_diag d = {0};
	char *out = NULL, *err = NULL;
	int rc;
	(void)state;
	assert_int_equal(amb_puppet_load(path, &before, &d), 0);
	for (int n = 0; n < 2; n++) {
		int i = n ? 0 : AMB_PUPPET_MAX_SERVOS - 1;
		rc = tu_run(&out, &err,
			    "yes '' | head -%d | %s calibrate %s --joint %s --sim-offset 40",
			    AMB_CALIB_MAX_POINTS + 4, AMBLER_TEST_BINARY, path, names[i]);
		if (rc != 0)
			fail_msg("calibrate %s: exit %d:\n%s%s", names[i], rc, out, err);
		free(out);
		free(err);
		if (amb_puppet_load(path, &after, &d) < 0)
			fail_msg("%s:%d: %s", d.file, d.line, d.msg);
		assert_int_equal(after.servo[i].calib.n, AMB_CALIB_MAX_POINTS);
		for (int p = 0; p < AMB_CALIB_MAX_POINTS; p++)
			assert_true(after.servo[i].calib.pt[p].ticks ==
				    before.servo[i].calib.pt[p].ticks + 40);
		assert_string_equal(after.servo[i].label, names[i]);
	}
	assert_int_equal(after.n_servos, AMB_PUPPET_MAX_SERVOS);
	assert_memory_equal(&before.servo[5], &after.servo[5], sizeof before.servo[5]);
}

/* The live status line on a terminal names the worst servo at its full length. */
static void status_line_on_a_terminal(void **state)
{
	char *out = NULL;
	int named = 0;
	(void)state;
	assert_int_equal(tu_run(&out, NULL,
				"sleep 8 | timeout 60 script -qfec \"%s run %s --duration 2 "
				"--priority 0\" /dev/null",
				AMBLER_TEST_BINARY, path),
			 0);
	assert_non_null(strstr(out, "\r\033[Kgait "));
	assert_non_null(strstr(out, "faults 0"));
	assert_non_null(strstr(out, "cycles at 100 Hz"));
	for (int i = 0; i < AMB_PUPPET_MAX_SERVOS; i++)
		named += strstr(out, names[i]) != NULL;
	assert_true(named > 0);
	free(out);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(loads_at_every_limit),
		cmocka_unit_test(records_and_checks),
		cmocka_unit_test(status_line_on_a_terminal),
		cmocka_unit_test(calibrates_and_rewrites_the_file),
	};
	return cmocka_run_group_tests(tests, setup, NULL);
}
