/* SPDX-License-Identifier: MIT */
/*
 * 'ambler bench' section "run": the control loop on the simulated chain at
 * 100 Hz and 200 Hz. Achieved rate, wake-up jitter (p50/p99/max) against a
 * bare sleep loop at the same rate as the baseline, CPU time per cycle (the
 * in-process simulator's work included), and the time from the start of the
 * pose evaluation to the sync-write bytes reaching the bus.
 */
#include "bench.h"
#include "cli.h"
#include "runsetup.h"

#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_CYCLES 4096

struct bench_run_state {
	struct amb_loop *loop;
	long n, want;		    /* gait cycles measured, and how many to measure */
	double cpu_first, cpu_last; /* process CPU time at the first and last of them */
	double t[MAX_CYCLES];
	double write_us[MAX_CYCLES];
	long writes;
	uint64_t last_eval_ns;
};

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static double pct(double *v, long n, double p)
{
	long k = (long)ceil(p * (double)n) - 1;
	return v[k < 0 ? 0 : k];
}

static double cpu_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* The sim sees the host's bytes: the first frame after a pose evaluation is its sync write. */
static void on_bytes(void *ctx, double t_s, char dir, const uint8_t *buf, size_t n)
{
	struct bench_run_state *b = ctx;
	struct amb_loop_status st;
	(void)t_s;
	(void)buf;
	(void)n;
	if (dir != 'i' || !b->loop)
		return;
	amb_loop_status(b->loop, &st);
	if (st.state != AMB_LOOP_GAIT)
		return;
	if (st.eval_ns == b->last_eval_ns || b->writes >= MAX_CYCLES)
		return;
	b->last_eval_ns = st.eval_ns;
	b->write_us[b->writes++] = (double)(bench_now_ns() - st.eval_ns) * 1e-3;
}

/* Only the gait's cycles count: the soft start is a different load. */
static int on_cycle(void *ctx, struct amb_loop *l, double t_s)
{
	struct bench_run_state *b = ctx;
	struct amb_loop_status st;
	amb_loop_status(l, &st);
	if (st.state != AMB_LOOP_GAIT)
		return 0;
	if (b->n < MAX_CYCLES)
		b->t[b->n++] = t_s;
	b->cpu_last = cpu_s();
	if (b->n == 1)
		b->cpu_first = b->cpu_last;
	return b->n >= b->want;
}

/* Period errors |t[i] - t[i-1] - T| in microseconds, sorted, into out; returns count. */
static long period_errors(const double *t, long n, double T, double *out)
{
	for (long i = 1; i < n; i++)
		out[i - 1] = fabs(t[i] - t[i - 1] - T) * 1e6;
	qsort(out, (size_t)(n - 1), sizeof *out, cmp_double);
	return n - 1;
}

static void sleep_baseline(double rate, long cycles, double *t)
{
	struct timespec next, now, start;
	long period = lround(1e9 / rate);
	clock_gettime(CLOCK_MONOTONIC, &start);
	next = start;
	for (long i = 0; i < cycles; i++) {
		clock_gettime(CLOCK_MONOTONIC, &now);
		t[i] = (double)(now.tv_sec - start.tv_sec) +
		       (double)(now.tv_nsec - start.tv_nsec) * 1e-9;
		next.tv_nsec += period;
		while (next.tv_nsec >= 1000000000L) {
			next.tv_nsec -= 1000000000L;
			next.tv_sec++;
		}
		clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
	}
}

/* One figure of a loop at hz: key NAME_HZ, label "LOOP HZ Hz: WHAT". */
static void add_at_rate(struct bench_report *r, int hz, const char *name, const char *loop,
			const char *what, double value, const char *unit)
{
	char key[64], label[96];
	snprintf(key, sizeof key, "%s_%d", name, hz);
	snprintf(label, sizeof label, "%s %d Hz: %s", loop, hz, what);
	bench_add(r, key, value, unit, label);
}

static int one_rate(struct bench_report *r, const char *puppet, double rate, long cycles,
		    struct bench_run_state *b)
{
	struct run_setup rs;
	struct run_options ro;
	struct gait_opts g;
	struct amb_loop_config lc = {0};
	struct amb_loop_timing tm;
	struct amb_diag d = {0};
	double *err = malloc(MAX_CYCLES * sizeof *err), elapsed;
	const char *base = "baseline bare sleep loop";
	int rc = -1, hz = (int)rate;
	long n;

	memset(b, 0, sizeof *b);
	b->want = cycles < MAX_CYCLES ? cycles : MAX_CYCLES;
	gaitopts_init(&g);
	run_options_init(&ro);
	ro.rate_hz = rate;
	ro.sim_start = RUN_SIM_REST;
	if (!err || run_load_puppet(&rs, puppet) < 0)
		goto out_free;
	if (run_apply_preset(&rs.puppet, "trot", &g) < 0 || gaitopts_build(&g) != 0 ||
	    run_open_bus(&rs, &ro) != 0)
		goto out;
	amb_sim_set_trace(rs.sim, on_bytes, b);
	lc.puppet = &rs.puppet;
	lc.synth = g.synth;
	lc.io = rs.io;
	lc.rate_hz = rate;
	lc.duration_s = 0;
	b->loop = amb_loop_new(&lc, &d);
	if (!b->loop || amb_loop_begin(b->loop, &d) < 0) {
		cli_diag(&d);
		goto out;
	}
	amb_loop_run(b->loop, on_cycle, b, &tm);
	amb_loop_abort(b->loop, 0); /* measured: torque off, no soft stop needed */
	elapsed = b->n > 1 ? b->t[b->n - 1] - b->t[0] : 0;
	n = period_errors(b->t, b->n, 1.0 / rate, err);
	add_at_rate(r, hz, "run_rate_hz", "run loop", "achieved rate",
		    elapsed > 0 ? (double)(b->n - 1) / elapsed : 0, "Hz");
	add_at_rate(r, hz, "run_jitter_p50_us", "run loop", "period error p50", pct(err, n, 0.5),
		    "us");
	add_at_rate(r, hz, "run_jitter_p99_us", "run loop", "period error p99", pct(err, n, 0.99),
		    "us");
	add_at_rate(r, hz, "run_jitter_max_us", "run loop", "period error max", err[n - 1], "us");
	add_at_rate(r, hz, "run_overruns", "run loop", "overruns", (double)tm.overruns, "");
	add_at_rate(r, hz, "run_cpu_us_per_cycle", "run loop", "CPU per cycle (with the simulator)",
		    b->n > 1 ? (b->cpu_last - b->cpu_first) / (double)(b->n - 1) * 1e6 : 0, "us");
	qsort(b->write_us, (size_t)b->writes, sizeof b->write_us[0], cmp_double);
	add_at_rate(r, hz, "run_eval_to_write_p50_us", "run loop",
		    "pose evaluation to sync write, p50", pct(b->write_us, b->writes, 0.5), "us");
	add_at_rate(r, hz, "run_eval_to_write_p99_us", "run loop",
		    "pose evaluation to sync write, p99", pct(b->write_us, b->writes, 0.99), "us");
	add_at_rate(r, hz, "run_eval_to_write_max_us", "run loop",
		    "pose evaluation to sync write, max", b->write_us[b->writes - 1], "us");

	/* Baseline: a bare loop of absolute sleeps at the same rate. */
	sleep_baseline(rate, b->n, b->t);
	n = period_errors(b->t, b->n, 1.0 / rate, err);
	add_at_rate(r, hz, "run_baseline_jitter_p50_us", base, "period error p50", pct(err, n, 0.5),
		    "us");
	add_at_rate(r, hz, "run_baseline_jitter_p99_us", base, "period error p99",
		    pct(err, n, 0.99), "us");
	add_at_rate(r, hz, "run_baseline_jitter_max_us", base, "period error max", err[n - 1],
		    "us");
	rc = 0;
out:
	amb_loop_free(b->loop);
	b->loop = NULL;
	run_close(&rs);
	gaitopts_free(&g);
out_free:
	free(err);
	return rc;
}

int bench_run(struct bench_report *r, int quick)
{
	static struct bench_run_state b;
	const char *found = cli_data_path("../config/horse.yaml");
	char path[4096];
	struct sched_param sp = {.sched_priority = 50}, old_sp;
	int old_policy = sched_getscheduler(0), rt, rc;
	if (!found) {
		cli_error("bench: the example puppet config/horse.yaml was not found");
		return -1;
	}
	snprintf(path, sizeof path, "%s", found); /* cli_data_path's buffer is reused */
	sched_getparam(0, &old_sp);
	/* The loop runs with real-time priority where it may, as 'ambler run' does. */
	rt = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
	bench_add(r, "run_realtime_priority", rt, "",
		  "run loop: SCHED_FIFO priority granted (1 yes)");
	rc = one_rate(r, path, 100, quick ? 100 : 1000, &b);
	if (rc == 0)
		rc = one_rate(r, path, 200, quick ? 200 : 2000, &b);
	if (rt)
		sched_setscheduler(0, old_policy, &old_sp);
	return rc;
}
