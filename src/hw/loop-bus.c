/* SPDX-License-Identifier: MIT */
/* The loop's servo access over a bus (and the simulated chain's clock). */
#include "ambler/bus.h"
#include "ambler/loop.h"
#include "ambler/sim.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

/* A cycle of the largest puppet is one frame each way: the sync write of its
 * goals (address, length, then id and 4 bytes a servo) and the sync read's
 * request (address, length, the ids). */
_Static_assert(4 + AMB_PUPPET_MAX_SERVOS * (1 + 4) <= AMB_PACKET_PARAMS_MAX,
	       "a pose of the largest puppet fits one sync write");
_Static_assert(AMB_PUPPET_MAX_SERVOS <= AMB_ID_BROADCAST,
	       "every servo of the largest puppet has an id of its own");

struct bus_io {
	struct amb_servo_io io; /* first: the io pointer is the struct's */
	struct amb_bus *bus;
	struct amb_sim *sim;
	double period_s, sim_t0;
	unsigned long cycles;
	int advanced; /* the chain's clock already moved on to the next cycle */
	int n;
	uint8_t alarm[AMB_PUPPET_MAX_SERVOS];
	uint64_t retries_seen[AMB_PUPPET_MAX_SERVOS];
};

static int index_of(const struct bus_io *b, int id)
{
	for (int i = 0; i < b->n; i++)
		if (amb_bus_id(b->bus, i) == id)
			return i;
	return -1;
}

static int io_torque(void *ctx, int on)
{
	struct bus_io *b = ctx;
	return amb_bus_torque(b->bus, AMB_ID_BROADCAST, on);
}

/* A cycle lasts one period for the servos, whatever the host's clock says. */
static void next_cycle(struct bus_io *b)
{
	double t = b->sim_t0 + (double)++b->cycles * b->period_s;
	if (t > amb_sim_time(b->sim))
		amb_sim_advance(b->sim, t);
}

static int io_write(void *ctx, const int32_t *goal)
{
	struct bus_io *b = ctx;
	if (b->sim && !b->advanced)
		next_cycle(b);
	b->advanced = 0;
	return amb_bus_write_pose(b->bus, goal);
}

static int io_read(void *ctx, int32_t *present, uint8_t *ok, uint8_t *alarm)
{
	struct bus_io *b = ctx;
	struct amb_bus_fault f;
	int answered = amb_bus_read_positions(b->bus, present, ok);
	/* Alarms come as records when they rise; they hold until a reboot. */
	while (amb_bus_fault_pop(b->bus, &f)) {
		int i = index_of(b, f.id);
		if (i >= 0 && f.kind == AMB_FAULT_HWERR)
			b->alarm[i] = (uint8_t)(f.detail ? f.detail : 0xff);
	}
	memcpy(alarm, b->alarm, (size_t)b->n);
	if (b->sim) {
		/* the rest of the period passes now, not in the next cycle's write */
		next_cycle(b);
		b->advanced = 1;
	}
	return answered;
}

static int io_retries(void *ctx, unsigned *per_servo)
{
	struct bus_io *b = ctx;
	for (int i = 0; i < b->n; i++) {
		struct amb_bus_servo_stats st;
		per_servo[i] = 0;
		if (amb_bus_stats(b->bus, amb_bus_id(b->bus, i), &st) < 0)
			continue;
		uint64_t seen = st.retries + st.crc_errors;
		per_servo[i] = (unsigned)(seen - b->retries_seen[i]);
		b->retries_seen[i] = seen;
	}
	return 0;
}

struct amb_servo_io *amb_servo_io_bus_new(struct amb_bus *bus, struct amb_sim *sim, double period_s)
{
	struct bus_io *b;
	if (!bus || amb_bus_count(bus) > AMB_PUPPET_MAX_SERVOS || !(period_s > 0)) {
		errno = EINVAL;
		return NULL;
	}
	b = calloc(1, sizeof *b);
	if (!b)
		return NULL;
	b->bus = bus;
	b->sim = sim;
	b->period_s = period_s;
	b->sim_t0 = sim ? amb_sim_time(sim) : 0;
	b->n = amb_bus_count(bus);
	b->io = (struct amb_servo_io){
	    .ctx = b,
	    .torque = io_torque,
	    .write_goals = io_write,
	    .read_present = io_read,
	    .retries = io_retries,
	};
	return &b->io;
}

void amb_servo_io_bus_free(struct amb_servo_io *io)
{
	free(io);
}
