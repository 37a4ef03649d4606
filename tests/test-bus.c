/* SPDX-License-Identifier: MIT */
/*
 * The bus layer against the simulated chain: scan, registers, a pose as one
 * sync-write frame, cyclic reads with their working counter, and every
 * fault the simulator can produce (timeouts counted, retries bounded, no
 * wrong value accepted).
 */
#include "testutil.h"

#include "ambler/bus.h"
#include "ambler/sim.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

struct rig {
	struct amb_sim *sim;
	struct amb_bus *bus;
};

static void rig_open(struct rig *r, const char *protocol, const char *ids, const char *model,
		     int no_fast)
{
	struct amb_bus_config c;
	r->sim = amb_sim_new(protocol, 1000000);
	assert_non_null(r->sim);
	assert_true(amb_sim_add_ids(r->sim, ids, model) > 0);
	amb_bus_config_init(&c);
	c.protocol = protocol;
	c.transport = "sim";
	c.transport_arg = r->sim;
	c.no_fast_read = no_fast;
	r->bus = amb_bus_open(&c);
	assert_non_null(r->bus);
	for (int i = 0; i < amb_sim_count(r->sim); i++)
		assert_int_equal(amb_bus_add(r->bus, amb_sim_id_at(r->sim, i), model), i);
}

static void rig_close(struct rig *r)
{
	amb_bus_close(r->bus);
	amb_sim_free(r->sim);
}

static int count_faults(struct amb_bus *b, int id, enum amb_bus_fault_kind kind)
{
	struct amb_bus_fault f;
	int n = 0;
	while (amb_bus_fault_pop(b, &f))
		n += (id < 0 || f.id == id) && f.kind == kind;
	return n;
}

static void test_scan(void **state)
{
	static const struct {
		const char *protocol, *model, *name;
	} cases[] = {
	    {"dxl2", "xl430", "XL430-W250"}, {"dxl2", "xm430", "XM430-W350"},
	    {"dxl1", "ax12", "AX-12A"},	     {"sts", "sts3215", "STS3215"},
	    {"scs", "scs0009", "SCS0009"},
	};
	(void)state;
	for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
		struct rig r;
		struct amb_bus_found found[16];
		rig_open(&r, cases[k].protocol, "2,5-6,200", cases[k].model, 0);
		assert_int_equal(amb_bus_scan(r.bus, 0, 253, found, 16), 4);
		assert_int_equal(found[0].id, 2);
		assert_int_equal(found[1].id, 5);
		assert_int_equal(found[2].id, 6);
		assert_int_equal(found[3].id, 200);
		for (int i = 0; i < 4; i++) {
			assert_non_null(found[i].model);
			assert_string_equal(found[i].model->name, cases[k].name);
		}
		if (!strcmp(cases[k].protocol, "dxl2")) {
			/* one broadcast ping, answered by all in turn */
			struct amb_bus_totals t;
			amb_bus_totals(r.bus, &t);
			assert_int_equal(t.frames_out, 1);
		} else {
			/* one ping per id, none retried */
			struct amb_bus_servo_stats st;
			amb_bus_stats(r.bus, 7, &st);
			assert_int_equal(st.requests, 1);
			assert_int_equal(st.retries, 0);
		}
		/* a part of the range */
		assert_int_equal(amb_bus_scan(r.bus, 3, 6, found, 16), 2);
		assert_int_equal(found[0].id, 5);
		assert_int_equal(found[1].id, 6);
		/* more found than room: counted, not stored past cap */
		assert_int_equal(amb_bus_scan(r.bus, 0, 253, found, 1), 4);
		assert_int_equal(found[0].id, 2);
		rig_close(&r);
	}
}

static void test_registers(void **state)
{
	struct rig r;
	int32_t v;
	uint16_t number;
	(void)state;
	rig_open(&r, "dxl2", "1-3", "xl430", 0);
	assert_int_equal(amb_bus_ping(r.bus, 2, &number), 0);
	assert_int_equal(number, 1060);
	assert_int_equal(amb_bus_write_reg(r.bus, 2, AMB_REG(goal_position), 1234), 0);
	assert_int_equal(amb_bus_read_reg(r.bus, 2, AMB_REG(goal_position), &v), 0);
	assert_int_equal(v, 1234);
	assert_int_equal(amb_bus_read_reg(r.bus, 2, AMB_REG(model_number), &v), 0);
	assert_int_equal(v, 1060);
	/* refused by the servo: a status error, not retried */
	assert_int_equal(amb_bus_write_reg(r.bus, 2, AMB_REG(present_position), 5), -1);
	assert_int_equal(errno, AMB_ESTATUS);
	{
		struct amb_bus_servo_stats st;
		amb_bus_stats(r.bus, 2, &st);
		assert_int_equal(st.status_errors, 1);
		assert_int_equal(st.retries, 0);
		assert_int_equal(st.last_error, 0x07);
	}
	assert_int_equal(count_faults(r.bus, 2, AMB_FAULT_STATUS), 1);
	/* not added / not in the model */
	assert_int_equal(amb_bus_read_reg(r.bus, 9, AMB_REG(goal_position), &v), -1);
	assert_int_equal(errno, AMB_ENOSERVO);
	/* torque: one servo, then all in one frame */
	assert_int_equal(amb_bus_torque(r.bus, 1, 1), 0);
	{
		uint32_t t;
		amb_sim_servo_get(r.sim, 1, AMB_REG(torque_enable), &t);
		assert_int_equal(t, 1);
	}
	{
		struct amb_bus_totals before, after;
		amb_bus_totals(r.bus, &before);
		assert_int_equal(amb_bus_torque(r.bus, AMB_ID_BROADCAST, 1), 0);
		amb_bus_totals(r.bus, &after);
		assert_int_equal(after.frames_out - before.frames_out, 1);
		for (int id = 1; id <= 3; id++) {
			uint32_t t;
			amb_sim_servo_get(r.sim, id, AMB_REG(torque_enable), &t);
			assert_int_equal(t, 1);
		}
	}
	rig_close(&r);

	/* Feetech sign-magnitude and SCS big-endian through the same calls */
	rig_open(&r, "scs", "1", "scs0009", 0);
	assert_int_equal(amb_bus_write_reg(r.bus, 1, AMB_REG(goal_velocity), 300), 0);
	assert_int_equal(amb_bus_read_reg(r.bus, 1, AMB_REG(goal_velocity), &v), 0);
	assert_int_equal(v, 300);
	{
		uint8_t raw[2];
		amb_sim_servo_peek(r.sim, 1, 46, raw, 2);
		assert_int_equal(raw[0], 300 >> 8);
		assert_int_equal(raw[1], 300 & 0xFF);
	}
	rig_close(&r);

	/* roles that name no register: the model lacks it, past the table, between two */
	rig_open(&r, "dxl1", "1", "ax12", 0);
	{
		static const size_t roles[] = {AMB_REG(profile_velocity), sizeof(struct amb_regs),
					       AMB_REG(goal_position) + 1, (size_t)-2,
					       (size_t)0 - sizeof(struct amb_reg)};
		for (size_t i = 0; i < sizeof roles / sizeof roles[0]; i++) {
			uint32_t raw;
			assert_int_equal(amb_bus_read_reg(r.bus, 1, roles[i], &v), -1);
			assert_int_equal(errno, AMB_ENOTSUP);
			assert_int_equal(amb_bus_write_reg(r.bus, 1, roles[i], 1), -1);
			assert_int_equal(errno, AMB_ENOTSUP);
			assert_int_equal(amb_sim_servo_get(r.sim, 1, roles[i], &raw), -1);
			assert_int_equal(errno, AMB_ENOTSUP);
			assert_int_equal(amb_sim_servo_set(r.sim, 1, roles[i], 1), -1);
			assert_int_equal(errno, AMB_ENOTSUP);
		}
	}
	rig_close(&r);

	/* X series present load: two bytes, two's complement (no sign bit) */
	rig_open(&r, "dxl2", "1", "xl430", 0);
	assert_int_equal(amb_sim_servo_set(r.sim, 1, AMB_REG(present_load), 0xFFF6), 0);
	assert_int_equal(amb_bus_read_reg(r.bus, 1, AMB_REG(present_load), &v), 0);
	assert_int_equal(v, -10);
	assert_int_equal(amb_sim_servo_set(r.sim, 1, AMB_REG(present_load), 0x0123), 0);
	assert_int_equal(amb_bus_read_reg(r.bus, 1, AMB_REG(present_load), &v), 0);
	assert_int_equal(v, 0x0123);
	rig_close(&r);
}

/* Pose out, positions back, for each protocol and read method. */
static void cycle_case(const char *protocol, const char *model, int no_fast)
{
	struct rig r;
	int32_t goal[12], present[12];
	uint8_t ok[12];
	struct amb_sim_stats s0, s1;
	struct amb_bus_totals t0, t1;
	rig_open(&r, protocol, "1-12", model, no_fast);
	assert_int_equal(amb_bus_torque(r.bus, AMB_ID_BROADCAST, 1), 0);
	for (int i = 0; i < 12; i++)
		goal[i] = 400 + 10 * i;
	amb_sim_stats(r.sim, &s0);
	amb_bus_totals(r.bus, &t0);
	assert_int_equal(amb_bus_write_pose(r.bus, goal), 0);
	amb_sim_stats(r.sim, &s1);
	amb_bus_totals(r.bus, &t1);
	/* exactly one frame on the wire, and it is a sync write */
	assert_int_equal(s1.packets_in - s0.packets_in, 1);
	assert_int_equal(s1.sync_writes - s0.sync_writes, 1);
	assert_int_equal(t1.frames_out - t0.frames_out, 1);
	assert_int_equal(s1.replies - s0.replies, 0);
	for (int i = 0; i < 12; i++) {
		uint32_t g;
		amb_sim_servo_get(r.sim, i + 1, AMB_REG(goal_position), &g);
		assert_int_equal(g, (uint32_t)goal[i]);
	}
	amb_sim_advance(r.sim, amb_sim_time(r.sim) + 2.0);
	memset(present, 0, sizeof present);
	assert_int_equal(amb_bus_read_positions(r.bus, present, ok), 12);
	for (int i = 0; i < 12; i++) {
		assert_int_equal(ok[i], 1);
		assert_int_equal(present[i], goal[i]);
	}
	rig_close(&r);
}

static void test_pose_cycle(void **state)
{
	(void)state;
	cycle_case("dxl2", "xl430", 0); /* fast sync read */
	cycle_case("dxl2", "xm430", 1); /* sync read */
	cycle_case("dxl1", "ax12", 0);	/* one read each */
	cycle_case("sts", "sts3215", 0);
	cycle_case("scs", "scs0009", 0);
}

static void test_read_write_all(void **state)
{
	struct rig r;
	int32_t v[3] = {100, 200, 300}, got[3];
	uint8_t ok[3];
	struct amb_bus_totals t0, t1;
	(void)state;
	rig_open(&r, "dxl2", "1-3", "xm430", 0);
	amb_bus_totals(r.bus, &t0);
	assert_int_equal(amb_bus_write_all(r.bus, AMB_REG(profile_velocity), v), 0);
	amb_bus_totals(r.bus, &t1);
	assert_int_equal(t1.frames_out - t0.frames_out, 1);
	memset(got, 0, sizeof got);
	assert_int_equal(amb_bus_read_all(r.bus, AMB_REG(profile_velocity), got, ok), 3);
	assert_memory_equal(got, v, sizeof v);
	amb_sim_servo_set(r.sim, 2, AMB_REG(present_temperature), 41);
	assert_int_equal(amb_bus_read_all(r.bus, AMB_REG(present_temperature), got, ok), 3);
	assert_int_equal(got[1], 41);
	assert_string_equal(amb_bus_model(r.bus, 2)->name, "XM430-W350");
	assert_null(amb_bus_model(r.bus, 3));
	rig_close(&r);
	/* the AX-12A has no hardware error register */
	rig_open(&r, "dxl1", "1-3", "ax12", 0);
	assert_int_equal(amb_bus_read_all(r.bus, AMB_REG(hardware_error), got, ok), -1);
	assert_int_equal(errno, AMB_ENOTSUP);
	rig_close(&r);
}

static void test_timeout_formula(void **state)
{
	struct rig r;
	(void)state;
	rig_open(&r, "dxl2", "1", "xl430", 0);
	/* 15 bytes at 1 Mbps = 150 us, one return delay 500 us, margin 100 us */
	assert_int_equal(amb_bus_timeout_us(r.bus, 15, 1, 500), 750);
	assert_int_equal(amb_bus_timeout_us(r.bus, 180, 12, 500), 1800 + 6000 + 100);
	rig_close(&r);
}

/* A servo that never answers: counted, retried a bounded number of times, others unaffected. */
static void test_noreply(void **state)
{
	static const int no_fast[] = {0, 1};
	(void)state;
	for (size_t k = 0; k < 2; k++) {
		struct rig r;
		int32_t present[4] = {-1, -1, -1, -1}, v;
		uint8_t ok[4];
		struct amb_bus_servo_stats st;
		rig_open(&r, "dxl2", "1-4", "xl430", no_fast[k]);
		assert_int_equal(amb_sim_fault(r.sim, "3:noreply", NULL), 0);
		assert_int_equal(amb_bus_read_positions(r.bus, present, ok), 3);
		assert_int_equal(ok[2], 0);
		assert_int_equal(present[2], -1); /* left alone */
		assert_int_equal(present[3], 2047);
		assert_int_equal(count_faults(r.bus, 3, AMB_FAULT_TIMEOUT), 1);
		amb_bus_stats(r.bus, 3, &st);
		assert_int_equal(st.timeouts, 1);
		/* unicast: 1 + 2 retries, then ETIMEOUT */
		assert_int_equal(amb_bus_read_reg(r.bus, 3, AMB_REG(present_position), &v), -1);
		assert_int_equal(errno, AMB_ETIMEOUT);
		amb_bus_stats(r.bus, 3, &st);
		assert_int_equal(st.requests, 1 + 3);
		assert_int_equal(st.retries, 2);
		assert_int_equal(st.timeouts, 1 + 3);
		assert_int_equal(st.replies, 0);
		rig_close(&r);
	}
}

static void test_corrupt(void **state)
{
	struct rig r;
	int32_t v = 12345, present[4];
	uint8_t ok[4];
	struct amb_bus_servo_stats st;
	(void)state;
	rig_open(&r, "dxl2", "1-4", "xl430", 1);
	assert_int_equal(amb_sim_fault(r.sim, "2:crc", NULL), 0);
	assert_int_equal(amb_bus_read_reg(r.bus, 2, AMB_REG(present_position), &v), -1);
	assert_int_equal(errno, AMB_ECRC);
	assert_int_equal(v, 12345);
	amb_bus_stats(r.bus, 2, &st);
	assert_int_equal(st.crc_errors, 3);
	assert_int_equal(st.replies, 0);
	assert_int_equal(amb_bus_read_positions(r.bus, present, ok), 3);
	assert_int_equal(ok[1], 0);
	amb_bus_stats(r.bus, 2, &st);
	assert_int_equal(st.crc_errors, 4);
	assert_int_equal(count_faults(r.bus, 2, AMB_FAULT_CORRUPT), 4);
	/* half the answers corrupt: retries recover most, the counters add up */
	amb_sim_fault_clear(r.sim);
	amb_sim_fault(r.sim, "2:crc=0.5", NULL);
	{
		int good = 0;
		for (int k = 0; k < 200; k++)
			if (amb_bus_read_reg(r.bus, 2, AMB_REG(present_position), &v) == 0) {
				assert_int_equal(v, 2047);
				good++;
			}
		assert_true(good > 150);
		amb_bus_stats(r.bus, 2, &st);
		assert_int_equal(st.requests, st.replies + st.crc_errors + st.timeouts);
	}
	rig_close(&r);
}

static void test_late(void **state)
{
	struct rig r;
	int32_t v;
	(void)state;
	rig_open(&r, "dxl2", "1-2", "xl430", 0);
	amb_sim_servo_set_present(r.sim, 1, 100);
	amb_sim_servo_set_present(r.sim, 2, 200);
	/* within the margin: fine; later than any timeout: lost */
	amb_sim_fault(r.sim, "2:late=50us", NULL);
	amb_sim_fault(r.sim, "1:late=3ms", NULL);
	assert_int_equal(amb_bus_read_reg(r.bus, 2, AMB_REG(present_position), &v), 0);
	assert_int_equal(v, 200);
	assert_int_equal(amb_bus_read_reg(r.bus, 1, AMB_REG(present_position), &v), -1);
	assert_int_equal(errno, AMB_ETIMEOUT);
	/* servo 1's late answers still on the line are never taken for servo 2's */
	amb_sim_fault_clear(r.sim);
	v = -1;
	if (amb_bus_read_reg(r.bus, 2, AMB_REG(present_position), &v) == 0)
		assert_int_equal(v, 200);
	else
		assert_true(errno == AMB_ETIMEOUT || errno == AMB_ECRC);
	assert_true(count_faults(r.bus, 1, AMB_FAULT_UNEXPECTED) > 0);
	/* once the line is quiet, all is well again */
	amb_sim_advance(r.sim, amb_sim_time(r.sim) + 0.01);
	assert_int_equal(amb_bus_read_reg(r.bus, 2, AMB_REG(present_position), &v), 0);
	assert_int_equal(v, 200);
	assert_int_equal(amb_bus_read_reg(r.bus, 1, AMB_REG(present_position), &v), 0);
	assert_int_equal(v, 100);
	rig_close(&r);
}

/*
 * The input is flushed before a frame only when bytes of an old transaction
 * may still come: after the open, a timeout or noise. Clean cycles cost no
 * flush, and a late answer is still never taken for the next one.
 */
static void test_flush_when_stale(void **state)
{
	struct rig r;
	struct amb_bus_totals t0, t1;
	int32_t goal[3] = {2047, 2047, 2047}, present[3], v;
	uint8_t ok[3];
	(void)state;
	rig_open(&r, "dxl2", "1-3", "xl430", 0);
	assert_int_equal(amb_bus_write_pose(r.bus, goal), 0);
	amb_bus_totals(r.bus, &t0);
	assert_int_equal(t0.flushes, 1); /* the first frame after the open */
	for (int k = 0; k < 10; k++) {
		assert_int_equal(amb_bus_write_pose(r.bus, goal), 0);
		assert_int_equal(amb_bus_read_positions(r.bus, present, ok), 3);
	}
	amb_bus_totals(r.bus, &t1);
	assert_int_equal(t1.flushes, t0.flushes);
	/* a timeout: the next frame flushes, once */
	assert_int_equal(amb_sim_fault(r.sim, "2:late=3ms", NULL), 0);
	assert_int_equal(amb_bus_read_reg(r.bus, 2, AMB_REG(present_position), &v), -1);
	assert_int_equal(errno, AMB_ETIMEOUT);
	amb_sim_fault_clear(r.sim);
	amb_sim_advance(r.sim, amb_sim_time(r.sim) + 0.01); /* servo 2's late answers are in */
	amb_bus_totals(r.bus, &t0);
	assert_int_equal(amb_bus_read_reg(r.bus, 1, AMB_REG(present_position), &v), 0);
	assert_int_equal(v, 2047);
	amb_bus_totals(r.bus, &t1);
	assert_int_equal(t1.flushes, t0.flushes + 1);
	assert_int_equal(amb_bus_read_reg(r.bus, 3, AMB_REG(present_position), &v), 0);
	amb_bus_totals(r.bus, &t0);
	assert_int_equal(t0.flushes, t1.flushes);
	/* a corrupt answer: skipped, and the next frame (its retry) flushes */
	assert_int_equal(amb_sim_fault(r.sim, "1:crc", NULL), 0);
	assert_int_equal(amb_bus_read_reg(r.bus, 1, AMB_REG(present_position), &v), -1);
	amb_sim_fault_clear(r.sim);
	amb_bus_totals(r.bus, &t1);
	assert_true(t1.garbage_bytes > t0.garbage_bytes);
	assert_int_equal(t1.flushes, t0.flushes + 2); /* the two retries */
	assert_int_equal(amb_bus_read_reg(r.bus, 1, AMB_REG(present_position), &v), 0);
	assert_int_equal(amb_bus_read_reg(r.bus, 1, AMB_REG(present_position), &v), 0);
	amb_bus_totals(r.bus, &t0);
	assert_int_equal(t0.flushes, t1.flushes + 1);
	rig_close(&r);
}

/* Noise on the whole bus: many cycles, never a wrong value. */
static void noise_case(const char *protocol, const char *model, const char *spec)
{
	struct rig r;
	int32_t goal[6], present[6];
	uint8_t ok[6];
	int answered = 0, cycles = 400;
	rig_open(&r, protocol, "1-6", model, 0);
	for (int i = 0; i < 6; i++) {
		goal[i] = 300 + 37 * i;
		amb_sim_servo_set_present(r.sim, i + 1, goal[i]);
	}
	assert_int_equal(amb_sim_fault(r.sim, spec, NULL), 0);
	amb_sim_seed(r.sim, 42);
	for (int k = 0; k < cycles; k++) {
		int n;
		for (int i = 0; i < 6; i++)
			present[i] = -1;
		n = amb_bus_read_positions(r.bus, present, ok);
		assert_true(n >= 0 && n <= 6);
		for (int i = 0; i < 6; i++) {
			if (ok[i])
				assert_int_equal(present[i], goal[i]);
			else
				assert_int_equal(present[i], -1);
		}
		answered += n;
	}
	/* the noise did something, and most answers still came through */
	assert_true(answered < 6 * cycles);
	assert_true(answered > 6 * cycles / 4);
	{
		struct amb_bus_servo_stats st;
		uint64_t lost = 0;
		for (int id = 1; id <= 6; id++) {
			amb_bus_stats(r.bus, id, &st);
			lost += st.timeouts + st.crc_errors;
		}
		assert_int_equal(lost + (uint64_t)answered, 6 * (uint64_t)cycles);
	}
	rig_close(&r);
}

static void test_noise(void **state)
{
	(void)state;
	noise_case("dxl2", "xl430", "all:bitflip=0.002");
	noise_case("dxl2", "xl430", "drop=0.01");
	noise_case("sts", "sts3215", "all:bitflip=0.001");
	noise_case("sts", "sts3215", "drop=0.01");
	noise_case("dxl1", "ax12", "drop=0.02");
}

static void test_overload_and_reboot(void **state)
{
	struct rig r;
	int32_t present[3];
	uint8_t ok[3], bits;
	(void)state;
	rig_open(&r, "dxl2", "1-3", "xl430", 0);
	assert_int_equal(amb_sim_fault(r.sim, "2:overload@1s", NULL), 0);
	assert_int_equal(amb_bus_torque(r.bus, AMB_ID_BROADCAST, 1), 0);
	assert_int_equal(amb_bus_read_positions(r.bus, present, ok), 3);
	assert_int_equal(count_faults(r.bus, -1, AMB_FAULT_HWERR), 0);
	amb_sim_advance(r.sim, 1.5);
	/* still answers (with the alert bit), once recorded, not on every cycle */
	assert_int_equal(amb_bus_read_positions(r.bus, present, ok), 3);
	assert_int_equal(amb_bus_read_positions(r.bus, present, ok), 3);
	assert_int_equal(count_faults(r.bus, 2, AMB_FAULT_HWERR), 1);
	assert_int_equal(amb_bus_hw_error(r.bus, 2, &bits), 0);
	assert_int_equal(bits, 0x20);
	assert_int_equal(amb_bus_torque(r.bus, 2, 1), -1);
	assert_int_equal(errno, AMB_EHWERR);
	assert_int_equal(amb_bus_reboot(r.bus, 2), 0);
	assert_int_equal(amb_bus_hw_error(r.bus, 2, &bits), 0);
	assert_int_equal(bits, 0);
	assert_int_equal(amb_bus_torque(r.bus, 2, 1), 0);
	rig_close(&r);

	/* STS: the alarm shows in the status byte and the Status register; no reboot */
	rig_open(&r, "sts", "1-2", "sts3215", 0);
	amb_sim_fault(r.sim, "1:overheat", NULL);
	assert_int_equal(amb_bus_read_positions(r.bus, present, ok), 2);
	assert_int_equal(count_faults(r.bus, 1, AMB_FAULT_HWERR), 1);
	assert_int_equal(amb_bus_hw_error(r.bus, 1, &bits), 0);
	assert_int_equal(bits, 0x04);
	assert_int_equal(amb_bus_reboot(r.bus, 1), -1);
	assert_int_equal(errno, AMB_ENOTSUP);
	rig_close(&r);

	/* AX-12A has no hardware error register: the status byte tells */
	rig_open(&r, "dxl1", "1", "ax12", 0);
	amb_sim_fault(r.sim, "1:overload", NULL);
	assert_int_equal(amb_bus_hw_error(r.bus, 1, &bits), 0);
	assert_int_equal(bits, 0x20);
	rig_close(&r);
}

static void test_vanish(void **state)
{
	struct rig r;
	int32_t present[4];
	uint8_t ok[4];
	int n[40];
	(void)state;
	rig_open(&r, "dxl2", "1-4", "xl430", 0);
	amb_sim_fault(r.sim, "4:vanish@0.2s", NULL);
	for (int k = 0; k < 40; k++) {
		n[k] = amb_bus_read_positions(r.bus, present, ok);
		amb_sim_advance(r.sim, amb_sim_time(r.sim) + 0.01);
	}
	assert_int_equal(n[0], 4);
	assert_int_equal(n[39], 3);
	/* the working counter drops in the cycle the servo goes */
	for (int k = 1; k < 40; k++)
		assert_true(n[k] <= n[k - 1]);
	assert_true(count_faults(r.bus, 4, AMB_FAULT_TIMEOUT) > 10);
	rig_close(&r);
}

static void test_fault_ring(void **state)
{
	struct amb_sim *sim = amb_sim_new("dxl2", 1000000);
	struct amb_bus_config c;
	struct amb_bus *bus;
	struct amb_bus_fault f;
	int32_t v;
	(void)state;
	amb_sim_add(sim, 1, "xl430");
	amb_bus_config_init(&c);
	c.protocol = "dxl2";
	c.transport = "sim";
	c.transport_arg = sim;
	c.fault_ring = 4;
	c.retries = 0;
	bus = amb_bus_open(&c);
	assert_non_null(bus);
	amb_bus_add(bus, 1, "xl430");
	amb_sim_fault(sim, "1:noreply", NULL);
	for (int k = 0; k < 10; k++)
		assert_int_equal(amb_bus_read_reg(bus, 1, AMB_REG(present_position), &v), -1);
	assert_int_equal(amb_bus_faults_lost(bus), 6);
	assert_int_equal(amb_bus_fault_pop(bus, &f), 1);
	assert_int_equal(f.id, 1);
	assert_int_equal(f.kind, AMB_FAULT_TIMEOUT);
	assert_string_equal(amb_bus_fault_name(f.kind), "timeout");
	/* the time is the simulator's: the first timeout ended after one timeout */
	assert_true(f.t_us > 0 && f.t_us < 10000);
	for (int k = 0; k < 3; k++)
		assert_int_equal(amb_bus_fault_pop(bus, &f), 1);
	assert_int_equal(amb_bus_fault_pop(bus, &f), 0);
	amb_bus_close(bus);
	amb_sim_free(sim);
}

static void test_open_errors(void **state)
{
	struct amb_bus_config c;
	(void)state;
	amb_bus_config_init(&c);
	c.protocol = "can";
	c.transport = "sim";
	assert_null(amb_bus_open(&c));
	assert_int_equal(errno, ENOENT);
	c.protocol = "dxl2";
	c.transport = "carrier-pigeon";
	assert_null(amb_bus_open(&c));
	assert_int_equal(errno, ENOENT);
	c.transport = "sim"; /* no chain given */
	assert_null(amb_bus_open(&c));
	assert_int_equal(errno, EINVAL);
	c.transport = "pty";
	c.port = "/nonexistent/tty";
	assert_null(amb_bus_open(&c));
	assert_int_equal(errno, ENOENT);
	assert_non_null(amb_transport_find("sim"));
	assert_non_null(amb_transport_find("pty"));
	assert_non_null(amb_transport_at(0));
	/* the baud rule of puppet files, sim and scan holds for the bus itself */
	c.port = "/dev/null";
	c.baud = AMB_BAUD_MIN - 1;
	errno = 0;
	assert_null(amb_bus_open(&c));
	assert_int_equal(errno, EINVAL);
	c.baud = AMB_BAUD_MAX + 1;
	assert_null(amb_bus_open(&c));
	assert_int_equal(errno, EINVAL);
	assert_int_equal(amb_baud_check(AMB_BAUD_MIN), 0);
	assert_int_equal(amb_baud_check(AMB_BAUD_MAX), 0);
	assert_int_equal(amb_baud_check(7), -1);
	assert_int_equal(amb_baud_check(-1000000), -1);
}

/* The same bus over a pseudo-terminal, the chain serving it from a child process. */
static void test_over_pty(void **state)
{
	struct amb_sim *sim = amb_sim_new("sts", 1000000);
	struct amb_sim_pty *pty;
	struct amb_bus_config c;
	struct amb_bus *bus;
	int32_t goal[6], present[6];
	uint8_t ok[6];
	pid_t pid, parent = getpid();
	int st;
	(void)state;
	assert_int_equal(amb_sim_add_ids(sim, "1-6", "sts3215"), 6);
	assert_int_equal(amb_sim_fault(sim, "4:noreply", NULL), 0);
	pty = amb_sim_pty_open(sim, 0);
	assert_non_null(pty);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		while (getppid() == parent)
			amb_sim_pty_serve(pty, 50);
		_exit(0);
	}
	amb_bus_config_init(&c);
	c.protocol = "sts";
	c.transport = "pty";
	c.port = amb_sim_pty_path(pty);
	c.margin_us = 200000; /* a busy machine must not turn into lost answers */
	bus = amb_bus_open(&c);
	assert_non_null(bus);
	for (int i = 0; i < 6; i++) {
		assert_int_equal(amb_bus_add(bus, i + 1, "sts3215"), i);
		goal[i] = 1000 + 100 * i;
	}
	assert_int_equal(amb_bus_torque(bus, AMB_ID_BROADCAST, 1), 0);
	assert_int_equal(amb_bus_write_pose(bus, goal), 0);
	/* the servos need a moment to get there; then everyone but 4 answers with its goal */
	for (int k = 0; k < 200; k++) {
		int n = amb_bus_read_positions(bus, present, ok);
		assert_int_equal(n, 5);
		if (present[0] == goal[0] && present[5] == goal[5])
			break;
		usleep(5000);
	}
	for (int i = 0; i < 6; i++) {
		assert_int_equal(ok[i], i != 3);
		if (i != 3)
			assert_int_equal(present[i], goal[i]);
	}
	amb_bus_close(bus);
	kill(pid, SIGTERM);
	assert_int_equal(waitpid(pid, &st, 0), pid);
	amb_sim_pty_close(pty);
	amb_sim_free(sim);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(test_scan),
	    cmocka_unit_test(test_registers),
	    cmocka_unit_test(test_pose_cycle),
	    cmocka_unit_test(test_read_write_all),
	    cmocka_unit_test(test_timeout_formula),
	    cmocka_unit_test(test_noreply),
	    cmocka_unit_test(test_corrupt),
	    cmocka_unit_test(test_late),
	    cmocka_unit_test(test_flush_when_stale),
	    cmocka_unit_test(test_noise),
	    cmocka_unit_test(test_overload_and_reboot),
	    cmocka_unit_test(test_vanish),
	    cmocka_unit_test(test_fault_ring),
	    cmocka_unit_test(test_open_errors),
	    cmocka_unit_test(test_over_pty),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
