/* SPDX-License-Identifier: MIT */
#include "testutil.h"

#include "ambler/recording.h"

#include "ambler/motion.h"
#include "ambler/options.h"
#include "ambler/shape.h"
#include "ambler/text.h"

#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

const char *tu_tmpdir(void)
{
	static char dir[256];
	const char *base = getenv("TMPDIR");
	snprintf(dir, sizeof dir, "%s/ambler-test-XXXXXX", base && *base ? base : "/tmp");
	if (!mkdtemp(dir))
		fail_msg("mkdtemp: %s", strerror(errno));
	return dir;
}

char *tu_read_file(const char *path, size_t *len)
{
	return amb_read_file(path, len); /* the library's reader: one way to read a file */
}

void tu_write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	if (!f)
		fail_msg("cannot write %s: %s", path, strerror(errno));
	fputs(text, f);
	fclose(f);
}

int tu_run(char **out, char **err, const char *fmt, ...)
{
	char cmd[8192], full[8400];
	char outpath[] = "/tmp/ambler-out-XXXXXX", errpath[] = "/tmp/ambler-err-XXXXXX";
	va_list ap;
	int fo = mkstemp(outpath), fe = mkstemp(errpath), st;
	if (fo < 0 || fe < 0)
		return -1;
	close(fo);
	close(fe);
	va_start(ap, fmt);
	vsnprintf(cmd, sizeof cmd, fmt, ap);
	va_end(ap);
	snprintf(full, sizeof full, "(%s) >%s 2>%s", cmd, outpath, errpath);
	st = system(full);
	if (out)
		*out = tu_read_file(outpath, NULL);
	if (err)
		*err = tu_read_file(errpath, NULL);
	unlink(outpath);
	unlink(errpath);
	if (st == -1 || !WIFEXITED(st))
		return -1;
	return WEXITSTATUS(st);
}

void tu_dir_and_horse(char *dir, size_t dir_size, char *puppet, size_t puppet_size)
{
	snprintf(dir, dir_size, "%s", tu_tmpdir());
	snprintf(puppet, puppet_size, "%s/config/horse.yaml", AMBLER_TEST_SOURCE_DIR);
}

const char *tu_data(const char *item)
{
	static char path[512];
	snprintf(path, sizeof path, "%s/data/%s", AMBLER_TEST_SOURCE_DIR, item);
	return path;
}

int tu_have_motions(void)
{
	char path[512];
	struct stat st;
	const char *env = getenv("AMBLER_DATA_DIR");
	snprintf(path, sizeof path, "%s/motions", env && *env ? env : AMBLER_TEST_SOURCE_DIR "/data");
	return stat(path, &st) == 0;
}

int tu_run_yaml_group(const char *name, const struct CMUnitTest *tests, size_t n,
		      CMFixtureFunction setup, CMFixtureFunction teardown)
{
#if !AMBLER_HAVE_YAML
	(void)name, (void)tests, (void)n, (void)setup, (void)teardown;
	puts("built without libyaml: nothing to test");
	return 0;
#else
	return _cmocka_run_group_tests(name, tests, n, setup, teardown);
#endif
}

void tu_make_example(struct amb_example *ex, int gait, const char *axis, const char *label, int high)
{
	memset(ex, 0, sizeof *ex);
	ex->gait = gait;
	ex->n_traits = 1;
	snprintf(ex->traits[0].axis, AMB_NAME_MAX, "%s", axis);
	snprintf(ex->traits[0].label, AMB_NAME_MAX, "%s", label);
	ex->traits[0].high = high;
	ex->period_s = (1.1 - 0.3 * gait) * (high ? 1.2 : 1.0);
	ex->harmonics = 3;
	for (int j = 0; j < AMB_SIDE_JOINTS; j++) {
		ex->joint[j].mean_deg = j * 1.5 - 4.0 + 2.0 * high + 3.0 * gait;
		for (int k = 0; k < 3; k++) {
			ex->joint[j].cos_deg[k] = (10.0 + 5.0 * gait) / (k + 1) + j * 0.37 - 2.0 * high;
			ex->joint[j].sin_deg[k] = -3.0 / (k + 1) + 4.0 * gait + 1.0 / 3.0;
		}
	}
	amb_example_mirror_right(ex, 0.5);
}

struct amb_motion_lib *tu_make_library(void)
{
	static const char *const axes[4] = { "weight", "weight", "age", "age" };
	static const char *const labels[4] = { "light", "heavy", "young", "old" };
	struct amb_motion_lib *lib = amb_motion_lib_new();
	struct amb_diag d = { 0 };
	for (int g = 0; g < AMB_GAITS; g++)
		for (int t = 0; t < 4; t++) {
			struct amb_example ex;
			tu_make_example(&ex, g, axes[t], labels[t], t & 1);
			if (t >= 2) /* age examples differ from the weight ones */
				ex.joint[AMB_LF_CARPUS].cos_deg[0] *= (t == 3) ? 0.5 : 1.5;
			if (g == AMB_RUN) { /* more harmonics than the other gaits */
				ex.harmonics = 5;
				for (int j = 0; j < AMB_SIDE_JOINTS; j++)
					ex.joint[j].cos_deg[3] = 1.5 + t, ex.joint[j].sin_deg[4] = -0.75 * j;
				amb_example_mirror_right(&ex, 0.5);
			}
			if (amb_motion_lib_add(lib, &ex, &d) < 0)
				fail_msg("tu_make_library: %s", d.msg);
		}
	return lib;
}

void tu_limit_file_size(long bytes)
{
	static struct rlimit saved;
	static int limited;
	struct rlimit lim;
	int err = errno;
	if (bytes > 0 && !limited) {
		assert_int_equal(getrlimit(RLIMIT_FSIZE, &saved), 0);
		lim = saved;
		lim.rlim_cur = (rlim_t)bytes;
		signal(SIGXFSZ, SIG_IGN);
		assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
		limited = 1;
	} else if (bytes <= 0 && limited) {
		assert_int_equal(setrlimit(RLIMIT_FSIZE, &saved), 0);
		signal(SIGXFSZ, SIG_DFL);
		limited = 0;
	}
	errno = err;
}

void tu_sim_start(struct tu_sim *s, const char *args)
{
	int fd[2];
	char cmd[1024];
	size_t n = 0;
	snprintf(s->errfile, sizeof s->errfile, "%s/sim.err", tu_tmpdir());
	snprintf(cmd, sizeof cmd, "exec %s sim %s 2>%s", AMBLER_TEST_BINARY, args, s->errfile);
	assert_int_equal(pipe(fd), 0);
	s->pid = fork();
	assert_true(s->pid >= 0);
	if (s->pid == 0) {
		dup2(fd[1], 1);
		close(fd[0]);
		close(fd[1]);
		execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
		_exit(127);
	}
	close(fd[1]);
	s->out = fd[0];
	/* the first line, within 10 s */
	while (n + 1 < sizeof s->path) {
		struct pollfd p = {.fd = s->out, .events = POLLIN};
		char c = 0;
		if (poll(&p, 1, 10000) != 1 || read(s->out, &c, 1) != 1)
			fail_msg("ambler sim printed no path");
		if (c == '\n')
			break;
		s->path[n++] = c;
	}
	s->path[n] = '\0';
	assert_true(strncmp(s->path, "/dev/", 5) == 0);
}

int tu_sim_stop(struct tu_sim *s)
{
	int st;
	kill(s->pid, SIGTERM);
	assert_int_equal(waitpid(s->pid, &st, 0), s->pid);
	close(s->out);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

void tu_load_shape(const char *name, struct amb_shape *s)
{
	char path[1024];
	struct amb_diag d = {0};
	if ((size_t)snprintf(path, sizeof path, "%s/%.200s.shape", tu_data("shapes"), name) >=
	    sizeof path)
		fail_msg("shape path too long for %s", name);
	if (amb_shape_load(path, s, &d) < 0)
		fail_msg("%s:%d: %s", d.file, d.line, d.msg);
}

void tu_check_against_golden(const char *recording, const char *puppet)
{
	char *out = NULL, *err = NULL;
	if (tu_run(&out, &err, "%s check %s --puppet %s --against %s/tests/golden/horse-show.csv",
		   AMBLER_TEST_BINARY, recording, puppet, AMBLER_TEST_SOURCE_DIR) != 0)
		fail_msg("check failed:\n%s%s", out, err);
	assert_non_null(strstr(out, "check passed"));
	/* the events too: kinds, order and times */
	assert_non_null(strstr(out, "events within 0.000 s"));
	free(out);
	free(err);
}

char *tu_replaced(const char *text, const char *from, const char *to)
{
	const char *at = strstr(text, from);
	char *out;
	size_t n;
	if (!at)
		fail_msg("'%s' is not in the text to change", from);
	n = strlen(text) - strlen(from) + strlen(to) + 1;
	out = malloc(n);
	assert_non_null(out);
	snprintf(out, n, "%.*s%s%s", (int)(at - text), text, to, at + strlen(from));
	return out;
}

int tu_run_reloaded(const char *puppet, const char *args, const char *rec, const char *errfile,
		    const char *changed, const char *after)
{
	return tu_run(NULL, NULL,
		      "rec=%s; setsid %s run %s %s --record %s </dev/null >/dev/null 2>%s & p=$!; "
		      "i=0; while [ \"$(wc -l <\"$rec\" 2>/dev/null || echo 0)\" -lt 100 ] && "
		      "[ $i -lt 400 ]; do sleep 0.05; i=$((i+1)); done; "
		      "cp %s %s; kill -HUP $p; %s wait $p",
		      rec, AMBLER_TEST_BINARY, puppet, args, rec, errfile, changed, puppet, after);
}

void tu_write_exhibit_with_gpio(const char *path)
{
	char src[512], *text, *out, *o;
	int in_gpio = 0;
	snprintf(src, sizeof src, "%s/config/horse-exhibit.yaml", AMBLER_TEST_SOURCE_DIR);
	text = tu_read_file(src, NULL);
	assert_non_null(text);
	out = o = malloc(strlen(text) + 1);
	assert_non_null(out);
	for (char *line = text, *next; *line; line = next) {
		next = strchr(line, '\n');
		next = next ? next + 1 : line + strlen(line);
		if (!strncmp(line, "#gpio:", 6))
			in_gpio = 1;
		else if (in_gpio && strncmp(line, "#  ", 3))
			in_gpio = 0;
		if (in_gpio)
			line++; /* the '#' */
		memcpy(o, line, (size_t)(next - line));
		o += next - line;
	}
	*o = '\0';
	assert_non_null(strstr(out, "\ngpio:\n  debounce_ms: 30\n  estop: {"));
	tu_write_file(path, out);
	free(out);
	free(text);
}

void tu_horse_plus(const char *dir, const char *name, const char *extra, char *path, size_t cap)
{
	char horse[512], *text, *all;
	size_t n;
	snprintf(horse, sizeof horse, "%s/config/horse.yaml", AMBLER_TEST_SOURCE_DIR);
	text = tu_read_file(horse, NULL);
	assert_non_null(text);
	n = strlen(text) + strlen(extra) + 1;
	all = malloc(n);
	assert_non_null(all);
	snprintf(all, n, "%s%s", text, extra);
	snprintf(path, cap, "%s/%s", dir, name);
	tu_write_file(path, all);
	free(all);
	free(text);
}

int tu_count_events(const struct amb_recording *r, int kind)
{
	int n = 0;
	for (int e = 0; e < r->n_events; e++)
		n += r->events[e].kind == kind;
	return n;
}
