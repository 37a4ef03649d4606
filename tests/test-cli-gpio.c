/* SPDX-License-Identifier: MIT */
/*
 * The exhibit's GPIO lines end to end: `ambler run --bus sim --sim-gpio` on
 * config/horse-exhibit.yaml with its example gpio section. An e-stop cuts
 * torque within a cycle and waits: nothing restarts while tripped or before
 * a start, and the start is a soft start `ambler check` passes, also in the
 * middle of a show's transition; the start button is debounced; the relay
 * goes on only once the bus answered and off on stop, e-stop and signals;
 * the LED shows idle, running and e-stop; every config error has its line;
 * libgpiod's backend names a chip that is not there.
 */
#include "testutil.h"

#include "ambler/check.h"
#include "ambler/recording.h"

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

static char dir[256], horse[512], exhibit[600];

static int setup(void **state)
{
	(void)state;
	TU_NEED_MOTIONS();
	tu_dir_and_horse(dir, sizeof dir, horse, sizeof horse);
	snprintf(exhibit, sizeof exhibit, "%s/exhibit.yaml", dir);
	tu_write_exhibit_with_gpio(exhibit);
	return 0;
}

/* Run the exhibit with args into dir/name.csv and check it; the recording, loaded. */
static void run_exhibit(const char *name, const char *args, struct amb_recording *r)
{
	char rec[400], *out = NULL, *err = NULL;
	struct amb_diag d = {0};
	snprintf(rec, sizeof rec, "%s/%s.csv", dir, name);
	if (tu_run(&out, &err, "%s run %s --bus sim --no-realtime --quiet --record %s %s",
		   AMBLER_TEST_BINARY, exhibit, rec, args) != 0)
		fail_msg("run %s:\n%s", args, err);
	free(out);
	free(err);
	if (tu_run(&out, NULL, "%s check %s --puppet %s", AMBLER_TEST_BINARY, rec, exhibit) != 0)
		fail_msg("check of %s:\n%s", name, out);
	assert_non_null(strstr(out, "  ok    estop ") ? out : strstr(out, "  -     estop "));
	free(out);
	assert_int_equal(amb_recording_load(r, rec, NULL, &d), 0);
	assert_true(r->has_events);
}

/* The i-th event of kind (0-based), or NULL. */
static const struct amb_event *nth(const struct amb_recording *r, int kind, int i)
{
	for (int e = 0; e < r->n_events; e++)
		if (r->events[e].kind == kind && i-- == 0)
			return &r->events[e];
	return NULL;
}

/* The row at time t. */
static long row_at(const struct amb_recording *r, double t)
{
	for (long k = 0; k < r->n_rows; k++)
		if (r->t_s[k] >= t - 1e-9)
			return k;
	return r->n_rows - 1;
}

/* The largest goal step (ticks per cycle) of rows [from, to). */
static double largest_step(const struct amb_recording *r, long from, long to)
{
	double m = 0;
	for (long k = from > 0 ? from : 1; k < to && k < r->n_rows; k++)
		for (int i = 0; i < r->n_servos; i++)
			m = fmax(m, fabs(r->goal[k * r->n_servos + i] - r->goal[(k - 1) * r->n_servos + i]));
	return m;
}

static void estop_end_to_end(void **state)
{
	struct amb_recording r;
	const struct amb_event *trip, *off, *rel, *ss, *refused, *start;
	long k_off, k_ss;
	(void)state;
	TU_NEED_MOTIONS();
	run_exhibit("estop",
		    "--preset trot --duration 6 --sim-gpio estop:trip@3.205s "
		    "--sim-gpio start:press@4s --sim-gpio estop:release@5s --sim-gpio start:press@6s",
		    &r);
	trip = nth(&r, AMB_EV_ESTOP_TRIP, 0);
	off = nth(&r, AMB_EV_ESTOP_TORQUE_OFF, 0);
	rel = nth(&r, AMB_EV_ESTOP_RELEASE, 0);
	assert_non_null(trip);
	assert_non_null(off);
	assert_non_null(rel);
	assert_int_equal(tu_count_events(&r, AMB_EV_ESTOP_TRIP), 1);
	/* seen in the first cycle after the line changed; torque off on the bus in that cycle */
	assert_true(fabs(trip->t_s - 3.205) < 1e-9);
	assert_true(fabs(off->t_s - 3.21) < 1e-9);
	assert_true(off->value > 0 && off->value <= 0.01);
	assert_non_null(strstr(off->detail, "torque off on the bus"));
	/* the start at 4 s came while tripped: refused */
	refused = nth(&r, AMB_EV_BUTTON, 0);
	assert_non_null(refused);
	assert_true(refused->value == 0 && fabs(refused->t_s - 4.0) < 0.05);
	/* released (stable for the debounce) after 5 s */
	assert_true(rel->t_s >= 5.0 && rel->t_s < 5.05);
	/* nothing restarted before the start at 6 s: the second soft start is the resume */
	assert_int_equal(tu_count_events(&r, AMB_EV_SOFT_START), 2);
	ss = nth(&r, AMB_EV_SOFT_START, 1);
	start = nth(&r, AMB_EV_BUTTON, 1);
	assert_true(ss->t_s >= 6.0 && ss->t_s < 6.05);
	assert_non_null(strstr(ss->detail, "resume from the present pose"));
	assert_true(start->value == 1 && fabs(start->t_s - ss->t_s) < 1e-9);
	/* torque off to the start: every goal stood still */
	k_off = row_at(&r, off->t_s);
	k_ss = row_at(&r, ss->t_s);
	assert_true(largest_step(&r, k_off + 1, k_ss) == 0);
	/* the resume: from where the servos were, no jump (within the soft start's limits) */
	assert_true(largest_step(&r, k_ss + 1, k_ss + 60) < 10);
	/* the run waited, then played its 6 s of gait on: past 6 + 2.8 s of stop */
	assert_true(r.t_s[r.n_rows - 1] > 9.0);
	amb_recording_release(&r);
}

/* Judge r against the exhibit: 1 when only the estop check fails, with want in its note. */
static void estop_check_fails(const struct amb_recording *r, const char *want)
{
	static struct amb_check_report rep;
	static struct amb_puppet p;
	struct amb_check_opts o;
	struct amb_diag d = {0};
	assert_int_equal(amb_puppet_load(exhibit, &p, &d), 0);
	amb_check_defaults(&o);
	assert_int_equal(amb_check_run(&p, r, NULL, &o, &rep, &d), 1);
	for (int k = 0; k < AMB_CHECKS; k++)
		if (k != AMB_CHECK_ESTOP && !rep.pass[k])
			fail_msg("%s failed too: %s", amb_check_name(k), rep.note[k]);
	assert_false(rep.pass[AMB_CHECK_ESTOP]);
	if (!strstr(rep.note[AMB_CHECK_ESTOP], want))
		fail_msg("estop: '%s' lacks '%s'", rep.note[AMB_CHECK_ESTOP], want);
}

/* The estop check fails each recording spoiled in one of the ways it is there to catch. */
static void estop_check_can_fail(void **state)
{
	struct amb_recording r;
	struct amb_event *off, *rel, saved;
	long k;
	(void)state;
	TU_NEED_MOTIONS();
	run_exhibit("estop-spoiled",
		    "--preset trot --duration 4 --sim-gpio estop:trip@2.005s "
		    "--sim-gpio estop:release@3s --sim-gpio start:press@3.5s",
		    &r);
	off = (struct amb_event *)nth(&r, AMB_EV_ESTOP_TORQUE_OFF, 0);
	rel = (struct amb_event *)nth(&r, AMB_EV_ESTOP_RELEASE, 0);
	assert_non_null(off);
	assert_non_null(rel);
	/* late: more than one cycle from the trip to the bus */
	saved = *off;
	off->value = 0.0125;
	estop_check_fails(&r, "torque off 12.50 ms after the trip, more than a cycle");
	/* no torque off at all */
	off->kind = AMB_EV_LED;
	estop_check_fails(&r, "1 of 1 e-stop trips have no torque off recorded");
	*off = saved;
	/* a goal that moved while the e-stop held */
	k = row_at(&r, 2.5);
	r.goal[k * r.n_servos + 3] += 1;
	estop_check_fails(&r, "goals moved at 2.500 s while the e-stop held");
	r.goal[k * r.n_servos + 3] -= 1;
	/* the soft start before the line was released */
	rel->t_s = 3.9;
	estop_check_fails(&r, "before the e-stop was released and a start given");
	amb_recording_release(&r);
}

/* The time of the show event whose detail is want. */
static double show_at(const struct amb_recording *r, const char *want)
{
	for (int e = 0; e < r->n_events; e++)
		if (r->events[e].kind == AMB_EV_SHOW && !strcmp(r->events[e].detail, want))
			return r->events[e].t_s;
	return NAN;
}

static void estop_in_a_shows_transition(void **state)
{
	struct amb_recording r;
	char args[300];
	double trot, trot2, run2;
	(void)state;
	TU_NEED_MOTIONS();
	run_exhibit("show-plain", "--show demo --duration 30", &r);
	trot = show_at(&r, "demo: trot");
	amb_recording_release(&r);
	assert_false(isnan(trot));
	/* the trot step's 2 s transition: trip 1 s into it, start again 3 s later */
	snprintf(args, sizeof args,
		 "--show demo --duration 30 --sim-gpio estop:trip@%.3fs --sim-gpio "
		 "estop:release@%.3fs --sim-gpio start:press@%.3fs",
		 trot + 1.0, trot + 2.0, trot + 4.0);
	run_exhibit("show-estop", args, &r);
	assert_int_equal(tu_count_events(&r, AMB_EV_ESTOP_TRIP), 1);
	assert_true(nth(&r, AMB_EV_ESTOP_TORQUE_OFF, 0)->value <= 0.01);
	/* the show stood still with the puppet and went on from where it stopped */
	trot2 = show_at(&r, "demo: trot");
	run2 = show_at(&r, "demo: young-run");
	assert_true(fabs(trot2 - trot) < 1e-6);
	assert_false(isnan(run2));
	assert_true(run2 > nth(&r, AMB_EV_SOFT_START, 1)->t_s);
	amb_recording_release(&r);
}

static void start_button_is_debounced(void **state)
{
	struct amb_recording r;
	const struct amb_event *b;
	(void)state;
	TU_NEED_MOTIONS();
	/* a 15 ms glitch is shorter than the 30 ms debounce; the bouncy press is one press */
	run_exhibit("button",
		    "--show demo --duration 12 --sim-gpio start:glitch=15ms@3s "
		    "--sim-gpio start:bouncy-press@5s",
		    &r);
	assert_int_equal(tu_count_events(&r, AMB_EV_BUTTON), 1);
	b = nth(&r, AMB_EV_BUTTON, 0);
	assert_true(b->value == 2 && b->t_s > 5.0 && b->t_s < 5.1);
	assert_string_equal(b->detail, "next step");
	/* exactly one next: the trot step begins then, not at its own time */
	assert_true(fabs(show_at(&r, "demo: trot") - b->t_s) < 0.011);
	amb_recording_release(&r);
}

static void relay_only_while_the_bus_answers(void **state)
{
	struct amb_recording r;
	int last_setup = -1, first_relay = -1, start = -1;
	const struct amb_event *e;
	(void)state;
	TU_NEED_MOTIONS();
	run_exhibit("relay",
		    "--duration 5 --sim-gpio estop:trip@2s --sim-gpio estop:release@2.5s "
		    "--sim-gpio start:press@3s",
		    &r);
	for (int i = 0; i < r.n_events; i++) {
		if (r.events[i].kind == AMB_EV_SETUP && first_relay < 0)
			last_setup = i;
		if (r.events[i].kind == AMB_EV_RELAY && first_relay < 0)
			first_relay = i;
		if (r.events[i].kind == AMB_EV_START)
			start = i;
	}
	/* on after the servos' set-up answered, before torque on */
	assert_true(last_setup >= 0 && first_relay > last_setup && first_relay < start);
	assert_int_equal(tu_count_events(&r, AMB_EV_RELAY), 4);
	e = nth(&r, AMB_EV_RELAY, 0);
	assert_true(e->value == 1 && !strcmp(e->detail, "the bus answers"));
	e = nth(&r, AMB_EV_RELAY, 1);
	assert_true(e->value == 0 && !strcmp(e->detail, "e-stop") && fabs(e->t_s - 2.0) < 0.011);
	e = nth(&r, AMB_EV_RELAY, 2);
	assert_true(e->value == 1 && e->t_s >= 3.0);
	e = nth(&r, AMB_EV_RELAY, 3);
	assert_true(e->value == 0 && !strcmp(e->detail, "stop"));
	assert_true(e->t_s >= nth(&r, AMB_EV_STOPPED, 0)->t_s);
	amb_recording_release(&r);
}

/* A signal ends the run softly, and the relay goes off with it. */
static void relay_off_on_a_signal(void **state)
{
	char rec[400], cmd[1500];
	struct amb_recording r;
	struct amb_diag d = {0};
	const struct amb_event *e;
	int status;
	pid_t pid;
	(void)state;
	TU_NEED_MOTIONS();
	snprintf(rec, sizeof rec, "%s/signal.csv", dir);
	snprintf(cmd, sizeof cmd, "exec %s run %s --bus sim --duration 0 --quiet --priority 0 "
		 "--record %s </dev/null",
		 AMBLER_TEST_BINARY, exhibit, rec);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
		_exit(127);
	}
	/* the recording appears when the run has started; then a second of gait */
	for (int i = 0; i < 300 && access(rec, F_OK) != 0; i++)
		usleep(100000);
	sleep(1);
	kill(pid, SIGTERM);
	assert_int_equal(waitpid(pid, &status, 0), pid);
	assert_true(WIFEXITED(status));
	assert_int_equal(amb_recording_load(&r, rec, NULL, &d), 0);
	e = nth(&r, AMB_EV_RELAY, tu_count_events(&r, AMB_EV_RELAY) - 1);
	assert_non_null(e);
	assert_true(e->value == 0);
	assert_int_equal(tu_count_events(&r, AMB_EV_RELAY), 2);
	amb_recording_release(&r);
}

/* The LED's patterns, in the order the run went through them, against want. */
static void expect_leds(const struct amb_recording *r, const char *const *want, int n_want)
{
	int n = 0;
	for (int e = 0; e < r->n_events; e++) {
		if (r->events[e].kind != AMB_EV_LED)
			continue;
		if (n >= n_want || strcmp(r->events[e].detail, want[n]))
			fail_msg("LED pattern %d at %.3f s: '%s', expected '%s'", n, r->events[e].t_s,
				 r->events[e].detail, n < n_want ? want[n] : "none");
		n++;
	}
	assert_int_equal(n, n_want);
}

static void led_shows_what_the_run_does(void **state)
{
	static const char *const estop[] = {"running", "estop", "idle", "running", "idle", "off"};
	static const char *const again[] = {"running", "idle", "running", "off"};
	struct amb_recording r;
	const struct amb_event *b;
	char args[200];
	double ended;
	(void)state;
	TU_NEED_MOTIONS();
	run_exhibit("led-plain", "--show demo --duration 45", &r);
	ended = show_at(&r, "demo: ended");
	amb_recording_release(&r);
	assert_true(ended > 10 && ended < 40);
	/* playing, tripped, released and waiting, playing, the show over (its idle), done */
	run_exhibit("led-estop",
		    "--show demo --duration 45 --sim-gpio estop:trip@4s --sim-gpio "
		    "estop:release@5s --sim-gpio start:press@6s",
		    &r);
	expect_leds(&r, estop, 6);
	amb_recording_release(&r);
	/* a start in the show's idle plays it again */
	snprintf(args, sizeof args, "--show demo --duration 45 --sim-gpio start:press@%.3fs",
		 ended + 1);
	run_exhibit("led-again", args, &r);
	expect_leds(&r, again, 4);
	b = nth(&r, AMB_EV_BUTTON, 0);
	assert_true(b && b->value == 1 && !strcmp(b->detail, "start: the show"));
	assert_true(fabs(show_at(&r, "demo: ended") - ended) < 1e-6);
	amb_recording_release(&r);
}

/* On a terminal the s key is the start button. */
/*
 * The status line says what holds the puppet: the e-stop tripped, then
 * released and waiting for a start; and once started, nothing.
 */
static void status_line_says_the_estop(void **state)
{
	char *out = NULL, *tail;
	const char *trip, *released;
	(void)state;
	TU_NEED_MOTIONS();
	/* on a terminal, where the status line is redrawn ten times a second */
	assert_int_equal(tu_run(&out, NULL,
				"timeout 60 script -qfec \"%s run %s --bus sim --priority 0 "
				"--preset trot --duration 6 --sim-gpio estop:trip@1s "
				"--sim-gpio estop:release@2s --sim-gpio start:press@3s\" /dev/null "
				"</dev/null",
				AMBLER_TEST_BINARY, exhibit),
			 0);
	trip = strstr(out, "[e-stop tripped]");
	released = strstr(out, "[e-stop released, waiting for a start]");
	if (!trip || !released || released < trip)
		fail_msg("no e-stop on the status line:\n%s", out);
	/* the last status lines, after the start, say nothing holds it */
	tail = strstr(out, "done ");
	assert_non_null(tail);
	assert_null(strstr(tail, "[e-stop"));
	free(out);
}

static void s_key_starts_after_the_estop(void **state)
{
	char rec[400], events[450], *out = NULL, *ev;
	(void)state;
	TU_NEED_MOTIONS();
	snprintf(rec, sizeof rec, "%s/keys.csv", dir);
	assert_int_equal(tu_run(&out, NULL,
				/* the keys once the run has started (its recording is there) */
				"(for i in $(seq 300); do [ -e %s ] && break; sleep 0.1; done; sleep 2.5; "
				"printf s; sleep 2; printf q) | timeout 60 script -qfec "
				"\"%s run %s --bus sim --priority 0 --duration 30 --record %s "
				"--sim-gpio estop:trip@0.5s --sim-gpio estop:release@1s\" /dev/null",
				rec, AMBLER_TEST_BINARY, exhibit, rec),
			 0);
	free(out);
	amb_recording_events_path(rec, events, sizeof events);
	ev = tu_read_file(events, NULL);
	assert_non_null(ev);
	assert_non_null(strstr(ev, ",estop-trip,"));
	assert_non_null(strstr(ev, ",button,1.000000,start after the e-stop\n"));
	assert_non_null(strstr(ev, "resume from the present pose\n"));
	assert_non_null(strstr(ev, "stop requested")); /* q */
	free(ev);
}

/* The horse puppet with a gpio section appended: validate says want at the line. */
static void expect_problem(const char *name, const char *extra, int line_in_extra, int col,
			   const char *msg)
{
	char path[600], want[800], *text = tu_read_file(horse, NULL), *all, *out = NULL, *err = NULL;
	int lines = 0;
	size_t n;
	assert_non_null(text);
	for (const char *c = text; *c; c++)
		lines += *c == '\n';
	n = strlen(text) + strlen(extra) + 1;
	all = malloc(n);
	snprintf(all, n, "%s%s", text, extra);
	snprintf(path, sizeof path, "%s/%s", dir, name);
	tu_write_file(path, all);
	free(all);
	free(text);
	if (tu_run(&out, &err, "%s validate %s", AMBLER_TEST_BINARY, path) != 3)
		fail_msg("%s: validate did not exit 3:\n%s%s", name, out, err);
	snprintf(want, sizeof want, "%s:%d:%d: %s", path, lines + line_in_extra, col, msg);
	if (!strstr(out, want))
		fail_msg("%s: expected\n  %s\ngot\n%s", name, want, out);
	assert_non_null(strstr(err, "1 problem"));
	free(out);
	free(err);
	/* and run refuses it before anything moves */
	assert_int_equal(tu_run(NULL, &err, "%s run %s --duration 1 --no-realtime --quiet",
				AMBLER_TEST_BINARY, path),
			 3);
	free(err);
}

static void config_errors_name_their_line(void **state)
{
	(void)state;
	TU_NEED_MOTIONS();
	expect_problem("g-unknown.yaml", "gpio:\n  estop: { chip: gpiochip0, line: 17, pull: up }\n",
		       2, 39, "gpio.estop: unknown key 'pull'");
	expect_problem("g-role.yaml", "gpio:\n  horn: { chip: gpiochip0, line: 17 }\n", 2, 3,
		       "gpio: unknown key 'horn'");
	expect_problem("g-type.yaml", "gpio:\n  estop: { chip: gpiochip0, line: 17, active_low: 1 }\n",
		       2, 51, "gpio.estop.active_low: expected true or false");
	expect_problem("g-bias.yaml", "gpio:\n  estop: { chip: gpiochip0, line: 17, bias: up }\n", 2,
		       45, "gpio.estop.bias: 'up' is not one of as-is, disabled, pull-up, pull-down");
	expect_problem("g-offset.yaml", "gpio:\n  estop: { chip: gpiochip0, line: 5000 }\n", 2, 35,
		       "gpio.estop.line: expected a whole number in 0..1023");
	expect_problem("g-chip.yaml", "gpio:\n  estop: { line: 17 }\n", 2, 10,
		       "gpio.estop: missing key 'chip'");
	expect_problem("g-map.yaml", "gpio:\n  estop: gpiochip0\n", 2, 10,
		       "gpio.estop: expected a mapping");
	expect_problem("g-twice.yaml",
		       "gpio:\n  estop: { chip: gpiochip0, line: 17 }\n  estop: { chip: gpiochip0, line: 18 }\n",
		       3, 3, "gpio: key 'estop' appears twice");
	expect_problem("g-shared.yaml",
		       "gpio:\n  estop: { chip: gpiochip0, line: 17 }\n"
		       "  relay: { chip: /dev/gpiochip0, line: 17 }\n",
		       3, 10, "gpio.relay: /dev/gpiochip0 line 17 is gpio.estop's already (line ");
	expect_problem("g-shared-name.yaml",
		       "gpio:\n  start: { chip: gpiochip1, line: BUTTON }\n"
		       "  led: { chip: gpiochip1, line: BUTTON }\n",
		       3, 8, "gpio.led: gpiochip1 line BUTTON is gpio.start's already (line ");
	expect_problem("g-debounce.yaml", "gpio:\n  debounce_ms: 0\n", 2, 16,
		       "gpio.debounce_ms: expected 1..1000 ms");
}

static void sim_gpio_usage_errors(void **state)
{
	char *err = NULL;
	(void)state;
	TU_NEED_MOTIONS();
	assert_int_equal(tu_run(NULL, &err, "%s run %s --no-realtime --sim-gpio estop:trip@1s",
				AMBLER_TEST_BINARY, horse),
			 2);
	assert_non_null(strstr(err, "--sim-gpio: "));
	assert_non_null(strstr(err, "has no gpio section"));
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s run %s --no-realtime --sim-gpio horn:trip@1s",
				AMBLER_TEST_BINARY, exhibit),
			 2);
	assert_non_null(strstr(err, "has no input 'horn'"));
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s run %s --no-realtime --sim-gpio estop:trip@later",
				AMBLER_TEST_BINARY, exhibit),
			 2);
	assert_non_null(strstr(err, "'later' is no time of the run"));
	free(err);
	/* tripped before the start: torque never goes on */
	assert_int_equal(tu_run(NULL, &err, "%s run %s --no-realtime --sim-gpio estop:trip@0s",
				AMBLER_TEST_BINARY, exhibit),
			 4);
	assert_non_null(strstr(err, "the e-stop is tripped"));
	free(err);
}

/*
 * Tripped before the start: torque never goes on; the run waits for the
 * release and then a start (a press while tripped counts for nothing), so a
 * service restarted by systemd cannot start the puppet by itself.
 */
static void tripped_before_the_start_waits(void **state)
{
	struct amb_recording r;
	char *err = NULL;
	(void)state;
	TU_NEED_MOTIONS();
	run_exhibit("prestart",
		    "--preset trot --duration 2 --sim-gpio estop:trip@0s --sim-gpio start:press@0.5s "
		    "--sim-gpio estop:release@1s --sim-gpio start:press@1.5s",
		    &r);
	/* the recording begins with the start: one soft start, the relay on when the bus answers */
	assert_int_equal(tu_count_events(&r, AMB_EV_SOFT_START), 1);
	assert_int_equal(tu_count_events(&r, AMB_EV_ESTOP_TRIP), 0);
	assert_non_null(nth(&r, AMB_EV_RELAY, 0));
	assert_true(nth(&r, AMB_EV_RELAY, 0)->value == 1);
	amb_recording_release(&r);
	/* released, but no start after the release: nothing moves, ever */
	assert_int_equal(tu_run(NULL, &err,
				"%s run %s --bus sim --no-realtime --quiet --sim-gpio estop:trip@0s "
				"--sim-gpio start:press@0.5s --sim-gpio estop:release@1s",
				AMBLER_TEST_BINARY, exhibit),
			 4);
	assert_non_null(strstr(err, "torque stays off"));
	assert_non_null(strstr(err, "e-stop released"));
	assert_non_null(strstr(err, "torque never went on"));
	assert_null(strstr(err, "the run begins"));
	free(err);
}

/* On a real bus the lines are libgpiod's: a chip that is not there is named. */
static void missing_chip_on_a_real_bus(void **state)
{
	struct tu_sim s;
	char path[600], *text, *err = NULL, *all;
	size_t n;
	(void)state;
	TU_NEED_MOTIONS();
	text = tu_read_file(horse, NULL);
	n = strlen(text) + 200;
	all = malloc(n);
	snprintf(all, n, "%sgpio:\n  estop: { chip: gpiochip-ambler-none, line: 17 }\n", text);
	snprintf(path, sizeof path, "%s/g-real.yaml", dir);
	tu_write_file(path, all);
	free(all);
	free(text);
	tu_sim_start(&s, "--ids 1-16 --model xl430");
	assert_int_equal(tu_run(NULL, &err, "%s run %s --bus %s --duration 1 --quiet",
				AMBLER_TEST_BINARY, path, s.path),
			 4);
	tu_sim_stop(&s);
	if (strstr(err, "built without libgpiod"))
		skip(); /* this build cannot have the backend; the message says so */
	if (!strstr(err, "g-real.yaml:") ||
	    !strstr(err, "gpio.estop: chip gpiochip-ambler-none: no such chip"))
		fail_msg("%s", err);
	free(err);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(estop_end_to_end),
	    cmocka_unit_test(estop_check_can_fail),
	    cmocka_unit_test(estop_in_a_shows_transition),
	    cmocka_unit_test(start_button_is_debounced),
	    cmocka_unit_test(relay_only_while_the_bus_answers),
	    cmocka_unit_test(relay_off_on_a_signal),
	    cmocka_unit_test(led_shows_what_the_run_does),
	    cmocka_unit_test(status_line_says_the_estop),
	    cmocka_unit_test(s_key_starts_after_the_estop),
	    cmocka_unit_test(config_errors_name_their_line),
	    cmocka_unit_test(sim_gpio_usage_errors),
	    cmocka_unit_test(tripped_before_the_start_waits),
	    cmocka_unit_test(missing_chip_on_a_real_bus),
	};
	return tu_run_yaml_tests(tests, setup, NULL);
}
