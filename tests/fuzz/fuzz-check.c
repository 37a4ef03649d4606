/* SPDX-License-Identifier: MIT */
/*
 * Fuzz target: the checker on recordings of the largest width, 32 servos
 * with the longest labels, the recording and its events file split at the
 * first NUL byte. Whatever the rows and events say (gaps, silences, clamps,
 * faults, start positions), the check judges it or the reader rejects it,
 * never a crash. Each input is judged on its own and against itself.
 */
#include "ambler/check.h"
#include "fixture.h"

#include <stdint.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Labels of AMB_LABEL_MAX - 1 characters: "s01.abcdefghijklmnopqrstuvwxyz0". */
#define LONGEST_LABEL "s00.abcdefghijklmnopqrstuvwxyz0"
_Static_assert(sizeof LONGEST_LABEL == AMB_LABEL_MAX, "the corpus's labels are the longest");

static void longest_label(char *s, int i)
{
	memcpy(s, LONGEST_LABEL, AMB_LABEL_MAX);
	s[1] = (char)('0' + (i + 1) / 10);
	s[2] = (char)('0' + (i + 1) % 10);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct amb_puppet p;
	static struct amb_check_report r;
	struct amb_recording rec;
	struct amb_check_opts o;
	struct amb_diag d;
	if (!p.n_servos)
		fuzz_make_puppet(&p, AMB_PUPPET_MAX_SERVOS, longest_label);
	if (fuzz_parse_recording(&rec, data, size, &d) < 0)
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
