/* SPDX-License-Identifier: MIT */
/* Show control over OSC when ambler is built without liblo: it says so. */
#include "ambler/options.h"

#if !AMBLER_HAVE_LIBLO
#include "ambler/osc.h"

#include <errno.h>

static const char built_without[] = "ambler was built without liblo (Debian: liblo-dev)";

int amb_osc_parse(const void *data, size_t size, struct amb_osc_msg *m)
{
	(void)data;
	(void)size;
	m->kind = AMB_OSC_REFUSED;
	m->why = built_without;
	return -1;
}

int amb_osc_parse_datagram(const void *data, size_t size, int64_t now_ns,
			   struct amb_osc_msg *out, int64_t *due_ns, int max)
{
	(void)now_ns;
	(void)due_ns;
	(void)max;
	return amb_osc_parse(data, size, out);
}

int amb_osc_allowed(const struct amb_puppet_osc *c, uint32_t addr)
{
	(void)c;
	(void)addr;
	return 0;
}

struct amb_osc *amb_osc_open(const struct amb_puppet_osc *c, struct amb_diag *d)
{
	(void)c;
	amb_diag_set(d, NULL, 0, AMB_ENOTSUP, "osc: %s", built_without);
	return NULL;
}

void amb_osc_close(struct amb_osc *o)
{
	(void)o;
}

/* No server is ever opened, so the rest is never reached. */
int amb_osc_port(const struct amb_osc *o)
{
	(void)o;
	return 0;
}

int amb_osc_take(struct amb_osc *o, struct amb_osc_msg *m)
{
	(void)o;
	(void)m;
	return 0;
}

int amb_osc_reply_status(struct amb_osc *o, const struct amb_osc_msg *m,
			 const struct amb_osc_status *st)
{
	(void)o;
	(void)m;
	(void)st;
	errno = AMB_ENOTSUP;
	return -1;
}

int amb_osc_reply_error(struct amb_osc *o, const struct amb_osc_msg *m, const char *why)
{
	(void)o;
	(void)m;
	(void)why;
	errno = AMB_ENOTSUP;
	return -1;
}
#else
/* Built with liblo: src/hw/osc.c is the server. */
typedef int amb_osc_none_unused;
#endif
