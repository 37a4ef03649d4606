/* SPDX-License-Identifier: MIT */
/*
 * Show control over OSC: the decoder on every address and on bad input
 * (messages built by liblo itself), the allow-list, then end to end: liblo's
 * client on loopback steers `ambler run --bus sim` on a free port. Each
 * control shows in the recording, /ambler/status is answered with the
 * state, refused messages are counted and the run goes on, a source outside
 * the allow-list is refused, and `ambler check` passes on the recording.
 * Skipped, with the reason, when ambler was built without liblo.
 */
#include "testutil.h"

#include "ambler/options.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if AMBLER_HAVE_LIBLO
#include "ambler/osc.h"

#include <arpa/inet.h>
#include <lo/lo.h>
#include <math.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static char dir[256], horse[512];

static int setup(void **state)
{
	(void)state;
	tu_dir_and_horse(dir, sizeof dir, horse, sizeof horse);
	return 0;
}

/* A message built by liblo, serialised: what a show controller sends. */
static size_t serialise(lo_message msg, const char *path, void *buf, size_t cap)
{
	size_t len = lo_message_length(msg, path);
	assert_true(len <= cap);
	assert_non_null(lo_message_serialise(msg, path, buf, &len));
	lo_message_free(msg);
	return len;
}

static int parse_msg(lo_message msg, const char *path, struct amb_osc_msg *m)
{
	char buf[2048];
	size_t n = serialise(msg, path, buf, sizeof buf);
	memset(m, 0, sizeof *m);
	return amb_osc_parse(buf, n, m);
}

static void decodes_every_address(void **state)
{
	static const struct {
		const char *path, *param;
	} params[] = {
	    {"/ambler/gait", "gait"},
	    {"/ambler/weight", "weight"},
	    {"/ambler/age", "age"},
	    {"/ambler/speed", "speed-multiplier"},
	};
	struct amb_osc_msg m;
	lo_message msg;
	(void)state;
	for (size_t i = 0; i < sizeof params / sizeof params[0]; i++) {
		msg = lo_message_new();
		lo_message_add_float(msg, 0.75f);
		assert_int_equal(parse_msg(msg, params[i].path, &m), 0);
		assert_int_equal(m.kind, AMB_OSC_PARAM);
		assert_string_equal(m.param, params[i].param);
		assert_true(m.value == 0.75);
		msg = lo_message_new();
		lo_message_add_int32(msg, 2);
		assert_int_equal(parse_msg(msg, params[i].path, &m), 0);
		assert_true(m.value == 2);
	}
	msg = lo_message_new();
	lo_message_add_string(msg, "exhibit");
	assert_int_equal(parse_msg(msg, "/ambler/show", &m), 0);
	assert_int_equal(m.kind, AMB_OSC_SHOW);
	assert_string_equal(m.text, "exhibit");
	msg = lo_message_new();
	lo_message_add_string(msg, "trot");
	assert_int_equal(parse_msg(msg, "/ambler/preset", &m), 0);
	assert_int_equal(m.kind, AMB_OSC_PRESET);
	msg = lo_message_new();
	lo_message_add_string(msg, "run");
	assert_int_equal(parse_msg(msg, "/ambler/gait", &m), 0);
	assert_int_equal(m.kind, AMB_OSC_GAIT_NAME);
	assert_string_equal(m.text, "run");
	assert_int_equal(parse_msg(lo_message_new(), "/ambler/stop", &m), 0);
	assert_int_equal(m.kind, AMB_OSC_STOP);
	assert_true(m.value == 1);
	assert_int_equal(parse_msg(lo_message_new(), "/ambler/start", &m), 0);
	assert_int_equal(m.kind, AMB_OSC_START);
	assert_int_equal(parse_msg(lo_message_new(), "/ambler/next", &m), 0);
	assert_int_equal(m.kind, AMB_OSC_NEXT);
	assert_int_equal(parse_msg(lo_message_new(), "/ambler/status", &m), 0);
	assert_int_equal(m.kind, AMB_OSC_STATUS);
	/* a TouchOSC button: 1 on its press, 0 on its release */
	msg = lo_message_new();
	lo_message_add_float(msg, 0);
	assert_int_equal(parse_msg(msg, "/ambler/stop", &m), 0);
	assert_true(m.value == 0);
}

static void refuses_bad_messages(void **state)
{
	struct amb_osc_msg m;
	lo_message msg;
	char buf[2048], name[100];
	static const char garbage[] = "\x00\x01\x02\x03garbage that is no OSC";
	(void)state;
	msg = lo_message_new();
	lo_message_add_string(msg, "heavy");
	assert_int_equal(parse_msg(msg, "/ambler/weight", &m), -1);
	assert_int_equal(m.kind, AMB_OSC_REFUSED);
	assert_string_equal(m.why, "expected one number (type tag f or i)");
	assert_string_equal(m.path, "/ambler/weight");
	msg = lo_message_new();
	lo_message_add_float(msg, 1);
	lo_message_add_float(msg, 2);
	assert_int_equal(parse_msg(msg, "/ambler/age", &m), -1);
	msg = lo_message_new();
	lo_message_add_float(msg, (float)NAN);
	assert_int_equal(parse_msg(msg, "/ambler/age", &m), -1);
	assert_string_equal(m.why, "not a finite number");
	msg = lo_message_new();
	lo_message_add_int32(msg, 3);
	assert_int_equal(parse_msg(msg, "/ambler/show", &m), -1);
	assert_string_equal(m.why, "expected one string (type tag s)");
	msg = lo_message_new();
	lo_message_add_string(msg, "x");
	assert_int_equal(parse_msg(msg, "/ambler/stop", &m), -1);
	memset(name, 'a', sizeof name - 1);
	name[sizeof name - 1] = '\0';
	msg = lo_message_new();
	lo_message_add_string(msg, name);
	assert_int_equal(parse_msg(msg, "/ambler/preset", &m), -1);
	assert_string_equal(m.why, "the name is too long");
	assert_int_equal(parse_msg(lo_message_new(), "/ambler/fly", &m), -1);
	assert_string_equal(m.why, "unknown address");
	assert_int_equal(amb_osc_parse(garbage, sizeof garbage, &m), -1);
	assert_string_equal(m.why, "not an OSC message");
	assert_int_equal(amb_osc_parse("/amb", 4, &m), -1); /* a path with no end */
	assert_int_equal(amb_osc_parse("", 0, &m), -1);
	memcpy(buf, "#bundle\0", 8);
	memset(buf + 8, 0, 8);
	assert_int_equal(amb_osc_parse(buf, 16, &m), -1);
	assert_string_equal(m.why, "a bundle where one message was expected");
	memset(buf, '/', sizeof buf);
	assert_int_equal(amb_osc_parse(buf, sizeof buf, &m), -1);
	assert_string_equal(m.why, "longer than 1024 bytes");
	/* every cut of a good message is refused, never read past */
	msg = lo_message_new();
	lo_message_add_float(msg, 1);
	size_t n = serialise(msg, "/ambler/weight", buf, sizeof buf);
	for (size_t k = 0; k < n; k++) {
		char *cut = malloc(k ? k : 1);
		memcpy(cut, buf, k);
		assert_int_equal(amb_osc_parse(cut, k, &m), -1);
		free(cut);
	}
}

/* A bundle built by liblo (the other implementation), serialised. */
static size_t serialise_bundle(lo_bundle b, void *buf, size_t cap)
{
	size_t len = lo_bundle_length(b);
	assert_true(len <= cap);
	assert_non_null(lo_bundle_serialise(b, buf, &len));
	lo_bundle_free_recursive(b);
	return len;
}

static lo_message weight(float w)
{
	lo_message msg = lo_message_new();
	lo_message_add_float(msg, w);
	return msg;
}

/* A time tag now + ahead_s, for the clock now_ns (CLOCK_REALTIME). */
static lo_timetag tag_at(int64_t now_ns, double ahead_s)
{
	double t = (double)now_ns * 1e-9 + ahead_s;
	lo_timetag tt;
	tt.sec = (uint32_t)((uint64_t)t + 2208988800u);
	tt.frac = (uint32_t)((t - floor(t)) * 4294967296.0);
	return tt;
}

/*
 * Bundles: taken apart in order, each message when its time tag says
 * (immediately, past: now; ahead: then; an inner bundle never before its
 * outer), the malformed, the too many, the too deep and the too far ahead
 * refused whole; every cut of a good one refused or shorter, never read past.
 */
static void takes_bundles_apart(void **state)
{
	static struct amb_osc_msg out[AMB_OSC_BUNDLE_MAX];
	int64_t due[AMB_OSC_BUNDLE_MAX], now = (int64_t)1800000000 * 1000000000;
	char buf[AMB_OSC_DATAGRAM_MAX + 64];
	lo_bundle b, inner;
	lo_message msg;
	size_t n;
	(void)state;
	/* immediately: three controls, in order, the second refused on its own */
	b = lo_bundle_new(LO_TT_IMMEDIATE);
	lo_bundle_add_message(b, "/ambler/weight", weight(30));
	lo_bundle_add_message(b, "/ambler/fly", lo_message_new());
	msg = lo_message_new();
	lo_message_add_string(msg, "trot");
	lo_bundle_add_message(b, "/ambler/preset", msg);
	n = serialise_bundle(b, buf, sizeof buf);
	assert_int_equal(amb_osc_parse_datagram(buf, n, now, out, due, AMB_OSC_BUNDLE_MAX), 3);
	assert_int_equal(out[0].kind, AMB_OSC_PARAM);
	assert_string_equal(out[0].param, "weight");
	assert_true(out[0].value == 30);
	assert_int_equal(out[1].kind, AMB_OSC_REFUSED);
	assert_string_equal(out[1].why, "unknown address");
	assert_int_equal(out[2].kind, AMB_OSC_PRESET);
	assert_string_equal(out[2].text, "trot");
	for (int i = 0; i < 3; i++)
		assert_true(due[i] == now);
	/* timed 2.5 s ahead; in the past: now */
	b = lo_bundle_new(tag_at(now, 2.5));
	lo_bundle_add_message(b, "/ambler/weight", weight(-20));
	n = serialise_bundle(b, buf, sizeof buf);
	assert_int_equal(amb_osc_parse_datagram(buf, n, now, out, due, AMB_OSC_BUNDLE_MAX), 1);
	assert_true(llabs(due[0] - (now + 2500000000)) < 1000);
	b = lo_bundle_new(tag_at(now, -100));
	lo_bundle_add_message(b, "/ambler/weight", weight(-20));
	n = serialise_bundle(b, buf, sizeof buf);
	assert_int_equal(amb_osc_parse_datagram(buf, n, now, out, due, AMB_OSC_BUNDLE_MAX), 1);
	assert_true(due[0] == now);
	/* nested: the inner "immediately" waits for its outer's time */
	b = lo_bundle_new(tag_at(now, 1));
	inner = lo_bundle_new(LO_TT_IMMEDIATE);
	lo_bundle_add_message(inner, "/ambler/next", lo_message_new());
	lo_bundle_add_message(b, "/ambler/weight", weight(10));
	lo_bundle_add_bundle(b, inner);
	n = serialise_bundle(b, buf, sizeof buf);
	assert_int_equal(amb_osc_parse_datagram(buf, n, now, out, due, AMB_OSC_BUNDLE_MAX), 2);
	assert_int_equal(out[1].kind, AMB_OSC_NEXT);
	assert_true(llabs(due[1] - (now + 1000000000)) < 1000);
	/* refused whole: too many, too far ahead, too deep, a bad element size */
	b = lo_bundle_new(LO_TT_IMMEDIATE);
	for (int i = 0; i <= AMB_OSC_BUNDLE_MAX; i++)
		lo_bundle_add_message(b, "/ambler/next", lo_message_new());
	n = serialise_bundle(b, buf, sizeof buf);
	assert_int_equal(amb_osc_parse_datagram(buf, n, now, out, due, AMB_OSC_BUNDLE_MAX), -1);
	assert_string_equal(out[0].why, "a bundle of more than 16 messages");
	b = lo_bundle_new(tag_at(now, AMB_OSC_AHEAD_MAX_S + 1));
	lo_bundle_add_message(b, "/ambler/next", lo_message_new());
	n = serialise_bundle(b, buf, sizeof buf);
	assert_int_equal(amb_osc_parse_datagram(buf, n, now, out, due, AMB_OSC_BUNDLE_MAX), -1);
	assert_string_equal(out[0].why, "a bundle timed more than 60 s ahead");
	inner = lo_bundle_new(LO_TT_IMMEDIATE);
	lo_bundle_add_message(inner, "/ambler/next", lo_message_new());
	for (int d = 1; d < AMB_OSC_BUNDLE_DEPTH + 1; d++) {
		b = lo_bundle_new(LO_TT_IMMEDIATE);
		lo_bundle_add_bundle(b, inner);
		inner = b;
	}
	n = serialise_bundle(b, buf, sizeof buf);
	assert_int_equal(amb_osc_parse_datagram(buf, n, now, out, due, AMB_OSC_BUNDLE_MAX), -1);
	assert_string_equal(out[0].why, "bundles nested too deep");
	b = lo_bundle_new(LO_TT_IMMEDIATE);
	lo_bundle_add_message(b, "/ambler/weight", weight(30));
	lo_bundle_add_message(b, "/ambler/weight", weight(40));
	n = serialise_bundle(b, buf, sizeof buf);
	buf[19] += 4; /* the first element's size, past its end */
	assert_int_equal(amb_osc_parse_datagram(buf, n, now, out, due, AMB_OSC_BUNDLE_MAX), -1);
	assert_string_equal(out[0].why, "a malformed bundle (an element's size)");
	buf[19] -= 4;
	assert_int_equal(amb_osc_parse_datagram(buf, n, now, out, due, AMB_OSC_BUNDLE_MAX), 2);
	for (size_t k = 8; k < n; k++) {
		char *cut = malloc(k);
		int got;
		memcpy(cut, buf, k);
		got = amb_osc_parse_datagram(cut, k, now, out, due, AMB_OSC_BUNDLE_MAX);
		assert_true(got == -1 || got < 2);
		if (got < 0)
			assert_non_null(out[0].why);
		free(cut);
	}
}

static void nap(double s);

/* A datagram to the server's port on loopback. */
static void send_to(int port, const void *buf, size_t n)
{
	int fd = socket(AF_INET, SOCK_DGRAM, 0);
	struct sockaddr_in to = {.sin_family = AF_INET};
	to.sin_port = htons((uint16_t)port);
	to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	assert_int_equal(sendto(fd, buf, n, 0, (struct sockaddr *)&to, sizeof to), (ssize_t)n);
	close(fd);
}

static int64_t realtime_now_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_REALTIME, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/*
 * amb_osc_take() with timed bundles: held until their time, earliest first;
 * no more than 64 held (the bundle that would pass it refused whole); a
 * plain message still goes through at once when the hold is full.
 */
static void take_holds_timed_bundles(void **state)
{
	struct amb_puppet_osc c = {0};
	struct amb_diag d = {0};
	struct amb_osc *o;
	struct amb_osc_msg m;
	char buf[AMB_OSC_DATAGRAM_MAX];
	int64_t t0 = realtime_now_ns();
	lo_bundle b;
	size_t n;
	int got = 0;
	(void)state;
	o = amb_osc_open(&c, &d);
	assert_non_null(o);
	/* 0.6 s ahead, then 0.3 s ahead: the later-sent goes first */
	b = lo_bundle_new(tag_at(t0, 0.6));
	lo_bundle_add_message(b, "/ambler/weight", weight(1));
	n = serialise_bundle(b, buf, sizeof buf);
	send_to(amb_osc_port(o), buf, n);
	b = lo_bundle_new(tag_at(t0, 0.3));
	lo_bundle_add_message(b, "/ambler/weight", weight(2));
	n = serialise_bundle(b, buf, sizeof buf);
	send_to(amb_osc_port(o), buf, n);
	nap(0.05);
	/* (a machine too busy to be early enough skips the "not yet"s, never the order) */
	if (realtime_now_ns() < t0 + 250000000) {
		assert_int_equal(amb_osc_take(o, &m), 0); /* the first, held */
		assert_int_equal(amb_osc_take(o, &m), 0); /* the second, held */
		assert_int_equal(amb_osc_take(o, &m), 0);
	}
	nap(0.35);
	assert_int_equal(amb_osc_take(o, &m), 1);
	assert_true(m.value == 2);
	assert_non_null(strstr(m.from, "127.0.0.1:")); /* the datagram's source, kept */
	assert_true(m.from_allowed);
	if (realtime_now_ns() < t0 + 550000000)
		assert_int_equal(amb_osc_take(o, &m), 0);
	nap(0.35);
	assert_int_equal(amb_osc_take(o, &m), 1);
	assert_true(m.value == 1);
	/* four bundles of 16, 10 s ahead, fill the hold; a fifth is refused whole */
	for (int k = 0; k < 5; k++) {
		b = lo_bundle_new(tag_at(t0, 10));
		for (int i = 0; i < AMB_OSC_BUNDLE_MAX; i++)
			lo_bundle_add_message(b, "/ambler/next", lo_message_new());
		n = serialise_bundle(b, buf, sizeof buf);
		send_to(amb_osc_port(o), buf, n);
	}
	{
		lo_message msg = weight(7);
		n = serialise(msg, "/ambler/weight", buf, sizeof buf);
		send_to(amb_osc_port(o), buf, n);
	}
	nap(0.05);
	for (int k = 0; k < 10; k++) {
		if (amb_osc_take(o, &m) != 1)
			continue;
		got++;
		if (got == 1) {
			assert_int_equal(m.kind, AMB_OSC_REFUSED);
			assert_string_equal(m.why, "too many bundled messages waiting for their time");
		} else {
			assert_int_equal(m.kind, AMB_OSC_PARAM);
			assert_true(m.value == 7);
		}
	}
	assert_int_equal(got, 2);
	amb_osc_close(o);
}

static void allow_list(void **state)
{
	struct amb_puppet_osc c = {0};
	(void)state;
	/* none given: loopback only */
	assert_true(amb_osc_allowed(&c, 0x7f000001));
	assert_true(amb_osc_allowed(&c, 0x7f000002));
	assert_false(amb_osc_allowed(&c, 0xc0a80105));
	c.n_allow = 2;
	c.allow_addr[0] = 0x7f000001;
	c.allow_bits[0] = 32;
	c.allow_addr[1] = 0xc0a80100; /* 192.168.1.0/24 */
	c.allow_bits[1] = 24;
	assert_true(amb_osc_allowed(&c, 0x7f000001));
	assert_false(amb_osc_allowed(&c, 0x7f000002));
	assert_true(amb_osc_allowed(&c, 0xc0a801fe));
	assert_false(amb_osc_allowed(&c, 0xc0a80201));
	c.allow_bits[1] = 0; /* 0.0.0.0/0: everyone */
	c.allow_addr[1] = 0;
	assert_true(amb_osc_allowed(&c, 0x08080808));
}

/* A UDP port nobody listens on now. */
static int free_port(void)
{
	lo_server s = lo_server_new(NULL, NULL);
	int port;
	assert_non_null(s);
	port = lo_server_get_port(s);
	lo_server_free(s);
	return port;
}

static int lines_of(const char *path)
{
	size_t len = 0;
	char *t = tu_read_file(path, &len);
	int n = 0;
	for (size_t i = 0; t && i < len; i++)
		n += t[i] == '\n';
	free(t);
	return n;
}

static void nap(double s)
{
	struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
	nanosleep(&ts, NULL);
}

/* `ambler run` in the background (a shell line); its pid. Waits until it records. */
static pid_t run_in_background(const char *cmd, const char *rec)
{
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
		_exit(127);
	}
	for (int i = 0; i < 600 && lines_of(rec) < 30; i++)
		nap(0.05);
	assert_true(lines_of(rec) >= 30);
	return pid;
}

static int wait_exit(pid_t pid)
{
	int status;
	assert_int_equal(waitpid(pid, &status, 0), pid);
	assert_true(WIFEXITED(status));
	return WEXITSTATUS(status);
}

/* What a /ambler/status reply carried. */
struct reply {
	int got;
	char types[16], show[64], step[64];
	float gait, weight, age, speed;
	int faults, refused;
};

static int on_reply(const char *path, const char *types, lo_arg **argv, int argc, lo_message msg,
		    void *user)
{
	struct reply *r = user;
	(void)msg;
	(void)path;
	snprintf(r->types, sizeof r->types, "%s", types);
	/* arguments are 4-byte aligned, lo_arg is not: copied out, not read through it */
	if (argc == 8 && !strcmp(types, "ssffffii")) {
		snprintf(r->show, sizeof r->show, "%s", (const char *)argv[0]);
		snprintf(r->step, sizeof r->step, "%s", (const char *)argv[1]);
		memcpy(&r->gait, argv[2], sizeof r->gait);
		memcpy(&r->weight, argv[3], sizeof r->weight);
		memcpy(&r->age, argv[4], sizeof r->age);
		memcpy(&r->speed, argv[5], sizeof r->speed);
		memcpy(&r->faults, argv[6], sizeof r->faults);
		memcpy(&r->refused, argv[7], sizeof r->refused);
	}
	r->got++;
	return 0;
}

/* Ask for the status from client's port and wait (up to 5 s) for the reply. */
static struct reply ask_status(lo_address run, lo_server client)
{
	struct reply r = {0};
	lo_method m = lo_server_add_method(client, "/ambler/status", NULL, on_reply, &r);
	assert_true(lo_send_from(run, client, LO_TT_IMMEDIATE, "/ambler/status", "") >= 0);
	for (int i = 0; i < 50 && !r.got; i++)
		lo_server_recv_noblock(client, 100);
	lo_server_del_method(client, "/ambler/status", NULL);
	(void)m;
	return r;
}

static char *events_of(const char *rec)
{
	char path[600];
	snprintf(path, sizeof path, "%.*s.events.csv", (int)(strlen(rec) - 4), rec);
	return tu_read_file(path, NULL);
}

static const char show_text[] =
    "shows:\n"
    "  s:\n    loops: forever\n    transition: 2\n    steps:\n"
    "      - { name: a, preset: walk, duration: 60 }\n"
    "      - { name: b, preset: trot, duration: 60 }\n"
    "  s2:\n    steps:\n      - { name: c, preset: walk, duration: 60 }\n";

/* Every address changes what the recording shows; status replies; refusals counted. */
/* A run of the horse with the shows above, steered over OSC from a liblo client. */
struct osc_run {
	char path[600], rec[400], errfile[400];
	int port;
	pid_t pid;
	lo_address run;
	lo_server client;
};

static void osc_run_start(struct osc_run *o, const char *name)
{
	char cmd[2048], portstr[16];
	o->port = free_port();
	snprintf(cmd, sizeof cmd, "%s.yaml", name);
	tu_horse_plus(dir, cmd, show_text, o->path, sizeof o->path);
	snprintf(o->rec, sizeof o->rec, "%s/%s.csv", dir, name);
	snprintf(o->errfile, sizeof o->errfile, "%s/%s.err", dir, name);
	remove(o->rec);
	snprintf(cmd, sizeof cmd,
		 "exec %s run %s --bus sim --show s --priority 0 --osc %d --record %s "
		 "</dev/null >/dev/null 2>%s",
		 AMBLER_TEST_BINARY, o->path, o->port, o->rec, o->errfile);
	o->pid = run_in_background(cmd, o->rec);
	snprintf(portstr, sizeof portstr, "%d", o->port);
	o->run = lo_address_new("127.0.0.1", portstr);
	o->client = lo_server_new(NULL, NULL);
	assert_non_null(o->run);
	assert_non_null(o->client);
}

/* SIGTERM, as a service's stop: exit 0; its stderr, to free. */
static char *osc_run_stop(struct osc_run *o)
{
	char *err;
	lo_address_free(o->run);
	lo_server_free(o->client);
	kill(o->pid, SIGTERM);
	assert_int_equal(wait_exit(o->pid), 0);
	err = tu_read_file(o->errfile, NULL);
	assert_non_null(err);
	return err;
}

static void steers_a_run(void **state)
{
	char *err, *ev, *out = NULL;
	struct osc_run o;
	int fd;
	struct reply st;
	struct sockaddr_in to = {.sin_family = AF_INET};
	(void)state;
	osc_run_start(&o, "osc");
	lo_address run = o.run;
	lo_server client = o.client;

	st = ask_status(run, client);
	assert_int_equal(st.got, 1);
	assert_string_equal(st.types, "ssffffii");
	assert_string_equal(st.show, "s");
	assert_string_equal(st.step, "a");
	assert_true(fabsf(st.gait - 0) < 1e-3); /* walk */
	assert_int_equal(st.refused, 0);
	assert_int_equal(st.faults, 0);

	/* past the soft start, which sets the speed multiplier again at its end */
	nap(1.5);
	assert_true(lo_send(run, "/ambler/weight", "f", 30.0f) >= 0);
	assert_true(lo_send(run, "/ambler/age", "i", 20) >= 0);
	assert_true(lo_send(run, "/ambler/speed", "f", 0.5f) >= 0);
	assert_true(lo_send(run, "/ambler/gait", "i", 1) >= 0); /* trot, with its preset's speed */
	nap(2.5);
	st = ask_status(run, client);
	assert_int_equal(st.got, 1);
	assert_true(fabsf(st.weight - 30) < 1e-3);
	assert_true(fabsf(st.age - 20) < 1e-3);
	assert_true(fabsf(st.gait - 1) < 1e-3);
	if (!(fabsf(st.speed - 0.3f) < 1e-3)) /* the trot preset's, after the gait */
		fail_msg("speed %g", (double)st.speed);

	/* refused, each counted; the run goes on */
	assert_true(lo_send(run, "/ambler/weight", "f", 1000.0f) >= 0);	 /* out of range */
	assert_true(lo_send(run, "/ambler/weight", "s", "heavy") >= 0);	 /* wrong type tag */
	assert_true(lo_send(run, "/ambler/fly", "") >= 0);		 /* unknown address */
	assert_true(lo_send(run, "/ambler/preset", "s", "gallop") >= 0); /* no such preset */
	assert_true(lo_send(run, "/ambler/show", "s", "circus") >= 0);	 /* no such show */
	fd = socket(AF_INET, SOCK_DGRAM, 0);
	to.sin_port = htons((uint16_t)o.port);
	to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	assert_int_equal(sendto(fd, "\x01\x02garbage", 9, 0, (struct sockaddr *)&to, sizeof to), 9);
	close(fd);
	nap(0.5);
	st = ask_status(run, client);
	assert_int_equal(st.got, 1);
	assert_int_equal(st.refused, 6);
	assert_true(fabsf(st.weight - 30) < 1e-3); /* 1000 did not get through */

	/* the show: next step, stop to idle, start again, another show */
	assert_true(lo_send(run, "/ambler/preset", "s", "heavy-walk") >= 0);
	nap(2);
	assert_true(lo_send(run, "/ambler/next", "") >= 0);
	nap(2);
	st = ask_status(run, client);
	assert_string_equal(st.step, "b");
	assert_true(lo_send(run, "/ambler/stop", "f", 1.0f) >= 0);
	assert_true(lo_send(run, "/ambler/stop", "f", 0.0f) >= 0); /* the button's release */
	nap(2);
	st = ask_status(run, client);
	assert_string_equal(st.step, "stopped");
	assert_true(lo_send(run, "/ambler/start", "") >= 0);
	nap(2);
	st = ask_status(run, client);
	assert_string_equal(st.step, "a");
	assert_true(lo_send(run, "/ambler/show", "s", "s2") >= 0);
	nap(2);
	st = ask_status(run, client);
	assert_string_equal(st.show, "s2");
	assert_string_equal(st.step, "c");
	assert_int_equal(st.refused, 6);

	err = osc_run_stop(&o);
	if (!strstr(err, "osc: listening on 127.0.0.1:"))
		fail_msg("no listening line:\n%s", err);
	assert_non_null(strstr(err, "osc: refused /ambler/weight from 127.0.0.1:"));
	assert_non_null(strstr(err, ": weight: expected "));
	if (!strstr(err, "osc: 16 controls taken, 6 refused"))
		fail_msg("summary:\n%s", err);
	free(err);
	ev = events_of(o.rec);
	assert_non_null(ev);
	assert_non_null(strstr(ev, ",osc,"));
	assert_non_null(strstr(ev, "weight 30 from 127.0.0.1:"));
	assert_non_null(strstr(ev, "weight=30/1.5")); /* the synthesizer's change */
	assert_non_null(strstr(ev, "age=20/1.5"));
	assert_non_null(strstr(ev, "gait=1/1.5"));
	assert_non_null(strstr(ev, "speed-multiplier=0.5/1.5"));
	assert_non_null(strstr(ev, "weight=50/1.5")); /* heavy-walk, traits and all */
	assert_non_null(strstr(ev, "/ambler/weight: weight: expected"));
	assert_non_null(strstr(ev, "/ambler/weight: expected one number"));
	assert_non_null(strstr(ev, "/ambler/fly: unknown address"));
	assert_non_null(strstr(ev, "?: not an OSC message"));
	assert_non_null(strstr(ev, "s: b"));
	assert_non_null(strstr(ev, "s: stopped"));
	assert_non_null(strstr(ev, "s2: c"));
	assert_null(strstr(ev, "weight=1000"));
	free(ev);
	/* the recording is sound: limits, continuity through every change (its timing is the
	 * machine's, shared with other builds, and not what is tested here) */
	if (tu_run(&out, &err, "%s check %s --puppet %s --timing 10 --stall 1000",
		   AMBLER_TEST_BINARY, o.rec, o.path) != 0)
		fail_msg("check:\n%s%s", out ? out : "", err ? err : "");
	free(out);
	free(err);
}

/*
 * Bundles steer a run: one "immediately" sets two traits at once; one timed
 * 2 s ahead waits for its time (the run's clock is the system's), then acts.
 */
static void bundles_steer_a_run(void **state)
{
	struct osc_run o;
	struct timespec ts;
	lo_bundle b;
	struct reply st;
	char *err;
	(void)state;
	osc_run_start(&o, "osc-b");
	lo_address run = o.run;
	lo_server client = o.client;
	nap(1.5); /* past the soft start */
	b = lo_bundle_new(LO_TT_IMMEDIATE);
	lo_bundle_add_message(b, "/ambler/weight", weight(40));
	lo_bundle_add_message(b, "/ambler/age", weight(10));
	assert_true(lo_send_bundle(run, b) >= 0);
	lo_bundle_free_recursive(b);
	nap(2);
	st = ask_status(run, client);
	assert_int_equal(st.got, 1);
	assert_true(fabsf(st.weight - 40) < 1e-3);
	assert_true(fabsf(st.age - 10) < 1e-3);
	/* timed by the system clock (the status asks count as controls too) */
	clock_gettime(CLOCK_REALTIME, &ts);
	b = lo_bundle_new(tag_at((int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec, 2));
	lo_bundle_add_message(b, "/ambler/weight", weight(-20));
	assert_true(lo_send_bundle(run, b) >= 0);
	lo_bundle_free_recursive(b);
	nap(1);
	st = ask_status(run, client);
	assert_true(fabsf(st.weight - 40) < 1e-3); /* not yet */
	nap(3);
	st = ask_status(run, client);
	assert_true(fabsf(st.weight + 20) < 1e-3);
	assert_int_equal(st.refused, 0);
	err = osc_run_stop(&o);
	if (!strstr(err, "osc: 6 controls taken, 0 refused"))
		fail_msg("summary:\n%s", err);
	free(err);
}

/* A source outside osc.allow is refused and gets nothing back. */
static void refuses_other_sources(void **state)
{
	char path[600], rec[400], errfile[400], cmd[2048], extra[600], buf[256], *err, *ev;
	int port = free_port(), fd, other;
	struct sockaddr_in from = {.sin_family = AF_INET}, to = {.sin_family = AF_INET};
	lo_message msg;
	size_t n;
	pid_t pid;
	(void)state;
	snprintf(extra, sizeof extra,
		 "%sosc:\n  port: %d\n  allow: [127.0.0.1]\n  error_replies: true\n", show_text,
		 port);
	tu_horse_plus(dir, "osc-allow.yaml", extra, path, sizeof path);
	snprintf(rec, sizeof rec, "%s/osc-allow.csv", dir);
	snprintf(errfile, sizeof errfile, "%s/osc-allow.err", dir);
	remove(rec);
	snprintf(cmd, sizeof cmd,
		 "exec %s run %s --bus sim --show s --priority 0 --record %s --duration 30 "
		 "</dev/null >/dev/null 2>%s",
		 AMBLER_TEST_BINARY, path, rec, errfile);
	pid = run_in_background(cmd, rec);
	to.sin_port = htons((uint16_t)port);
	to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	/* from 127.0.0.2: loopback, but not on the list */
	other = socket(AF_INET, SOCK_DGRAM, 0);
	from.sin_addr.s_addr = htonl(0x7f000002);
	assert_int_equal(bind(other, (struct sockaddr *)&from, sizeof from), 0);
	msg = lo_message_new();
	lo_message_add_int32(msg, 2);
	n = serialise(msg, "/ambler/gait", buf, sizeof buf);
	assert_int_equal(sendto(other, buf, n, 0, (struct sockaddr *)&to, sizeof to), (ssize_t)n);
	n = serialise(lo_message_new(), "/ambler/status", buf, sizeof buf);
	assert_int_equal(sendto(other, buf, n, 0, (struct sockaddr *)&to, sizeof to), (ssize_t)n);
	/* from 127.0.0.1: allowed; a refused value gets /ambler/error back */
	fd = socket(AF_INET, SOCK_DGRAM, 0);
	from.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	assert_int_equal(bind(fd, (struct sockaddr *)&from, sizeof from), 0);
	msg = lo_message_new();
	lo_message_add_float(msg, -1000);
	n = serialise(msg, "/ambler/age", buf, sizeof buf);
	assert_int_equal(sendto(fd, buf, n, 0, (struct sockaddr *)&to, sizeof to), (ssize_t)n);
	{
		struct timeval tv = {5, 0};
		ssize_t got;
		lo_message reply;
		int res;
		setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
		got = recv(fd, buf, sizeof buf, 0);
		assert_true(got > 0);
		assert_string_equal(buf, "/ambler/error");
		reply = lo_message_deserialise(buf, (size_t)got, &res);
		assert_non_null(reply);
		assert_string_equal(lo_message_get_types(reply), "ss");
		assert_string_equal((const char *)lo_message_get_argv(reply)[0], "/ambler/age");
		assert_non_null(
		    strstr((const char *)lo_message_get_argv(reply)[1], "age: expected"));
		lo_message_free(reply);
		/* nothing ever went back to 127.0.0.2 */
		tv.tv_sec = 0;
		tv.tv_usec = 300000;
		setsockopt(other, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
		assert_true(recv(other, buf, sizeof buf, 0) < 0);
	}
	/* a flood: taken at most AMB_OSC_PER_CYCLE a cycle, the rest waits or is dropped */
	n = serialise(lo_message_new(), "/ambler/stop", buf, sizeof buf);
	for (int i = 0; i < 1000; i++)
		sendto(other, buf, n, 0, (struct sockaddr *)&to, sizeof to);
	nap(2);
	close(fd);
	close(other);
	kill(pid, SIGTERM);
	assert_int_equal(wait_exit(pid), 0);
	err = tu_read_file(errfile, NULL);
	assert_non_null(err);
	if (!strstr(err, "osc: refused a datagram from 127.0.0.2:"))
		fail_msg("no refusal:\n%s", err);
	assert_non_null(strstr(err, "source not allowed (osc.allow)"));
	{
		const char *sum = strstr(err, "osc: 0 controls taken, ");
		assert_non_null(sum);
		/* the three, and of the flood what the socket held (its buffer: hundreds) */
		if (atoi(sum + strlen("osc: 0 controls taken, ")) < 100)
			fail_msg("%s", sum);
	}
	assert_non_null(strstr(err, "(from the osc.allow list)"));
	free(err);
	ev = events_of(rec);
	assert_non_null(ev);
	assert_non_null(strstr(ev, "?: source not allowed (osc.allow)"));
	assert_null(strstr(ev, "gait=2"));
	/* no cycle took more than AMB_OSC_PER_CYCLE: count the refusals at each time */
	{
		char last[32] = "", *line = ev;
		int same = 0, most = 0;
		while ((line = strstr(line, ",osc-refused,")) != NULL) {
			char *start = line;
			while (start > ev && start[-1] != '\n')
				start--;
			if ((size_t)(line - start) < sizeof last &&
			    !strncmp(start, last, (size_t)(line - start)) &&
			    last[line - start] == '\0') {
				same++;
			} else {
				snprintf(last, sizeof last, "%.*s", (int)(line - start), start);
				same = 1;
			}
			most = same > most ? same : most;
			line++;
		}
		if (most > AMB_OSC_PER_CYCLE)
			fail_msg("%d refusals in one cycle", most);
		assert_true(most == AMB_OSC_PER_CYCLE); /* the flood did fill cycles */
	}
	free(ev);
}

/* Bad options and sections: a clear message, nothing started. */
static void usage_errors(void **state)
{
	char path[600], *err = NULL;
	int held;
	struct sockaddr_in sa = {.sin_family = AF_INET};
	socklen_t len = sizeof sa;
	(void)state;
	assert_int_equal(
	    tu_run(NULL, &err, "%s run %s --bus sim --osc 70000", AMBLER_TEST_BINARY, horse), 2);
	assert_non_null(strstr(err, "--osc: expected a UDP port"));
	free(err);
	tu_horse_plus(dir, "osc-bad.yaml", "osc:\n  allow: [10.0.0.0/33]\n", path, sizeof path);
	assert_int_equal(tu_run(&err, NULL, "%s validate %s", AMBLER_TEST_BINARY, path), 3);
	if (!strstr(err, "osc.allow: '10.0.0.0/33' is not an IPv4 address or net"))
		fail_msg("%s", err);
	free(err);
	tu_horse_plus(dir, "osc-bad2.yaml", "osc:\n  listen: localhost\n", path, sizeof path);
	assert_int_equal(tu_run(&err, NULL, "%s validate %s", AMBLER_TEST_BINARY, path), 3);
	assert_non_null(strstr(err, "osc.listen: 'localhost' is not an IPv4 address"));
	free(err);
	/* a port in use: refused before torque */
	held = socket(AF_INET, SOCK_DGRAM, 0);
	sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	assert_int_equal(bind(held, (struct sockaddr *)&sa, sizeof sa), 0);
	assert_int_equal(getsockname(held, (struct sockaddr *)&sa, &len), 0);
	assert_int_equal(tu_run(NULL, &err, "%s run %s --bus sim --osc %d --no-realtime",
				AMBLER_TEST_BINARY, horse, ntohs(sa.sin_port)),
			 4);
	assert_non_null(strstr(err, "osc: cannot listen on 127.0.0.1:"));
	assert_null(strstr(err, "cycles at"));
	free(err);
	close(held);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(decodes_every_address),
	    cmocka_unit_test(refuses_bad_messages),
	    cmocka_unit_test(takes_bundles_apart),
	    cmocka_unit_test(take_holds_timed_bundles),
	    cmocka_unit_test(allow_list),
	    cmocka_unit_test(steers_a_run),
	    cmocka_unit_test(bundles_steer_a_run),
	    cmocka_unit_test(refuses_other_sources),
	    cmocka_unit_test(usage_errors),
	};
	return tu_run_yaml_tests(tests, setup, NULL);
}
#else
static void built_without_liblo(void **state)
{
	(void)state;
	print_message("ambler was built without liblo (Debian: liblo-dev): no OSC to test\n");
	skip();
}

int main(void)
{
	const struct CMUnitTest tests[] = {cmocka_unit_test(built_without_liblo)};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
#endif
