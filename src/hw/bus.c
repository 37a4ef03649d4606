/* SPDX-License-Identifier: MIT */
/* The bus layer: transactions over a transport, timeouts, retries, counters, faults. */
#include "ambler/bus.h"
#include "ambler/options.h"
#include "ambler/ports.h"
#include "ambler/sim.h"
#include "proto-internal.h"
#include "transport.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BUS_IDS 256
#define BUS_RX_MAX (AMB_PACKET_MAX * 4)

static const struct amb_transport_ops *const transports[] = {
    &amb_transport_sim,
    &amb_transport_pty,
#if AMBLER_HAVE_SERIALPORT
    &amb_transport_serial,
#endif
};

const struct amb_transport_ops *amb_transport_find(const char *name)
{
	for (size_t i = 0; name && i < sizeof transports / sizeof transports[0]; i++)
		if (!strcmp(transports[i]->name, name))
			return transports[i];
	errno = ENOENT;
	return NULL;
}

const char *amb_transport_default(void)
{
	return AMBLER_HAVE_SERIALPORT ? "serial" : "pty";
}

int amb_bus_echo_from_name(const char *name, int *out)
{
	static const char *const names[] = {"auto", "on", "off"};
	for (int i = 0; name && i < 3; i++)
		if (!strcmp(name, names[i])) {
			*out = i;
			return 0;
		}
	errno = EINVAL;
	return -1;
}

const char *amb_bus_echo_name(int echo)
{
	return echo == AMB_ECHO_ON ? "on" : echo == AMB_ECHO_OFF ? "off" : "auto";
}

const struct amb_transport_ops *amb_transport_at(size_t i)
{
	return i < sizeof transports / sizeof transports[0] ? transports[i] : NULL;
}

struct bus_servo {
	uint8_t id;
	const struct amb_model *model;
	uint32_t return_delay_us;
};

struct amb_bus {
	const struct amb_proto *proto;
	const struct amb_transport_ops *ops;
	void *link;
	uint32_t baud;
	uint32_t margin_us;
	int64_t return_delay_cfg;
	uint32_t return_delay_max_us; /* for ids not added (scan) */
	unsigned retries;
	int fast_read;
	int per_servo_read; /* no sync read on this protocol's servos */
	int echo;	    /* enum amb_bus_echo; auto until the first frame tells */
	int echo_cfg;	    /* what was asked for: a reopened adapter may differ */
	int64_t margin_cfg;
	int gone;	    /* the port went away (unplugged): no I/O until reopened */
	char port[256];	    /* the name given: a path or a USB identity */
	char path[320];	    /* the device it named when last opened */

	struct bus_servo servo[BUS_IDS];
	int n;
	int index_of[BUS_IDS];

	struct amb_bus_servo_stats stats[BUS_IDS];
	uint8_t alarm_seen[BUS_IDS];
	uint8_t skip[BUS_IDS]; /* by index: left out of cyclic reads */
	uint64_t deadline_us;  /* end of this cycle's bus time, 0: none */
	uint64_t line_free_us; /* when the frames sent so far have all left the wire */
	int turn;	       /* who goes first in second tries, moving round */
	struct amb_bus_totals totals;

	uint8_t rx[BUS_RX_MAX];
	size_t rxn;
	/*
	 * Bytes of an old transaction may still come in: after a timeout, noise,
	 * a failed write or a (re)open. Only then does a new frame flush the
	 * input first; a cycle whose replies all came in clean costs no flush.
	 */
	int stale;
	uint8_t tx[AMB_PACKET_MAX];
	struct amb_packet pkt;
	/* a fast sync read's corrupt reply, kept for the pieces that are whole */
	uint8_t bad[AMB_PACKET_MAX];
	size_t badn;
	int keep_bad;

	struct amb_bus_fault *ring;
	size_t ring_cap, ring_head, ring_len;
	uint64_t lost;
};

int amb_baud_check(long baud)
{
	if (baud < AMB_BAUD_MIN || baud > AMB_BAUD_MAX) {
		errno = EINVAL;
		return -1;
	}
	return 0;
}

void amb_bus_config_init(struct amb_bus_config *c)
{
	memset(c, 0, sizeof *c);
	c->transport = amb_transport_default();
	c->baud = 1000000;
	c->margin_us = -1;
	c->return_delay_us = -1;
	c->retries = 2;
	c->fault_ring = 256;
}

static uint32_t model_return_delay_us(const struct amb_model *m)
{
	return (uint32_t)m->return_delay_default * m->return_delay_unit_us;
}

struct amb_bus *amb_bus_open(const struct amb_bus_config *c)
{
	const struct amb_proto *p = amb_proto_find(c->protocol);
	const struct amb_transport_ops *ops;
	struct amb_bus *b;
	const struct amb_model *m;
	int e;

	if (!p)
		return NULL;
	ops = amb_transport_find(c->transport ? c->transport : amb_transport_default());
	if (!ops)
		return NULL;
	if (amb_baud_check((long)c->baud) < 0)
		return NULL;
	b = calloc(1, sizeof *b);
	if (!b)
		return NULL;
	b->proto = p;
	b->ops = ops;
	b->baud = c->baud;
	b->margin_us = c->margin_us < 0 ? ops->margin_us : (uint32_t)c->margin_us;
	b->return_delay_cfg = c->return_delay_us;
	b->retries = c->retries;
	b->fast_read = !c->no_fast_read && p->supports(AMB_INST_FAST_SYNC_READ);
	/* Protocol 1.0 has no sync read (its servo here, the AX-12A, not even bulk read) */
	b->per_servo_read = !p->supports(AMB_INST_SYNC_READ);
	/*
	 * The in-process chain has no adapter, so auto is off there, unless it
	 * plays an echoing one (amb_sim_set_echo()): then the first frame tells,
	 * as on a real port.
	 */
	b->echo = c->echo;
	if (!strcmp(ops->name, "sim") && c->echo == AMB_ECHO_AUTO &&
	    !(c->transport_arg && amb_sim_echo(c->transport_arg)))
		b->echo = AMB_ECHO_OFF;
	for (size_t i = 0; (m = amb_model_at(i)); i++)
		if (!strcmp(m->protocol, p->name) &&
		    model_return_delay_us(m) > b->return_delay_max_us)
			b->return_delay_max_us = model_return_delay_us(m);
	if (c->return_delay_us >= 0)
		b->return_delay_max_us = (uint32_t)c->return_delay_us;
	for (int i = 0; i < BUS_IDS; i++)
		b->index_of[i] = -1;
	b->ring_cap = c->fault_ring ? c->fault_ring : 1;
	b->ring = calloc(b->ring_cap, sizeof *b->ring);
	if (!b->ring)
		goto fail;
	b->echo_cfg = c->echo;
	b->margin_cfg = c->margin_us;
	if (c->port && strcmp(ops->name, "sim")) {
		/* a USB identity names whichever node the adapter has now */
		if ((size_t)snprintf(b->port, sizeof b->port, "%s", c->port) >= sizeof b->port) {
			errno = ENAMETOOLONG;
			goto fail;
		}
		if (amb_port_resolve(c->port, b->path, sizeof b->path, NULL) < 0)
			goto fail;
	}
	b->stale = 1;
	b->link = ops->open(b->path[0] ? b->path : c->port, c->baud, c->transport_arg,
			    c->pace ? AMB_TRANSPORT_PACE : 0);
	if (!b->link)
		goto fail;
	if (c->margin_us < 0 && ops->link_margin_us)
		b->margin_us = ops->link_margin_us(b->link);
	return b;
fail:
	e = errno;
	free(b->ring);
	free(b);
	errno = e;
	return NULL;
}

void amb_bus_close(struct amb_bus *b)
{
	if (!b)
		return;
	b->ops->close(b->link);
	free(b->ring);
	free(b);
}

const struct amb_proto *amb_bus_proto(const struct amb_bus *b)
{
	return b->proto;
}

uint64_t amb_bus_now_us(const struct amb_bus *b)
{
	return b->ops->now_us(b->link);
}

int amb_bus_add(struct amb_bus *b, int id, const char *model)
{
	const struct amb_model *m = amb_model_find(model ? model : "");
	struct bus_servo *s;
	if (!m)
		return -1;
	if (strcmp(m->protocol, b->proto->name)) {
		errno = AMB_EINCONSISTENT;
		return -1;
	}
	if (id < 0 || id > b->proto->max_id) {
		errno = EINVAL;
		return -1;
	}
	if (b->index_of[id] >= 0) {
		errno = EEXIST;
		return -1;
	}
	s = &b->servo[b->n];
	s->id = (uint8_t)id;
	s->model = m;
	s->return_delay_us =
	    b->return_delay_cfg >= 0 ? (uint32_t)b->return_delay_cfg : model_return_delay_us(m);
	b->index_of[id] = b->n;
	return b->n++;
}

int amb_bus_count(const struct amb_bus *b)
{
	return b->n;
}

int amb_bus_id(const struct amb_bus *b, int i)
{
	return i >= 0 && i < b->n ? b->servo[i].id : -1;
}

uint32_t amb_bus_timeout_us(const struct amb_bus *b, size_t reply_bytes, unsigned nreplies,
			    uint32_t return_delay_us)
{
	uint64_t wire = ((uint64_t)reply_bytes * 10u * 1000000u + b->baud - 1) / b->baud;
	uint64_t t = wire + (uint64_t)nreplies * return_delay_us + b->margin_us;
	return t > UINT32_MAX ? UINT32_MAX : (uint32_t)t;
}

static uint32_t return_delay_of(const struct amb_bus *b, int id)
{
	if (id >= 0 && id < BUS_IDS && b->index_of[id] >= 0)
		return b->servo[b->index_of[id]].return_delay_us;
	return b->return_delay_max_us;
}

/* ---- faults ---- */

static void fault(struct amb_bus *b, int id, enum amb_bus_fault_kind kind, uint32_t detail)
{
	struct amb_bus_fault *f;
	if (b->ring_len == b->ring_cap) {
		b->lost++;
		return;
	}
	f = &b->ring[(b->ring_head + b->ring_len++) % b->ring_cap];
	f->t_us = b->ops->now_us(b->link);
	f->id = id;
	f->kind = kind;
	f->detail = detail;
}

/*
 * What read and write say once the device is gone (a USB adapter unplugged,
 * the far end of a pty closed): EIO from the tty layer, ENXIO or ENODEV
 * from the driver.
 */
static int port_gone(int err)
{
	return err == EIO || err == ENXIO || err == ENODEV;
}

/* A transport call failed with err: a gone port is lost once, recorded, ENODEV from then on. */
static int link_failed(struct amb_bus *b, int err)
{
	b->stale = 1;
	if (port_gone(err) && !b->gone) {
		b->gone = 1;
		fault(b, -1, AMB_FAULT_LOST, (uint32_t)err);
	}
	errno = b->gone ? ENODEV : err;
	return -1;
}

static ssize_t link_read(struct amb_bus *b, uint8_t *buf, size_t n, uint32_t timeout_us)
{
	ssize_t r = b->ops->read(b->link, buf, n, timeout_us);
	return r < 0 ? link_failed(b, errno) : r;
}

int amb_bus_lost(const struct amb_bus *b)
{
	return b->gone;
}

const char *amb_bus_port(const struct amb_bus *b)
{
	return b->port;
}

const char *amb_bus_path(const struct amb_bus *b)
{
	return b->path;
}

int amb_bus_reopen(struct amb_bus *b)
{
	char path[sizeof b->path];
	const struct amb_transport_ops *ops = b->ops;
	void *link;
	if (!b->port[0]) {
		errno = AMB_ENOTSUP; /* the in-process chain cannot be unplugged */
		return -1;
	}
	if (amb_port_resolve(b->port, path, sizeof path, NULL) < 0)
		return -1;
	link = ops->open(path, b->baud, NULL, 0);
	if (!link)
		return -1;
	ops->close(b->link);
	b->link = link;
	snprintf(b->path, sizeof b->path, "%s", path);
	b->gone = 0;
	b->rxn = 0;
	b->stale = 1;
	b->echo = b->echo_cfg; /* it may be another adapter: auto asks again */
	b->margin_us = b->margin_cfg < 0 ? ops->margin_us : (uint32_t)b->margin_cfg;
	if (b->margin_cfg < 0 && ops->link_margin_us)
		b->margin_us = ops->link_margin_us(b->link);
	memset(b->alarm_seen, 0, sizeof b->alarm_seen);
	return 0;
}

int amb_bus_fault_pop(struct amb_bus *b, struct amb_bus_fault *f)
{
	if (!b->ring_len)
		return 0;
	*f = b->ring[b->ring_head];
	b->ring_head = (b->ring_head + 1) % b->ring_cap;
	b->ring_len--;
	return 1;
}

uint64_t amb_bus_faults_lost(const struct amb_bus *b)
{
	return b->lost;
}

const char *amb_bus_fault_name(enum amb_bus_fault_kind kind)
{
	switch (kind) {
	case AMB_FAULT_TIMEOUT:
		return "timeout";
	case AMB_FAULT_CORRUPT:
		return "corrupt";
	case AMB_FAULT_STATUS:
		return "status";
	case AMB_FAULT_HWERR:
		return "hwerr";
	case AMB_FAULT_UNEXPECTED:
		return "unexpected";
	case AMB_FAULT_ECHO:
		return "echo";
	case AMB_FAULT_LOST:
		return "lost";
	}
	return "unknown";
}

int amb_bus_stats(const struct amb_bus *b, int id, struct amb_bus_servo_stats *st)
{
	if (id < 0 || id >= BUS_IDS) {
		errno = EINVAL;
		return -1;
	}
	*st = b->stats[id];
	return 0;
}

void amb_bus_totals(const struct amb_bus *b, struct amb_bus_totals *t)
{
	*t = b->totals;
}

int amb_bus_echo(const struct amb_bus *b)
{
	return b->echo;
}

/* ---- status error bytes ---- */

static int error_number(const struct amb_bus *b)
{
	return (b->proto->caps & AMB_PROTO_ERROR_NUMBER) != 0;
}

static int ping_model(const struct amb_bus *b)
{
	return (b->proto->caps & AMB_PROTO_PING_MODEL) != 0;
}

/* Bits that mean "the servo's alarm is up" (it still did what was asked). */
static uint8_t alarm_bits(const struct amb_bus *b, uint8_t error)
{
	if (error_number(b))
		return error & AMB_DXL2_ERR_ALERT;
	return error & (AMB_DXL1_ERR_VOLTAGE | AMB_DXL1_ERR_OVERHEAT | AMB_DXL1_ERR_OVERLOAD);
}

/* Bits that mean "the servo refused the instruction". */
static uint8_t refusal_bits(const struct amb_bus *b, uint8_t error)
{
	if (error_number(b))
		return error & 0x7F;
	return error & (AMB_DXL1_ERR_ANGLE | AMB_DXL1_ERR_RANGE | AMB_DXL1_ERR_CHECKSUM |
			AMB_DXL1_ERR_INSTRUCTION);
}

/* Count and record a status error byte; returns 0 when the reply's data may be used. */
static int note_status(struct amb_bus *b, int id, uint8_t error)
{
	struct amb_bus_servo_stats *st = &b->stats[id];
	uint8_t alarm = alarm_bits(b, error);
	st->last_error = error;
	if (alarm && !b->alarm_seen[id])
		fault(b, id, AMB_FAULT_HWERR, error);
	b->alarm_seen[id] = alarm;
	if (refusal_bits(b, error)) {
		st->status_errors++;
		fault(b, id, AMB_FAULT_STATUS, error);
		errno = AMB_ESTATUS;
		return -1;
	}
	return 0;
}

/* ---- bytes ---- */

static void consume(struct amb_bus *b, size_t used)
{
	if (used > b->rxn)
		used = b->rxn;
	memmove(b->rx, b->rx + used, b->rxn - used);
	b->rxn -= used;
}

/* Drop n received bytes that are no reply: counted, and the line is no longer clean. */
static void discard(struct amb_bus *b, size_t n)
{
	if (n > b->rxn)
		n = b->rxn;
	b->totals.garbage_bytes += n;
	consume(b, n);
	b->stale = 1;
}

/*
 * Where a reply's time starts: once the frame has left the wire. A
 * transport's write may return as soon as the driver has the bytes (termios,
 * a pty), before they are out; a timeout counted from then would be short by
 * the frame's own wire time (at 57600 bps, 13 ms for a sync write of 12).
 */
static uint64_t reply_from_us(const struct amb_bus *b)
{
	uint64_t now = b->ops->now_us(b->link);
	return now > b->line_free_us ? now : b->line_free_us;
}

/*
 * A half-duplex adapter that hears itself hands back every byte it sent
 * before any servo can answer; on Protocol 1.0 and Feetech an echoed read
 * would decode as a status. Read those len bytes back, match them byte for
 * byte and drop them. A mismatch (two talkers at once, TX/RX wired wrong) or
 * a short echo is an echo fault: the frame may not have gone out as sent.
 * In auto mode the first frame decides: a full, exact echo turns it on,
 * anything else off (the bytes stay for the reply decoder).
 */
static int drop_echo(struct amb_bus *b, size_t len)
{
	uint64_t deadline = reply_from_us(b) + amb_bus_timeout_us(b, len, 0, 0);
	size_t same = 0;
	while (b->rxn < len) {
		uint64_t now = b->ops->now_us(b->link);
		ssize_t r;
		if (now >= deadline)
			break;
		r = link_read(b, b->rx + b->rxn, len - b->rxn, (uint32_t)(deadline - now));
		if (r < 0)
			return -1;
		b->rxn += (size_t)r;
		b->totals.bytes_in += (uint64_t)r;
	}
	while (same < b->rxn && same < len && b->rx[same] == b->tx[same])
		same++;
	if (b->echo == AMB_ECHO_AUTO) {
		b->echo = same == len ? AMB_ECHO_ON : AMB_ECHO_OFF;
		if (b->echo == AMB_ECHO_OFF)
			return 0;
	}
	if (same == len) {
		b->totals.echo_bytes += len;
		consume(b, len);
		return 0;
	}
	b->totals.echo_faults++;
	fault(b, -1, AMB_FAULT_ECHO, (uint32_t)same);
	discard(b, len);
	errno = AMB_EECHO;
	return -1;
}

static int send_frame(struct amb_bus *b, int len)
{
	uint64_t line_start;
	ssize_t w;
	if (len < 0)
		return -1;
	if (b->gone) {
		errno = ENODEV; /* until amb_bus_reopen() */
		return -1;
	}
	/* a new transaction: whatever is still around belongs to an old one */
	if (b->stale || b->rxn) {
		if (b->ops->flush(b->link))
			return link_failed(b, errno);
		discard(b, b->rxn);
		b->stale = 0;
		b->totals.flushes++;
	}
	line_start = b->ops->now_us(b->link);
	if (line_start < b->line_free_us)
		line_start = b->line_free_us;
	w = b->ops->write(b->link, b->tx, (size_t)len);
	if (w < 0)
		return link_failed(b, errno);
	/* rounded down: never later than a clock that counts the wire time itself (sim) */
	b->line_free_us = line_start + (uint64_t)len * 10u * 1000000u / b->baud;
	b->totals.bytes_out += (uint64_t)len;
	b->totals.frames_out++;
	return b->echo == AMB_ECHO_OFF ? 0 : drop_echo(b, (size_t)len);
}

/*
 * Receive one status packet (from expect_id, or any id when < 0) by
 * deadline_us. *corrupt counts corrupt packets skipped on the way.
 * Returns 0 with b->pkt filled, or -1 with AMB_ETIMEOUT or a transport errno.
 */
static int recv_status(struct amb_bus *b, int expect_id, size_t expect_bytes, uint64_t deadline_us,
		       int *corrupt)
{
	for (;;) {
		uint64_t now;
		size_t want;
		ssize_t r;
		while (b->rxn) {
			size_t used = 0;
			int rc = b->proto->decode_status(b->rx, b->rxn, expect_id, &b->pkt, &used);
			int err = errno;
			if (rc == 0) {
				consume(b, used);
				return 0;
			}
			if (err == AMB_ETRUNC || err == AMB_EHEADER) {
				discard(b, used);
				break;
			}
			if (err == AMB_ECRC || err == AMB_ELENGTH) {
				(*corrupt)++;
				/* the decoder skips one byte past the header it found */
				if (b->keep_bad && !b->badn && used) {
					size_t at = used - 1, n = b->rxn - at;
					n = n < sizeof b->bad ? n : sizeof b->bad;
					memcpy(b->bad, b->rx + at, n);
					b->badn = n;
				}
			} else if (err == AMB_EID || err == AMB_EINSTR)
				fault(b, b->pkt.id, AMB_FAULT_UNEXPECTED, b->pkt.id);
			discard(b, used ? used : 1);
		}
		now = b->ops->now_us(b->link);
		if (now >= deadline_us) {
			b->stale = 1;
			errno = AMB_ETIMEOUT;
			return -1;
		}
		if (b->rxn >= sizeof b->rx) {
			/* a buffer of noise: keep the newest half */
			discard(b, sizeof b->rx / 2);
		}
		want = expect_bytes > b->rxn ? expect_bytes - b->rxn : 1;
		if (want > sizeof b->rx - b->rxn)
			want = sizeof b->rx - b->rxn;
		r = link_read(b, b->rx + b->rxn, want, (uint32_t)(deadline_us - now));
		if (r < 0)
			return -1;
		b->rxn += (size_t)r;
		b->totals.bytes_in += (uint64_t)r;
	}
}

static void count_reply(struct amb_bus *b, int id, uint32_t return_delay_us)
{
	b->stats[id].replies++;
	b->totals.replies++;
	b->totals.reply_delay_us += return_delay_us;
}

/*
 * A unicast transaction: send b->tx (len bytes) to id and wait for its
 * status with nparams data bytes; retry on timeout or corruption.
 * Returns 0 with b->pkt holding the status, or -1 with errno.
 */
static int transact(struct amb_bus *b, int id, int len, size_t nparams, unsigned retries)
{
	struct amb_bus_servo_stats *st = &b->stats[id];
	uint32_t rd = return_delay_of(b, id);
	size_t expect = amb_proto_status_size(b->proto, nparams);
	int err = AMB_ETIMEOUT;
	if (len < 0)
		return -1;
	for (unsigned attempt = 0; attempt <= retries; attempt++) {
		int corrupt = 0;
		uint64_t deadline;
		if (attempt)
			st->retries++;
		st->requests++;
		if (send_frame(b, len)) {
			if (errno != AMB_EECHO)
				return -1;
			err = AMB_EECHO; /* a collision: try again */
			continue;
		}
		deadline = reply_from_us(b) + amb_bus_timeout_us(b, expect, 1, rd);
		if (recv_status(b, id, expect, deadline, &corrupt) == 0) {
			if (b->pkt.nparams == nparams || refusal_bits(b, b->pkt.error)) {
				count_reply(b, id, rd);
				return note_status(b, id, b->pkt.error);
			}
			corrupt++; /* a well-framed answer of the wrong size is no answer */
		} else if (errno != AMB_ETIMEOUT) {
			return -1;
		}
		if (corrupt) {
			st->crc_errors++;
			fault(b, id, AMB_FAULT_CORRUPT, AMB_ECRC);
			err = AMB_ECRC;
		} else {
			st->timeouts++;
			fault(b, id, AMB_FAULT_TIMEOUT, 0);
			err = AMB_ETIMEOUT;
		}
	}
	errno = err;
	return -1;
}

/* ---- unicast operations ---- */

/* Where this protocol keeps the model number (the first model of the protocol tells). */
static struct amb_reg model_number_reg(const struct amb_bus *b)
{
	const struct amb_model *m;
	struct amb_reg none = {0, 0};
	for (size_t i = 0; (m = amb_model_at(i)); i++)
		if (!strcmp(m->protocol, b->proto->name))
			return m->regs.model_number;
	return none;
}

static int ping(struct amb_bus *b, int id, uint16_t *model_number, unsigned retries)
{
	size_t nparams = ping_model(b) ? 3 : 0;
	if (id < 0 || id > b->proto->max_id) {
		errno = EINVAL;
		return -1;
	}
	if (transact(b, id, amb_proto_ping(b->proto, b->tx, sizeof b->tx, (uint8_t)id), nparams,
		     retries))
		return -1;
	if (!model_number)
		return 0;
	if (ping_model(b)) {
		*model_number = (uint16_t)(b->pkt.params[0] | b->pkt.params[1] << 8);
	} else {
		/* Protocol 1.0 and Feetech pings say nothing: read the register */
		struct amb_reg r = model_number_reg(b);
		if (!r.size) {
			errno = AMB_ENOTSUP;
			return -1;
		}
		if (transact(b, id,
			     amb_proto_read(b->proto, b->tx, sizeof b->tx, (uint8_t)id, r.addr, r.size),
			     r.size, retries))
			return -1;
		*model_number = (uint16_t)amb_proto_get(b->proto, b->pkt.params, r.size);
	}
	return 0;
}

int amb_bus_ping(struct amb_bus *b, int id, uint16_t *model_number)
{
	return ping(b, id, model_number, b->retries);
}

static void found_one(struct amb_bus *b, struct amb_bus_found *found, size_t cap, int *count,
		      int id, uint16_t number)
{
	if ((size_t)*count < cap) {
		found[*count].id = (uint8_t)id;
		found[*count].model_number = number;
		found[*count].model = amb_model_by_number(b->proto->name, number);
	}
	(*count)++;
}

/*
 * Protocol 2.0: one broadcast ping, and every servo answers in turn, in id
 * order (e-manual), each after its return delay.
 */
static int scan_broadcast(struct amb_bus *b, int first, int last, struct amb_bus_found *found,
			  size_t cap)
{
	size_t each = amb_proto_status_size(b->proto, 3);
	unsigned slots = (unsigned)(last - first + 1);
	uint8_t seen[BUS_IDS] = {0};
	uint64_t deadline;
	int count = 0, corrupt = 0;
	if (send_frame(b, amb_proto_ping(b->proto, b->tx, sizeof b->tx, AMB_ID_BROADCAST)))
		return -1;
	deadline = reply_from_us(b) +
		   amb_bus_timeout_us(b, each * slots, slots, b->return_delay_max_us);
	while (recv_status(b, -1, each, deadline, &corrupt) == 0) {
		int id = b->pkt.id;
		if (b->pkt.nparams != 3 || seen[id] || id < first || id > last)
			continue;
		seen[id] = 1;
		b->stats[id].replies++;
		found_one(b, found, cap, &count, id,
			  (uint16_t)(b->pkt.params[0] | b->pkt.params[1] << 8));
	}
	if (errno != AMB_ETIMEOUT)
		return -1;
	/* the answers came in id order; keep the list sorted whatever happened */
	for (int i = 1; i < count && (size_t)i < cap; i++)
		for (int j = i; j > 0 && found[j - 1].id > found[j].id; j--) {
			struct amb_bus_found t = found[j];
			found[j] = found[j - 1];
			found[j - 1] = t;
		}
	return count;
}

int amb_bus_scan(struct amb_bus *b, int first, int last, struct amb_bus_found *found, size_t cap)
{
	int count = 0;
	if (first < 0)
		first = 0;
	if (last > b->proto->max_id)
		last = b->proto->max_id;
	if (first > last)
		return 0;
	if (ping_model(b))
		return scan_broadcast(b, first, last, found, cap);
	for (int id = first; id <= last; id++) {
		uint16_t number = 0;
		if (ping(b, id, &number, 0)) {
			if (errno == AMB_ETIMEOUT || errno == AMB_ECRC || errno == AMB_ESTATUS)
				continue;
			return -1;
		}
		found_one(b, found, cap, &count, id, number);
	}
	return count;
}

int amb_bus_read(struct amb_bus *b, int id, uint16_t addr, uint8_t *data, uint16_t len)
{
	if (id < 0 || id > b->proto->max_id) {
		errno = EINVAL;
		return -1;
	}
	if (transact(b, id, amb_proto_read(b->proto, b->tx, sizeof b->tx, (uint8_t)id, addr, len),
		     len, b->retries))
		return -1;
	memcpy(data, b->pkt.params, len);
	return 0;
}

int amb_bus_write(struct amb_bus *b, int id, uint16_t addr, const uint8_t *data, uint16_t len)
{
	int n;
	if (id < 0 || (id > b->proto->max_id && id != AMB_ID_BROADCAST)) {
		errno = EINVAL;
		return -1;
	}
	n = amb_proto_write(b->proto, b->tx, sizeof b->tx, (uint8_t)id, addr, data, len);
	if (id == AMB_ID_BROADCAST)
		return send_frame(b, n);
	if (transact(b, id, n, 0, b->retries))
		return -1;
	/* it answered, but with its alarm up a write may not have taken (torque stays off) */
	if (alarm_bits(b, b->pkt.error)) {
		errno = AMB_EHWERR;
		return -1;
	}
	return 0;
}

static const struct bus_servo *added(const struct amb_bus *b, int id)
{
	if (id < 0 || id >= BUS_IDS || b->index_of[id] < 0) {
		errno = AMB_ENOSERVO;
		return NULL;
	}
	return &b->servo[b->index_of[id]];
}

/* Which sign convention a register of this role uses. */
static unsigned sign_bit_of(const struct amb_model *m, size_t role)
{
	if (role == AMB_REG(goal_position) || role == AMB_REG(present_position) ||
	    role == AMB_REG(min_position) || role == AMB_REG(max_position))
		return m->pos_sign_bit;
	if (role == AMB_REG(goal_velocity) || role == AMB_REG(present_velocity))
		return m->speed_sign_bit;
	if (role == AMB_REG(present_load))
		return m->load_sign_bit;
	return 0;
}

static int32_t reg_decode(const struct amb_model *m, size_t role, struct amb_reg r, uint32_t raw)
{
	unsigned bit = sign_bit_of(m, role);
	if (bit)
		return amb_sm_decode(raw, bit);
	/* without a sign bit, 2-byte velocity and load are two's complement; positions unsigned */
	if (r.size == 2 && (role == AMB_REG(goal_velocity) || role == AMB_REG(present_velocity) ||
			    role == AMB_REG(present_load)))
		return (int16_t)raw;
	return (int32_t)raw;
}

static uint32_t reg_encode(const struct amb_model *m, size_t role, int32_t v)
{
	unsigned bit = sign_bit_of(m, role);
	return bit ? amb_sm_encode(v, bit) : (uint32_t)v;
}

/* A register that holds one value here: 1 to 4 bytes; else -1 with AMB_ENOTSUP. */
static int check_value_reg(struct amb_reg r)
{
	if (r.size && r.size <= 4)
		return 0;
	errno = AMB_ENOTSUP;
	return -1;
}

/* Added servo id and its register of role in *r, or NULL with errno. */
static const struct bus_servo *servo_reg(const struct amb_bus *b, int id, size_t role,
					 struct amb_reg *r)
{
	const struct bus_servo *s = added(b, id);
	if (!s)
		return NULL;
	*r = amb_model_reg(s->model, role);
	return check_value_reg(*r) ? NULL : s;
}

int amb_bus_read_reg(struct amb_bus *b, int id, size_t role, int32_t *value)
{
	struct amb_reg r;
	const struct bus_servo *s = servo_reg(b, id, role, &r);
	uint8_t buf[4];
	if (!s || amb_bus_read(b, id, r.addr, buf, r.size))
		return -1;
	*value = reg_decode(s->model, role, r, amb_proto_get(b->proto, buf, r.size));
	return 0;
}

int amb_bus_write_reg(struct amb_bus *b, int id, size_t role, int32_t value)
{
	struct amb_reg r;
	const struct bus_servo *s = servo_reg(b, id, role, &r);
	uint8_t buf[4];
	if (!s)
		return -1;
	amb_proto_put(b->proto, buf, r.size, reg_encode(s->model, role, value));
	return amb_bus_write(b, id, r.addr, buf, r.size);
}

int amb_bus_reboot(struct amb_bus *b, int id)
{
	if (!b->proto->supports(AMB_INST_REBOOT)) {
		errno = AMB_ENOTSUP;
		return -1;
	}
	if (id < 0 || id > b->proto->max_id) {
		errno = EINVAL;
		return -1;
	}
	if (transact(b, id, amb_proto_reboot(b->proto, b->tx, sizeof b->tx, (uint8_t)id), 0,
		     b->retries))
		return -1;
	b->alarm_seen[id] = 0;
	return 0;
}

int amb_bus_hw_error(struct amb_bus *b, int id, uint8_t *bits)
{
	const struct bus_servo *s = added(b, id);
	int32_t v;
	if (!s)
		return -1;
	if (s->model->regs.hardware_error.size) {
		if (amb_bus_read_reg(b, id, AMB_REG(hardware_error), &v))
			return -1;
		*bits = (uint8_t)v;
		return 0;
	}
	if (transact(b, id, amb_proto_ping(b->proto, b->tx, sizeof b->tx, (uint8_t)id), 0,
		     b->retries))
		return -1;
	*bits = alarm_bits(b, b->pkt.error);
	return 0;
}

/* ---- cyclic operations ---- */

/* The register of role if every added servo has it at the same place, else size 0. */
static struct amb_reg common_reg(const struct amb_bus *b, size_t role)
{
	struct amb_reg r = {0, 0};
	for (int i = 0; i < b->n; i++) {
		struct amb_reg ri = amb_model_reg(b->servo[i].model, role);
		if (i == 0)
			r = ri;
		else if (ri.addr != r.addr || ri.size != r.size)
			r.size = 0;
	}
	return r;
}

/* One sync write of one register of every added servo, values[i] for index i. */
static int sync_write_reg(struct amb_bus *b, size_t role, const int32_t *values)
{
	uint8_t ids[BUS_IDS], data[BUS_IDS * 4];
	struct amb_reg r = common_reg(b, role);
	int len;
	if (!b->n)
		return 0;
	if (check_value_reg(r))
		return -1;
	for (int i = 0; i < b->n; i++) {
		ids[i] = b->servo[i].id;
		amb_proto_put(b->proto, data + (size_t)i * r.size, r.size,
			      reg_encode(b->servo[i].model, role, values[i]));
	}
	len = amb_proto_sync_write(b->proto, b->tx, sizeof b->tx, r.addr, r.size, ids, data,
				   (size_t)b->n);
	if (send_frame(b, len))
		return -1;
	b->totals.sync_writes++;
	return 0;
}

int amb_bus_torque(struct amb_bus *b, int id, int on)
{
	int32_t values[BUS_IDS];
	if (id != AMB_ID_BROADCAST)
		return amb_bus_write_reg(b, id, AMB_REG(torque_enable), on ? 1 : 0);
	for (int i = 0; i < b->n; i++)
		values[i] = on ? 1 : 0;
	return sync_write_reg(b, AMB_REG(torque_enable), values);
}

int amb_bus_write_pose(struct amb_bus *b, const int32_t *goal_ticks)
{
	return sync_write_reg(b, AMB_REG(goal_position), goal_ticks);
}

/* One cyclic read: which servos, which registers, where the values go. */
struct cyc {
	size_t role;			   /* the register wanted */
	int health;			   /* the span up to the temperature, decoded too */
	int32_t *values;		   /* by index */
	struct amb_bus_health *health_out; /* by index, or NULL */
	uint8_t got[BUS_IDS];		   /* by index: 0 no answer, 1 taken, 2 refused */
	uint8_t want[BUS_IDS];		   /* by index: to be read by this call */
};

static unsigned reg_end(struct amb_reg r)
{
	return (unsigned)r.addr + r.size;
}

/* What a read of servo i takes: the role's register, or with health the span to the temperature. */
static struct amb_reg span_of(const struct amb_bus *b, const struct cyc *c, int i)
{
	const struct amb_model *m = b->servo[i].model;
	struct amb_reg r = amb_model_reg(m, c->role);
	if (c->health && r.size) {
		const struct amb_reg more[] = {m->regs.present_load, m->regs.present_voltage,
					       m->regs.present_temperature};
		unsigned lo = r.addr, hi = reg_end(r);
		for (size_t k = 0; k < sizeof more / sizeof more[0]; k++) {
			if (!more[k].size)
				continue;
			if (more[k].addr < lo)
				lo = more[k].addr;
			if (reg_end(more[k]) > hi)
				hi = reg_end(more[k]);
		}
		r.addr = (uint16_t)lo;
		r.size = (uint8_t)(hi - lo);
	}
	return r;
}

/* The span every servo to be read shares, else size 0 (then each is read on its own). */
static struct amb_reg common_span(const struct amb_bus *b, const struct cyc *c)
{
	struct amb_reg r = {0, 0};
	int first = 1;
	for (int i = 0; i < b->n; i++) {
		struct amb_reg ri;
		if (!c->want[i])
			continue;
		ri = span_of(b, c, i);
		if (first)
			r = ri;
		else if (ri.addr != r.addr || ri.size != r.size)
			r.size = 0;
		first = 0;
	}
	return r;
}

/* Register role of a model out of data read from span. */
static int32_t reg_in_span(const struct amb_bus *b, const struct amb_model *m, size_t role,
			   struct amb_reg span, const uint8_t *data)
{
	struct amb_reg r = amb_model_reg(m, role);
	return reg_decode(m, role, r, amb_proto_get(b->proto, data + (r.addr - span.addr), r.size));
}

/*
 * Take servo i's reading out of a reply of span. got[i] becomes 1 (value
 * taken) or 2 (answered, but refused). counted: transact() already counted
 * it. Returns 1 when the value was taken.
 */
static int take_value(struct amb_bus *b, struct cyc *c, int i, struct amb_reg span, uint8_t error,
		      const uint8_t *data, uint32_t rd_us, int counted)
{
	const struct bus_servo *s = &b->servo[i];
	const struct amb_model *m = s->model;
	if (!counted) {
		count_reply(b, s->id, rd_us);
		if (note_status(b, s->id, error)) {
			c->got[i] = 2;
			return 0;
		}
	}
	c->values[i] = reg_in_span(b, m, c->role, span, data);
	if (c->health && c->health_out) {
		/* units: 1 deg C, 0.1 V and 0.1 % on every model ambler knows */
		struct amb_bus_health *h = &c->health_out[i];
		if (m->regs.present_temperature.size)
			h->temp_c = reg_in_span(b, m, AMB_REG(present_temperature), span, data);
		if (m->regs.present_voltage.size)
			h->voltage_v =
			    reg_in_span(b, m, AMB_REG(present_voltage), span, data) / 10.0;
		if (m->regs.present_load.size)
			h->load_pct = reg_in_span(b, m, AMB_REG(present_load), span, data) / 10.0;
	}
	c->got[i] = 1;
	return 1;
}

/* Servos that did not answer: a timeout each, or corruption when corrupt packets came. */
static void count_missing(struct amb_bus *b, const struct cyc *c, int corrupt)
{
	for (int i = 0; i < b->n; i++) {
		int id = b->servo[i].id;
		if (!c->want[i] || c->got[i])
			continue;
		if (corrupt > 0) {
			corrupt--;
			b->stats[id].crc_errors++;
			fault(b, id, AMB_FAULT_CORRUPT, AMB_ECRC);
		} else {
			b->stats[id].timeouts++;
			fault(b, id, AMB_FAULT_TIMEOUT, 0);
		}
	}
}

/* Whether a second try of us microseconds still ends within this cycle's bus time (none: no). */
static int fits(const struct amb_bus *b, uint64_t us)
{
	return b->deadline_us && b->ops->now_us(b->link) + us <= b->deadline_us;
}

/* One unicast read of servo i; retries: attempts after the first. 1 when taken, 0 not, -1 failed.
 */
static int read_one(struct amb_bus *b, struct cyc *c, int i, unsigned retries)
{
	int id = b->servo[i].id;
	struct amb_reg r = span_of(b, c, i);
	int len = amb_proto_read(b->proto, b->tx, sizeof b->tx, (uint8_t)id, r.addr, r.size);
	if (transact(b, id, len, r.size, retries)) {
		if (errno == AMB_ESTATUS)
			c->got[i] = 2;
		else if (errno != AMB_ETIMEOUT && errno != AMB_ECRC)
			return -1;
		return 0;
	}
	return take_value(b, c, i, r, 0, b->pkt.params, 0, 1);
}

static int read_each(struct amb_bus *b, struct cyc *c)
{
	int answered = 0;
	for (int i = 0; i < b->n; i++) {
		int rc = c->want[i] ? read_one(b, c, i, 0) : 0;
		if (rc < 0)
			return -1;
		answered += rc;
	}
	return answered;
}

/*
 * The whole pieces of a corrupt fast sync read reply: each servo closes its
 * piece with the CRC of the packet so far, so every piece before the first
 * spoilt byte checks out on its own. @return the values taken.
 */
static int salvage_fast(struct amb_bus *b, struct cyc *c, struct amb_reg r, uint32_t rd)
{
	const uint8_t *p = b->bad;
	size_t each = r.size + 4u, off = 8;
	int answered = 0;
	if (b->badn < off + each || p[0] != 0xFF || p[1] != 0xFF || p[2] != 0xFD ||
	    p[4] != AMB_ID_BROADCAST || p[7] != AMB_INST_STATUS)
		return 0;
	for (int j = 0; off + each <= b->badn; j++, off += each) {
		size_t end = off + each - 2;
		int i = b->index_of[p[off + 1]];
		if ((uint16_t)(p[end] | p[end + 1] << 8) != amb_crc16(0, p, end))
			break;
		if (i < 0 || !c->want[i] || c->got[i])
			break;
		answered += take_value(b, c, i, r, p[off], p + off + 2, j == 0 ? rd : 0, 0);
	}
	b->totals.salvaged += (uint64_t)answered;
	return answered;
}

static int read_fast(struct amb_bus *b, struct cyc *c, struct amb_reg r)
{
	struct amb_reply_item items[BUS_IDS];
	uint8_t ids[BUS_IDS];
	size_t n = 0;
	size_t expect;
	uint32_t rd = 0;
	uint64_t deadline;
	int corrupt = 0, answered = 0, k, len, err;
	for (int i = 0; i < b->n; i++) {
		if (!c->want[i])
			continue;
		ids[n++] = b->servo[i].id;
		b->stats[b->servo[i].id].requests++;
		if (b->servo[i].return_delay_us > rd)
			rd = b->servo[i].return_delay_us;
	}
	/* header, id, length, instruction; per servo error, id, data, CRC */
	expect = 8 + n * (r.size + 4u);
	len = amb_proto_fast_sync_read(b->proto, b->tx, sizeof b->tx, r.addr, r.size, ids, n);
	if (send_frame(b, len))
		return -1;
	deadline = reply_from_us(b) + amb_bus_timeout_us(b, expect, 1, rd);
	b->keep_bad = 1;
	b->badn = 0;
	k = recv_status(b, AMB_ID_BROADCAST, expect, deadline, &corrupt);
	err = errno;
	b->keep_bad = 0;
	if (k < 0 && err == AMB_ETIMEOUT && !b->badn && b->rxn) {
		/* cut short (a servo late, bytes lost): the pieces that came may be whole */
		b->badn = b->rxn < sizeof b->bad ? b->rxn : sizeof b->bad;
		memcpy(b->bad, b->rx, b->badn);
	}
	if (k < 0 && err == AMB_ETIMEOUT && b->badn)
		answered += salvage_fast(b, c, r, rd);
	b->badn = 0;
	if (k == 0) {
		k = amb_proto_fast_sync_parse(b->proto, &b->pkt, r.size, items, BUS_IDS);
		if (k < 0)
			corrupt++;
		if (k > BUS_IDS)
			k = BUS_IDS; /* the parse counts pieces past the BUS_IDS it filled */
		for (int j = 0; j < k; j++) {
			int i = b->index_of[items[j].id];
			if (i < 0 || !c->want[i] || c->got[i]) {
				fault(b, items[j].id, AMB_FAULT_UNEXPECTED, items[j].id);
				continue;
			}
			/* the servos take turns without a pause: one return delay in all */
			answered += take_value(b, c, i, r, items[j].error, items[j].data,
					       j == 0 ? rd : 0, 0);
		}
	} else if (err != AMB_ETIMEOUT) {
		errno = err;
		return -1;
	}
	count_missing(b, c, corrupt ? b->n : 0);
	return answered;
}

/* Fast sync reads of the servos one lost, at most, before the plain sync read. */
#define FAST_TRIES 2

/* The wire time of a fast sync read of the wanted servos. */
static uint64_t fast_read_us(const struct amb_bus *b, const struct cyc *c, struct amb_reg r)
{
	size_t bytes = 14 + 8;
	uint32_t rd = 0;
	for (int i = 0; i < b->n; i++)
		if (c->want[i]) {
			bytes += 1 + r.size + 4u;
			if (b->servo[i].return_delay_us > rd)
				rd = b->servo[i].return_delay_us;
		}
	return amb_bus_timeout_us(b, bytes, 1, rd);
}

/*
 * Keep wanting as many of the wanted servos as a sync read can serve
 * before the deadline, from servo b->turn on, so that when time is short
 * a different servo waits each cycle, never the same one. @return how many.
 */
static int trim_to_fit(struct amb_bus *b, struct cyc *c, struct amb_reg r)
{
	uint64_t now = b->ops->now_us(b->link), left;
	size_t each = amb_proto_status_size(b->proto, r.size), bytes = 14;
	uint64_t rd_sum = 0;
	int k = 0;
	left = b->deadline_us > now ? b->deadline_us - now : 0;
	for (int j = 0; j < b->n; j++) {
		int i = (b->turn + j) % b->n;
		uint64_t rd = rd_sum + b->servo[i].return_delay_us;
		if (!c->want[i])
			continue;
		if (amb_bus_timeout_us(b, bytes + each + 1, 0, 0) + rd <= left) {
			bytes += each + 1;
			rd_sum = rd;
			k++;
		} else {
			c->want[i] = 0;
		}
	}
	return k;
}

static int read_sync(struct amb_bus *b, struct cyc *c, struct amb_reg r)
{
	size_t each = amb_proto_status_size(b->proto, r.size);
	uint8_t ids[BUS_IDS];
	size_t n = 0;
	uint32_t rd_sum = 0;
	uint64_t deadline;
	int corrupt = 0, answered = 0, seen = 0, len;
	for (int i = 0; i < b->n; i++) {
		if (!c->want[i])
			continue;
		ids[n++] = b->servo[i].id;
		b->stats[b->servo[i].id].requests++;
		rd_sum += b->servo[i].return_delay_us;
	}
	len = amb_proto_sync_read(b->proto, b->tx, sizeof b->tx, r.addr, r.size, ids, n);
	if (send_frame(b, len))
		return -1;
	/* one deadline for the whole train of replies */
	deadline = reply_from_us(b) + amb_bus_timeout_us(b, each * n, 0, 0) + rd_sum;
	while (seen < (int)n) {
		int i;
		if (recv_status(b, -1, each * (n - (size_t)seen), deadline, &corrupt)) {
			if (errno != AMB_ETIMEOUT)
				return -1;
			break;
		}
		i = b->index_of[b->pkt.id];
		if (i < 0 || !c->want[i] || c->got[i]) {
			fault(b, b->pkt.id, AMB_FAULT_UNEXPECTED, b->pkt.id);
			continue;
		}
		if (b->pkt.nparams != r.size && !refusal_bits(b, b->pkt.error)) {
			corrupt++;
			continue;
		}
		seen++;
		answered += take_value(b, c, i, r, b->pkt.error, b->pkt.params,
				       b->servo[i].return_delay_us, 0);
	}
	count_missing(b, c, corrupt);
	return answered;
}

/* Keep wanting only the servos that gave no answer at all; @return how many. */
static int want_missing(const struct amb_bus *b, struct cyc *c)
{
	int k = 0;
	for (int i = 0; i < b->n; i++) {
		c->want[i] = c->want[i] && !c->got[i];
		k += c->want[i];
	}
	return k;
}

/*
 * A cyclic read, never retried as such; but a servo lost to noise is tried
 * again the slower way while the cycle's bus time allows (amb_bus_set_deadline()):
 * after a fast sync read, a plain sync read of the servos it lost, then one
 * unicast read of each still missing.
 */
static int read_cyclic(struct amb_bus *b, struct cyc *c)
{
	struct amb_reg span;
	int answered, more;
	for (int i = 0; i < b->n; i++) {
		struct amb_reg r = amb_model_reg(b->servo[i].model, c->role);
		c->got[i] = 0;
		c->want[i] = !b->skip[i];
		if (check_value_reg(r))
			return -1;
	}
	span = common_span(b, c);
	if (b->per_servo_read || !span.size)
		answered = read_each(b, c);
	else if (b->fast_read)
		answered = read_fast(b, c, span);
	else
		answered = read_sync(b, c, span);
	if (answered < 0)
		return -1;
	if (!b->deadline_us || !want_missing(b, c))
		return answered;
	/* a fast sync read of the servos lost, while it fits: one return delay for all */
	for (int tries = 0; b->fast_read && span.size && tries < FAST_TRIES && want_missing(b, c) &&
			    fits(b, fast_read_us(b, c, span));
	     tries++) {
		b->totals.fallback_reads++;
		if ((more = read_fast(b, c, span)) < 0)
			return -1;
		answered += more;
	}
	for (int i = 0; i < b->n; i++)
		c->want[i] = !b->skip[i] && !c->got[i];
	if (b->fast_read && span.size && trim_to_fit(b, c, span)) {
		b->totals.fallback_reads++;
		if ((more = read_sync(b, c, span)) < 0)
			return -1;
		answered += more;
	}
	for (int i = 0; i < b->n; i++)
		c->want[i] = !b->skip[i] && !c->got[i];
	for (int j = 0; j < b->n; j++) {
		int i = (b->turn + j) % b->n;
		struct amb_reg r = span_of(b, c, i);
		size_t bytes = amb_proto_status_size(b->proto, r.size) + 16;
		if (!c->want[i] ||
		    !fits(b, amb_bus_timeout_us(b, bytes, 1, b->servo[i].return_delay_us)))
			continue;
		b->stats[b->servo[i].id].retries++;
		if ((more = read_one(b, c, i, 0)) < 0)
			return -1;
		answered += more;
	}
	b->turn = (b->turn + 1) % b->n;
	return answered;
}

int amb_bus_read_all(struct amb_bus *b, size_t role, int32_t *values, uint8_t *ok)
{
	struct cyc c = {.role = role, .values = values};
	int answered;
	if (!b->n)
		return 0;
	if (check_value_reg(common_reg(b, role)))
		return -1;
	answered = read_cyclic(b, &c);
	if (ok && answered >= 0)
		for (int i = 0; i < b->n; i++)
			ok[i] = c.got[i] == 1;
	return answered;
}

int amb_bus_read_health(struct amb_bus *b, int32_t *present_ticks, struct amb_bus_health *health,
			uint8_t *ok)
{
	struct cyc c = {.role = AMB_REG(present_position),
			.health = 1,
			.values = present_ticks,
			.health_out = health};
	int answered;
	if (!b->n)
		return 0;
	answered = read_cyclic(b, &c);
	if (ok && answered >= 0)
		for (int i = 0; i < b->n; i++)
			ok[i] = c.got[i] == 1;
	return answered;
}

int amb_bus_write_all(struct amb_bus *b, size_t role, const int32_t *values)
{
	return sync_write_reg(b, role, values);
}

int amb_bus_read_positions(struct amb_bus *b, int32_t *present_ticks, uint8_t *ok)
{
	return amb_bus_read_all(b, AMB_REG(present_position), present_ticks, ok);
}

int amb_bus_set_skip(struct amb_bus *b, int i, int on)
{
	if (i < 0 || i >= b->n) {
		errno = EINVAL;
		return -1;
	}
	b->skip[i] = on != 0;
	return 0;
}

void amb_bus_set_deadline(struct amb_bus *b, uint64_t t_us)
{
	b->deadline_us = t_us;
}

const struct amb_model *amb_bus_model(const struct amb_bus *b, int i)
{
	return i >= 0 && i < b->n ? b->servo[i].model : NULL;
}

/* ---- timing ---- */

int amb_bus_set_return_delay(struct amb_bus *b, int id, uint32_t return_delay_us)
{
	if (id < 0 || id >= BUS_IDS || b->index_of[id] < 0) {
		errno = AMB_ENOSERVO;
		return -1;
	}
	b->servo[b->index_of[id]].return_delay_us = return_delay_us;
	return 0;
}

uint32_t amb_bus_return_delay(const struct amb_bus *b, int i)
{
	return i >= 0 && i < b->n ? b->servo[i].return_delay_us : 0;
}

static uint64_t wire_us(const struct amb_bus *b, size_t bytes)
{
	return ((uint64_t)bytes * 10u * 1000000u + b->baud - 1) / b->baud;
}

int amb_bus_cycle_us(const struct amb_bus *b, uint32_t *write_us, uint32_t *read_us,
		     uint32_t *delay_us)
{
	static const uint8_t zeros[BUS_IDS * 4];
	uint8_t ids[BUS_IDS], frame[AMB_PACKET_MAX];
	struct amb_reg w = common_reg(b, AMB_REG(goal_position));
	struct amb_reg r = common_reg(b, AMB_REG(present_position));
	uint64_t read = 0, rd_max = 0, rd_sum = 0, delays;
	int len;
	*write_us = *read_us = 0;
	if (delay_us)
		*delay_us = 0;
	if (!b->n)
		return 0;
	if (check_value_reg(w) || check_value_reg(r))
		return -1;
	for (int i = 0; i < b->n; i++) {
		ids[i] = b->servo[i].id;
		rd_sum += b->servo[i].return_delay_us;
		if (b->servo[i].return_delay_us > rd_max)
			rd_max = b->servo[i].return_delay_us;
	}
	len = amb_proto_sync_write(b->proto, frame, sizeof frame, w.addr, w.size, ids, zeros,
				   (size_t)b->n);
	if (len < 0)
		return -1;
	*write_us = (uint32_t)wire_us(b, (size_t)len);
	delays = b->fast_read && !b->per_servo_read ? rd_max : rd_sum;
	if (b->per_servo_read) {
		for (int i = 0; i < b->n; i++) {
			len = amb_proto_read(b->proto, frame, sizeof frame, ids[i], r.addr, r.size);
			if (len < 0)
				return -1;
			read += wire_us(b, (size_t)len + amb_proto_status_size(b->proto, r.size)) +
				b->servo[i].return_delay_us;
		}
	} else if (b->fast_read) {
		/* one packet from all: header, id, length, instruction; per servo error, id, data, CRC */
		len = amb_proto_fast_sync_read(b->proto, frame, sizeof frame, r.addr, r.size, ids,
					       (size_t)b->n);
		if (len < 0)
			return -1;
		read = wire_us(b, (size_t)len + 8 + (size_t)b->n * (r.size + 4u)) + rd_max;
	} else {
		len = amb_proto_sync_read(b->proto, frame, sizeof frame, r.addr, r.size, ids,
					  (size_t)b->n);
		if (len < 0)
			return -1;
		read = wire_us(b, (size_t)len +
				      (size_t)b->n * amb_proto_status_size(b->proto, r.size)) +
		       rd_sum;
	}
	*read_us = read > UINT32_MAX ? UINT32_MAX : (uint32_t)read;
	if (delay_us)
		*delay_us = delays > UINT32_MAX ? UINT32_MAX : (uint32_t)delays;
	return 0;
}
