/* SPDX-License-Identifier: MIT */
/*
 * The OSC decoder of show control (osc.h) over arbitrary datagrams: it
 * refuses with a reason or decodes a control whose names end inside their
 * fields and whose values are finite; a decoded control, encoded again by
 * liblo, decodes to the same control. Bundles: at most the asked number of
 * messages, each one such control or refused with a reason, none due
 * before now or later than the limit ahead.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ambler/options.h"
#include "ambler/osc.h"

#if AMBLER_HAVE_LIBLO
#include <lo/lo.h>
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#if AMBLER_HAVE_LIBLO
/* The control m again, as a show controller would send it. */
static void round_trip(const struct amb_osc_msg *m)
{
	static char buf[AMB_OSC_DATAGRAM_MAX];
	struct amb_osc_msg again;
	lo_message msg = lo_message_new();
	size_t len;
	if (!msg)
		abort();
	if (m->kind == AMB_OSC_SHOW || m->kind == AMB_OSC_PRESET || m->kind == AMB_OSC_GAIT_NAME)
		lo_message_add_string(msg, m->text);
	else
		lo_message_add_double(msg, m->value);
	len = lo_message_length(msg, m->path);
	if (len > sizeof buf || !lo_message_serialise(msg, m->path, buf, &len))
		abort();
	lo_message_free(msg);
	if (amb_osc_parse(buf, len, &again) != 0 || again.kind != m->kind ||
	    strcmp(again.text, m->text) || strcmp(again.param, m->param) || again.value != m->value)
		abort();
}
#endif

/* One decoded message: refused with a reason, or a sound control. */
static void check_msg(const struct amb_osc_msg *mp, int rc)
{
	const struct amb_osc_msg m = *mp;
	if (rc < 0) {
		if (m.kind != AMB_OSC_REFUSED || !m.why || !*m.why)
			abort();
		return;
	}
	if (rc != 0 || m.kind < AMB_OSC_SHOW || m.kind > AMB_OSC_STATUS || m.why ||
	    !memchr(m.path, '\0', sizeof m.path) || !memchr(m.text, '\0', sizeof m.text) ||
	    !memchr(m.param, '\0', sizeof m.param) || !isfinite(m.value) || m.path[0] != '/')
		abort();
	if ((m.kind == AMB_OSC_SHOW || m.kind == AMB_OSC_PRESET || m.kind == AMB_OSC_GAIT_NAME) &&
	    !m.text[0])
		abort();
#if AMBLER_HAVE_LIBLO
	round_trip(&m);
#endif
}

static void one(const uint8_t *data, size_t size)
{
	static struct amb_osc_msg m, out[AMB_OSC_BUNDLE_MAX];
	const int64_t now = (int64_t)1800000000 * 1000000000;
	int64_t due[AMB_OSC_BUNDLE_MAX];
	int n;
	check_msg(&m, amb_osc_parse(data, size, &m));
	n = amb_osc_parse_datagram(data, size, now, out, due, AMB_OSC_BUNDLE_MAX);
	if (n < 0) {
		check_msg(&out[0], -1);
		return;
	}
	if (n > AMB_OSC_BUNDLE_MAX)
		abort();
	for (int i = 0; i < n; i++) {
		check_msg(&out[i], out[i].kind == AMB_OSC_REFUSED ? -1 : 0);
		if (due[i] < now || due[i] > now + (int64_t)AMB_OSC_AHEAD_MAX_S * 1000000000)
			abort();
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	one(data, size);
	/* OSC is in units of 4 bytes: most cuts and inserts break that, so also the
	 * input cut to whole units, which reaches the type tags and arguments */
	if (size % 4)
		one(data, size & ~(size_t)3);
	return 0;
}
