/* SPDX-License-Identifier: MIT */
/*
 * Fuzz target: the set-up path of `ambler run`. Any puppet file that loads
 * is put on the simulated chain (servos at rest, as --sim-start rest does),
 * the loop begins, and the recorder writes its header and first rows; they
 * must read back as a recording of that puppet, every label whole. A file
 * that is refused anywhere on the way is fine; a crash, a leak, undefined
 * behaviour or a recording that does not read back is not.
 */
#include "ambler/bus.h"
#include "ambler/loop.h"
#include "ambler/puppet.h"
#include "ambler/record.h"
#include "ambler/recording.h"
#include "ambler/sim.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define ROWS 6

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static struct amb_motion_lib *lib;
static char csv[4096], events[4096];

/* Once: the shipped motion library, and a scratch directory for the files. */
static int init(void)
{
	static char dir[] = "/tmp/ambler-fuzz-run-XXXXXX";
	struct amb_diag d = {0};
	if (lib)
		return 0;
	if (!mkdtemp(dir))
		return -1;
	snprintf(csv, sizeof csv, "%s/run.csv", dir);
	amb_recording_events_path(csv, events, sizeof events);
	lib = amb_motion_lib_new();
	if (!lib || amb_motion_lib_load_dir(lib, AMBLER_FUZZ_DATA_DIR "/motions", &d) < 0)
		abort(); /* the harness itself is broken */
	return 0;
}

/* The recording of the first rows reads back as one of this puppet. */
static void check_recording(const struct amb_puppet *p)
{
	struct amb_recording rec;
	struct amb_diag d = {0};
	if (amb_recording_load(&rec, csv, events, &d) < 0 || rec.n_servos != p->n_servos ||
	    rec.n_rows != ROWS || rec.truncated || !rec.has_events)
		abort();
	for (int i = 0; i < p->n_servos; i++)
		if (strcmp(rec.label[i], p->servo[i].label) ||
		    amb_recording_column(&rec, p->servo[i].label) < 0)
			abort();
	amb_recording_release(&rec);
}

static void run(const struct amb_puppet *p, struct amb_sim *sim, struct amb_bus *bus)
{
	struct amb_diag d = {0};
	struct amb_loop_config lc = {0};
	struct amb_loop_status st;
	struct amb_servo_io *io = amb_servo_io_bus_new(bus, sim, 1.0 / p->rate_hz);
	struct amb_synth *synth = amb_synth_new(lib, &d);
	struct amb_loop *loop = NULL;
	struct amb_recorder *rec = NULL;
	int begun = 0;
	if (!io || !synth)
		goto out;
	lc.puppet = p;
	lc.synth = synth;
	lc.io = io;
	lc.duration_s = 1;
	lc.start_in_s = -1;
	loop = amb_loop_new(&lc, &d);
	if (!loop)
		goto out;
	rec = amb_recorder_open_staged(csv, events, p, &d);
	if (!rec)
		abort(); /* any puppet that loads can be recorded */
	begun = amb_loop_begin(loop, &d) == 0;
	if (begun) {
		if (amb_recorder_commit(rec, &d) < 0)
			abort();
		amb_loop_status(loop, &st);
		amb_recorder_row(rec, 0, st.goal, st.present, st.present_ok);
		for (int k = 1; k < ROWS; k++) {
			double t = k * amb_loop_period(loop);
			amb_loop_cycle(loop, t);
			amb_loop_status(loop, &st);
			amb_recorder_row(rec, t, st.goal, st.present, st.present_ok);
			amb_recorder_drain(rec, amb_loop_events(loop));
		}
	}
	if (amb_recorder_close(rec) < 0)
		abort();
	if (begun)
		check_recording(p);
out:
	amb_loop_free(loop);
	amb_synth_free(synth);
	amb_servo_io_bus_free(io);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct amb_puppet p;
	struct amb_diag d = {0};
	struct amb_bus_config bc;
	struct amb_sim *sim;
	struct amb_bus *bus = NULL;
	if (amb_puppet_parse((const char *)data, size, "fuzz", &p, &d) < 0 || init() < 0)
		return 0;
	sim = amb_sim_new(p.protocol, (uint32_t)p.baud);
	if (!sim)
		return 0;
	for (int i = 0; i < p.n_servos; i++)
		if (amb_sim_add(sim, p.servo[i].id, p.servo[i].model) < 0 ||
		    amb_sim_servo_set_present(sim, p.servo[i].id, round(p.servo[i].rest_ticks)) < 0)
			goto out;
	amb_bus_config_init(&bc);
	bc.protocol = p.protocol;
	bc.baud = (uint32_t)p.baud;
	bc.transport = "sim";
	bc.transport_arg = sim;
	bus = amb_bus_open(&bc);
	if (!bus)
		goto out;
	for (int i = 0; i < p.n_servos; i++)
		if (amb_bus_add(bus, p.servo[i].id, p.servo[i].model) < 0)
			goto out;
	run(&p, sim, bus);
out:
	amb_bus_close(bus);
	amb_sim_free(sim);
	return 0;
}
