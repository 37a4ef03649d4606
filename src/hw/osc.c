/* SPDX-License-Identifier: MIT */
/*
 * Show control over OSC (osc.h): liblo decodes and encodes the messages;
 * bundles are taken apart here (liblo's server would dispatch them, but on
 * its own socket and clock). The socket is ambler's own, read with
 * recvfrom(): the source address is known and checked before a byte is
 * parsed, at most one datagram is read a call, and the live run and the
 * fuzz target go through one decoder.
 */
#include "ambler/osc.h"

#include <arpa/inet.h>
#include <errno.h>
#include <lo/lo.h>
#include <math.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

/* Messages of bundles held for their time; their turn takes a bundle's more. */
#define QUEUE_MAX 64

struct amb_osc {
	int fd, port;
	struct amb_puppet_osc c;
	uint32_t reply_addr; /* host order; 0: the sender's */
	int nq;
	struct {
		struct amb_osc_msg m;
		int64_t due_ns;
	} q[QUEUE_MAX + AMB_OSC_BUNDLE_MAX];
};

/* The addresses: each with what it asks for and the parameter it sets. */
/* clang-format off */
static const struct {
	const char *path;
	int kind;
	const char *param;
} addresses[] = {
    {"/ambler/show", AMB_OSC_SHOW, NULL},
    {"/ambler/preset", AMB_OSC_PRESET, NULL},
    {"/ambler/gait", AMB_OSC_PARAM, "gait"},
    {"/ambler/weight", AMB_OSC_PARAM, "weight"},
    {"/ambler/age", AMB_OSC_PARAM, "age"},
    {"/ambler/speed", AMB_OSC_PARAM, "speed-multiplier"},
    {"/ambler/stop", AMB_OSC_STOP, NULL},
    {"/ambler/start", AMB_OSC_START, NULL},
    {"/ambler/next", AMB_OSC_NEXT, NULL},
    {"/ambler/status", AMB_OSC_STATUS, NULL},
};
/* clang-format on */

static int refuse(struct amb_osc_msg *m, const char *why)
{
	m->kind = AMB_OSC_REFUSED;
	m->why = why;
	return -1;
}

/*
 * A number of any of OSC's numeric types (i f d h), or -1. Read with memcpy():
 * OSC arguments are 4-byte aligned, lo_arg (a union with doubles) is not.
 */
static int number(char type, const lo_arg *a, double *v)
{
	int32_t i;
	float f;
	double d;
	int64_t h;
	switch (type) {
	case LO_INT32:
		memcpy(&i, a, sizeof i);
		*v = i;
		return 0;
	case LO_FLOAT:
		memcpy(&f, a, sizeof f);
		*v = f;
		return 0;
	case LO_DOUBLE:
		memcpy(&d, a, sizeof d);
		*v = d;
		return 0;
	case LO_INT64:
		memcpy(&h, a, sizeof h);
		*v = (double)h;
		return 0;
	default:
		return -1;
	}
}

/* What the message asks, from its address and arguments (types: their tags). */
static int decode(const char *types, lo_arg **argv, int kind, const char *param,
		  struct amb_osc_msg *m)
{
	size_t n = strlen(types);
	if (kind == AMB_OSC_SHOW || kind == AMB_OSC_PRESET ||
	    (kind == AMB_OSC_PARAM && !strcmp(param, "gait") && n == 1 &&
	     (types[0] == LO_STRING || types[0] == LO_SYMBOL))) {
		const char *s;
		if (n != 1 || (types[0] != LO_STRING && types[0] != LO_SYMBOL))
			return refuse(m, "expected one string (type tag s)");
		s = (const char *)argv[0]; /* not &argv[0]->s: see number() */
		if (!*s)
			return refuse(m, "an empty name");
		if (strlen(s) >= sizeof m->text)
			return refuse(m, "the name is too long");
		memcpy(m->text, s, strlen(s) + 1);
		m->kind = kind == AMB_OSC_PARAM ? AMB_OSC_GAIT_NAME : kind;
		return 0;
	}
	if (kind == AMB_OSC_PARAM) {
		if (n != 1 || number(types[0], argv[0], &m->value) < 0)
			return refuse(m, "expected one number (type tag f or i)");
		if (!isfinite(m->value))
			return refuse(m, "not a finite number");
		snprintf(m->param, sizeof m->param, "%s", param);
		m->kind = kind;
		return 0;
	}
	/* a trigger: no argument, or a button's one number (0: its release) */
	m->value = 1;
	if (n > 1 || (n == 1 && number(types[0], argv[0], &m->value) < 0))
		return refuse(m, "expected no argument, or one number");
	if (!isfinite(m->value))
		return refuse(m, "not a finite number");
	m->kind = kind;
	return 0;
}

int amb_osc_parse(const void *data, size_t size, struct amb_osc_msg *m)
{
	/* liblo wants its input writable; it works on a copy of the datagram */
	_Alignas(8) char buf[AMB_OSC_DATAGRAM_MAX];
	lo_message msg;
	int res = 0, rc, kind = -1;
	const char *param = NULL;
	m->kind = AMB_OSC_REFUSED;
	m->why = NULL;
	m->path[0] = m->param[0] = m->text[0] = '\0';
	m->value = 0;
	if (size > sizeof buf)
		return refuse(m, "longer than 1024 bytes");
	if (size >= 8 && !memcmp(data, "#bundle", 8))
		return refuse(m, "a bundle where one message was expected");
	if (size < 4 || ((const char *)data)[0] != '/')
		return refuse(m, "not an OSC message");
	memcpy(buf, data, size);
	msg = lo_message_deserialise(buf, size, &res);
	if (!msg)
		return refuse(m, "not an OSC message");
	snprintf(m->path, sizeof m->path, "%.*s", (int)sizeof m->path - 1,
		 buf); /* deserialise checked its end */
	for (size_t i = 0; i < sizeof addresses / sizeof addresses[0]; i++)
		if (!strcmp(buf, addresses[i].path)) {
			kind = addresses[i].kind;
			param = addresses[i].param;
		}
	if (kind < 0)
		rc = refuse(m, "unknown address");
	else
		rc = decode(lo_message_get_types(msg), lo_message_get_argv(msg), kind, param, m);
	lo_message_free(msg);
	return rc;
}

static uint32_t be32(const uint8_t *p)
{
	return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* Seconds from the NTP epoch (1900), which OSC time tags count from, to the Unix one. */
#define NTP_UNIX_S 2208988800u

struct bundle_walk {
	int64_t now_ns;
	struct amb_osc_msg *out;
	int64_t *due;
	int max, n;
	const char *why;
};

static int bad(struct bundle_walk *w, const char *why)
{
	w->why = why;
	return -1;
}

/* One bundle at p (size bytes, starting "#bundle"), its messages to w; -1 with w->why. */
static int walk_bundle(struct bundle_walk *w, const uint8_t *p, size_t size, int64_t outer_due,
		       int depth)
{
	uint32_t sec, frac;
	int64_t due = outer_due;
	size_t at = 16;
	if (depth > AMB_OSC_BUNDLE_DEPTH)
		return bad(w, "bundles nested too deep");
	if (size < 16 || size % 4 || memcmp(p, "#bundle", 8))
		return bad(w, "a malformed bundle");
	sec = be32(p + 8);
	frac = be32(p + 12);
	if (sec || frac != 1) { /* 1: immediately */
		int64_t tag_ns = ((int64_t)sec - NTP_UNIX_S) * 1000000000 +
				 (int64_t)(((uint64_t)frac * 1000000000u) >> 32);
		if (tag_ns > w->now_ns + (int64_t)AMB_OSC_AHEAD_MAX_S * 1000000000)
			return bad(w, "a bundle timed more than 60 s ahead");
		if (tag_ns > due)
			due = tag_ns;
	}
	while (at < size) {
		uint32_t n;
		if (size - at < 4)
			return bad(w, "a malformed bundle");
		n = be32(p + at);
		at += 4;
		if (!n || n % 4 || n > size - at)
			return bad(w, "a malformed bundle (an element's size)");
		if (n >= 8 && !memcmp(p + at, "#bundle", 8)) {
			if (walk_bundle(w, p + at, n, due, depth + 1) < 0)
				return -1;
		} else {
			if (w->n == w->max)
				return bad(w, "a bundle of more than 16 messages");
			amb_osc_parse(p + at, n, &w->out[w->n]); /* a refused one says why itself */
			w->due[w->n++] = due;
		}
		at += n;
	}
	return 0;
}

int amb_osc_parse_datagram(const void *data, size_t size, int64_t now_ns,
			   struct amb_osc_msg *out, int64_t *due_ns, int max)
{
	struct bundle_walk w = {now_ns, out, due_ns, max, 0, NULL};
	if (max < 1) {
		errno = EINVAL;
		return -1;
	}
	if (size < 8 || memcmp(data, "#bundle", 8)) {
		amb_osc_parse(data, size, &out[0]);
		due_ns[0] = now_ns;
		return 1;
	}
	if (size > AMB_OSC_DATAGRAM_MAX)
		return refuse(&out[0], "longer than 1024 bytes");
	if (walk_bundle(&w, data, size, now_ns, 1) < 0) {
		out[0].path[0] = out[0].param[0] = out[0].text[0] = '\0';
		out[0].value = 0;
		return refuse(&out[0], w.why);
	}
	return w.n;
}

int amb_osc_allowed(const struct amb_puppet_osc *c, uint32_t addr)
{
	if (!c->n_allow)
		return addr >> 24 == 127;
	for (int i = 0; i < c->n_allow; i++) {
		uint32_t mask = c->allow_bits[i] ? ~(uint32_t)0 << (32 - c->allow_bits[i]) : 0;
		if ((addr & mask) == c->allow_addr[i])
			return 1;
	}
	return 0;
}

struct amb_osc *amb_osc_open(const struct amb_puppet_osc *c, struct amb_diag *d)
{
	struct amb_osc *o = calloc(1, sizeof *o);
	struct sockaddr_in sa = {.sin_family = AF_INET};
	socklen_t len = sizeof sa;
	const char *listen = c->listen[0] ? c->listen : "127.0.0.1";
	struct in_addr reply;
	int e;
	if (!o) {
		amb_diag_set(d, NULL, 0, errno, "osc: out of memory");
		return NULL;
	}
	o->c = *c;
	o->fd = -1;
	if (c->reply_host[0]) {
		if (inet_pton(AF_INET, c->reply_host, &reply) != 1) {
			amb_diag_set(d, NULL, 0, EINVAL,
				     "osc: reply_host '%s' is not an IPv4 address", c->reply_host);
			free(o);
			return NULL;
		}
		o->reply_addr = ntohl(reply.s_addr);
	}
	if (inet_pton(AF_INET, listen, &sa.sin_addr) != 1) {
		amb_diag_set(d, NULL, 0, EINVAL, "osc: listen '%s' is not an IPv4 address", listen);
		free(o);
		return NULL;
	}
	sa.sin_port = htons((uint16_t)c->port);
	o->fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
	if (o->fd < 0 || bind(o->fd, (struct sockaddr *)&sa, sizeof sa) < 0 ||
	    getsockname(o->fd, (struct sockaddr *)&sa, &len) < 0) {
		e = errno;
		amb_diag_set(d, NULL, 0, e, "osc: cannot listen on %s:%d: %s", listen, c->port,
			     strerror(e));
		if (o->fd >= 0)
			close(o->fd);
		free(o);
		errno = e;
		return NULL;
	}
	o->port = ntohs(sa.sin_port);
	return o;
}

void amb_osc_close(struct amb_osc *o)
{
	if (!o)
		return;
	close(o->fd);
	free(o);
}

int amb_osc_port(const struct amb_osc *o)
{
	return o->port;
}

static int64_t realtime_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_REALTIME, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* The earliest queued message that is due by now_ns (the first to come of equals) into m. */
static int take_due(struct amb_osc *o, int64_t now_ns, struct amb_osc_msg *m)
{
	int best = -1;
	for (int i = 0; i < o->nq; i++)
		if (o->q[i].due_ns <= now_ns && (best < 0 || o->q[i].due_ns < o->q[best].due_ns))
			best = i;
	if (best < 0)
		return 0;
	*m = o->q[best].m;
	memmove(&o->q[best], &o->q[best + 1], (size_t)(o->nq - best - 1) * sizeof o->q[0]);
	o->nq--;
	return 1;
}

/* The datagram's source, which m has, to each message it carried. */
static void from_of(struct amb_osc_msg *msg, const struct amb_osc_msg *m)
{
	msg->from_allowed = m->from_allowed;
	memcpy(msg->from, m->from, sizeof msg->from);
	msg->from_addr = m->from_addr;
	msg->from_port = m->from_port;
}

int amb_osc_take(struct amb_osc *o, struct amb_osc_msg *m)
{
	_Alignas(8) char buf[AMB_OSC_DATAGRAM_MAX + 1];
	struct amb_osc_msg got[AMB_OSC_BUNDLE_MAX];
	int64_t due[AMB_OSC_BUNDLE_MAX], now = realtime_ns();
	struct sockaddr_in from;
	socklen_t len = sizeof from;
	char addr[INET_ADDRSTRLEN];
	ssize_t n;
	int k, held = 0;
	if (take_due(o, now, m))
		return 1;
	n = recvfrom(o->fd, buf, sizeof buf, MSG_DONTWAIT | MSG_TRUNC, (struct sockaddr *)&from,
		     &len);
	if (n < 0)
		return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR ? 0 : -1;
	m->from_addr = from.sin_family == AF_INET ? ntohl(from.sin_addr.s_addr) : 0;
	m->from_port = from.sin_family == AF_INET ? ntohs(from.sin_port) : 0;
	if (!inet_ntop(AF_INET, &from.sin_addr, addr, sizeof addr))
		snprintf(addr, sizeof addr, "?");
	snprintf(m->from, sizeof m->from, "%s:%u", addr, (unsigned)m->from_port);
	m->from_allowed = from.sin_family == AF_INET && amb_osc_allowed(&o->c, m->from_addr);
	if (!m->from_allowed) {
		m->path[0] = m->param[0] = m->text[0] = '\0';
		refuse(m, "source not allowed (osc.allow)");
		return 1;
	}
	/* MSG_TRUNC: n is the datagram's whole length */
	k = amb_osc_parse_datagram(buf, (size_t)n, now, got, due, AMB_OSC_BUNDLE_MAX);
	/*
	 * Only messages held for a time ahead count against the hold: take_due()
	 * found nothing due in it, so what is due now is this datagram's alone
	 * and goes through at once, however full the hold.
	 */
	for (int i = 0; i < k; i++)
		held += due[i] > now;
	if (o->nq + held > QUEUE_MAX) {
		k = -1;
		got[0].path[0] = '\0';
		refuse(&got[0], "too many bundled messages waiting for their time");
	}
	if (k < 0) {
		from_of(&got[0], m);
		*m = got[0];
		return 1;
	}
	for (int i = 0; i < k; i++) {
		from_of(&got[i], m);
		o->q[o->nq].m = got[i];
		o->q[o->nq++].due_ns = due[i];
	}
	return take_due(o, now, m);
}

/* m's sender, or the configured reply address; the message from the listening socket. */
static int send_reply(struct amb_osc *o, const struct amb_osc_msg *m, const char *path,
		      lo_message msg)
{
	struct sockaddr_in to = {.sin_family = AF_INET};
	size_t len = 0;
	void *bytes;
	ssize_t n;
	if (!m->from_allowed) {
		lo_message_free(msg);
		errno = EPERM; /* nothing goes back to a source that was refused */
		return -1;
	}
	to.sin_addr.s_addr = htonl(o->reply_addr ? o->reply_addr : m->from_addr);
	to.sin_port = htons(o->c.reply_port ? (uint16_t)o->c.reply_port : m->from_port);
	bytes = lo_message_serialise(msg, path, NULL, &len);
	lo_message_free(msg);
	if (!bytes) {
		errno = ENOMEM;
		return -1;
	}
	n = sendto(o->fd, bytes, len, MSG_DONTWAIT, (struct sockaddr *)&to, sizeof to);
	free(bytes);
	return n == (ssize_t)len ? 0 : -1;
}

int amb_osc_reply_status(struct amb_osc *o, const struct amb_osc_msg *m,
			 const struct amb_osc_status *st)
{
	lo_message msg = lo_message_new();
	if (!msg) {
		errno = ENOMEM;
		return -1;
	}
	lo_message_add_string(msg, st->show ? st->show : "");
	lo_message_add_string(msg, st->step ? st->step : "");
	lo_message_add_float(msg, (float)st->gait);
	lo_message_add_float(msg, (float)st->weight);
	lo_message_add_float(msg, (float)st->age);
	lo_message_add_float(msg, (float)st->speed);
	lo_message_add_int32(msg, (int32_t)(st->faults > INT32_MAX ? INT32_MAX : st->faults));
	lo_message_add_int32(msg, (int32_t)(st->refused > INT32_MAX ? INT32_MAX : st->refused));
	return send_reply(o, m, "/ambler/status", msg);
}

int amb_osc_reply_error(struct amb_osc *o, const struct amb_osc_msg *m, const char *why)
{
	lo_message msg = lo_message_new();
	if (!msg) {
		errno = ENOMEM;
		return -1;
	}
	lo_message_add_string(msg, m->path);
	lo_message_add_string(msg, why ? why : "");
	return send_reply(o, m, "/ambler/error", msg);
}
