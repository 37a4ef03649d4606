/* SPDX-License-Identifier: MIT */
/*
 * Servo bus benchmark: codec speed, and pose-out/positions-in cycles of 12
 * servos against the simulated chain, in-process and over a pseudo-terminal,
 * free-running and paced at 1 Mbps. The paced runs are judged against the
 * wire limit worked out from the same run's byte counts and return delays.
 * Every figure stands beside the same measurement of a plain Protocol 2.0
 * host written without the library (bench-plain.c), and the ratio.
 */
/* posix_openpt() and friends are X/Open */
#define _XOPEN_SOURCE 700
#include "bench.h"
#include "cli.h"

#include "ambler/bus.h"
#include "ambler/proto.h"
#include "ambler/sim.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#define SERVOS BENCH_SERVOS
#define BAUD 1000000

static double seconds_since(uint64_t t0)
{
	return (double)(bench_now_ns() - t0) * 1e-9;
}

/* Our figure, then the plain host's beside it: KEY, KEY_plain and KEY_vs_plain (ours / plain). */
static void add_vs_plain(struct bench_report *r, const char *key, double ours, double plain,
			 const char *unit, const char *ours_label, const char *what)
{
	char k[48], label[96];
	bench_add(r, key, ours, unit, ours_label);
	snprintf(k, sizeof k, "%s_plain", key);
	snprintf(label, sizeof label, "bus: baseline, plain host: %s", what);
	bench_add(r, k, plain, unit, label);
	snprintf(k, sizeof k, "%s_vs_plain", key);
	snprintf(label, sizeof label, "bus: ours / plain host, %s", what);
	bench_add(r, k, plain > 0 ? ours / plain : 0, "x", label);
}

/* Sync writes the plain encoder makes in run_s; -1 if its bytes are not the codec's. */
static double plain_encode_per_s(const uint8_t *ids, const uint8_t *data, const uint8_t *ref,
				 size_t ref_len, double run_s)
{
	uint8_t out[AMB_PACKET_MAX];
	uint32_t goal[SERVOS];
	uint64_t t0, n = 0;
	double dt;
	for (int i = 0; i < SERVOS; i++)
		goal[i] = (uint32_t)data[4 * i] | (uint32_t)data[4 * i + 1] << 8 |
			  (uint32_t)data[4 * i + 2] << 16 | (uint32_t)data[4 * i + 3] << 24;
	if (plain_sync_write(out, 116, ids, goal, SERVOS) != ref_len || memcmp(out, ref, ref_len))
		return -1;
	t0 = bench_now_ns();
	do {
		for (int k = 0; k < 1000; k++) {
			goal[0] = (goal[0] & ~0xFFu) | (uint8_t)k;
			if (plain_sync_write(out, 116, ids, goal, SERVOS) == 0)
				return -1;
		}
		n += 1000;
	} while ((dt = seconds_since(t0)) < run_s);
	return (double)n / dt;
}

/* Status packets the plain decoder reads in run_s; -1 if it reads them otherwise than the codec. */
static double plain_decode_per_s(const struct amb_proto *p, const uint8_t *stream, size_t len,
				 double run_s)
{
	static struct amb_packet pkt;
	struct plain_status st;
	size_t at = 0, used, pused;
	uint64_t t0, n = 0;
	double dt;
	while (at < len && p->decode_status(stream + at, len - at, -1, &pkt, &used) == 0) {
		if (plain_status(stream + at, len - at, &pused, &st) || pused != used ||
		    st.id != pkt.id || st.error != pkt.error || st.nparams != pkt.nparams ||
		    memcmp(st.params, pkt.params, st.nparams))
			return -1;
		at += used;
	}
	t0 = bench_now_ns();
	do {
		for (int k = 0; k < 100; k++) {
			at = 0;
			while (at < len && plain_status(stream + at, len - at, &used, &st) == 0) {
				at += used;
				n++;
			}
		}
	} while ((dt = seconds_since(t0)) < run_s);
	return (double)n / dt;
}

static int bench_codec(struct bench_report *r, double run_s)
{
	const struct amb_proto *p = amb_proto_find("dxl2");
	uint8_t ids[SERVOS], data[SERVOS * 4], out[AMB_PACKET_MAX], stream[SERVOS * 16];
	static struct amb_packet pkt;
	size_t len = 0;
	uint64_t t0, n = 0;
	double dt, ours, plain;
	int out_len;

	for (int i = 0; i < SERVOS; i++) {
		ids[i] = (uint8_t)(i + 1);
		amb_proto_put(p, data + 4 * i, 4, (uint32_t)(1000 + 100 * i));
	}
	t0 = bench_now_ns();
	do {
		for (int k = 0; k < 1000; k++) {
			data[0] = (uint8_t)k; /* not a constant the compiler could fold */
			if (amb_proto_sync_write(p, out, sizeof out, 116, 4, ids, data, SERVOS) <
			    0) {
				cli_error("bench: encode: %s", amb_strerror(errno));
				return -1;
			}
		}
		n += 1000;
	} while ((dt = seconds_since(t0)) < run_s);
	ours = (double)n / dt;
	/* the baseline: how many of them a 1 Mbps wire carries */
	out_len = amb_proto_sync_write(p, out, sizeof out, 116, 4, ids, data, SERVOS);
	bench_add(r, "bus_wire_sync_writes_per_s", BAUD / 10.0 / out_len, "1/s",
		  "bus: baseline, such packets a 1 Mbps wire carries");
	plain = plain_encode_per_s(ids, data, out, (size_t)out_len, run_s);
	if (plain < 0) {
		cli_error("bench: the plain encoder's sync write differs from the codec's");
		return -1;
	}
	add_vs_plain(r, "bus_encode_per_s", ours, plain, "1/s",
		     "bus: sync-write packets (12 servos) encoded", "sync writes encoded");

	/* a train of 12 present-position status packets, as a sync read brings */
	for (int i = 0; i < SERVOS; i++) {
		int w = p->encode_status(stream + len, sizeof stream - len, (uint8_t)(i + 1), 0,
					 data + 4 * i, 4);
		if (w < 0)
			return -1;
		len += (size_t)w;
	}
	n = 0;
	t0 = bench_now_ns();
	do {
		for (int k = 0; k < 100; k++) {
			size_t at = 0, used;
			while (at < len &&
			       p->decode_status(stream + at, len - at, -1, &pkt, &used) == 0) {
				at += used;
				n++;
			}
		}
	} while ((dt = seconds_since(t0)) < run_s);
	ours = (double)n / dt;
	plain = plain_decode_per_s(p, stream, len, run_s);
	if (plain < 0) {
		cli_error(
		    "bench: the plain decoder reads the status packets otherwise than the codec");
		return -1;
	}
	add_vs_plain(r, "bus_decode_per_s", ours, plain, "1/s", "bus: status packets decoded",
		     "status packets decoded");
	return 0;
}

static struct amb_sim *chain_at(uint32_t baud, int no_return_delay)
{
	struct amb_sim *sim = amb_sim_new("dxl2", baud);
	if (!sim || amb_sim_add_ids(sim, "1-12", "xl430") != SERVOS) {
		cli_error("bench: cannot make the simulated chain: %s", amb_strerror(errno));
		amb_sim_free(sim);
		return NULL;
	}
	for (int i = 0; no_return_delay && i < SERVOS; i++)
		amb_sim_servo_set(sim, i + 1, AMB_REG(return_delay), 0);
	return sim;
}

static struct amb_sim *chain(void)
{
	return chain_at(BAUD, 0);
}

/* This process's CPU time, user and system, s. */
static double cpu_s(void)
{
	struct rusage ru;
	getrusage(RUSAGE_SELF, &ru);
	return (double)ru.ru_utime.tv_sec + (double)ru.ru_utime.tv_usec * 1e-6 +
	       (double)ru.ru_stime.tv_sec + (double)ru.ru_stime.tv_usec * 1e-6;
}

static struct amb_bus *bus_at(const char *transport, const char *port, struct amb_sim *sim,
			      int pace, uint32_t baud, int64_t return_delay_us, int64_t margin_us)
{
	struct amb_bus_config c;
	struct amb_bus *bus;
	amb_bus_config_init(&c);
	c.protocol = "dxl2";
	c.transport = transport;
	c.port = port;
	c.transport_arg = sim;
	c.pace = pace;
	c.baud = baud;
	c.return_delay_us = return_delay_us;
	c.margin_us = margin_us;
	/* the chain does not echo, and the plain host does not look for an echo either */
	c.echo = AMB_ECHO_OFF;
	bus = amb_bus_open(&c);
	if (!bus) {
		cli_error("bench: cannot open the bus (%s): %s", transport, amb_strerror(errno));
		return NULL;
	}
	for (int i = 0; i < SERVOS; i++)
		amb_bus_add(bus, i + 1, "xl430");
	return bus;
}

static struct amb_bus *bus_on(const char *transport, const char *port, struct amb_sim *sim,
			      int pace)
{
	return bus_at(transport, port, sim, pace, BAUD, -1, -1);
}

/* Sync write + positions read, for run_s of wall time; the wire time at baud. */
static int run_cycles_at(struct amb_bus *bus, double run_s, uint32_t baud,
			 struct bench_cycles *out, double *cpu_per_cycle_s)
{
	int32_t goal[SERVOS], present[SERVOS];
	struct amb_bus_totals t0, t1;
	uint64_t start, n = 0;
	double dt, cpu0 = cpu_s();
	memset(out, 0, sizeof *out);
	for (int i = 0; i < SERVOS; i++)
		goal[i] = 2047;
	/*
	 * One cycle before the clock starts: the bus's first frame finds out
	 * whether the adapter echoes (it waits out an echo that does not come),
	 * once per open, not per cycle.
	 */
	if (amb_bus_write_pose(bus, goal) || amb_bus_read_positions(bus, present, NULL) < 0) {
		cli_error("bench: bus cycle: %s", amb_strerror(errno));
		return -1;
	}
	cpu0 = cpu_s();
	amb_bus_totals(bus, &t0);
	start = bench_now_ns();
	do {
		for (int i = 0; i < SERVOS; i++)
			goal[i] = 2047 + (int32_t)((n + (uint64_t)i) % 64);
		if (amb_bus_write_pose(bus, goal) ||
		    amb_bus_read_positions(bus, present, NULL) < 0) {
			cli_error("bench: bus cycle: %s", amb_strerror(errno));
			return -1;
		}
		n++;
	} while ((dt = seconds_since(start)) < run_s);
	amb_bus_totals(bus, &t1);
	if (cpu_per_cycle_s)
		*cpu_per_cycle_s = (cpu_s() - cpu0) / (double)n;
	out->per_s = (double)n / dt;
	out->wire_s =
	    ((double)(t1.bytes_out - t0.bytes_out + t1.bytes_in - t0.bytes_in) * 10.0 / baud +
	     (double)(t1.reply_delay_us - t0.reply_delay_us) * 1e-6) /
	    (double)n;
	out->incomplete = (int)((uint64_t)SERVOS * n - (t1.replies - t0.replies));
	out->out = (size_t)((t1.bytes_out - t0.bytes_out) / n);
	out->in = (size_t)((t1.bytes_in - t0.bytes_in) / n);
	return 0;
}

static int run_cycles(struct amb_bus *bus, double run_s, struct bench_cycles *out)
{
	return run_cycles_at(bus, run_s, BAUD, out, NULL);
}

/* The plain host on a fresh chain, free-running and paced; its wire time from the first. */
static int plain_inproc(double run_s, struct bench_cycles *c, struct bench_cycles *paced)
{
	struct amb_sim *sim = chain(), *sim_paced = chain();
	int rc = -1;
	if (sim && sim_paced && plain_cycles_inproc(sim, 0, run_s, c) == 0 &&
	    plain_cycles_inproc(sim_paced, 1, run_s, paced) == 0) {
		paced->wire_s = c->wire_s;
		rc = c->incomplete || paced->incomplete ? -1 : 0;
		if (rc)
			cli_error("bench: the plain host missed answers from the in-process chain");
	}
	amb_sim_free(sim);
	amb_sim_free(sim_paced);
	return rc;
}

static int bench_inproc(struct bench_report *r, double run_s, double *plain_wire_s)
{
	struct amb_sim *sim = chain();
	struct amb_bus *bus = NULL;
	struct bench_cycles c, paced, plain, plain_paced;
	int rc = -1;
	if (!sim)
		return -1;
	if (!(bus = bus_on("sim", NULL, sim, 0)) || run_cycles(bus, run_s, &c))
		goto out;
	amb_bus_close(bus);
	/* paced: the simulator's clock held to the wall clock */
	if (!(bus = bus_on("sim", NULL, sim, 1)) || run_cycles(bus, run_s, &paced))
		goto out;
	if (plain_inproc(run_s, &plain, &plain_paced))
		goto out;
	*plain_wire_s = plain.wire_s;
	add_vs_plain(r, "bus_cycles_per_s_inproc", c.per_s, plain.per_s, "1/s",
		     "bus: pose + positions cycles, 12 servos, in-process sim",
		     "in-process cycles");
	bench_add(r, "bus_wire_limit_cycles_per_s", 1.0 / c.wire_s, "1/s",
		  "bus: baseline, that cycle's limit on a 1 Mbps wire");
	add_vs_plain(r, "bus_paced_cycles_per_s", paced.per_s, plain_paced.per_s, "1/s",
		     "bus: cycles paced at 1 Mbps, in-process", "paced in-process cycles");
	add_vs_plain(r, "bus_paced_fraction_of_wire", paced.per_s * paced.wire_s,
		     plain_paced.per_s * plain_paced.wire_s, "",
		     "bus: paced in-process / wire limit (target >= 0.9)",
		     "paced in-process / wire limit");
	rc = 0;
out:
	amb_bus_close(bus);
	amb_sim_free(sim);
	return rc;
}

/* The chain in a child process behind a pty; returns the child's pid, or -1. */
static pid_t serve_chain_in_child(struct amb_sim *sim, int pace, char *path, size_t cap)
{
	struct amb_sim_pty *pty;
	pid_t pid, parent = getpid();
	if (!sim)
		return -1;
	pty = amb_sim_pty_open(sim, pace);
	if (!pty) {
		cli_error("bench: cannot open a pseudo-terminal: %s", strerror(errno));
		amb_sim_free(sim);
		return -1;
	}
	snprintf(path, cap, "%s", amb_sim_pty_path(pty));
	fflush(NULL);
	pid = fork();
	if (pid == 0) {
		/* serve until the parent says stop (or is gone) */
		while (getppid() == parent)
			amb_sim_pty_serve(pty, 50);
		_exit(0);
	}
	amb_sim_pty_close(pty);
	amb_sim_free(sim);
	if (pid < 0)
		cli_error("bench: fork: %s", strerror(errno));
	return pid;
}

static pid_t serve_in_child(int pace, char *path, size_t cap)
{
	return serve_chain_in_child(chain(), pace, path, cap);
}

static void stop_child(pid_t pid)
{
	kill(pid, SIGTERM);
	waitpid(pid, NULL, 0);
}

/*
 * The servos of a real bus answer without waiting for a scheduler: the
 * chain's process gets a real-time priority where that is allowed (root, or
 * an RLIMIT_RTPRIO), so that under load it is the host and the pty that are
 * measured, not the simulator's turn on the CPU. 1 if granted.
 */
static int raise_chain(pid_t pid)
{
	struct sched_param sp = {.sched_priority = 1};
	return sched_setscheduler(pid, SCHED_FIFO, &sp) == 0;
}

/*
 * The bus over the transport a real bus gets (amb_transport_default(): the
 * serial port through libserialport, or termios), to a paced chain behind a
 * pty at baud with every return delay 0, so the wire is the only limit.
 * libserialport refuses a pty outside the tests (docs/bus.md): then the
 * termios transport. The same chain, the plain host over the same pty, is
 * the baseline. *transport: which one was used; *rt: whether the chain got
 * its real-time priority.
 */
static int real_cycles(double run_s, uint32_t baud, int plain, struct bench_cycles *c,
		       double *cpu_per_cycle_s, const char **transport, int *rt)
{
	char path[128];
	pid_t pid = serve_chain_in_child(chain_at(baud, 1), 1, path, sizeof path);
	struct amb_bus *bus = NULL;
	int rc = -1;
	if (pid < 0)
		return -1;
	*rt = raise_chain(pid);
	if (plain) {
		double cpu0 = cpu_s();
		rc = plain_cycles_pty(path, run_s, c);
		if (rc)
			cli_error("bench: plain host on %s: %s", path, strerror(errno));
		else
			*cpu_per_cycle_s = (cpu_s() - cpu0) / (c->per_s * run_s);
	} else {
		struct amb_bus_config probe;
		*transport = amb_transport_default();
		amb_bus_config_init(&probe);
		probe.protocol = "dxl2";
		probe.transport = *transport;
		probe.port = path;
		bus = amb_bus_open(&probe);
		if (!bus)
			*transport = "pty"; /* libserialport and a pty: no */
		amb_bus_close(bus);
		/* a wide margin: a reply the loaded machine delivers late still counts */
		if ((bus = bus_at(*transport, path, NULL, 0, baud, 0, 20000)))
			rc = run_cycles_at(bus, run_s, baud, c, cpu_per_cycle_s);
	}
	amb_bus_close(bus);
	stop_child(pid);
	return rc;
}

/*
 * The rig's own ceiling: the most any host could get over this kernel's
 * pseudo-terminal. A bare chain (a child that reads a cycle's out bytes,
 * waits out the cycle's wire time on the clock and answers its in bytes)
 * and a bare host (one write, one read, nothing encoded or decoded),
 * scheduled as the real runs are. What the pty's two hand-offs a cycle cost
 * is 1 - ceiling; no host can do better than the ceiling on this machine.
 */
static int rig_ceiling(uint32_t baud, size_t out, size_t in, double run_s, double *fraction)
{
	uint8_t buf[1024] = {0};
	double wire_s = (double)(out + in) * 10.0 / baud, dt;
	uint64_t start, n = 0;
	struct termios tio;
	int master = posix_openpt(O_RDWR | O_NOCTTY), host = -1, rc = -1;
	const char *name;
	pid_t pid = -1;
	if (out > sizeof buf || in > sizeof buf || master < 0 || grantpt(master) ||
	    unlockpt(master) || !(name = ptsname(master)) ||
	    (host = open(name, O_RDWR | O_NOCTTY | O_NONBLOCK)) < 0 || tcgetattr(host, &tio))
		goto out;
	cfmakeraw(&tio);
	if (tcsetattr(host, TCSANOW, &tio))
		goto out;
	fflush(NULL);
	pid = fork();
	if (pid == 0) {
		close(host);
		for (;;) {
			size_t got = 0;
			uint64_t due;
			while (got < out) {
				ssize_t r = read(master, buf, out - got);
				if (r <= 0)
					_exit(0); /* the host closed its end */
				got += (size_t)r;
			}
			due = bench_now_ns() + (uint64_t)(wire_s * 1e9);
			while (bench_now_ns() < due)
				;
			if (write(master, buf, in) != (ssize_t)in)
				_exit(0);
		}
	}
	if (pid < 0)
		goto out;
	raise_chain(pid);
	start = bench_now_ns();
	do {
		size_t got = 0;
		if (write(host, buf, out) != (ssize_t)out)
			goto out;
		while (got < in) {
			struct pollfd pfd = {.fd = host, .events = POLLIN};
			ssize_t r;
			if (poll(&pfd, 1, 1000) <= 0)
				goto out;
			r = read(host, buf, in - got);
			if (r > 0)
				got += (size_t)r;
		}
		n++;
	} while ((dt = seconds_since(start)) < run_s);
	*fraction = (double)n * wire_s / dt;
	rc = 0;
out:
	if (rc)
		cli_error("bench: the pty rig's ceiling: %s", strerror(errno));
	if (host >= 0)
		close(host);
	if (master >= 0)
		close(master);
	if (pid > 0)
		waitpid(pid, NULL, 0);
	return rc;
}

/* A rate's name in the keys: 57600, 1M, 4M. */
static void rate_name(char *out, size_t cap, uint32_t baud)
{
	if (baud % 1000000 == 0)
		snprintf(out, cap, "%uM", (unsigned)(baud / 1000000));
	else
		snprintf(out, cap, "%u", (unsigned)baud);
}

static int bench_real(struct bench_report *r, double run_s)
{
	static const uint32_t bauds[] = {57600, 1000000, 4000000};
	double load[1] = {0};
	int rc = 0;
	if (getloadavg(load, 1) == 1)
		bench_add(r, "bus_real_load_average", load[0], "",
			  "bus: the machine's load average (1 min) before the real runs");

	for (size_t k = 0; k < sizeof bauds / sizeof bauds[0]; k++) {
		struct bench_cycles c, plain;
		double cpu = 0, cpu_plain = 0, ceiling = 0;
		const char *transport = "";
		char key[64], label[160], what[80], rate[16];
		int rt = 0, rt_plain = 0;
		rate_name(rate, sizeof rate, bauds[k]);
		if (real_cycles(run_s, bauds[k], 0, &c, &cpu, &transport, &rt) ||
		    real_cycles(run_s, bauds[k], 1, &plain, &cpu_plain, &transport, &rt_plain)) {
			rc = -1;
			break;
		}
		if (rig_ceiling(bauds[k], c.out, c.in, run_s, &ceiling)) {
			rc = -1;
			break;
		}
		plain.wire_s = c.wire_s; /* the same bytes on the wire */
		snprintf(key, sizeof key, "bus_real_fraction_of_wire_%s", rate);
		snprintf(label, sizeof label, "bus: %s bps, rd 0, %s, paced chain: cycles / wire limit",
			 rate, transport);
		bench_add_target(r, key, c.per_s * c.wire_s, bench_wire_target(r), "", label);
		snprintf(key, sizeof key, "bus_real_fraction_of_wire_%s_plain", rate);
		snprintf(label, sizeof label, "bus: baseline, plain host: %s bps paced / wire limit",
			 rate);
		bench_add(r, key, plain.per_s * plain.wire_s, "", label);
		snprintf(key, sizeof key, "bus_real_fraction_of_wire_%s_vs_plain", rate);
		snprintf(label, sizeof label, "bus: ours / plain host, %s bps paced / wire limit",
			 rate);
		bench_add(r, key, plain.per_s > 0 ? c.per_s / plain.per_s : 0, "x", label);
		snprintf(key, sizeof key, "bus_real_rig_ceiling_%s", rate);
		snprintf(label, sizeof label,
			 "bus: baseline, bare host and bare chain over the pty at %s bps / wire limit",
			 rate);
		bench_add(r, key, ceiling, "", label);
		snprintf(key, sizeof key, "bus_real_fraction_of_ceiling_%s", rate);
		snprintf(label, sizeof label, "bus: ours / the pty rig's ceiling at %s bps", rate);
		bench_add(r, key, ceiling > 0 ? c.per_s * c.wire_s / ceiling : 0, "x", label);
		snprintf(key, sizeof key, "bus_real_wire_limit_cycles_per_s_%s", rate);
		snprintf(label, sizeof label, "bus: baseline, that cycle's limit on a %s bps wire",
			 rate);
		bench_add(r, key, 1.0 / c.wire_s, "1/s", label);
		snprintf(key, sizeof key, "bus_real_cpu_us_per_cycle_%s", rate);
		snprintf(label, sizeof label, "bus: CPU time of the host per cycle at %s bps", rate);
		snprintf(what, sizeof what, "CPU per cycle at %s bps", rate);
		add_vs_plain(r, key, cpu * 1e6, cpu_plain * 1e6, "us", label, what);
		snprintf(key, sizeof key, "bus_real_incomplete_cycles_%s", rate);
		bench_add(r, key, c.incomplete, "", "bus: answers missed in those cycles (expect 0)");
		snprintf(key, sizeof key, "bus_real_chain_realtime_%s", rate);
		bench_add(r, key, rt && rt_plain, "",
			  "bus: the chain's process ran SCHED_FIFO (1 yes)");
	}
	return rc;
}

/* Cycles through a pty to a chain in a child process: the bus's, then the plain host's. */
static int pty_cycles(double run_s, int pace, int plain, struct bench_cycles *c)
{
	char path[128];
	pid_t pid = serve_in_child(pace, path, sizeof path);
	struct amb_bus *bus = NULL;
	int rc = -1;
	if (pid < 0)
		return -1;
	if (plain) {
		rc = plain_cycles_pty(path, run_s, c);
		if (rc)
			cli_error("bench: plain host on %s: %s", path, strerror(errno));
	} else if ((bus = bus_on("pty", path, NULL, 0))) {
		rc = run_cycles(bus, run_s, c);
	}
	amb_bus_close(bus);
	stop_child(pid);
	return rc;
}

static int bench_pty(struct bench_report *r, double run_s, int pace, double plain_wire_s)
{
	struct bench_cycles c, plain;
	if (pty_cycles(run_s, pace, 0, &c) || pty_cycles(run_s, pace, 1, &plain))
		return -1;
	/* the plain host puts the in-process run's bytes on the wire */
	plain.wire_s = plain_wire_s;
	if (!pace) {
		add_vs_plain(r, "bus_cycles_per_s_pty", c.per_s, plain.per_s, "1/s",
			     "bus: pose + positions cycles, 12 servos, over a pty", "pty cycles");
	} else {
		add_vs_plain(r, "bus_paced_cycles_per_s_pty", c.per_s, plain.per_s, "1/s",
			     "bus: cycles paced at 1 Mbps, over a pty", "paced pty cycles");
		add_vs_plain(r, "bus_paced_fraction_of_wire_pty", c.per_s * c.wire_s,
			     plain.per_s * plain.wire_s, "", "bus: paced pty / wire limit",
			     "paced pty / wire limit");
	}
	bench_add(r, pace ? "bus_incomplete_cycles_paced_pty" : "bus_incomplete_cycles_pty",
		  c.incomplete, "", "bus: answers missed in those cycles (expect 0)");
	bench_add(r, pace ? "bus_incomplete_paced_pty_plain" : "bus_incomplete_pty_plain",
		  plain.incomplete, "", "bus: baseline, plain host: answers missed over the pty");
	return 0;
}

int bench_bus(struct bench_report *r, int quick)
{
	double run_s = quick ? 0.05 : 0.5, plain_wire_s = 0;
	if (bench_codec(r, run_s) || bench_inproc(r, run_s, &plain_wire_s) ||
	    bench_pty(r, run_s, 0, plain_wire_s) || bench_pty(r, run_s, 1, plain_wire_s) ||
	    bench_real(r, quick ? 0.05 : 1.0))
		return -1;
	return 0;
}
