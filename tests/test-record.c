/* SPDX-License-Identifier: MIT */
/* The recorder's files read back exactly, whatever the values and details. */
#include "testutil.h"

#include "ambler/record.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int range(const char *model, double *lo, double *hi, void *ctx)
{
	(void)model;
	(void)ctx;
	*lo = 0;
	*hi = 4095;
	return 0;
}

static void make_puppet(struct amb_puppet *p)
{
	memset(p, 0, sizeof *p);
	p->rate_hz = 100;
	p->read_every = 1;
	p->n_servos = 2;
	for (int i = 0; i < 2; i++) {
		struct amb_puppet_servo *s = &p->servo[i];
		s->id = 7 + i;
		strcpy(s->model, "xl430");
		strcpy(s->label, i ? "rh.hock" : "knee");
		s->n_terms = 1;
		s->term[0].joint = i;
		s->term[0].weight = 1;
		s->calib.n = 2;
		s->calib.pt[0] = (struct amb_calib_point){-90, 1024};
		s->calib.pt[1] = (struct amb_calib_point){90, 3072};
		s->min_deg = -60;
		s->max_deg = 60;
		s->max_velocity_dps = 300;
		s->max_accel_dps2 = 5000;
	}
	assert_int_equal(amb_puppet_finish(p, range, NULL, NULL), 0);
}

static void rows_and_events_round_trip(void **state)
{
	static struct amb_puppet p;
	struct amb_diag d = {0};
	struct amb_recorder *r;
	struct amb_recording rec;
	struct amb_event_ring *ring = amb_event_ring_new(2);
	char csv[300];
	const char *dir = tu_tmpdir();
	int32_t goal[2] = {0, 4095}, present[2] = {-12, 2147483647};
	uint8_t ok[2] = {1, 0};
	(void)state;
	make_puppet(&p);
	snprintf(csv, sizeof csv, "%s/r.csv", dir);
	{
		char ev[320];
		amb_recording_events_path(csv, ev, sizeof ev);
		assert_string_equal(ev + strlen(ev) - 13, "/r.events.csv");
		r = amb_recorder_open(csv, ev, &p, &d);
	}
	assert_non_null(r);
	assert_int_equal(amb_recorder_row(r, 0, goal, present, ok), 0);
	goal[0] = -3;
	ok[1] = 1;
	assert_int_equal(amb_recorder_row(r, 1.9999999, goal, present, ok), 0);
	assert_int_equal(amb_recorder_row(r, 12345.000001, goal, present, NULL), 0);
	amb_event_push(ring, 0.5, 8, AMB_EV_FAULT_HWERR, 4, "overload, \"hot\"\nreally");
	amb_event_push(ring, 0.6, -1, AMB_EV_PARAM, -0.25, "gait=run/1.5");
	amb_event_push(ring, 0.7, 7, AMB_EV_RETRY, 1, NULL); /* the ring is full: dropped */
	assert_int_equal(amb_recorder_drain(r, ring), 3);
	assert_int_equal(amb_recorder_rows(r), 3);
	assert_int_equal(amb_recorder_close(r), 0);

	assert_int_equal(amb_recording_load(&rec, csv, NULL, &d), 0);
	assert_int_equal(rec.n_servos, 2);
	assert_string_equal(rec.label[0], "knee");
	assert_string_equal(rec.label[1], "rh.hock");
	assert_int_equal(rec.n_rows, 3);
	assert_true(rec.t_s[1] == 2.0);
	assert_true(fabs(rec.t_s[2] - 12345.000001) < 1e-9);
	assert_true(rec.goal[0] == 0 && rec.goal[1] == 4095 && rec.goal[2] == -3);
	assert_true(rec.present[0] == -12);
	assert_true(isnan(rec.present[1]));
	assert_true(rec.present[3] == 2147483647.0);
	assert_int_equal(rec.n_events, 3);
	assert_int_equal(rec.events[0].kind, AMB_EV_FAULT_HWERR);
	assert_int_equal(rec.events[0].servo_id, 8);
	assert_string_equal(rec.events[0].detail, "overload; ;hot;;really");
	assert_true(rec.events[1].value == -0.25);
	assert_int_equal(rec.events[2].kind, AMB_EV_DROPPED);
	assert_true(rec.events[2].value == 1);
	amb_recording_release(&rec);
	{
		char *text = tu_read_file(csv, NULL);
		assert_non_null(strstr(text,
				       "t_s,knee.goal,knee.present,rh.hock.goal,rh.hock.present\n"
				       "0.000000,0,-12,4095,\n"));
		free(text);
	}
	amb_event_ring_free(ring);
}

static void open_fails_cleanly(void **state)
{
	static struct amb_puppet p;
	struct amb_diag d = {0};
	(void)state;
	make_puppet(&p);
	assert_null(amb_recorder_open("/nonexistent/dir/r.csv", NULL, &p, &d));
	assert_non_null(strstr(d.msg, "cannot create"));
	assert_string_equal(d.file, "/nonexistent/dir/r.csv");
	assert_int_equal(amb_recorder_close(NULL), 0);
}

/* Staged files: the old recording stays until the commit; without one it is untouched. */
static void staged_until_committed(void **state)
{
	static struct amb_puppet p;
	struct amb_diag d = {0};
	struct amb_recorder *r;
	char csv[300], ev[320], partial[340], *text;
	const char *dir = tu_tmpdir();
	int32_t goal[2] = {1, 2}, present[2] = {3, 4};
	(void)state;
	make_puppet(&p);
	snprintf(csv, sizeof csv, "%s/s.csv", dir);
	snprintf(ev, sizeof ev, "%s/s.events.csv", dir);
	snprintf(partial, sizeof partial, "%s.partial", csv);
	tu_write_file(csv, "old\n");
	r = amb_recorder_open_staged(csv, ev, &p, &d);
	assert_non_null(r);
	text = tu_read_file(partial, NULL);
	assert_non_null(text); /* the header went to the staged name */
	free(text);
	assert_int_equal(amb_recorder_close(r), 0);
	text = tu_read_file(csv, NULL);
	assert_string_equal(text, "old\n");
	free(text);
	assert_null(tu_read_file(partial, NULL));
	assert_null(tu_read_file(ev, NULL));
	/* committed: the rows before and after are all there, under the real name */
	r = amb_recorder_open_staged(csv, ev, &p, &d);
	assert_non_null(r);
	assert_int_equal(amb_recorder_row(r, 0, goal, present, NULL), 0);
	assert_int_equal(amb_recorder_commit(r, &d), 0);
	assert_int_equal(amb_recorder_row(r, 0.01, goal, present, NULL), 0);
	assert_int_equal(amb_recorder_close(r), 0);
	text = tu_read_file(csv, NULL);
	assert_string_equal(text, "t_s,knee.goal,knee.present,rh.hock.goal,rh.hock.present\n"
				  "0.000000,1,3,2,4\n0.010000,1,3,2,4\n");
	free(text);
	assert_null(tu_read_file(partial, NULL));
	/* a device is written in place, a directory refused */
	r = amb_recorder_open_staged("/dev/null", NULL, &p, &d);
	assert_non_null(r);
	assert_int_equal(amb_recorder_commit(r, &d), 0);
	assert_int_equal(amb_recorder_close(r), 0);
	assert_null(amb_recorder_open_staged(dir, NULL, &p, &d));
	assert_non_null(strstr(d.msg, "is a directory"));
}

/* The longest lines the limits allow: 32 servos with the longest labels, the
 * widest numbers and the longest detail all come back whole. */
static void longest_lines_round_trip(void **state)
{
	static struct amb_puppet p;
	struct amb_diag d = {0};
	struct amb_recorder *r;
	struct amb_recording rec;
	struct amb_event ev = {.t_s = 8.9e12, .servo_id = 31, .value = -8.9e12};
	int32_t goal[AMB_PUPPET_MAX_SERVOS], present[AMB_PUPPET_MAX_SERVOS];
	char csv[300], events[320];
	(void)state;
	memset(&p, 0, sizeof p);
	p.n_servos = AMB_PUPPET_MAX_SERVOS;
	for (int i = 0; i < AMB_PUPPET_MAX_SERVOS; i++) {
		memset(p.servo[i].label, 'a' + i % 26, AMB_LABEL_MAX - 1);
		p.servo[i].label[0] = (char)('A' + i % 26);
		p.servo[i].label[1] = (char)('0' + i / 26);
		p.servo[i].id = i;
		goal[i] = INT32_MIN;
		present[i] = INT32_MIN + 1;
	}
	ev.kind = AMB_EV_CLAMP_VELOCITY;
	memset(ev.detail, 'd', AMB_EVENT_DETAIL_MAX - 1);
	snprintf(csv, sizeof csv, "%s/long.csv", tu_tmpdir());
	snprintf(events, sizeof events, "%s/long.events.csv", tu_tmpdir());
	r = amb_recorder_open(csv, events, &p, &d);
	assert_non_null(r);
	assert_int_equal(amb_recorder_row(r, -8.9e12, goal, present, NULL), 0);
	assert_int_equal(amb_recorder_event(r, &ev), 0);
	assert_int_equal(amb_recorder_close(r), 0);
	if (amb_recording_load(&rec, csv, events, &d) < 0)
		fail_msg("%s:%d: %s", d.file, d.line, d.msg);
	assert_int_equal(rec.n_servos, AMB_PUPPET_MAX_SERVOS);
	assert_int_equal(rec.n_rows, 1);
	for (int i = 0; i < AMB_PUPPET_MAX_SERVOS; i++) {
		assert_string_equal(rec.label[i], p.servo[i].label);
		assert_true(rec.goal[i] == INT32_MIN);
	}
	assert_int_equal(rec.n_events, 1);
	assert_string_equal(rec.events[0].detail, ev.detail);
	amb_recording_release(&rec);
}

/* Close right after open, many times: the writer never misses the stop (it
 * once could, and close then waited for ever). */
static void close_never_waits_for_ever(void **state)
{
	static struct amb_puppet p;
	struct amb_diag d = {0};
	int32_t goal[2] = {0, 0};
	char csv[300];
	(void)state;
	make_puppet(&p);
	snprintf(csv, sizeof csv, "%s/c.csv", tu_tmpdir());
	for (int k = 0; k < 500; k++) {
		struct amb_recorder *r = amb_recorder_open(csv, NULL, &p, &d);
		assert_non_null(r);
		amb_recorder_row(r, 0, goal, goal, NULL);
		assert_int_equal(amb_recorder_close(r), 0);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(rows_and_events_round_trip),
	    cmocka_unit_test(open_fails_cleanly),
	    cmocka_unit_test(staged_until_committed),
	    cmocka_unit_test(longest_lines_round_trip),
	    cmocka_unit_test(close_never_waits_for_ever),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
