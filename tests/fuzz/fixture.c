/* SPDX-License-Identifier: MIT */
#include "fixture.h"

#include <string.h>

static int range(const char *model, double *lo, double *hi, void *ctx)
{
	(void)model;
	(void)ctx;
	*lo = 0;
	*hi = 4095;
	return 0;
}

void fuzz_make_puppet(struct amb_puppet *p, int n, void (*label)(char *s, int i))
{
	memset(p, 0, sizeof *p);
	p->rate_hz = 100;
	p->read_every = 1;
	p->n_servos = n;
	for (int i = 0; i < p->n_servos; i++) {
		struct amb_puppet_servo *s = &p->servo[i];
		s->id = i + 1;
		strcpy(s->model, "xl430");
		label(s->label, i);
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

int fuzz_parse_recording(struct amb_recording *rec, const uint8_t *data, size_t size,
			 struct amb_diag *d)
{
	const char *text = (const char *)data, *nul = memchr(data, 0, size);
	size_t len = nul ? (size_t)(nul - text) : size;
	return amb_recording_parse(rec, text, len, "rec", nul ? nul + 1 : NULL,
				   nul ? size - len - 1 : 0, "events", d);
}
