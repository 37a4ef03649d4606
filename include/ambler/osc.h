/* SPDX-License-Identifier: MIT */
/*
 * Show control over OSC (Open Sound Control) on UDP: QLab, TouchOSC,
 * TouchDesigner or Max steer a running puppet (docs/osc.md). The socket is
 * read without blocking, one datagram a call; the source is checked against
 * the allow-list before a byte of it is parsed; the message is decoded by
 * liblo and checked for its address and type tags. Values are not checked
 * against the synthesizer's ranges here: the caller passes them on the same
 * way a key press goes. Built only with liblo; without it amb_osc_open()
 * fails with AMB_ENOTSUP.
 */
#ifndef AMBLER_OSC_H
#define AMBLER_OSC_H

#include "ambler/common.h"
#include "ambler/puppet.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Datagrams a caller should take at most per control cycle (a flood waits in the socket). */
#define AMB_OSC_PER_CYCLE 16
/** The largest datagram read; longer ones are refused. */
#define AMB_OSC_DATAGRAM_MAX 1024
/** Messages one datagram may carry (a bundle's, nested bundles flattened); more: refused. */
#define AMB_OSC_BUNDLE_MAX 16
/** Bundles nested deeper than this are refused. */
#define AMB_OSC_BUNDLE_DEPTH 8
/** How far ahead a bundle's time tag may be, s: later ones are refused (the sender's clock is off). */
#define AMB_OSC_AHEAD_MAX_S 60

/** What a message asks for. */
enum amb_osc_kind {
	AMB_OSC_REFUSED = -1, /**< not a control: why says why */
	AMB_OSC_SHOW,	      /**< /ambler/show s: play that show */
	AMB_OSC_PRESET,	      /**< /ambler/preset s */
	AMB_OSC_PARAM,	      /**< /ambler/gait|weight|age|speed f (or i): param, value */
	AMB_OSC_GAIT_NAME,    /**< /ambler/gait s: a gait by name (text) */
	AMB_OSC_STOP,	      /**< /ambler/stop: the show to its idle preset */
	AMB_OSC_START,	      /**< /ambler/start: the show from its first step */
	AMB_OSC_NEXT,	      /**< /ambler/next: the show's next step */
	AMB_OSC_STATUS,	      /**< /ambler/status: reply with the state */
};

/** One datagram, decoded. */
struct amb_osc_msg {
	int kind;		  /**< enum amb_osc_kind */
	char path[40];		  /**< the OSC address as sent (cut to fit), "" when none */
	char param[AMB_NAME_MAX]; /**< AMB_OSC_PARAM: the synthesizer's parameter name */
	char text[AMB_NAME_MAX];  /**< AMB_OSC_SHOW, _PRESET, _GAIT_NAME: the name */
	double value;		  /**< AMB_OSC_PARAM: the value */
	const char *why;	  /**< AMB_OSC_REFUSED: why (static text) */
	int from_allowed;	  /**< the source passed the allow-list (replies go only there) */
	char from[48];		  /**< the source, "ADDRESS:PORT" (amb_osc_take) */
	uint32_t from_addr;	  /**< IPv4, host order */
	uint16_t from_port;
};

/**
 * Decode one OSC message (not a bundle) into m: its address, its type tags
 * against the address's, a name's length. Never reads past size.
 * @return 0, or -1 with m->kind AMB_OSC_REFUSED and m->why.
 */
AMB_API int amb_osc_parse(const void *data, size_t size, struct amb_osc_msg *m);

/**
 * Decode a datagram: one message, or a bundle of them (nested bundles
 * flattened, in their order). Each message goes to out[i] as
 * amb_osc_parse() leaves it (a refused one with its why), and due_ns[i]
 * gets when it is to act on the CLOCK_REALTIME clock: now_ns for a plain
 * message and for a bundle timed "immediately" or in the past, its time tag
 * otherwise (an inner bundle never before its outer one). Never reads past
 * size. @return the number of messages (0: an empty bundle), or -1 with
 * out[0] refused and why: a malformed bundle, more than max messages, nested
 * deeper than AMB_OSC_BUNDLE_DEPTH or timed more than AMB_OSC_AHEAD_MAX_S
 * ahead. Then none of it is to be taken.
 */
AMB_API int amb_osc_parse_datagram(const void *data, size_t size, int64_t now_ns,
				   struct amb_osc_msg *out, int64_t *due_ns, int max);

/** 1 when addr (IPv4, host order) is in one of the nets of c (none given: loopback only). */
AMB_API int amb_osc_allowed(const struct amb_puppet_osc *c, uint32_t addr);

struct amb_osc;

/**
 * Listen on c's address and port (port 0: a free one, see amb_osc_port()).
 * @return the server, or NULL with errno and d (AMB_ENOTSUP: built without
 * liblo; EADDRINUSE, EACCES, ...). Free with amb_osc_close().
 */
AMB_API struct amb_osc *amb_osc_open(const struct amb_puppet_osc *c, struct amb_diag *d);
AMB_API void amb_osc_close(struct amb_osc *o);
/** The UDP port it listens on. */
AMB_API int amb_osc_port(const struct amb_osc *o);

/**
 * Take one control that is due, without blocking: a message of a bundle
 * whose time has come (they wait in o, up to 64, earliest first), else one
 * datagram from the socket. A source outside the allow-list is refused
 * before anything is parsed; a bundle's messages after the first, and all
 * of a bundle timed ahead, wait their turn.
 * @return 1 with m filled (see m->kind), 0 nothing due, -1 errno.
 */
AMB_API int amb_osc_take(struct amb_osc *o, struct amb_osc_msg *m);

/** The state a status reply carries. */
struct amb_osc_status {
	const char *show;		 /**< "" : none */
	const char *step;		 /**< the step's name, or the show's state ("idle", ...) */
	double gait, weight, age, speed; /**< speed: the speed multiplier */
	long faults, refused;
};

/**
 * Reply /ambler/status ssffffii (show, step, gait, weight, age, speed,
 * faults, refused) to the sender of m, or to the configured reply address.
 * Only to an allowed source. @return 0, or -1 errno.
 */
AMB_API int amb_osc_reply_status(struct amb_osc *o, const struct amb_osc_msg *m,
				 const struct amb_osc_status *st);
/** Reply /ambler/error ss (the address refused, why), as amb_osc_reply_status(). */
AMB_API int amb_osc_reply_error(struct amb_osc *o, const struct amb_osc_msg *m, const char *why);

#ifdef __cplusplus
}
#endif

#endif
