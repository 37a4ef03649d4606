/* SPDX-License-Identifier: MIT */
/*
 * Shows from the puppet file, end to end on the simulated bus: `ambler
 * validate` names every problem at its file, line and column (one test per
 * class) and `run` refuses a file with any; the shipped examples validate,
 * play and pass `ambler check`; a schedule on a simulated clock; a show
 * that ends ends the run; --start-at makes two runs the same and lets a late
 * one join in phase; SIGHUP reloads a service's shows at the next step and
 * refuses an invalid file while the show goes on.
 */
#include "testutil.h"

#include "ambler/recording.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char dir[256], horse[512];

static int setup(void **state)
{
	(void)state;
	tu_dir_and_horse(dir, sizeof dir, horse, sizeof horse);
	return 0;
}

/* Lines of horse.yaml: the first appended line is this one. */
static int horse_lines(void)
{
	char *text = tu_read_file(horse, NULL);
	int n = 0;
	for (const char *c = text; *c; c++)
		n += *c == '\n';
	free(text);
	return n;
}

/* validate must exit 3 and print want (a "LINE:COL: message" after the file name). */
static void expect_problem(const char *name, const char *extra, int line, int col, const char *msg)
{
	char path[600], want[800], *out = NULL, *err = NULL;
	tu_horse_plus(dir, name, extra, path, sizeof path);
	if (tu_run(&out, &err, "%s validate %s", AMBLER_TEST_BINARY, path) != 3)
		fail_msg("%s: validate did not exit 3:\n%s%s", name, out, err);
	snprintf(want, sizeof want, "%s:%d:%d: %s", path, line, col, msg);
	if (!strstr(out, want))
		fail_msg("%s: expected\n%sgot\n%s", name, want, out);
	assert_non_null(strstr(err, "1 problem"));
	free(out);
	free(err);
	/* and run refuses it before anything moves */
	assert_int_equal(tu_run(NULL, &err, "%s run %s --duration 1 --no-realtime --quiet",
				AMBLER_TEST_BINARY, path),
			 3);
	assert_non_null(strstr(err, "nothing was started"));
	free(err);
}

static void unknown_key(void **state)
{
	int n = horse_lines();
	(void)state;
	expect_problem("unknown-key.yaml",
		       "shows:\n  s:\n    steps:\n      - { preset: walk, duration: 2, speeed: 3 }\n",
		       n + 4, 38,
		       "show 's': step 1: unknown key 'speeed' (name, preset, set, duration, strides, "
		       "transition)");
	expect_problem("unknown-show-key.yaml",
		       "shows:\n  s:\n    loop: 2\n    steps: [{ preset: walk, duration: 2 }]\n", n + 3,
		       5, "s: unknown key 'loop' (steps, loops, idle, transition, schedule)");
}

static void wrong_type(void **state)
{
	int n = horse_lines();
	(void)state;
	expect_problem("type-steps.yaml", "shows:\n  s:\n    steps: walk\n", n + 3, 12,
		       "show 's': steps: expected a list of steps");
	expect_problem("type-duration.yaml",
		       "shows:\n  s:\n    steps:\n      - { preset: walk, duration: long }\n", n + 4,
		       35, "show 's': step 1: duration: expected a number (0.1..86400 s)");
	expect_problem("type-set.yaml",
		       "shows:\n  s:\n    steps:\n      - { set: [gait, trot], duration: 2 }\n", n + 4,
		       16, "show 's': step 1: set: expected a mapping (key: value)");
}

static void out_of_range(void **state)
{
	int n = horse_lines();
	(void)state;
	expect_problem("range-transition.yaml",
		       "shows:\n  s:\n    steps:\n      - { preset: walk, duration: 5, transition: 90 }\n",
		       n + 4, 50, "show 's': step 1: transition: 90 is outside 0.1..60 s");
	expect_problem("range-loops.yaml",
		       "shows:\n  s:\n    loops: 0\n    steps: [{ preset: walk, duration: 2 }]\n", n + 3,
		       12, "show 's': loops: 0 is outside 1..1e+06 or forever");
	expect_problem("range-weight.yaml",
		       "shows:\n  s:\n    steps:\n      - { set: { weight: 75 }, duration: 2 }\n", n + 4,
		       26, "show 's': step 1: set: weight: 75 is outside -50..50");
}

static void unknown_preset(void **state)
{
	int n = horse_lines();
	(void)state;
	expect_problem("preset.yaml", "shows:\n  s:\n    steps:\n      - { preset: gallop, duration: 2 }\n",
		       n + 4, 19,
		       "show 's': step 1: unknown preset 'gallop' (the puppet's presets: walk, trot, "
		       "run, heavy-walk, old-trot, young-run)");
	expect_problem("idle.yaml",
		       "shows:\n  s:\n    idle: nap\n    steps: [{ preset: walk, duration: 2 }]\n", n + 3,
		       11,
		       "show 's': idle: unknown preset 'nap' (the puppet's presets: walk, trot, run, "
		       "heavy-walk, old-trot, young-run)");
}

static void duplicate_names(void **state)
{
	int n = horse_lines();
	char path[600], *out = NULL, *err = NULL, *text, *at;
	(void)state;
	expect_problem("dup-step.yaml",
		       "shows:\n  s:\n    steps:\n      - { name: a, preset: walk, duration: 2 }\n"
		       "      - { name: a, preset: trot, duration: 2 }\n",
		       n + 5, 9, "show 's': step 2: the name 'a' is step 1's already (line " /* */
		       "");
	/* the show defined again in an included file: the include is the repeat */
	snprintf(path, sizeof path, "%s/more-shows.yaml", dir);
	tu_write_file(path, "shows:\n  s: { steps: [{ preset: trot, duration: 2 }] }\n");
	tu_horse_plus(dir, "dup-show.yaml",
		   "include: more-shows.yaml\nshows:\n  s:\n    steps: [{ preset: walk, duration: 2 }]\n",
		   path, sizeof path);
	assert_int_equal(tu_run(&out, &err, "%s validate %s", AMBLER_TEST_BINARY, path), 3);
	assert_non_null(strstr(out, "/more-shows.yaml:2:3: shows: show 's' is defined twice (first at "));
	free(out);
	free(err);
	/* a preset named twice: the puppet reader's word, at its line */
	text = tu_read_file(horse, NULL);
	at = strstr(text, "  trot: { gait: trot,");
	assert_non_null(at);
	memcpy(at, "  walk", 6);
	snprintf(path, sizeof path, "%s/dup-preset.yaml", dir);
	tu_write_file(path, text);
	free(text);
	assert_int_equal(tu_run(&out, &err, "%s validate %s", AMBLER_TEST_BINARY, path), 3);
	assert_non_null(strstr(out, "dup-preset.yaml:39:3: presets: key 'walk' appears twice"));
	free(out);
	free(err);
}

/* the message of the first class above ends in the line of step 1 */
static void missing_include(void **state)
{
	int n = horse_lines();
	(void)state;
	expect_problem("include.yaml", "include: [nothere.yaml]\n", n + 1, 11, "include: cannot read '");
}

static void bad_schedule(void **state)
{
	int n = horse_lines();
	(void)state;
	expect_problem("time.yaml",
		       "shows:\n  s:\n    schedule: [{ start: \"9:00\", stop: \"17:00\" }]\n"
		       "    steps: [{ preset: walk, duration: 2 }]\n",
		       n + 3, 25,
		       "show 's': schedule 1: start: '9:00' is not a time of day HH:MM[:SS], 00:00..24:00");
	expect_problem("days.yaml",
		       "shows:\n  s:\n    schedule: [{ days: [mon, funday], start: \"09:00\", stop: "
		       "\"17:00\" }]\n    steps: [{ preset: walk, duration: 2 }]\n",
		       n + 3, 30,
		       "show 's': schedule 1: days: 'funday' is not daily, weekdays, weekends, a day "
		       "(mon..sun), a range (mon-fri) or a list");
	expect_problem("empty.yaml",
		       "shows:\n  s:\n    schedule: [{ start: \"10:00\", stop: \"10:00\" }]\n"
		       "    steps: [{ preset: walk, duration: 2 }]\n",
		       n + 3, 16, "show 's': schedule 1: start and stop are the same time: an empty window");
}

/* Every problem at once, each at its place. */
static void every_problem_at_once(void **state)
{
	char path[600], *out = NULL, *err = NULL;
	int lines = 0;
	(void)state;
	tu_horse_plus(dir, "all.yaml",
		   "include: [gone.yaml]\n"
		   "shows:\n"
		   "  s:\n"
		   "    loops: many\n"
		   "    idle: nap\n"
		   "    schedule: [{ days: someday, start: \"25:00\", stop: \"10:00\" }]\n"
		   "    steps:\n"
		   "      - { name: a, preset: gallop, duration: 2, colour: red }\n"
		   "      - { name: a, set: { weight: 99 }, strides: 2, duration: 1 }\n",
		   path, sizeof path);
	assert_int_equal(tu_run(&out, &err, "%s validate %s", AMBLER_TEST_BINARY, path), 3);
	for (const char *c = out; *c; c++)
		lines += *c == '\n';
	if (lines != 10)
		fail_msg("expected 10 problems:\n%s", out);
	assert_non_null(strstr(err, "10 problems"));
	free(out);
	free(err);
}

/* The puppet's own problems too, each at its place, with the shows'. */
static void puppet_problems_at_once(void **state)
{
	char path[600], *text, *out = NULL, *err = NULL, *at;
	int n = horse_lines();
	(void)state;
	text = tu_read_file(horse, NULL);
	at = strstr(text, "  baud: 1000000");
	assert_non_null(at);
	memcpy(at, "  baud: 1000001", 15);
	at = strstr(text, "    joint: lf.elbow");
	assert_non_null(at);
	memcpy(at, "    joint: lf.elbo ", 19);
	snprintf(path, sizeof path, "%s/puppet-all.yaml", dir);
	{
		size_t len = strlen(text) + 200;
		char *all = malloc(len);
		snprintf(all, len, "%sshows:\n  s:\n    loops: -1\n    steps: [{ preset: walk, duration: 2 }]\n",
			 text);
		tu_write_file(path, all);
		free(all);
	}
	free(text);
	assert_int_equal(tu_run(&out, &err, "%s validate %s", AMBLER_TEST_BINARY, path), 3);
	assert_non_null(strstr(out, "puppet-all.yaml:22:3: bus.baud: 1000001 is not a baud rate of dxl2"));
	assert_non_null(strstr(out, "puppet-all.yaml:54:12: joint: 'lf.elbo'"));
	{
		char want[64];
		snprintf(want, sizeof want, "puppet-all.yaml:%d:12: show 's': loops: -1", n + 3);
		assert_non_null(strstr(out, want));
	}
	assert_non_null(strstr(err, "3 problems"));
	free(out);
	free(err);
}

/* Play a shipped example (TZ=UTC, so schedules read the simulated clock as written). */
static char *play(const char *config, const char *args, const char *rec)
{
	char *out = NULL, *err = NULL, *ev, events[700];
	if (tu_run(&out, &err, "TZ=UTC %s run %s/config/%s %s --no-realtime --record %s",
		   AMBLER_TEST_BINARY, AMBLER_TEST_SOURCE_DIR, config, args, rec) != 0)
		fail_msg("%s %s:\n%s", config, args, err);
	free(out);
	if (tu_run(&out, NULL, "%s check %s --puppet %s/config/%s", AMBLER_TEST_BINARY, rec,
		   AMBLER_TEST_SOURCE_DIR, config) != 0)
		fail_msg("check of %s:\n%s", config, out);
	free(out);
	amb_recording_events_path(rec, events, sizeof events);
	ev = tu_read_file(events, NULL);
	assert_non_null(ev);
	assert_null(strstr(ev, "clamp-")); /* nothing the servos cannot do */
	free(ev);
	return err;
}

static char *events_of(const char *rec)
{
	char path[700];
	amb_recording_events_path(rec, path, sizeof path);
	return tu_read_file(path, NULL);
}

static void shipped_examples_validate_play_and_check(void **state)
{
	static const char *const files[] = {"horse-exhibit.yaml", "lion-show.yaml", "minimal.yaml",
					    "horse.yaml", "pony.yaml"};
	char rec[400], *out = NULL, *ev;
	(void)state;
	for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
		if (tu_run(&out, NULL, "%s validate %s/config/%s", AMBLER_TEST_BINARY,
			   AMBLER_TEST_SOURCE_DIR, files[i]) != 0)
			fail_msg("%s:\n%s", files[i], out);
		assert_non_null(strstr(out, ": valid: "));
		free(out);
	}
	/* the exhibit's demo: one pass, then its idle preset; the status line names the step */
	snprintf(rec, sizeof rec, "%s/demo.csv", dir);
	free(play("horse-exhibit.yaml", "--show demo --duration 45", rec));
	ev = events_of(rec);
	assert_non_null(strstr(ev, ",show,0.000000,demo: old-walk\n"));
	assert_non_null(strstr(ev, ",show,2.000000,demo: young-run\n"));
	assert_non_null(strstr(ev, ",show,4.000000,demo: walk-home\n"));
	assert_non_null(strstr(ev, ",show,-1.000000,demo: ended\n"));
	free(ev);
	snprintf(rec, sizeof rec, "%s/lion.csv", dir);
	free(play("lion-show.yaml", "--show feeding --duration 30 --sim-clock 2026-05-02T15:00:00Z",
		  rec));
	ev = events_of(rec);
	assert_non_null(strstr(ev, "feeding: charge"));
	free(ev);
	snprintf(rec, sizeof rec, "%s/minimal.csv", dir);
	free(play("minimal.yaml", "--show walk --duration 25", rec));
	ev = events_of(rec);
	assert_non_null(strstr(ev, ",show,0.000000,walk: step 1\n"));
	free(ev);
}

/* Opening hours on a simulated clock: idle until 09:30, the show, idle from 17:30. */
static void schedule_on_a_simulated_clock(void **state)
{
	char rec[400], *ev;
	(void)state;
	snprintf(rec, sizeof rec, "%s/open.csv", dir);
	free(play("horse-exhibit.yaml",
		  "--show exhibit --duration 20 --sim-clock 2026-05-04T09:29:50Z", rec));
	ev = events_of(rec);
	assert_non_null(strstr(ev, "0.000000,-1,,show,-1.000000,exhibit: waiting\n"));
	/* 09:30:00 is 10 s after the start */
	assert_non_null(strstr(ev, "\n10.000000,-1,,show,0.000000,exhibit: old-walk\n"));
	free(ev);
	snprintf(rec, sizeof rec, "%s/close.csv", dir);
	free(play("horse-exhibit.yaml",
		  "--show exhibit --duration 20 --sim-clock 2026-05-04T17:29:50Z", rec));
	ev = events_of(rec);
	/* joined 29 min 50 s into the day's show, then closed at 17:30:00 */
	assert_non_null(strstr(ev, "0.000000,-1,,show,"));
	assert_non_null(strstr(ev, "\n10.000000,-1,,show,-1.000000,exhibit: waiting\n"));
	free(ev);
}

/* The status line names the show, the step (or waiting) and the time to the next:
 * the last one a run prints, so no sampling of a fast run can miss it. */
static void status_line_names_show_and_step(void **state)
{
	char rec[400], *err;
	(void)state;
	snprintf(rec, sizeof rec, "%s/status.csv", dir);
	err = play("horse-exhibit.yaml", "--show demo --duration 3", rec);
	assert_non_null(strstr(err, "show demo: old-walk, next in "));
	free(err);
	err = play("horse-exhibit.yaml",
		   "--show exhibit --duration 3 --sim-clock 2026-05-04T09:29:50Z", rec);
	assert_non_null(strstr(err, "show exhibit: waiting, next in "));
	free(err);
}

/* A show of two loops without an idle preset ends the run when it ends. */
static void a_show_that_ends_ends_the_run(void **state)
{
	char path[600], rec[400], *err = NULL, *ev;
	struct amb_recording r;
	struct amb_diag d = {0};
	(void)state;
	tu_horse_plus(dir, "twice.yaml",
		   "shows:\n  twice:\n    loops: 2\n    steps:\n"
		   "      - { preset: walk, duration: 3 }\n      - { preset: trot, duration: 2 }\n",
		   path, sizeof path);
	snprintf(rec, sizeof rec, "%s/twice.csv", dir);
	assert_int_equal(tu_run(NULL, &err, "%s run %s --show twice --no-realtime --record %s",
				AMBLER_TEST_BINARY, path, rec),
			 0);
	free(err);
	ev = events_of(rec);
	assert_non_null(strstr(ev, ",show,1.000000,twice: step 2\n"));
	assert_non_null(strstr(ev, ",show,-1.000000,twice: ended\n"));
	assert_non_null(strstr(ev, ",soft-stop,"));
	free(ev);
	assert_int_equal(amb_recording_load(&r, rec, NULL, &d), 0);
	/* 10 s of show after the soft start, then the soft stop: well before the default 10 s + */
	assert_true(r.t_s[r.n_rows - 1] > 10 && r.t_s[r.n_rows - 1] < 16);
	amb_recording_release(&r);
}

/* Goals of b at the rows whose wall time matches a's (b started shift_s later). */
static double worst_goal_difference(const struct amb_recording *a, const struct amb_recording *b,
				    double shift_s, double from_s, double to_s, long *compared)
{
	double worst = 0;
	long j = 0;
	*compared = 0;
	for (long i = 0; i < a->n_rows; i++) {
		double t = a->t_s[i];
		if (t < from_s || t > to_s)
			continue;
		while (j < b->n_rows && b->t_s[j] + shift_s < t - 1e-6)
			j++;
		if (j == b->n_rows)
			break;
		if (fabs(b->t_s[j] + shift_s - t) > 1e-6)
			continue;
		for (int k = 0; k < a->n_servos; k++)
			worst = fmax(worst, fabs(a->goal[i * a->n_servos + k] -
						 b->goal[j * b->n_servos + k]));
		(*compared)++;
	}
	return worst;
}

/*
 * Three runs of the shipped exhibit with args (a show, --start-at), each
 * started on the simulated clock at 2026-05-04 starts[i] (UTC) for
 * duration[i] s, recorded into rec[i] and loaded into r[i].
 */
static void synced_runs(const char *name, const char *args, const char *const starts[3],
			const double duration[3], char rec[3][400], struct amb_recording r[3])
{
	struct amb_diag d = {0};
	for (int i = 0; i < 3; i++) {
		char *err = NULL;
		snprintf(rec[i], 400, "%s/%s%d.csv", dir, name, i);
		if (tu_run(NULL, &err,
			   "TZ=UTC %s run %s/config/horse-exhibit.yaml %s --no-realtime --quiet "
			   "--sim-clock 2026-05-04T%sZ --duration %g --record %s",
			   AMBLER_TEST_BINARY, AMBLER_TEST_SOURCE_DIR, args, starts[i], duration[i],
			   rec[i]) != 0)
			fail_msg("run %d:\n%s", i, err);
		free(err);
		assert_int_equal(amb_recording_load(&r[i], rec[i], NULL, &d), 0);
	}
}

/*
 * --start-at: two runs started at different times before TIME play the
 * same goals at the same wall times; one started 10 s after TIME catches up
 * and then plays within a tick of them.
 */
static void start_at_plays_in_phase(void **state)
{
	static const char *const starts[] = {"10:00:00", "10:00:03", "10:00:20"};
	static const double duration[] = {45, 42, 25};
	char rec[3][400];
	struct amb_recording r[3];
	double worst;
	long n;
	(void)state;
	synced_runs("sync", "--show demo --start-at 2026-05-04T10:00:10Z", starts, duration, rec, r);
	/* from TIME (10 s into the first run) until the first soft stop */
	worst = worst_goal_difference(&r[0], &r[1], 3, 10, 45, &n);
	assert_true(n > 3000);
	if (worst != 0)
		fail_msg("the same --start-at, %g ticks apart", worst);
	/* the late run, from 15 s after its start */
	worst = worst_goal_difference(&r[0], &r[2], 20, 35, 45, &n);
	assert_true(n > 900);
	if (worst > 1.0)
		fail_msg("the late run is %g ticks off", worst);
	for (int i = 0; i < 3; i++)
		amb_recording_release(&r[i]);
}

/*
 * --start-at with a scheduled show: the schedule decides when it plays, and
 * the show's time 0 is the window's opening, so runs started at different
 * times in the window play the same goals at the same wall times: one that
 * waited for the opening (09:30) standing, and two that came 10 s and 20 s
 * late and played the window up to then before their start.
 */
static void start_at_with_a_schedule(void **state)
{
	static const char *const starts[] = {"09:29:50", "09:30:10", "09:30:20"};
	static const double duration[] = {60, 40, 30};
	char rec[3][400], *ev;
	struct amb_recording r[3];
	double worst;
	long n;
	(void)state;
	/* TIME days before: the window open at the start, or the next */
	synced_runs("sched-sync", "--show exhibit --start-at 2026-05-01T08:00:00Z", starts, duration,
		    rec, r);
	/* standing in the first step's pose until the opening, then on to the next step */
	ev = events_of(rec[0]);
	assert_non_null(strstr(ev, "0.000000,-1,,show,0.000000,exhibit: old-walk\n"));
	assert_null(strstr(ev, "exhibit: waiting"));
	assert_non_null(strstr(ev, "exhibit: trot\n"));
	free(ev);
	for (long i = 1; i < r[0].n_rows && r[0].t_s[i] < 9.9; i++)
		if (r[0].t_s[i] > 1.5) /* after the soft start */
			for (int k = 0; k < r[0].n_servos; k++)
				assert_true(r[0].goal[i * r[0].n_servos + k] ==
					    r[0].goal[(i - 1) * r[0].n_servos + k]);
	/* the late ones, once caught up from their soft start */
	worst = worst_goal_difference(&r[0], &r[1], 20, 40, 55, &n);
	assert_true(n > 1400);
	if (worst > 1.0)
		fail_msg("the run started 10 s into the window is %g ticks off", worst);
	worst = worst_goal_difference(&r[0], &r[2], 30, 45, 55, &n);
	assert_true(n > 900);
	if (worst > 1.0)
		fail_msg("the run started 20 s into the window is %g ticks off", worst);
	for (int i = 0; i < 3; i++)
		amb_recording_release(&r[i]);
}

/* The first show event of a run of the night show at the simulated CLOCK in Berlin's zone. */
static char *night_run(const char *clock, const char *args, const char *name)
{
	static const char *const night =
	    "shows:\n  night:\n    loops: forever\n"
	    "    schedule:\n      - { days: daily, start: \"01:30\", stop: \"03:30\" }\n"
	    "    steps:\n      - { name: a, preset: walk, duration: 1800 }\n"
	    "      - { name: b, preset: trot, duration: 3600 }\n";
	char path[600], rec[400], *err = NULL, *ev;
	tu_horse_plus(dir, "night.yaml", night, path, sizeof path);
	snprintf(rec, sizeof rec, "%s/%s.csv", dir, name);
	/* Europe/Berlin's rules written out, so no time zone database is needed */
	if (tu_run(NULL, &err,
		   "TZ=CET-1CEST,M3.5.0,M10.5.0/3 %s run %s --show night --no-realtime --quiet "
		   "--sim-clock %s %s --record %s",
		   AMBLER_TEST_BINARY, path, clock, args, rec) != 0)
		fail_msg("%s:\n%s", clock, err);
	free(err);
	ev = events_of(rec);
	assert_non_null(ev);
	return ev;
}

/*
 * Daylight saving (docs/shows.md): a window reads the wall clock, so it
 * closes at 03:30 local time on the mornings the clocks change, and stays
 * open across the change; --start-at counts from the opening in real time,
 * an hour less (March) or more (October) than the wall clock says.
 */
static void schedule_across_daylight_saving(void **state)
{
	char *ev;
	(void)state;
	/* 01:59:50 CET, 10 s before the clocks go forward: open through 03:00 CEST */
	ev = night_run("2026-03-29T00:59:50Z", "--duration 20", "dst-spring");
	assert_null(strstr(ev, "night: waiting"));
	free(ev);
	/* 02:59:50 CEST, 10 s before they go back: open through 02:00 CET */
	ev = night_run("2026-10-25T00:59:50Z", "--duration 20", "dst-autumn");
	assert_null(strstr(ev, "night: waiting"));
	free(ev);
	/* closed at 03:30 by the wall clock: 01:30Z in March, 02:30Z in October */
	ev = night_run("2026-03-29T01:29:50Z", "--duration 20", "dst-spring-close");
	assert_non_null(strstr(ev, "\n10.000000,-1,,show,-1.000000,night: waiting\n"));
	free(ev);
	ev = night_run("2026-10-25T02:29:50Z", "--duration 20", "dst-autumn-close");
	assert_non_null(strstr(ev, "\n10.000000,-1,,show,-1.000000,night: waiting\n"));
	free(ev);
	/* the second 02:29:50 of the October night (CET) is still inside the window */
	ev = night_run("2026-10-25T01:29:50Z", "--duration 20", "dst-autumn-twice");
	assert_null(strstr(ev, "night: waiting"));
	free(ev);
	/*
	 * --start-at, joining at 03:10 local: the window opened 40 min before in
	 * March (step b, after a's 30 min), 160 min before in October (70 min into
	 * the second pass: b); on an ordinary day 100 min (10 min into a)
	 */
	ev = night_run("2026-03-29T01:10:00Z", "--duration 2 --start-at 2026-01-01T00:00:00Z",
		       "dst-spring-join");
	assert_non_null(strstr(ev, "0.000000,-1,,show,1.000000,night: b\n"));
	free(ev);
	ev = night_run("2026-10-25T02:10:00Z", "--duration 2 --start-at 2026-01-01T00:00:00Z",
		       "dst-autumn-join");
	assert_non_null(strstr(ev, "0.000000,-1,,show,1.000000,night: b\n"));
	free(ev);
	ev = night_run("2026-05-04T01:10:00Z", "--duration 2 --start-at 2026-01-01T00:00:00Z",
		       "dst-none-join");
	assert_non_null(strstr(ev, "0.000000,-1,,show,0.000000,night: a\n"));
	free(ev);
}

/*
 * A service (no controlling terminal: setsid) gets SIGHUP after its file
 * was rewritten: the new show takes over at the next step; then an invalid
 * file: reported with its place, and the show goes on.
 */
static void sighup_reloads_a_service(void **state)
{
	static const char *const show_a =
	    "shows:\n  s:\n    loops: forever\n    transition: 0.5\n    steps:\n"
	    "      - { name: a, preset: walk, duration: 1.5 }\n"
	    "      - { name: b, preset: trot, duration: 1.5 }\n";
	static const char *const show_b =
	    "shows:\n  s:\n    loops: forever\n    transition: 0.5\n    steps:\n"
	    "      - { name: a2, preset: walk, duration: 1.5 }\n"
	    "      - { name: b2, preset: heavy-walk, duration: 1.5 }\n";
	static const char *const show_bad =
	    "shows:\n  s:\n    loops: forever\n    transition: 0.5\n    steps:\n"
	    "      - { name: a3, preset: walk, duration: 1.5, tempo: 2 }\n";
	char path[600], valid[600], invalid[600], rec[400], errfile[400], *err, *ev, *after;
	(void)state;
	tu_horse_plus(dir, "svc.yaml", show_a, path, sizeof path);
	tu_horse_plus(dir, "svc-b.yaml", show_b, valid, sizeof valid);
	tu_horse_plus(dir, "svc-bad.yaml", show_bad, invalid, sizeof invalid);
	snprintf(rec, sizeof rec, "%s/svc.csv", dir);
	snprintf(errfile, sizeof errfile, "%s/svc.err", dir);
	tu_run(NULL, NULL,
	       "rec=%s; n=100; setsid %s run %s --show s --priority 0 --record %s </dev/null "
	       ">/dev/null 2>%s & p=$!; "
	       "i=0; while [ \"$(wc -l <\"$rec\" 2>/dev/null || echo 0)\" -lt $n ] && [ $i -lt 400 ]; "
	       "do sleep 0.05; i=$((i+1)); done; "
	       "cp %s %s; kill -HUP $p; sleep 4; "
	       "cp %s %s; kill -HUP $p; sleep 3; kill -TERM $p; wait $p",
	       rec, AMBLER_TEST_BINARY, path, rec, errfile, valid, path, invalid, path);
	err = tu_read_file(errfile, NULL);
	assert_non_null(err);
	if (!strstr(err, "reload: ") || !strstr(err, "is valid: it takes effect at the next step"))
		fail_msg("no reload:\n%s", err);
	assert_non_null(strstr(err, "reload refused: "));
	assert_non_null(strstr(err, "1 problem; the show goes on"));
	assert_non_null(strstr(err, "svc.yaml:"));
	assert_non_null(strstr(err, ": show 's': step 1: unknown key 'tempo'"));
	/* SIGHUP stopped nothing: SIGTERM did */
	assert_non_null(strstr(err, "stopped by signal 15 "));
	free(err);
	ev = events_of(rec);
	assert_non_null(ev);
	after = strstr(ev, "reload accepted");
	assert_non_null(after);
	/* at the next boundary, the new show */
	assert_non_null(strstr(after, " (reloaded)"));
	after = strstr(after, "reload refused");
	assert_non_null(after);
	/* the show went on with the valid file's steps */
	assert_non_null(strstr(after, "s: a2") ? strstr(after, "s: a2") : strstr(after, "s: b2"));
	assert_null(strstr(ev, "s: a3"));
	assert_non_null(strstr(ev, "stop requested"));
	assert_non_null(strstr(ev, "stopped,0.000000,torque-off"));
	free(ev);
}

/*
 * A reload whose file also changes the rate, the baud, a calibration and the
 * gpio section: the
 * shows are taken, and the run says those need a restart (message, event);
 * the loop's rate stays what it was.
 */
static void reload_names_what_needs_a_restart(void **state)
{
	static const char *const show =
	    "shows:\n  s:\n    loops: forever\n    transition: 0.5\n    steps:\n"
	    "      - { name: a, preset: walk, duration: 1.5 }\n"
	    "      - { name: b, preset: trot, duration: 1.5 }\n";
	char path[600], changed[600], rec[400], errfile[400], *err, *ev, *text, *t1, *t2, *t3, *t4;
	struct amb_recording r;
	struct amb_diag d = {0};
	(void)state;
	tu_horse_plus(dir, "svc-r.yaml", show, path, sizeof path);
	text = tu_read_file(path, NULL);
	/* a comment line moves every servo's line: no change by itself */
	t1 = tu_replaced(text, "rate_hz: 100", "# faster\nrate_hz: 50");
	t2 = tu_replaced(t1, "baud: 1000000", "baud: 57600");
	t3 = tu_replaced(t2, "[-110, 811]", "[-110, 815]");
	snprintf(changed, sizeof changed, "%s/svc-r2.yaml", dir);
	/* and an e-stop line, which is requested at the start only */
	t4 = malloc(strlen(t3) + 64);
	assert_non_null(t4);
	sprintf(t4, "%sgpio:\n  estop: { chip: gpiochip0, line: 17 }\n", t3);
	tu_write_file(changed, t4);
	free(t4);
	free(text);
	free(t1);
	free(t2);
	free(t3);
	snprintf(rec, sizeof rec, "%s/svc-r.csv", dir);
	snprintf(errfile, sizeof errfile, "%s/svc-r.err", dir);
	tu_run_reloaded(path, "--show s --priority 0", rec, errfile, changed,
			"sleep 3; kill -TERM $p;");
	err = tu_read_file(errfile, NULL);
	assert_non_null(err);
	if (!strstr(err, "is valid: it takes effect at the next step") ||
	    !strstr(err, "also changes the bus, calibration, rates, gpio: not taken, they need a "
			 "restart of the run"))
		fail_msg("no restart named:\n%s", err);
	free(err);
	ev = events_of(rec);
	assert_non_null(ev);
	assert_non_null(strstr(ev, "reload accepted"));
	assert_non_null(strstr(ev, "restart needed: bus; calibration; rates")); /* the CSV has no commas there */
	assert_non_null(strstr(ev, " (reloaded)"));
	free(ev);
	/* still 100 Hz, the rate of the start, to the end: no step of 50 Hz's 20 ms */
	assert_int_equal(amb_recording_load(&r, rec, NULL, &d), 0);
	assert_true(r.n_rows > 200);
	{
		double least = 1;
		for (int i = r.n_rows - 100; i < r.n_rows; i++)
			least = fmin(least, r.t_s[i] - r.t_s[i - 1]);
		assert_true(least < 0.015);
	}
	amb_recording_release(&r);
}

/* Usage: an unknown show, --start-at without --show, bad times. */
static void usage_errors(void **state)
{
	char *err = NULL;
	(void)state;
	assert_int_equal(tu_run(NULL, &err, "%s run %s/config/horse-exhibit.yaml --show circus",
				AMBLER_TEST_BINARY, AMBLER_TEST_SOURCE_DIR),
			 2);
	assert_non_null(strstr(err, "no show 'circus' (the file's shows: exhibit, demo)"));
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s run %s --start-at 2026-05-04T10:00:00Z",
				AMBLER_TEST_BINARY, horse),
			 2);
	assert_non_null(strstr(err, "--start-at needs --show"));
	free(err);
	assert_int_equal(tu_run(NULL, &err,
				"%s run %s/config/horse-exhibit.yaml --show demo --start-at "
				"2026-05-04T10:00:00",
				AMBLER_TEST_BINARY, AMBLER_TEST_SOURCE_DIR),
			 2);
	assert_non_null(strstr(err, "expected an ISO 8601 time with its zone"));
	free(err);
	assert_int_equal(tu_run(NULL, &err,
				"%s run %s/config/horse-exhibit.yaml --show demo --change 1:gait=run",
				AMBLER_TEST_BINARY, AMBLER_TEST_SOURCE_DIR),
			 2);
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s run %s --sim-clock 2026-05-04T10:00:00Z",
				AMBLER_TEST_BINARY, horse),
			 2);
	assert_non_null(strstr(err, "--sim-clock needs --no-realtime"));
	free(err);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(unknown_key),
	    cmocka_unit_test(wrong_type),
	    cmocka_unit_test(out_of_range),
	    cmocka_unit_test(unknown_preset),
	    cmocka_unit_test(duplicate_names),
	    cmocka_unit_test(missing_include),
	    cmocka_unit_test(bad_schedule),
	    cmocka_unit_test(every_problem_at_once),
	    cmocka_unit_test(puppet_problems_at_once),
	    cmocka_unit_test(shipped_examples_validate_play_and_check),
	    cmocka_unit_test(schedule_on_a_simulated_clock),
	    cmocka_unit_test(status_line_names_show_and_step),
	    cmocka_unit_test(a_show_that_ends_ends_the_run),
	    cmocka_unit_test(start_at_plays_in_phase),
	    cmocka_unit_test(start_at_with_a_schedule),
	    cmocka_unit_test(schedule_across_daylight_saving),
	    cmocka_unit_test(sighup_reloads_a_service),
	    cmocka_unit_test(reload_names_what_needs_a_restart),
	    cmocka_unit_test(usage_errors),
	};
	return tu_run_yaml_tests(tests, setup, NULL);
}
