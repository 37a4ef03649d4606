/* SPDX-License-Identifier: MIT */
/* Benchmarks behind 'ambler bench': each module adds its figures to a report. */
#ifndef AMBLER_BENCH_H
#define AMBLER_BENCH_H

#include <stddef.h>
#include <stdint.h>

struct bench_report;

/* Add one figure: key is the JSON field name, label the human text. */
void bench_add(struct bench_report *r, const char *key, double value, const char *unit,
	       const char *label);
/*
 * A figure that has a target (value >= target): the key's figure, and, when
 * it falls short, a missed target the command reports and fails on.
 */
void bench_add_target(struct bench_report *r, const char *key, double value, double target,
		      const char *unit, const char *label);
/* The fraction of the wire limit the real-transport bus cycles must reach (--wire-target). */
double bench_wire_target(const struct bench_report *r);
/* Monotonic clock in nanoseconds. */
uint64_t bench_now_ns(void);

/* Sections; quick makes them shorter (tests). Return 0, or -1 after cli_error(). */
int bench_core(struct bench_report *r, int quick);
int bench_bus(struct bench_report *r, int quick);
int bench_run(struct bench_report *r, int quick);
int bench_modbus(struct bench_report *r, int quick);

/* The bus section's chain: servos 1..12 (XL430) at 1 Mbps. */
#define BENCH_SERVOS 12

/* Pose-out/positions-in cycles of the bus section, and of its plain baseline. */
struct bench_cycles {
	double per_s;	/* achieved, wall clock */
	double wire_s;	/* wire time per cycle: bytes and return delays */
	int incomplete; /* servo answers missed over the run */
	size_t out, in;	/* bytes a cycle sends and receives (the bus's runs) */
};

/*
 * A plain Protocol 2.0 host written from the e-manual (bench-plain.c), the
 * bus figures' baseline: byte-by-byte framing, bitwise CRC, a bare cycle loop.
 */
struct plain_status {
	uint8_t id, error;
	size_t nparams;
	uint8_t params[64];
};
struct amb_sim;
size_t plain_sync_write(uint8_t *out, uint16_t addr, const uint8_t *ids, const uint32_t *values,
			int n);
size_t plain_fast_sync_read(uint8_t *out, uint16_t addr, const uint8_t *ids, int n);
/* One status packet from buf[0..len): 0 and *used past it, or -1. */
int plain_status(const uint8_t *buf, size_t len, size_t *used, struct plain_status *st);
/* Cycles against the chain in this process (its clock held to the wall clock with pace). */
int plain_cycles_inproc(struct amb_sim *sim, int pace, double run_s, struct bench_cycles *out);
/* Cycles against a chain served on the pseudo-terminal at path. */
int plain_cycles_pty(const char *path, double run_s, struct bench_cycles *out);

#endif
