/* SPDX-License-Identifier: MIT */
/*
 * `ambler run` with a recover section comes back by itself after a fault:
 * it holds, waits with a back-off, probes every servo, sets them up again
 * and resumes with a soft start from the present pose once all answer; the
 * show goes on and the run ends with exit 0. A servo that never comes back
 * makes it give up (exit 4) after the tries it was given. All on the
 * simulated chain, cycles back to back (--no-realtime): the times in the
 * events file are whole periods, so the waits are exact.
 */
#include "testutil.h"

#include "ambler/events.h"
#include "ambler/recording.h"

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

/*
 * The exhibit horse (16 servos, the show "demo") with fault_policy policy
 * and the recover section's lines recover (none: NULL), into name.
 */
static void exhibit(char *path, size_t size, const char *name, const char *policy,
		    const char *recover)
{
	char src[512], *text, *at, out[65536];
	snprintf(src, sizeof src, "%s/config/horse-exhibit.yaml", AMBLER_TEST_SOURCE_DIR);
	text = tu_read_file(src, NULL);
	assert_non_null(text);
	/* the shipped file's own recover section out: the test's in */
	at = strstr(text, "\nrecover:");
	if (at) {
		char *end = strchr(at + 1, '\n');
		while (end && !strncmp(end + 1, "  ", 2))
			end = strchr(end + 1, '\n');
		assert_non_null(end);
		memmove(at, end, strlen(end) + 1);
	}
	at = strstr(text, "fault_policy: rest\n");
	assert_non_null(at);
	snprintf(out, sizeof out, "%.*sfault_policy: %s\n%s%s%s", (int)(at - text), text, policy,
		 recover ? "recover:\n" : "", recover ? recover : "",
		 at + strlen("fault_policy: rest\n"));
	free(text);
	snprintf(path, size, "%s/%s", dir, name);
	tu_write_file(path, out);
}

/* Run the demo show for gait time duration_s with the faults; stderr into *err. */
static int run_show(const char *puppet, const char *rec, double duration_s, const char *faults,
		    char **err)
{
	char *out = NULL;
	int rc = tu_run(&out, err,
			"%s run %s --show demo --bus sim --no-realtime --duration %g --record %s %s",
			AMBLER_TEST_BINARY, puppet, duration_s, rec, faults);
	free(out);
	return rc;
}

static void load(const char *rec, struct amb_recording *r)
{
	struct amb_diag d = {0};
	char events[600];
	amb_recording_events_path(rec, events, sizeof events);
	if (amb_recording_load(r, rec, events, &d) < 0)
		fail_msg("%s: %s", rec, d.msg);
}

/* The first event of kind from e on (detail containing what, if given), or -1. */
static int find(const struct amb_recording *r, int e, int kind, const char *what)
{
	for (; e >= 0 && e < r->n_events; e++)
		if (r->events[e].kind == kind && (!what || strstr(r->events[e].detail, what)))
			return e;
	return -1;
}

/* The row at time t. */
static long row_at(const struct amb_recording *r, double t)
{
	for (long k = 0; k < r->n_rows; k++)
		if (fabs(r->t_s[k] - t) < 1e-6)
			return k;
	fail_msg("no row at %.3f s", t);
	return -1;
}

/* `ambler check` of the recording, without --allow-faults: 0 when it passes. */
static int check(const char *rec, const char *puppet, char **out)
{
	char *err = NULL;
	int rc = tu_run(out, &err, "%s check %s --puppet %s", AMBLER_TEST_BINARY, rec, puppet);
	free(err);
	return rc;
}

/*
 * Servo 5 goes silent at 5 s and answers again at 9 s. The fault is noticed
 * after miss_limit reads; the run holds and tries after 1, 2 and 4 s (the
 * times in the events file), finds servo 5 silent twice, and on the third
 * try, with every servo answering, sets up again and resumes with a soft
 * start whose first row is the present pose. The show goes on to its later
 * steps, the recording passes the checker, and the run exits 0.
 */
static void test_servo_comes_back(void **state)
{
	char puppet[400], rec[400], *err = NULL, *out = NULL;
	struct amb_recording r;
	int fault, wait[3], try[3], resume, back, setup_again;
	(void)state;
	TU_NEED_MOTIONS();
	exhibit(puppet, sizeof puppet, "back.yaml", "hold",
		"  first_wait_s: 1\n  longest_wait_s: 8\n  jitter: 0\n  tries: 6\n");
	snprintf(rec, sizeof rec, "%s/back.csv", dir);
	assert_int_equal(run_show(puppet, rec, 25, "--sim-fault 5:noreply@5s-9s", &err), 0);
	if (!strstr(err, "recover: servo 5 (lh.hip) still silent; trying again in 2.0 s (try 2)") ||
	    !strstr(err, "recover: every servo answers (try 3); soft start from the present pose") ||
	    !strstr(err, "recover: recovered after ") || !strstr(err, "1 faults (1 recovered)"))
		fail_msg("%s", err);
	free(err);

	load(rec, &r);
	fault = find(&r, 0, AMB_EV_FAULT_TIMEOUT, NULL);
	assert_true(fault >= 0);
	assert_int_equal(r.events[fault].servo_id, 5);
	assert_true(r.events[fault].t_s > 5 && r.events[fault].t_s < 5.1);
	/* the waits double: 1, 2, 4 s, each try that long after the one before */
	wait[0] = find(&r, fault, AMB_EV_RECOVER_WAIT, NULL);
	try[0] = find(&r, wait[0], AMB_EV_RECOVER_TRY, NULL);
	for (int k = 1; k < 3; k++) {
		wait[k] = find(&r, try[k - 1], AMB_EV_RECOVER_WAIT, NULL);
		try[k] = find(&r, wait[k], AMB_EV_RECOVER_TRY, NULL);
	}
	for (int k = 0; k < 3; k++) {
		double from = k ? r.events[try[k - 1]].t_s : r.events[fault].t_s;
		assert_true(wait[k] >= 0 && try[k] >= 0);
		assert_float_equal(r.events[wait[k]].value, (double)(1 << k), 1e-9);
		assert_float_equal(r.events[try[k]].value, k + 1, 1e-9);
		assert_float_equal(r.events[try[k]].t_s - from, (double)(1 << k), 1e-6);
	}
	/* what was missing, by try: servo 5 at the first two, nothing at the third */
	assert_true(find(&r, try[0], AMB_EV_RECOVER_MISSING, "lh.hip still silent") < wait[1]);
	assert_true(find(&r, try[1], AMB_EV_RECOVER_MISSING, "lh.hip still silent") < wait[2]);
	assert_int_equal(find(&r, try[2], AMB_EV_RECOVER_MISSING, NULL), -1);
	assert_int_equal(tu_count_events(&r, AMB_EV_RECOVER_MISSING), 2);
	/* the set-up again, then the soft start from the present pose, at the third try */
	setup_again = find(&r, try[2], AMB_EV_SETUP, NULL);
	resume = find(&r, try[2], AMB_EV_SOFT_START, "resume from the present pose");
	assert_true(setup_again > try[2] && resume > setup_again);
	assert_float_equal(r.events[resume].t_s, r.events[try[2]].t_s, 1e-9);
	{
		long k = row_at(&r, r.events[resume].t_s);
		for (int i = 0; i < r.n_servos; i++)
			assert_true(r.goal[k * r.n_servos + i] == r.present[k * r.n_servos + i]);
	}
	back = find(&r, resume, AMB_EV_RECOVERED, "3 tries");
	assert_true(back > resume);
	assert_true(find(&r, resume, AMB_EV_GAIT_START, NULL) < back);
	/* the show goes on: steps after the recovery, the end of the run as asked */
	assert_true(find(&r, back, AMB_EV_SHOW, "demo: ") > back);
	assert_true(find(&r, back, AMB_EV_SOFT_STOP, "end of show") > back);
	assert_int_equal(tu_count_events(&r, AMB_EV_GAVE_UP), 0);
	amb_recording_release(&r);

	/* within every limit and continuous, the resume no jump, the fault recovered */
	if (check(rec, puppet, &out) != 0 || !strstr(out, "ok    faults        1 servo faults recorded, all recovered"))
		fail_msg("check:\n%s", out);
	free(out);
}

/*
 * A servo that never comes back: three tries, then the run gives up, says
 * what was missing, ends with its stop policy and exits 4; the checker
 * fails the recording on the fault left open.
 */
static void test_servo_never_back(void **state)
{
	char puppet[400], rec[400], status[500], *err = NULL, *out = NULL;
	struct amb_recording r;
	int gave_up;
	(void)state;
	TU_NEED_MOTIONS();
	exhibit(puppet, sizeof puppet, "never.yaml", "hold",
		"  first_wait_s: 0.5\n  longest_wait_s: 1\n  jitter: 0\n  tries: 3\n");
	snprintf(rec, sizeof rec, "%s/never.csv", dir);
	snprintf(status, sizeof status, "--sim-fault 5:noreply@3s --status-file %s/never.status", dir);
	assert_int_equal(run_show(puppet, rec, 60, status, &err), 4);
	if (!strstr(err, "recover: gave up after 3 tries in 2.5 s: servo 5 (lh.hip) still silent; the run ends") ||
	    !strstr(err, "1 faults (gave up)"))
		fail_msg("%s", err);
	free(err);
	/* the status file's last word says so too */
	assert_int_equal(tu_run(&out, NULL, "%s status --status-file %s/never.status %s",
				AMBLER_TEST_BINARY, dir, puppet), 1);
	if (!strstr(out, "held:   recover: gave up after 3 tries"))
		fail_msg("%s", out);
	free(out);
	out = NULL;
	load(rec, &r);
	assert_int_equal(tu_count_events(&r, AMB_EV_RECOVER_TRY), 3);
	assert_int_equal(tu_count_events(&r, AMB_EV_RECOVERED), 0);
	gave_up = find(&r, 0, AMB_EV_GAVE_UP, NULL);
	assert_true(gave_up >= 0);
	assert_float_equal(r.events[gave_up].value, 3, 1e-9);
	assert_true(find(&r, gave_up, AMB_EV_STOPPED, NULL) > gave_up);
	/* long before the 60 s asked for */
	assert_true(r.t_s[r.n_rows - 1] < 10);
	amb_recording_release(&r);
	assert_int_equal(check(rec, puppet, &out), 1);
	assert_non_null(strstr(out, "FAIL  faults"));
	free(out);
}

/*
 * A fault during the resumed soft start is the same fault still: the run
 * holds again and the tries go on, with the longer wait (try 4 after 8 s),
 * until the soft start completes; then recovered, exit 0.
 */
static void test_fault_during_resume(void **state)
{
	char puppet[400], rec[400], *err = NULL, *out = NULL;
	struct amb_recording r;
	int resume, again, wait, try4, back;
	(void)state;
	TU_NEED_MOTIONS();
	exhibit(puppet, sizeof puppet, "twice.yaml", "hold",
		"  first_wait_s: 1\n  longest_wait_s: 8\n  jitter: 0\n");
	snprintf(rec, sizeof rec, "%s/twice.csv", dir);
	/* the third try, at 12 s, resumes; its soft start lasts about half a second */
	assert_int_equal(run_show(puppet, rec, 30,
				  "--sim-fault 5:noreply@5s-9s --sim-fault 5:noreply@12.1s-13s", &err),
			 0);
	if (!strstr(err, "recover: a fault during the resumed soft start; trying again in 8.0 s (try 4)") ||
	    !strstr(err, "2 faults (2 recovered)"))
		fail_msg("%s", err);
	free(err);
	load(rec, &r);
	resume = find(&r, 0, AMB_EV_SOFT_START, "resume from the present pose");
	again = find(&r, resume, AMB_EV_FAULT_TIMEOUT, NULL);
	assert_true(resume >= 0 && again > resume);
	/* no gait between: the fault came inside the soft start */
	assert_true(find(&r, resume, AMB_EV_GAIT_START, NULL) > again);
	wait = find(&r, again, AMB_EV_RECOVER_WAIT, "try 4");
	try4 = find(&r, wait, AMB_EV_RECOVER_TRY, NULL);
	assert_true(wait >= 0 && try4 >= 0);
	assert_float_equal(r.events[try4].value, 4, 1e-9);
	assert_float_equal(r.events[try4].t_s - r.events[wait].t_s, 8, 1e-6);
	back = find(&r, try4, AMB_EV_RECOVERED, "4 tries");
	assert_true(back > try4);
	assert_int_equal(tu_count_events(&r, AMB_EV_RECOVERED), 1);
	amb_recording_release(&r);
	if (check(rec, puppet, &out) != 0)
		fail_msg("check:\n%s", out);
	free(out);
}

/*
 * A latched hardware error (an overload shutdown) clears only by a reboot:
 * with recover.reboot the servo is rebooted at the first try and the run
 * comes back; without, every try names the latched error and the run
 * gives up.
 */
static void test_latched_error(void **state)
{
	char puppet[400], rec[400], *err = NULL;
	struct amb_recording r;
	int reboot;
	(void)state;
	TU_NEED_MOTIONS();
	exhibit(puppet, sizeof puppet, "reboot.yaml", "hold",
		"  jitter: 0\n  tries: 2\n  reboot: true\n");
	snprintf(rec, sizeof rec, "%s/reboot.csv", dir);
	assert_int_equal(run_show(puppet, rec, 20, "--sim-fault 5:overload@5s", &err), 0);
	free(err);
	load(rec, &r);
	assert_true(find(&r, 0, AMB_EV_FAULT_HWERR, NULL) >= 0);
	reboot = find(&r, 0, AMB_EV_RECOVER_REBOOT, "hardware error 0x20: rebooted");
	assert_true(reboot >= 0);
	assert_int_equal(r.events[reboot].servo_id, 5);
	assert_true(find(&r, reboot, AMB_EV_RECOVERED, "1 try") > reboot);
	amb_recording_release(&r);

	exhibit(puppet, sizeof puppet, "noreboot.yaml", "hold", "  jitter: 0\n  tries: 2\n");
	snprintf(rec, sizeof rec, "%s/noreboot.csv", dir);
	assert_int_equal(run_show(puppet, rec, 20, "--sim-fault 5:overload@5s", &err), 4);
	if (!strstr(err, "servo 5 (lh.hip) hardware error 0x20 latched (recover.reboot: false)") ||
	    !strstr(err, "recover: gave up after 2 tries"))
		fail_msg("%s", err);
	free(err);
}

/*
 * A servo that lost power and came back (a vanish window: RAM defaults,
 * torque off) under the rest policy: the run moves to rest and waits there,
 * the try writes the set-up again (its Bus Watchdog) and resumes from rest.
 */
static void test_power_cycled_servo_rest_policy(void **state)
{
	char puppet[400], rec[400], *err = NULL, *out = NULL;
	struct amb_recording r;
	int stop, resume, wd;
	(void)state;
	TU_NEED_MOTIONS();
	exhibit(puppet, sizeof puppet, "vanish.yaml", "rest", "  jitter: 0\n");
	snprintf(rec, sizeof rec, "%s/vanish.csv", dir);
	assert_int_equal(run_show(puppet, rec, 25, "--sim-fault 5:vanish@5s-6.5s", &err), 0);
	free(err);
	load(rec, &r);
	stop = find(&r, 0, AMB_EV_SOFT_STOP, "fault: to rest");
	resume = find(&r, stop, AMB_EV_SOFT_START, "resume from the present pose");
	assert_true(stop >= 0 && resume > stop);
	/* the watchdog the power cycle cleared, written again for servo 5 before the resume */
	wd = -1;
	for (int e = find(&r, stop, AMB_EV_RECOVER_TRY, NULL); e >= 0 && e < resume; e++)
		if (r.events[e].kind == AMB_EV_SETUP && r.events[e].servo_id == 5 &&
		    strstr(r.events[e].detail, "watchdog_ms 0->"))
			wd = e;
	assert_true(wd >= 0);
	/* it waited at rest: the resume's first row is the rest pose, within a tick or two */
	{
		long k = row_at(&r, r.events[resume].t_s);
		assert_true(fabs(r.goal[k * r.n_servos] - r.goal[(k - 1) * r.n_servos]) <= 2);
	}
	assert_true(find(&r, resume, AMB_EV_RECOVERED, NULL) > resume);
	amb_recording_release(&r);
	if (check(rec, puppet, &out) != 0)
		fail_msg("check:\n%s", out);
	free(out);
}

/* Jitter: each wait within its fraction of the doubling, never the same for every try. */
static void test_jitter(void **state)
{
	char puppet[400], rec[400], *err = NULL;
	struct amb_recording r;
	int n = 0, off = 0;
	(void)state;
	TU_NEED_MOTIONS();
	exhibit(puppet, sizeof puppet, "jitter.yaml", "hold",
		"  first_wait_s: 0.5\n  longest_wait_s: 2\n  jitter: 0.2\n  tries: 5\n");
	snprintf(rec, sizeof rec, "%s/jitter.csv", dir);
	assert_int_equal(run_show(puppet, rec, 60, "--sim-fault 5:noreply@3s", &err), 4);
	free(err);
	load(rec, &r);
	for (int e = 0; e < r.n_events; e++)
		if (r.events[e].kind == AMB_EV_RECOVER_WAIT) {
			double nominal = fmin(0.5 * (1 << n), 2);
			assert_true(fabs(r.events[e].value - nominal) <= 0.2 * nominal + 1e-9);
			off += fabs(r.events[e].value - nominal) > 1e-6;
			n++;
		}
	assert_int_equal(n, 5);
	assert_true(off > 0);
	amb_recording_release(&r);
}

/*
 * A reload (SIGHUP to a service playing a show) takes the recover section's
 * new numbers at once: started with 10 tries, reloaded with 2, a servo that
 * never comes back is given up on after 2, and the run says what it took.
 */
static void test_reload_retunes(void **state)
{
	char puppet[400], changed[400], rec[400], errfile[400], *text, *retuned, *err;
	int rc;
	(void)state;
	TU_NEED_MOTIONS();
	exhibit(puppet, sizeof puppet, "retune.yaml", "hold",
		"  enabled: true\n  first_wait_s: 0.3\n  longest_wait_s: 0.3\n  jitter: 0\n"
		"  tries: 10\n");
	text = tu_read_file(puppet, NULL);
	retuned = tu_replaced(text, "  tries: 10\n", "  tries: 2\n");
	snprintf(changed, sizeof changed, "%s/retune2.yaml", dir);
	tu_write_file(changed, retuned);
	free(text);
	free(retuned);
	snprintf(rec, sizeof rec, "%s/retune.csv", dir);
	snprintf(errfile, sizeof errfile, "%s/retune.err", dir);
	rc = tu_run_reloaded(puppet,
			     "--show demo --bus sim --priority 0 --duration 30 "
			     "--sim-fault 5:noreply@3s",
			     rec, errfile, changed, "");
	err = tu_read_file(errfile, NULL);
	assert_non_null(err);
	if (rc != 4 ||
	    !strstr(err, "reload: recover now: waits 0.3..0.3 s, jitter 0, 2 tries, give up "
			 "after 0 s (no limit), reboot off") ||
	    !strstr(err, "recover: gave up after 2 tries"))
		fail_msg("exit %d:\n%s", rc, err);
	free(err);
}

/* Without a recover section a fault holds for good, as ever: no tries, exit 4. */
static void test_off_by_default(void **state)
{
	char puppet[400], rec[400], *err = NULL;
	struct amb_recording r;
	(void)state;
	TU_NEED_MOTIONS();
	exhibit(puppet, sizeof puppet, "off.yaml", "hold", NULL);
	snprintf(rec, sizeof rec, "%s/off.csv", dir);
	assert_int_equal(run_show(puppet, rec, 15, "--sim-fault 5:noreply@3s-4s", &err), 4);
	assert_null(strstr(err, "recover"));
	free(err);
	load(rec, &r);
	assert_int_equal(tu_count_events(&r, AMB_EV_RECOVER_WAIT) + tu_count_events(&r, AMB_EV_RECOVER_TRY), 0);
	assert_int_equal(find(&r, 0, AMB_EV_SOFT_START, "resume"), -1);
	amb_recording_release(&r);
}

/* Bad keys name file, line and key. */
static void test_bad_keys(void **state)
{
	static const struct {
		const char *lines, *want;
	} bad[] = {
	    {"  jitter: 2\n", "bad.yaml:22:11: recover.jitter: expected a fraction in 0..0.5"},
	    {"  enabled: maybe\n", "bad.yaml:22:12: recover.enabled: 'maybe' is not true, false or service"},
	    {"  first_wait_s: 0\n", "bad.yaml:22:17: recover.first_wait_s: expected 0.01..3600 s"},
	    {"  tries: -1\n", "bad.yaml:22:10: recover.tries: expected a whole number in 0..100000"},
	    {"  reboot: yes\n", "bad.yaml:22:11: recover.reboot: 'yes' is not true or false"},
	    {"  first_wait_s: 10\n  longest_wait_s: 5\n",
	     "bad.yaml:22:3: recover: longest_wait_s 5 is less than first_wait_s 10"},
	    {"  retries: 3\n", "bad.yaml:22:3: recover: unknown key 'retries'"},
	};
	(void)state;
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		char puppet[400], *out = NULL, *err = NULL;
		exhibit(puppet, sizeof puppet, "bad.yaml", "hold", bad[i].lines);
		assert_int_not_equal(tu_run(&out, &err, "%s validate %s", AMBLER_TEST_BINARY, puppet), 0);
		if (!strstr(out, bad[i].want))
			fail_msg("%s: wanted '%s' in:\n%s%s", bad[i].lines, bad[i].want, out, err);
		free(out);
		free(err);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(test_servo_comes_back),
	    cmocka_unit_test(test_servo_never_back),
	    cmocka_unit_test(test_fault_during_resume),
	    cmocka_unit_test(test_latched_error),
	    cmocka_unit_test(test_power_cycled_servo_rest_policy),
	    cmocka_unit_test(test_jitter),
	    cmocka_unit_test(test_reload_retunes),
	    cmocka_unit_test(test_off_by_default),
	    cmocka_unit_test(test_bad_keys),
	};
	return tu_run_yaml_tests(tests, setup, NULL);
}
