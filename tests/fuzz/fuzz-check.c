/* SPDX-License-Identifier: MIT */
/*
 * Fuzz target: the checker on recordings of the largest width, 32 servos
 * with the longest labels, the recording and its events file split at the
 * first NUL byte. Whatever the rows and events say (gaps, silences, clamps,
 * faults, start positions), the check judges it or the reader rejects it,
 * never a crash. Each input is judged on its own and against itself.
 */
#include "ambler/check.h"

#include <stdint.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int range(const char *model, double *lo, double *hi, void *ctx)
{
	(void)model;
	(void)ctx;
	*lo = 0;
	*hi = 4095;
	return 0;
}

/* Labels of AMB_LABEL_MAX - 1 characters: "s01.abcdefghijklmnopqrstuvwxyz0". */
#define LONGEST_LABEL "s00.abcdefghijklmnopqrstuvwxyz0"
_Static_assert(sizeof LONGEST_LABEL == AMB_LABEL_MAX, "the corpus's labels are the longest");

static void make_puppet(struct amb_puppet *p)
{
	memset(p, 0, sizeof *p);
	p->rate_hz = 100;
	p->read_every = 1;
	p->n_servos = AMB_PUPPET_MAX_SERVOS;
	for (int i = 0; i < p->n_servos; i++) {
		struct amb_puppet_servo *s = &p->servo[i];
		s->id = i + 1;
		strcpy(s->model, "xl430");
		memcpy(s->label, LONGEST_LABEL, AMB_LABEL_MAX);
		s->label[1] = (char)('0' + (i + 1) / 10);
		s->label[2] = (char)('0' + (i + 1) % 10);
		s->n_terms = 1;
		s->term[0].joint = i % AMB_JOINTS;
		s->term[0].weight = 1;
		s->calib.n = 2;
		s->calib.pt[0].angle_deg = -90;
		s->calib.pt[0].ticks = 1024;
		s->calib.pt[1].angle_deg = 90;
		s->calib.pt[1].ticks = 3072;
		s->min_deg = -60;
		s->max_deg = 60;
		s->max_velocity_dps = 300;
		s->max_accel_dps2 = 5000;
	}
	amb_puppet_finish(p, range, NULL, NULL);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct amb_puppet p;
	static struct amb_check_report r;
	struct amb_recording rec;
	struct amb_check_opts o;
	struct amb_diag d;
	const char *text = (const char *)data, *nul = memchr(data, 0, size);
	size_t len = nul ? (size_t)(nul - text) : size;
	if (!p.n_servos)
		make_puppet(&p);
	if (amb_recording_parse(&rec, text, len, "rec", nul ? nul + 1 : NULL,
				nul ? size - len - 1 : 0, "events", &d) < 0)
		return 0;
	amb_check_defaults(&o);
	amb_check_run(&p, &rec, NULL, &o, &r, &d);
	/* the tightest options: every gap a stall, every deviation a failure */
	o.stall_periods = 1;
	o.tolerance_ticks = o.present_tolerance_ticks = 0;
	o.event_tolerance_s = 1e-9;
	o.allow_faults = 1;
	amb_check_run(&p, &rec, &rec, &o, &r, &d);
	amb_recording_release(&rec);
	return 0;
}
