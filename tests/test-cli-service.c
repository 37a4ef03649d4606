/* SPDX-License-Identifier: MIT */
/*
 * ambler run as a systemd service, without systemd: the notifications it
 * sends to a NOTIFY_SOCKET the test binds (readiness, watchdog pings at the
 * asked rate and none while the loop overruns, STATUS=, reload, stop), the
 * status file and `ambler status`, and the journal's priority prefixes.
 */
#include "testutil.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static char dir[512], horse[600], show[700];

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void nap(double s)
{
	struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
	nanosleep(&ts, NULL);
}

static int setup(void **state)
{
	char *text, *full, *at;
	size_t n;
	(void)state;
	tu_dir_and_horse(dir, sizeof dir, horse, sizeof horse);
	/* the horse with a show: two named steps, the second long enough for any run here */
	text = tu_read_file(horse, &n);
	assert_non_null(text);
	full = malloc(n + 256);
	assert_non_null(full);
	/* and health reads: temperatures for ambler status */
	at = strstr(text, "servo_defaults:\n");
	assert_non_null(at);
	at += strlen("servo_defaults:\n");
	snprintf(full, n + 256, "%.*s  health: {every: 10, max_temperature_c: 80}\n%s",
		 (int)(at - text), text, at);
	free(text);
	text = full;
	full = malloc(n + 512);
	assert_non_null(full);
	snprintf(full, n + 512,
		 "%s\nshows:\n  parade:\n    steps:\n"
		 "      - { name: amble, preset: walk, duration: 2 }\n"
		 "      - { name: canter, preset: trot, duration: 600 }\n",
		 text);
	snprintf(show, sizeof show, "%s/parade.yaml", dir);
	tu_write_file(show, full);
	free(full);
	free(text);
	return 0;
}

/* What arrived on the socket, and when (s after the run was started). */
struct note {
	double t;
	char text[512];
};
#define NOTES_MAX 4096
static struct note notes[NOTES_MAX];
static int n_notes;

static int bind_notify(const char *path)
{
	struct sockaddr_un a = {.sun_family = AF_UNIX};
	int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
	assert_true(fd >= 0);
	unlink(path);
	assert_true(strlen(path) < sizeof a.sun_path);
	memcpy(a.sun_path, path, strlen(path) + 1);
	assert_int_equal(bind(fd, (struct sockaddr *)&a, sizeof a), 0);
	return fd;
}

/*
 * sh -c CMD with the service's variables: NOTIFY_SOCKET, WATCHDOG_USEC, and
 * WATCHDOG_PID this process's own (watchdog_pid 1) or another's (0). In a
 * session of its own: no controlling terminal, as under systemd.
 */
static pid_t spawn(const char *cmd, const char *sock, const char *watchdog_usec, int own_pid)
{
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		char buf[32];
		setsid();
		if (sock)
			setenv("NOTIFY_SOCKET", sock, 1);
		if (watchdog_usec) {
			setenv("WATCHDOG_USEC", watchdog_usec, 1);
			snprintf(buf, sizeof buf, "%ld", own_pid ? (long)getpid() : 1L);
			setenv("WATCHDOG_PID", buf, 1);
		}
		execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
		_exit(127);
	}
	return pid;
}

/*
 * Take notifications until the child is gone; at signal_at s (> 0) send it
 * sig. Returns its exit status.
 */
static int collect(int fd, pid_t pid, double t0, double signal_at, int sig)
{
	int status = -1, done = 0;
	n_notes = 0;
	while (!done || n_notes < NOTES_MAX) {
		struct pollfd pf = {.fd = fd, .events = POLLIN};
		if (!done && waitpid(pid, &status, WNOHANG) == pid)
			done = 1;
		if (signal_at > 0 && now_s() - t0 >= signal_at) {
			kill(pid, sig);
			signal_at = 0;
		}
		if (poll(&pf, 1, done ? 0 : 20) > 0) {
			ssize_t n = recv(fd, notes[n_notes].text, sizeof notes[n_notes].text - 1, 0);
			if (n < 0)
				continue;
			notes[n_notes].text[n] = '\0';
			notes[n_notes++].t = now_s() - t0;
		} else if (done) {
			break;
		}
	}
	return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* The first note from index from on with a line that begins with what; -1: none. */
static int find(int from, const char *what)
{
	for (int i = from; i < n_notes; i++)
		for (const char *p = notes[i].text; p; p = strchr(p, '\n'), p = p ? p + 1 : NULL)
			if (!strncmp(p, what, strlen(what)))
				return i;
	return -1;
}

static int count_between(const char *what, int from, int to)
{
	int n = 0;
	for (int i = from; i < to && i < n_notes; i++)
		n += strcmp(notes[i].text, what) == 0;
	return n;
}

static void dump_notes(void)
{
	for (int i = 0; i < n_notes; i++)
		print_message("  %.2f %s\n", notes[i].t, notes[i].text);
}

static void notifications_around_a_run(void **state)
{
	char sock[700], cmd[3000], status[700], errfile[700], *text;
	int fd, rc, ready, stopping, reloading, first_ping, pings = 0;
	double t0, last_ping = -1, worst_gap = 0;
	pid_t pid;
	(void)state;
#if !defined(AMBLER_TEST_HAVE_SYSTEMD)
	skip(); /* built without libsystemd: ambler run sends no notifications */
#endif
	snprintf(sock, sizeof sock, "%s/notify.sock", dir);
	snprintf(status, sizeof status, "%s/parade.status", dir);
	snprintf(errfile, sizeof errfile, "%s/notify.err", dir);
	fd = bind_notify(sock);
	snprintf(cmd, sizeof cmd,
		 "exec %s run %s --bus sim --show parade --duration 5 --status-file %s "
		 "</dev/null 2>%s",
		 AMBLER_TEST_BINARY, show, status, errfile);
	t0 = now_s();
	/* WATCHDOG_USEC 2 s: a ping every 0.5 s */
	pid = spawn(cmd, sock, "2000000", 1);
	rc = collect(fd, pid, t0, 3.0, SIGHUP);
	close(fd);
	text = tu_read_file(errfile, NULL);
	if (rc != 0)
		fail_msg("ambler run exited %d: %s", rc, text);
	free(text);
	ready = find(0, "READY=1");
	stopping = find(0, "STOPPING=1");
	reloading = find(0, "RELOADING=1");
	first_ping = find(0, "WATCHDOG=1");
	if (ready < 0 || stopping < 0 || reloading < 0 || first_ping < 0)
		dump_notes();
	assert_true(ready >= 0);
	assert_true(stopping > ready);
	/* readiness comes first: before it the start could still fail */
	assert_true(first_ping > ready);
	/* the show and its step in STATUS=, from READY=1 on */
	assert_true(find(ready, "STATUS=show parade: amble") >= 0 ||
		    find(ready, "STATUS=show parade: canter") >= 0);
	assert_non_null(strstr(notes[ready].text, "STATUS=show parade"));
	/* the SIGHUP at 3 s: RELOADING=1 with the time systemd wants, then READY=1 again */
	assert_true(reloading > ready && reloading < stopping);
	assert_true(notes[reloading].t >= 2.9);
	assert_non_null(strstr(notes[reloading].text, "MONOTONIC_USEC="));
	assert_true(find(reloading + 1, "READY=1") > reloading);
	/* pings while the gait plays: every 0.5 s, never 2 s (the watchdog) apart */
	for (int i = ready; i < stopping; i++)
		if (!strcmp(notes[i].text, "WATCHDOG=1")) {
			if (last_ping >= 0 && notes[i].t - last_ping > worst_gap)
				worst_gap = notes[i].t - last_ping;
			last_ping = notes[i].t;
			pings++;
		}
	print_message("%d pings in %.2f s between READY=1 and STOPPING=1, worst gap %.2f s\n",
		      pings, notes[stopping].t - notes[ready].t, worst_gap);
	assert_true(pings >= (int)((notes[stopping].t - notes[ready].t) / 0.5 * 0.6));
	assert_true(pings <= (int)((notes[stopping].t - notes[ready].t) / 0.5) + 2);
	assert_true(worst_gap < 1.5);
	/* the soft stop after the run's 5 s of gait */
	assert_true(notes[stopping].t >= 5.0);
	/* the last status file says the run is over */
	text = tu_read_file(status, NULL);
	assert_non_null(text);
	assert_non_null(strstr(text, "\nstate stopped\nexit 0\n"));
	free(text);
}

/* systemctl stop: SIGTERM is the soft stop, STOPPING=1, and exit 0 (not restarted). */
static void sigterm_stops_softly_with_exit_0(void **state)
{
	char sock[700], cmd[3000];
	int fd, stopping;
	pid_t pid;
	(void)state;
#if !defined(AMBLER_TEST_HAVE_SYSTEMD)
	skip();
#endif
	snprintf(sock, sizeof sock, "%s/notify2.sock", dir);
	fd = bind_notify(sock);
	snprintf(cmd, sizeof cmd, "exec %s run %s --bus sim --duration 0 --quiet </dev/null",
		 AMBLER_TEST_BINARY, horse);
	/* WATCHDOG_PID names another process: the watchdog is not this run's */
	pid = spawn(cmd, sock, "400000", 0);
	assert_int_equal(collect(fd, pid, now_s(), 2.0, SIGTERM), 0);
	close(fd);
	stopping = find(0, "STOPPING=1");
	if (stopping < 0)
		dump_notes();
	assert_true(find(0, "READY=1") >= 0);
	assert_true(stopping >= 0 && notes[stopping].t >= 2.0);
	assert_int_equal(find(0, "WATCHDOG=1"), -1);
}

/*
 * Tripped before the start, under systemd: the run says READY=1 with a
 * STATUS= naming the e-stop and pings the watchdog while it waits for the
 * release and a start, so that TimeoutStartSec and WatchdogSec do not
 * restart it (five restarts would leave the exhibit stopped for good).
 */
static void waiting_for_the_estop_is_ready_and_pinging(void **state)
{
	char sock[700], cmd[3000], exhibit[600];
	int fd, ready, released, started;
	pid_t pid;
	(void)state;
#if !defined(AMBLER_TEST_HAVE_SYSTEMD)
	skip();
#endif
	TU_NEED_MOTIONS();
	snprintf(exhibit, sizeof exhibit, "%s/exhibit.yaml", dir);
	tu_write_exhibit_with_gpio(exhibit);
	snprintf(sock, sizeof sock, "%s/notify-estop.sock", dir);
	fd = bind_notify(sock);
	snprintf(cmd, sizeof cmd,
		 "exec %s run %s --bus sim --preset trot --duration 1 --quiet --priority 0 "
		 "--sim-gpio estop:trip@0s --sim-gpio estop:release@2s "
		 "--sim-gpio start:press@2.5s </dev/null",
		 AMBLER_TEST_BINARY, exhibit);
	pid = spawn(cmd, sock, "400000", 1);
	assert_int_equal(collect(fd, pid, now_s(), 0, 0), 0);
	close(fd);
	ready = find(0, "READY=1");
	released = find(0, "STATUS=e-stop released before the start");
	started = find(0, "STATUS=starting after the e-stop");
	if (ready < 0 || released < 0 || started < 0 || released > started) {
		dump_notes();
		fail_msg("no e-stop wait in the notifications");
	}
	assert_true(notes[ready].t < 1.0);
	assert_non_null(strstr(notes[ready].text, "STATUS=e-stop tripped before the start"));
	assert_true(notes[released].t >= 1.9);
	/* 2.5 s of waiting at a ping every 0.1 s: none of the watchdog's 0.4 s missed */
	assert_true(count_between("WATCHDOG=1", ready, started) >= 15);
	for (int i = ready + 1; i < started; i++)
		if (!strcmp(notes[i].text, "WATCHDOG=1"))
			assert_true(notes[i].t - notes[i - 1].t < 0.4);
}

/*
 * A loop that overruns every cycle: the horse at 500 Hz over a pty whose
 * servo 1 answers 6 ms late (well inside the pty's 20 ms timeout margin: no
 * fault), so every read takes three periods.
 * While it plays no ping goes out, so systemd would restart it.
 */
static void no_pings_while_the_loop_overruns(void **state)
{
	struct tu_sim s;
	char sock[700], cmd[3000], errfile[700], stall[700], *text, *slow;
	int fd, ready, stopping, rc;
	pid_t pid;
	(void)state;
#if !defined(AMBLER_TEST_HAVE_SYSTEMD)
	skip();
#endif
	/* a read that misses on a loaded machine is no fault here: the loop is to go on, late */
	text = tu_read_file(horse, NULL);
	assert_non_null(text);
	slow = malloc(strlen(text) + 64);
	assert_non_null(slow);
	sprintf(slow, "%s\nmiss_limit: 100\n", text);
	snprintf(stall, sizeof stall, "%s/stall.yaml", dir);
	tu_write_file(stall, slow);
	free(slow);
	free(text);
	tu_sim_start(&s, "--ids 1-16 --fault 1:late=6ms");
	snprintf(sock, sizeof sock, "%s/notify3.sock", dir);
	snprintf(errfile, sizeof errfile, "%s/stall.err", dir);
	fd = bind_notify(sock);
	snprintf(cmd, sizeof cmd,
		 "exec %s run %s --bus %s --rate 500 --duration 1 --status-file %s/stall.status "
		 "</dev/null 2>%s",
		 AMBLER_TEST_BINARY, stall, s.path, dir, errfile);
	/* WATCHDOG_USEC 0.4 s: a healthy loop pings every 0.1 s */
	pid = spawn(cmd, sock, "400000", 1);
	rc = collect(fd, pid, now_s(), 0, 0);
	close(fd);
	tu_sim_stop(&s);
	text = tu_read_file(errfile, NULL);
	ready = find(0, "READY=1");
	stopping = find(0, "STOPPING=1");
	if (ready < 0 || stopping < 0)
		dump_notes();
	assert_true(ready >= 0 && stopping > ready);
	print_message("ambler run exited %d after %.2f s without a ping\n", rc,
		      notes[stopping].t - notes[ready].t);
	/* it did overrun: the run's summary says so */
	assert_non_null(strstr(text, " overruns ("));
	assert_null(strstr(text, " 0 overruns ("));
	free(text);
	/* long enough that a healthy loop would have pinged ten times */
	assert_true(notes[stopping].t - notes[ready].t >= 1.0);
	assert_int_equal(count_between("WATCHDOG=1", ready, stopping), 0);
}

/* `ambler status` of the parade puppet (the default place: $XDG_RUNTIME_DIR/ambler). */
static int status_of(char **out, const char *xdg, const char *opts)
{
	return tu_run(out, NULL, "env -u RUNTIME_DIRECTORY XDG_RUNTIME_DIR=%s %s status %s %s", xdg,
		      AMBLER_TEST_BINARY, show, opts);
}

static double json_number(const char *json, const char *key)
{
	const char *p = strstr(json, key);
	assert_non_null(p);
	return strtod(p + strlen(key), NULL);
}

static void status_while_running_and_after(void **state)
{
	char xdg[700], cmd[3000], *out = NULL, *j1 = NULL, *j2 = NULL;
	int rows = 0, status;
	pid_t pid;
	double t0;
	(void)state;
	snprintf(xdg, sizeof xdg, "%s/xdg", dir);
	snprintf(cmd, sizeof cmd, "mkdir -p %s && chmod 700 %s", xdg, xdg);
	assert_int_equal(system(cmd), 0);
	/* before any run: nothing there */
	assert_int_equal(status_of(&out, xdg, ""), 1);
	assert_non_null(strstr(out, "not running (no status file"));
	free(out);
	snprintf(cmd, sizeof cmd,
		 "env -u RUNTIME_DIRECTORY XDG_RUNTIME_DIR=%s %s run %s --bus sim --show parade "
		 "--duration 4 --quiet </dev/null",
		 xdg, AMBLER_TEST_BINARY, show);
	t0 = now_s();
	pid = spawn(cmd, NULL, NULL, 0);
	nap(1.6);
	assert_int_equal(status_of(&out, xdg, ""), 0);
	assert_non_null(strstr(out, ": running, pid "));
	assert_true(strstr(out, "show:   parade, step amble") ||
		    strstr(out, "show:   parade, step canter"));
	/* a row per servo: its id first */
	for (const char *p = out; (p = strchr(p, '\n')) != NULL; p++)
		rows += p[1] >= '1' && p[1] <= '9';
	assert_int_equal(rows, 16);
	assert_non_null(strstr(out, "lf.shoulder"));
	assert_non_null(strstr(out, "rh.fetlock"));
	free(out);
	assert_int_equal(status_of(&j1, xdg, "--json"), 0);
	nap(1.2);
	assert_int_equal(status_of(&j2, xdg, "--json"), 0);
	assert_non_null(strstr(j1, "\"running\": true"));
	assert_non_null(strstr(j1, "\"show\": \"parade\""));
	/* the puppet reads health: every servo has its temperature */
	assert_null(strstr(j2, "\"temp_c\": null"));
	assert_non_null(strstr(j2, "\"label\": \"lf.shoulder\", \"temp_c\": "));
	/* sixteen servos, each with its counts */
	rows = 0;
	for (const char *p = j2; (p = strstr(p, "\"missed_reads\": ")) != NULL; p++)
		rows++;
	assert_int_equal(rows, 16 + 1); /* the run's own and each servo's */
	/* the uptime grows with the time between the looks; the loop goes on */
	assert_true(json_number(j2, "\"uptime_s\": ") - json_number(j1, "\"uptime_s\": ") > 0.9);
	assert_true(json_number(j2, "\"cycles\": ") > json_number(j1, "\"cycles\": "));
	assert_true(json_number(j2, "\"gait_t_s\": ") > json_number(j1, "\"gait_t_s\": "));
	free(j1);
	free(j2);
	assert_int_equal(waitpid(pid, &status, 0), pid);
	assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
	assert_true(now_s() - t0 > 4);
	/* over: it says since when, and how it ended */
	assert_int_equal(status_of(&out, xdg, ""), 1);
	assert_non_null(strstr(out, ": not running since "));
	assert_non_null(strstr(out, "(stopped, exit 0)"));
	free(out);
	assert_int_equal(status_of(&out, xdg, "--json"), 1);
	assert_non_null(strstr(out, "\"running\": false"));
	assert_non_null(strstr(out, "\"exit\": 0"));
	free(out);
}

/* A status file of the given text, read by ambler status --status-file. */
static int status_file(const char *name, const char *text, char **out, char **err)
{
	char path[700];
	snprintf(path, sizeof path, "%s/%s", dir, name);
	tu_write_file(path, text);
	return tu_run(out, err, "%s status --status-file %s", AMBLER_TEST_BINARY, path);
}

static void torn_and_garbled_status_files(void **state)
{
	char *out = NULL, *err = NULL, text[1024];
	struct timespec now;
	pid_t gone;
	(void)state;
	assert_int_equal(status_file("empty.status", "", NULL, &err), 3);
	assert_non_null(strstr(err, "empty.status: empty: not a status file of ambler run"));
	free(err);
	assert_int_equal(status_file("other.status", "hello\nworld\n", NULL, &err), 3);
	assert_non_null(strstr(err, "other.status:1: not a status file of ambler run"));
	free(err);
	assert_int_equal(status_file("torn.status", "ambler-status 1\npid 12\nstate gait\nupda",
				     NULL, &err),
			 3);
	assert_non_null(strstr(err, "torn.status:"));
	free(err);
	assert_int_equal(status_file("cut.status",
				     "ambler-status 1\npid 12\nupdated 5\nstate gait\nservo 1 - 0 0 0 a\n",
				     NULL, &err),
			 3);
	assert_non_null(strstr(err, "cut.status: cut short (no end line)"));
	free(err);
	assert_int_equal(status_file("bad.status",
				     "ambler-status 1\npid 12\nupdated 5\nstate gait\ncycles lots\nend\n",
				     NULL, &err),
			 3);
	assert_non_null(strstr(err, "bad.status:5: garbled status line"));
	free(err);
	assert_int_equal(status_file("servo.status",
				     "ambler-status 1\npid 12\nupdated 5\nstate gait\nservo 1 hot\nend\n",
				     NULL, &err),
			 3);
	assert_non_null(strstr(err, "servo.status:5: garbled status line"));
	free(err);
	/* a run that died without its last word: its pid is gone */
	gone = fork();
	if (gone == 0)
		_exit(0);
	waitpid(gone, NULL, 0);
	clock_gettime(CLOCK_REALTIME, &now);
	snprintf(text, sizeof text,
		 "ambler-status 1\npid %ld\npuppet /x/horse.yaml\nstarted %ld\nupdated %ld\nstate "
		 "gait\nshow -\nstep -\ncycles 10\nend\n",
		 (long)gone, (long)now.tv_sec - 10, (long)now.tv_sec);
	assert_int_equal(status_file("dead.status", text, &out, NULL), 1);
	assert_non_null(strstr(out, "/x/horse.yaml: not running since "));
	assert_non_null(strstr(out, "ended without its last word"));
	free(out);
	/* alive (this test's pid) but the file stopped changing a minute ago */
	snprintf(text, sizeof text,
		 "ambler-status 1\npid %ld\npuppet /x/horse.yaml\nstarted %ld\nupdated %ld\nstate "
		 "gait\nshow -\nstep -\nend\n",
		 (long)getpid(), (long)now.tv_sec - 100, (long)now.tv_sec - 60);
	assert_int_equal(status_file("stale.status", text, &out, NULL), 1);
	assert_non_null(strstr(out, "not responding"));
	free(out);
	/* a status file that is not there */
	assert_int_equal(tu_run(&out, NULL, "%s status --status-file %s/none.status",
				AMBLER_TEST_BINARY, dir),
			 1);
	assert_non_null(strstr(out, "not running (no status file"));
	free(out);
	/* a puppet file that is not there either: bad input */
	assert_int_equal(tu_run(NULL, &err, "%s status %s/nopuppet.yaml", AMBLER_TEST_BINARY, dir),
			 3);
	assert_non_null(strstr(err, "nopuppet.yaml: No such file or directory"));
	free(err);
}

/*
 * Standard error as the journal ($JOURNAL_STREAM names it): every line
 * with its priority, a fault as an error, no terminal codes, the status line
 * only at the start and the end. The fault that ends the run: exit 4, a
 * failure systemd's Restart=on-failure restarts.
 */
static void journal_lines_have_priorities(void **state)
{
	char errfile[700], *text, *line, *save = NULL;
	int status_lines = 0, errors = 0, lines = 0;
	(void)state;
	snprintf(errfile, sizeof errfile, "%s/journal.err", dir);
	assert_int_equal(tu_run(NULL, NULL,
				"exec 2>%s; JOURNAL_STREAM=$(stat -L -c %%d:%%i /proc/self/fd/2) "
				"exec %s run %s --bus sim --duration 3 --sim-fault 5:noreply@1s "
				"</dev/null",
				errfile, AMBLER_TEST_BINARY, horse),
			 4);
	text = tu_read_file(errfile, NULL);
	assert_non_null(text);
	assert_null(strchr(text, '\033'));
	assert_null(strchr(text, '\r'));
	for (line = strtok_r(text, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
		lines++;
		if (line[0] != '<' || line[1] < '0' || line[1] > '7' || line[2] != '>')
			fail_msg("a line without its priority: %s", line);
		if (strstr(line, "ambler run: soft-start ") || strstr(line, "ambler run: gait ") ||
		    strstr(line, "ambler run: done "))
			status_lines++, assert_int_equal(line[1], '6');
		if (strstr(line, "servo 5: fault-timeout"))
			errors++, assert_int_equal(line[1], '3');
	}
	free(text);
	assert_true(lines >= 4);
	assert_int_equal(errors, 1);
	assert_int_equal(status_lines, 2);
	/* the variable naming another stream (a child handed another stderr): plain lines */
	assert_int_equal(tu_run(NULL, NULL,
				"JOURNAL_STREAM=1:1 %s run %s --bus sim --duration 0.5 --no-realtime "
				"2>%s </dev/null",
				AMBLER_TEST_BINARY, horse, errfile),
			 0);
	text = tu_read_file(errfile, NULL);
	assert_non_null(text);
	assert_int_equal(strncmp(text, "ambler run: ", 12), 0);
	assert_null(strstr(text, "\n<"));
	free(text);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(notifications_around_a_run),
	    cmocka_unit_test(sigterm_stops_softly_with_exit_0),
	    cmocka_unit_test(waiting_for_the_estop_is_ready_and_pinging),
	    cmocka_unit_test(no_pings_while_the_loop_overruns),
	    cmocka_unit_test(status_while_running_and_after),
	    cmocka_unit_test(torn_and_garbled_status_files),
	    cmocka_unit_test(journal_lines_have_priorities),
	};
	return tu_run_yaml_tests(tests, setup, NULL);
}
