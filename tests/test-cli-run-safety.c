/* SPDX-License-Identifier: MIT */
/*
 * `ambler run` never leaves the puppet moving and never loses data: a
 * closed terminal, a closed pipe and SIGTERM end the run with the soft stop
 * and torque off (a second SIGTERM cuts torque at once); a recording never
 * replaces an input of the run, and a refused start keeps the recording that
 * was there; a simulator fault no servo can take is refused as `ambler sim`
 * refuses it. All on the simulated bus.
 */
#include "testutil.h"

#include "ambler/puppet.h"
#include "ambler/recording.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char dir[256], puppet[512];

static int setup(void **state)
{
	(void)state;
	tu_dir_and_horse(dir, sizeof dir, puppet, sizeof puppet);
	return 0;
}

/* Shell: wait (up to 20 s) until the recording $rec has $n rows, however busy the machine. */
#define WAIT_ROWS                                                                                  \
	"i=0; while [ \"$(wc -l <\"$rec\" 2>/dev/null || echo 0)\" -lt $n ] && [ $i -lt 400 ]; "   \
	"do sleep 0.05; i=$((i+1)); done; "

static char *events_of(const char *csv)
{
	char path[600];
	char *text;
	amb_recording_events_path(csv, path, sizeof path);
	text = tu_read_file(path, NULL);
	if (!text)
		fail_msg("no events file %s", path);
	return text;
}

/*
 * A soft stop, seen in the files: the soft stop began and ended with torque
 * off, nothing was cut short, the recording passes `ambler check` (every
 * step within the velocity and acceleration limits; cycle timing is left to
 * the machine's load) and its last goals are the rest pose.
 */
static void assert_soft_stop(const char *rec)
{
	char *ev = events_of(rec), *out = NULL, *err = NULL;
	struct amb_recording r;
	struct amb_puppet p;
	struct amb_diag d = {0};
	int rc;
	assert_non_null(strstr(ev, ",soft-stop,"));
	assert_non_null(strstr(ev, "stop requested"));
	assert_non_null(strstr(ev, "stopped,0.000000,torque-off"));
	assert_null(strstr(ev, "abort"));
	free(ev);
	rc = tu_run(&out, &err, "%s check %s --puppet %s --timing 100 --stall 100",
		    AMBLER_TEST_BINARY, rec, puppet);
	if (rc != 0)
		fail_msg("check exit %d:\n%s%s", rc, out, err);
	free(out);
	free(err);
	assert_int_equal(amb_puppet_load(puppet, &p, &d), 0);
	assert_int_equal(amb_recording_load(&r, rec, NULL, &d), 0);
	assert_int_equal(r.n_servos, p.n_servos);
	for (int i = 0; i < p.n_servos; i++)
		assert_true(fabs(r.goal[(r.n_rows - 1) * r.n_servos + i] - p.servo[i].rest_ticks) <=
			    1.0);
	/* long before --duration 60 */
	assert_true(r.t_s[r.n_rows - 1] < 40);
	amb_recording_release(&r);
}

static void sigterm_stops_softly(void **state)
{
	char rec[400], *out = NULL, *err = NULL;
	(void)state;
	snprintf(rec, sizeof rec, "%s/term.csv", dir);
	assert_int_equal(tu_run(&out, &err,
				"rec=%s; n=150; %s run %s --duration 60 --priority 0 --record $rec & "
				"pid=$!; " WAIT_ROWS "kill -TERM $pid; wait $pid",
				rec, AMBLER_TEST_BINARY, puppet),
			 0);
	assert_non_null(strstr(err, "stopped by signal 15"));
	free(out);
	free(err);
	assert_soft_stop(rec);
}

static void second_sigterm_cuts_torque(void **state)
{
	char rec[400], *ev;
	(void)state;
	snprintf(rec, sizeof rec, "%s/term2.csv", dir);
	/* the second SIGTERM comes during the soft stop (it lasts over a second) */
	assert_int_equal(tu_run(NULL, NULL,
				"rec=%s; n=150; %s run %s --duration 60 --priority 0 --quiet "
				"--record $rec & pid=$!; " WAIT_ROWS
				"kill -TERM $pid; n=165; " WAIT_ROWS "kill -TERM $pid; wait $pid",
				rec, AMBLER_TEST_BINARY, puppet),
			 0);
	ev = events_of(rec);
	assert_non_null(strstr(ev, ",soft-stop,"));
	assert_non_null(strstr(ev, "abort,0.000000,torque off at once"));
	assert_null(strstr(ev, "stopped,")); /* the soft stop did not finish */
	free(ev);
}

/*
 * The terminal closes under a run: the pseudo-terminal's master goes away
 * (script(1) is killed), its shell gets SIGHUP and passes it on to the job as
 * an interactive shell does, and the run's writes to the terminal now fail.
 */
static void closed_terminal_stops_softly(void **state)
{
	char rec[400], script[600], status[600], *st, *out = NULL;
	(void)state;
	snprintf(rec, sizeof rec, "%s/hup.csv", dir);
	snprintf(script, sizeof script, "%s/hup.sh", dir);
	snprintf(status, sizeof status, "%s/hup.status", dir);
	{
		char text[2048];
		snprintf(text, sizeof text,
			 "trap 'kill -HUP $p' HUP\n"
			 "%s run %s --duration 60 --priority 0 --record %s & p=$!\n"
			 "wait $p; wait $p; echo $? >%s\n",
			 AMBLER_TEST_BINARY, puppet, rec, status);
		tu_write_file(script, text);
	}
	tu_run(&out, NULL,
	       "rec=%s; n=150; script -qfec 'sh %s' /dev/null </dev/null >/dev/null 2>&1 & sp=$!; "
	       WAIT_ROWS "kill -KILL $sp; wait $sp; "
	       "i=0; while [ ! -s %s ] && [ $i -lt 400 ]; do sleep 0.05; i=$((i+1)); done",
	       rec, script, status);
	free(out);
	st = tu_read_file(status, NULL);
	assert_non_null(st);
	assert_string_equal(st, "0\n");
	free(st);
	assert_soft_stop(rec);
}

/* `ambler run ... 2>&1 | head`: the status line's pipe closes under the run. */
static void closed_pipe_stops_softly(void **state)
{
	char rec[400], status[600], *st;
	(void)state;
	snprintf(rec, sizeof rec, "%s/pipe.csv", dir);
	snprintf(status, sizeof status, "%s/pipe.status", dir);
	tu_run(NULL, NULL,
	       "{ %s run %s --duration 60 --priority 0 --record %s; echo $? >%s; } 2>&1 | "
	       "head -c 1 >/dev/null",
	       AMBLER_TEST_BINARY, puppet, rec, status);
	st = tu_read_file(status, NULL);
	assert_non_null(st);
	assert_string_equal(st, "0\n");
	free(st);
	assert_soft_stop(rec);
}

static void record_never_replaces_an_input(void **state)
{
	char copy[400], *before, *after, *out = NULL, *err = NULL;
	(void)state;
	snprintf(copy, sizeof copy, "%s/v.yaml", dir);
	before = tu_read_file(puppet, NULL);
	tu_write_file(copy, before);
	/* by name, */
	assert_int_equal(tu_run(&out, &err, "%s run %s --no-realtime --record %s",
				AMBLER_TEST_BINARY, copy, copy),
			 2);
	assert_non_null(strstr(err, "ambler run: --record "));
	assert_non_null(strstr(err, "v.yaml: that is the puppet file of this run"));
	free(out);
	free(err);
	/* through a link or another spelling of it, */
	assert_int_equal(tu_run(&out, &err,
				"cd %s && ln -sf v.yaml link.csv && %s run v.yaml --no-realtime "
				"--record ./link.csv",
				dir, AMBLER_TEST_BINARY),
			 2);
	assert_non_null(strstr(err, "that is the puppet file of this run"));
	free(out);
	free(err);
	/* or as the recording's events file */
	assert_int_equal(tu_run(&out, &err,
				"cd %s && cp v.yaml p.events.csv && %s run p.events.csv "
				"--no-realtime --record p.csv",
				dir, AMBLER_TEST_BINARY),
			 2);
	assert_non_null(strstr(err, "its events file p.events.csv is the puppet file"));
	free(out);
	free(err);
	/* nor a file of the motion library */
	assert_int_equal(tu_run(&out, &err,
				"cd %s && mkdir -p lib && cp %s/* lib/ && %s run v.yaml --motions lib "
				"--no-realtime --record lib/$(ls lib | head -1)",
				dir, tu_data("motions"), AMBLER_TEST_BINARY),
			 2);
	assert_non_null(strstr(err, "is a file of the motion library of this run"));
	free(out);
	free(err);
	after = tu_read_file(copy, NULL);
	assert_string_equal(before, after);
	free(after);
	free(before);
}

static void refused_start_keeps_the_recording(void **state)
{
	char rec[400], ev[400], partial[420], *out = NULL, *err = NULL, *text;
	struct stat st;
	(void)state;
	snprintf(rec, sizeof rec, "%s/keep.csv", dir);
	snprintf(ev, sizeof ev, "%s/keep.events.csv", dir);
	snprintf(partial, sizeof partial, "%s.partial", rec);
	tu_write_file(rec, "the recording of yesterday\n");
	tu_write_file(ev, "its events\n");
	/* servo 1 does not answer: the run is refused before torque goes on */
	assert_int_equal(tu_run(&out, &err,
				"%s run %s --no-realtime --sim-fault 1:noreply --record %s",
				AMBLER_TEST_BINARY, puppet, rec),
			 4);
	assert_non_null(strstr(err, "servo 1 (lf.shoulder) does not answer"));
	free(out);
	free(err);
	text = tu_read_file(rec, NULL);
	assert_string_equal(text, "the recording of yesterday\n");
	free(text);
	text = tu_read_file(ev, NULL);
	assert_string_equal(text, "its events\n");
	free(text);
	assert_int_not_equal(stat(partial, &st), 0); /* nothing left behind */
	/* a run that starts replaces it */
	assert_int_equal(tu_run(NULL, NULL, "%s run %s --no-realtime --duration 1 --quiet --record %s",
				AMBLER_TEST_BINARY, puppet, rec),
			 0);
	text = tu_read_file(rec, NULL);
	assert_true(!strncmp(text, "t_s,lf.shoulder.goal,", 21));
	free(text);
	assert_int_not_equal(stat(partial, &st), 0);
}

/* Killed outright, a run still leaves its recording under its own name. */
static void killed_run_leaves_the_recording_in_place(void **state)
{
	char rec[400], partial[420];
	struct stat st;
	struct amb_recording r;
	struct amb_diag d = {0};
	(void)state;
	snprintf(rec, sizeof rec, "%s/killed.csv", dir);
	snprintf(partial, sizeof partial, "%s.partial", rec);
	tu_write_file(rec, "an older recording\n");
	tu_run(NULL, NULL,
	       "rec=%s; n=120; %s run %s --duration 0 --priority 0 --quiet --record $rec & "
	       "pid=$!; " WAIT_ROWS "kill -KILL $pid; wait $pid",
	       rec, AMBLER_TEST_BINARY, puppet);
	assert_int_not_equal(stat(partial, &st), 0);
	/* the new recording, whole rows only (the timing is the loaded machine's) */
	if (amb_recording_load(&r, rec, NULL, &d) < 0)
		fail_msg("%s:%d: %s", d.file, d.line, d.msg);
	assert_true(r.n_rows >= 100);
	assert_int_equal(r.n_servos, 16);
	amb_recording_release(&r);
}

static void sim_fault_needs_a_servo_of_the_chain(void **state)
{
	char *out = NULL, *err = NULL;
	(void)state;
	assert_int_equal(tu_run(&out, &err, "%s run %s --no-realtime --sim-fault 40:noreply",
				AMBLER_TEST_BINARY, puppet),
			 2);
	assert_non_null(strstr(err, "ambler run: --sim-fault '40:noreply': no such servo in the chain"));
	free(out);
	free(err);
	assert_int_equal(tu_run(&out, &err, "%s sim --ids 1-16 --fault 40:noreply",
				AMBLER_TEST_BINARY),
			 2);
	assert_non_null(strstr(err, "ambler sim: --fault '40:noreply': no such servo in the chain"));
	free(out);
	free(err);
	/* a range that takes in a servo of the chain, and the whole bus, are fine */
	assert_int_equal(tu_run(NULL, NULL,
				"%s run %s --no-realtime --duration 0.5 --quiet "
				"--sim-fault 16-40:noreply@100s --sim-fault all:late=1ms@100s",
				AMBLER_TEST_BINARY, puppet),
			 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(sigterm_stops_softly),
		cmocka_unit_test(second_sigterm_cuts_torque),
		cmocka_unit_test(closed_terminal_stops_softly),
		cmocka_unit_test(closed_pipe_stops_softly),
		cmocka_unit_test(record_never_replaces_an_input),
		cmocka_unit_test(refused_start_keeps_the_recording),
		cmocka_unit_test(killed_run_leaves_the_recording_in_place),
		cmocka_unit_test(sim_fault_needs_a_servo_of_the_chain),
	};
	return cmocka_run_group_tests(tests, setup, NULL);
}
