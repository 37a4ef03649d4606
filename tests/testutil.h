/* SPDX-License-Identifier: MIT */
/* Helpers shared by the tests: temp dirs, files, running the CLI. */
#ifndef AMBLER_TESTUTIL_H
#define AMBLER_TESTUTIL_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

/* A fresh temporary directory (removed by nothing: tests leave evidence). */
const char *tu_tmpdir(void);
/* Whole file, NUL-terminated; NULL if unreadable. Caller frees. */
char *tu_read_file(const char *path, size_t *len);
/* Write a whole file; fails the test on error. */
void tu_write_file(const char *path, const char *text);
/*
 * `ambler run PUPPET ARGS --record REC` as a service (setsid, no terminal),
 * its stderr into errfile; once REC has 100 rows, the puppet file is
 * replaced by changed and the run gets SIGHUP; then the shell runs after
 * ("": nothing) and waits for the run. Returns the run's exit status.
 */
int tu_run_reloaded(const char *puppet, const char *args, const char *rec, const char *errfile,
		    const char *changed, const char *after);
/* config/horse.yaml with extra appended, written to dir/name; its path into path. */
void tu_horse_plus(const char *dir, const char *name, const char *extra, char *path, size_t cap);
struct amb_recording;
/* The events of kind in a recording. */
int tu_count_events(const struct amb_recording *r, int kind);
/* config/horse-exhibit.yaml with its example gpio section out of its comment, into path. */
void tu_write_exhibit_with_gpio(const char *path);
/* text with the first from replaced by to (which must be there; fails the test if not); free it. */
char *tu_replaced(const char *text, const char *from, const char *to);
/*
 * Run a shell command (printf-style) and capture its standard output
 * (caller frees *out; out may be NULL). Returns the exit status, or -1.
 * stderr is captured into *err when err is not NULL.
 */
int tu_run(char **out, char **err, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* A fresh temporary directory into dir and the source tree's config/horse.yaml
 * into puppet: what the command-line tests start from. */
void tu_dir_and_horse(char *dir, size_t dir_size, char *puppet, size_t puppet_size);
/* Path of the shipped data directory in the source tree, e.g. tu_data("motions"). */
const char *tu_data(const char *item);
/* 1 when the shipped motion library is there (AMBLER_DATA_DIR's, else the source tree's). */
int tu_have_motions(void);
/* Skip the test, saying why, when the shipped motion library is not there. */
#define TU_NEED_MOTIONS()                                                                  \
	do {                                                                               \
		if (!tu_have_motions()) {                                                  \
			print_message("the shipped motion library is not there: skipped\n"); \
			skip();                                                            \
		}                                                                          \
	} while (0)
/* Load the shipped shape preset NAME into *s; fails the test, naming the
 * file and line, if it does not load. */
struct amb_shape;
void tu_load_shape(const char *name, struct amb_shape *s);
/* ambler check of a recording of the horse show against the golden one: passed, events to the ms. */
void tu_check_against_golden(const char *recording, const char *puppet);

/* "ambler sim" in its own process, and the pseudo-terminal it serves. */
struct tu_sim {
	int pid;
	int out;	   /* its stdout */
	char path[128];	   /* the pty it printed */
	char errfile[300]; /* its stderr */
};
/* Start "ambler sim ARGS" and read the pty path from its first line (within
 * 10 s); fails the test otherwise. */
void tu_sim_start(struct tu_sim *s, const char *args);
/* SIGTERM it and wait; returns its exit status (-1 if it did not exit). */
int tu_sim_stop(struct tu_sim *s);

/*
 * cmocka_run_group_tests for a program whose tests all read puppet files: in
 * a build without libyaml it says so and passes instead.
 */
#define tu_run_yaml_tests(tests, setup, teardown)                                          \
	tu_run_yaml_group(#tests, tests, sizeof(tests) / sizeof((tests)[0]), setup, teardown)
int tu_run_yaml_group(const char *name, const struct CMUnitTest *tests, size_t n,
		      CMFixtureFunction setup, CMFixtureFunction teardown);

/* Heap calls so far, in a test linked with tests/heapcount.c. */
extern long tu_heap_calls;

/* A synthetic example: one trait, 3 harmonics, right = left shifted by 0.5;
 * coefficients depend on gait and end so examples differ. */
struct amb_example;
void tu_make_example(struct amb_example *ex, int gait, const char *axis, const char *label, int high);
/* The 12 examples walk/trot/run x light/heavy/young/old of tu_make_example. */
struct amb_motion_lib *tu_make_library(void);

/*
 * Make writes past bytes fail (EFBIG; SIGXFSZ ignored), to cut a save short;
 * tu_limit_file_size(0) lifts the limit again. Keeps errno.
 */
void tu_limit_file_size(long bytes);

#endif
