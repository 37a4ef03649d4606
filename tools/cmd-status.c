/* SPDX-License-Identifier: MIT */
/* ambler status: what a running puppet is doing, from the status file its run keeps. */
#include "cli.h"
#include "commands.h"
#include "statusfile.h"

#include "ambler/puppet.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

/* Older than this, a running state is stale: the run stopped writing (stuck, or stopped). */
#define STATUS_STALE_S 5.0

static void help(void)
{
	printf("usage: ambler status PUPPET [--status-file PATH] [--json]\n\n"
	       "Say what the run of PUPPET (an `ambler run`, e.g. the service ambler@NAME)\n"
	       "is doing: its show and step, state, uptime, faults, and per servo the last\n"
	       "temperature read (when the puppet reads health), errors and missed reads.\n"
	       "It reads the status file the run keeps (about once a second) in\n"
	       "$RUNTIME_DIRECTORY, $XDG_RUNTIME_DIR/ambler, /run/ambler/NAME (the service\n"
	       "ambler@NAME) or /run/ambler; a run that is over, or whose file has not\n"
	       "changed for %d s, is not running.\n\n"
	       "  --status-file PATH   read that file (as given to ambler run --status-file)\n"
	       "  --json               one JSON object\n"
	       "  -h, --help\n\n"
	       "Exit status: 0 running, 1 not running, 3 an unreadable status file.\n",
	       (int)STATUS_STALE_S);
}

#define STATUS_MAX_BYTES 65536

struct status_servo {
	int id, lost, have_temp;
	double temp_c;
	unsigned long errors, missed;
	char label[AMB_LABEL_MAX];
};

struct status {
	long pid;
	char puppet[PATH_MAX], state[32], show[64], step[64], condition[96];
	double started, updated, gait_t, rate_hz;
	unsigned long cycles, faults, clamps, missed;
	int exit_code, have_exit;
	int n_servos;
	struct status_servo servo[AMB_PUPPET_MAX_SERVOS];
};

/* A whole unsigned or signed number, or a finite double: the rest of the line after the key. */
static int num_ul(const char *s, unsigned long *v)
{
	char *end;
	if (*s < '0' || *s > '9')
		return -1;
	errno = 0;
	*v = strtoul(s, &end, 10);
	return errno || *end ? -1 : 0;
}

static int num_d(const char *s, double *v)
{
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	return errno || end == s || *end || !isfinite(*v) ? -1 : 0;
}

static int text(const char *s, char *out, size_t size)
{
	if (!*s || strlen(s) >= size)
		return -1;
	memcpy(out, s, strlen(s) + 1);
	return 0;
}

/* "servo ID TEMP ERRORS MISSED LOST LABEL" */
static int parse_servo(char *s, struct status_servo *sv)
{
	char *f[6], *save = NULL;
	unsigned long id, lost;
	for (int i = 0; i < 5; i++)
		if (!(f[i] = strtok_r(i ? NULL : s, " ", &save)))
			return -1;
	f[5] = strtok_r(NULL, "", &save);
	if (!f[5] || num_ul(f[0], &id) < 0 || id > 255 || num_ul(f[2], &sv->errors) < 0 ||
	    num_ul(f[3], &sv->missed) < 0 || num_ul(f[4], &lost) < 0 || lost > 1 ||
	    text(f[5], sv->label, sizeof sv->label) < 0)
		return -1;
	sv->id = (int)id;
	sv->lost = (int)lost;
	sv->have_temp = strcmp(f[1], "-") != 0;
	return sv->have_temp ? num_d(f[1], &sv->temp_c) : 0;
}

/* One line "key value". Returns 0, or -1: malformed. Unknown keys are for newer versions. */
static int parse_line(struct status *st, char *line)
{
	char *v = strchr(line, ' ');
	unsigned long u;
	if (!v)
		return -1;
	*v++ = '\0';
#define IS(k) (!strcmp(line, k))
	if (IS("pid"))
		return num_ul(v, &u) < 0 || u == 0 || u > INT_MAX ? -1 : (st->pid = (long)u, 0);
	if (IS("puppet"))
		return text(v, st->puppet, sizeof st->puppet);
	if (IS("started"))
		return num_d(v, &st->started);
	if (IS("updated"))
		return num_d(v, &st->updated);
	if (IS("state"))
		return text(v, st->state, sizeof st->state);
	if (IS("exit"))
		return num_ul(v, &u) < 0 || u > 255 ? -1 : (st->exit_code = (int)u, st->have_exit = 1, 0);
	if (IS("show"))
		return text(v, st->show, sizeof st->show);
	if (IS("step"))
		return text(v, st->step, sizeof st->step);
	if (IS("condition"))
		return text(v, st->condition, sizeof st->condition);
	if (IS("gait_t"))
		return num_d(v, &st->gait_t);
	if (IS("rate_hz"))
		return num_d(v, &st->rate_hz);
	if (IS("cycles"))
		return num_ul(v, &st->cycles);
	if (IS("faults"))
		return num_ul(v, &st->faults);
	if (IS("clamps"))
		return num_ul(v, &st->clamps);
	if (IS("missed"))
		return num_ul(v, &st->missed);
	if (IS("servo")) {
		if (st->n_servos == AMB_PUPPET_MAX_SERVOS)
			return -1;
		return parse_servo(v, &st->servo[st->n_servos++]);
	}
#undef IS
	return 0;
}

/* Read and check the file whole. Returns 0, or -1 after saying what is wrong with it. */
static int read_status(const char *path, struct status *st)
{
	FILE *f = fopen(path, "r");
	char *buf, *line, *save = NULL;
	size_t n;
	int lineno = 0, ended = 0;
	if (!f) {
		cli_error("%s: %s", path, strerror(errno));
		return -1;
	}
	buf = malloc(STATUS_MAX_BYTES + 1);
	if (!buf) {
		fclose(f);
		cli_error("out of memory");
		return -1;
	}
	n = fread(buf, 1, STATUS_MAX_BYTES + 1, f);
	fclose(f);
	buf[n > STATUS_MAX_BYTES ? STATUS_MAX_BYTES : n] = '\0';
	memset(st, 0, sizeof *st);
	if (n > STATUS_MAX_BYTES || memchr(buf, '\0', n)) {
		cli_error("%s: not a status file of ambler run (%s)", path,
			  n > STATUS_MAX_BYTES ? "too long" : "binary");
		free(buf);
		return -1;
	}
	for (line = strtok_r(buf, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
		lineno++;
		if (lineno == 1 && strcmp(line, STATUSFILE_MAGIC)) {
			cli_error("%s:1: not a status file of ambler run (expected '%s')", path,
				  STATUSFILE_MAGIC);
			free(buf);
			return -1;
		}
		if (lineno == 1)
			continue;
		if (ended || (!strcmp(line, "end") && (ended = 1)))
			continue;
		if (parse_line(st, line) < 0) {
			cli_error("%s:%d: garbled status line; the run that writes it may be of "
				  "another version", path, lineno);
			free(buf);
			return -1;
		}
	}
	free(buf);
	if (!lineno) {
		cli_error("%s: empty: not a status file of ambler run", path);
		return -1;
	}
	if (!ended || !st->pid || !st->state[0] || st->updated <= 0) {
		cli_error("%s: cut short (no %s): a status file is replaced whole, so something "
			  "else wrote it", path, !ended ? "end line" : !st->pid ? "pid" : !st->state[0] ? "state" : "update time");
		return -1;
	}
	return 0;
}

/* "2026-12-15 10:41:02" in local time. */
static const char *when(double epoch_s, char *buf, size_t size)
{
	time_t t = (time_t)epoch_s;
	struct tm tm;
	if (!localtime_r(&t, &tm) || !strftime(buf, size, "%Y-%m-%d %H:%M:%S %Z", &tm))
		snprintf(buf, size, "%.0f", epoch_s);
	return buf;
}

static void duration(double s, char *buf, size_t size)
{
	long v = (long)s;
	if (s < 60)
		snprintf(buf, size, "%.1f s", s);
	else if (v < 3600)
		snprintf(buf, size, "%ld min %02ld s", v / 60, v % 60);
	else if (v < 86400)
		snprintf(buf, size, "%ld h %02ld min", v / 3600, v % 3600 / 60);
	else
		snprintf(buf, size, "%ld d %ld h", v / 86400, v % 86400 / 3600);
}

/* Running, and if not why: "" running, else the reason. */
static const char *not_running(const struct status *st, double now)
{
	if (!strcmp(st->state, "stopped"))
		return "stopped";
	if (kill((pid_t)st->pid, 0) < 0 && errno == ESRCH)
		return "ended without its last word (killed, or crashed)";
	if (now - st->updated > STATUS_STALE_S)
		return "not responding: the status has not changed";
	return "";
}

static void print_json(const struct status *st, const char *path, const char *why, double now)
{
	printf("{\"running\": %s, \"status_file\": ", *why ? "false" : "true");
	cli_json_string(path);
	printf(", \"why\": ");
	cli_json_string(*why ? why : "running");
	printf(", \"pid\": %ld, \"puppet\": ", st->pid);
	cli_json_string(st->puppet);
	printf(", \"state\": ");
	cli_json_string(st->state);
	printf(", \"show\": ");
	if (strcmp(st->show, "-"))
		cli_json_string(st->show);
	else
		printf("null");
	printf(", \"step\": ");
	if (strcmp(st->step, "-"))
		cli_json_string(st->step);
	else
		printf("null");
	printf(", \"held\": ");
	if (st->condition[0] && strcmp(st->condition, "-"))
		cli_json_string(st->condition);
	else
		printf("null");
	printf(", \"started\": %.3f, \"updated\": %.3f, \"uptime_s\": %.1f", st->started,
	       st->updated, (*why ? st->updated : now) - st->started);
	printf(", \"gait_t_s\": %.3f, \"cycles\": %lu, \"rate_hz\": %.1f, \"faults\": %lu, "
	       "\"clamps\": %lu, \"missed_reads\": %lu, \"exit\": ",
	       st->gait_t, st->cycles, st->rate_hz, st->faults, st->clamps, st->missed);
	if (st->have_exit)
		printf("%d", st->exit_code);
	else
		printf("null");
	printf(", \"servos\": [");
	for (int i = 0; i < st->n_servos; i++) {
		const struct status_servo *sv = &st->servo[i];
		printf("%s{\"id\": %d, \"label\": ", i ? ", " : "", sv->id);
		cli_json_string(sv->label);
		if (sv->have_temp)
			printf(", \"temp_c\": %.1f", sv->temp_c);
		else
			printf(", \"temp_c\": null");
		printf(", \"errors\": %lu, \"missed_reads\": %lu, \"lost\": %s}", sv->errors,
		       sv->missed, sv->lost ? "true" : "false");
	}
	printf("]}\n");
}

static void print_text(const struct status *st, const char *why, double now)
{
	char t1[64], t2[64];
	if (*why) {
		printf("%s: not running since %s (%s", st->puppet, when(st->updated, t1, sizeof t1), why);
		if (st->have_exit)
			printf(", exit %d", st->exit_code);
		printf(")\n");
		if (st->cycles)
			printf("last:   ");
	} else {
		duration(now - st->started, t2, sizeof t2);
		printf("%s: running, pid %ld, up %s (since %s)\n", st->puppet, st->pid, t2,
		       when(st->started, t1, sizeof t1));
		printf("now:    ");
	}
	if (*why && !st->cycles)
		return;
	printf("%s, gait time %.1f s, %.1f Hz, %lu cycles\n", st->state, st->gait_t, st->rate_hz,
	       st->cycles);
	if (strcmp(st->show, "-"))
		printf("show:   %s, step %s\n", st->show, st->step);
	if (st->condition[0] && strcmp(st->condition, "-"))
		printf("held:   %s\n", st->condition);
	printf("faults: %lu, clamps %lu, missed reads %lu\n", st->faults, st->clamps, st->missed);
	if (!st->n_servos)
		return;
	printf("%-4s %-16s %8s %7s %7s\n", "id", "servo", "temp", "errors", "missed");
	for (int i = 0; i < st->n_servos; i++) {
		const struct status_servo *sv = &st->servo[i];
		char temp[24] = "-";
		if (sv->have_temp)
			snprintf(temp, sizeof temp, "%.1f C", sv->temp_c);
		printf("%-4d %-16s %8s %7lu %7lu%s\n", sv->id, sv->label, temp, sv->errors,
		       sv->missed, sv->lost ? "  lost" : "");
	}
}

int cmd_status(int argc, char **argv)
{
	static const struct option longopts[] = {
	    {"status-file", required_argument, NULL, 'f'},
	    {"json", no_argument, NULL, 'j'},
	    CLI_OPT_HELP,
	    {NULL, 0, NULL, 0},
	};
	struct cli_opts cl = {.longopts = longopts, .help = help, .operands = -1, .operand = "PUPPET"};
	static struct status st;
	char path[PATH_MAX + 128];
	const char *file = NULL, *puppet, *why;
	int opt, json = 0, found;
	struct timespec now;
	while ((opt = cli_getopt(argc, argv, &cl)) > 0) {
		if (opt == 'f')
			file = optarg;
		else if (opt == 'j')
			json = 1;
	}
	if (opt < 0)
		return cl.status;
	if (argc - optind > 1 || (argc - optind == 0 && !file))
		return cli_operands(argc, argv, 1, "PUPPET");
	puppet = argc > optind ? argv[optind] : NULL;
	if (file) {
		snprintf(path, sizeof path, "%s", file);
		found = access(file, F_OK) == 0;
	} else {
		found = statusfile_find(puppet, path, sizeof path);
		if (found < 0) {
			cli_error("%s: %s", puppet, strerror(errno));
			return CLI_EXIT_DATA;
		}
	}
	if (!found) {
		if (json) {
			printf("{\"running\": false, \"status_file\": ");
			cli_json_string(path);
			printf(", \"why\": \"no status file: never run here, or the machine restarted\"}\n");
		} else {
			printf("%s: not running (no status file %s: never run here since the machine "
			       "started, or with --status-file elsewhere)\n",
			       puppet ? puppet : file, path);
		}
		return CLI_EXIT_FAIL;
	}
	if (read_status(path, &st) < 0)
		return CLI_EXIT_DATA;
	clock_gettime(CLOCK_REALTIME, &now);
	why = not_running(&st, (double)now.tv_sec + (double)now.tv_nsec * 1e-9);
	if (json)
		print_json(&st, path, why, (double)now.tv_sec + (double)now.tv_nsec * 1e-9);
	else
		print_text(&st, why, (double)now.tv_sec + (double)now.tv_nsec * 1e-9);
	return *why ? CLI_EXIT_FAIL : CLI_EXIT_OK;
}
