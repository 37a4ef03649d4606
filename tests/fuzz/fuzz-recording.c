/* SPDX-License-Identifier: MIT */
/*
 * Fuzz target: a recording and its events file (split at the first NUL byte)
 * must either be rejected or judged by the checker, never crash it.
 */
#include "ambler/check.h"
#include "fixture.h"

#include <stdint.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void letter_label(char *s, int i)
{
	strcpy(s, i ? "b" : "a");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct amb_puppet p;
	static struct amb_check_report r;
	struct amb_recording rec;
	struct amb_check_opts o;
	struct amb_diag d;
	if (!p.n_servos)
		fuzz_make_puppet(&p, 2, letter_label);
	if (fuzz_parse_recording(&rec, data, size, &d) < 0)
		return 0;
	amb_check_defaults(&o);
	amb_check_run(&p, &rec, &rec, &o, &r, &d);
	amb_recording_release(&rec);
	return 0;
}
