/* SPDX-License-Identifier: MIT */
/**
 * @file bus.h
 * @brief A servo bus: a protocol codec over a transport, with timeouts,
 *        retries, per-servo error counters and a fault ring.
 *
 * The bus knows the servos it is told about (amb_bus_add()) in the order
 * they were added; a pose is an array in that order. Writing a pose is one
 * sync-write frame. Reading the present positions is one sync read (fast
 * sync read on Protocol 2.0, one read per servo on Protocol 1.0, whose
 * AX-12A has no sync read) and returns how many servos answered: the caller
 * compares it with amb_bus_count(), as an EtherCAT master checks its
 * working counter, and learns the details from the fault ring.
 *
 * Every wait is bounded: a reply's timeout is its bytes at 10 bits per byte
 * at the baud rate, plus the servos' return delay, plus a margin. A unicast
 * transaction that times out or comes back corrupt is retried up to the
 * configured number of times; cyclic reads are not retried (the next cycle
 * is the retry).
 *
 * Errors: -1 with errno, AMB_ETIMEOUT, AMB_ECRC, AMB_ESTATUS (the servo
 * refused: status error), AMB_EHWERR (it answered with its alarm set),
 * AMB_ENOSERVO, AMB_ENOTSUP, or a system errno from the transport.
 * A bus is used by one thread at a time.
 */
#ifndef AMBLER_BUS_H
#define AMBLER_BUS_H

#include "ambler/common.h"
#include "ambler/proto.h"

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#ifdef __cplusplus
extern "C" {
#endif

/** A register by its role: AMB_REG(goal_position). */
#ifndef AMB_REG
#define AMB_REG(member) offsetof(struct amb_regs, member)
#endif

/* ---- transports ---- */

/** Flags for amb_transport_ops.open. */
enum {
	AMB_TRANSPORT_PACE = 1, /**< in-process simulator: keep its clock on the wall clock */
};

/**
 * A byte pipe to the servos: the serial port, a pseudo-terminal, the
 * in-process simulator. Found by name (amb_transport_find()); the table
 * only grows at the end (version says how far it goes).
 */
struct amb_transport_ops {
	const char *name;	 /**< "sim", "pty", "serial" */
	const char *description; /**< one line for --help */
	unsigned version;	 /**< 1 */
	uint32_t margin_us;	 /**< default timeout margin for this kind of link */
	/**
	 * Open. port: device path (pty, serial); arg: struct amb_sim * for "sim".
	 * @return the transport's state, or NULL with errno.
	 */
	void *(*open)(const char *port, uint32_t baud, void *arg, int flags);
	void (*close)(void *priv);
	/** Send all n bytes (returns when they are handed to the line). @return n or -1. */
	ssize_t (*write)(void *priv, const uint8_t *buf, size_t n);
	/**
	 * Receive up to n bytes; return when n have arrived or timeout_us has
	 * passed. @return the bytes received (0 on timeout) or -1.
	 */
	ssize_t (*read)(void *priv, uint8_t *buf, size_t n, uint32_t timeout_us);
	/** Discard bytes received and not read yet. */
	int (*flush)(void *priv);
	int (*set_baud)(void *priv, uint32_t baud);
	/** The link's clock in microseconds (the simulator's clock for "sim"). */
	uint64_t (*now_us)(void *priv);
	/**
	 * Optional: this open link's timeout margin, where the link knows better
	 * than margin_us (a USB adapter's latency timer, from sysfs).
	 */
	uint32_t (*link_margin_us)(void *priv);
};

/** @return the transport called name, or NULL with errno ENOENT. */
AMB_API const struct amb_transport_ops *amb_transport_find(const char *name);
/** @return the i-th transport compiled in, or NULL past the end. */
AMB_API const struct amb_transport_ops *amb_transport_at(size_t i);
/**
 * The transport for a device path, the one rule of run, scan, calibrate and
 * amb_bus_config_init(): "serial" (libserialport) when compiled in, else
 * "pty" (termios). Pseudo-terminals get the same one.
 */
AMB_API const char *amb_transport_default(void);

/* ---- the bus ---- */

/** Slowest baud rate ambler drives a bus at (puppet files, the simulator, scan). */
#define AMB_BAUD_MIN 1200
/** Fastest baud rate ambler drives a bus at. */
#define AMB_BAUD_MAX 20000000

/**
 * The one baud rate rule: a whole number of bits per second in
 * AMB_BAUD_MIN..AMB_BAUD_MAX.
 * @return 0, or -1 with errno EINVAL.
 */
AMB_API int amb_baud_check(long baud);

/** Whether the adapter echoes what it sends (half-duplex adapters without echo cancelling). */
enum amb_bus_echo {
	AMB_ECHO_AUTO, /**< find out from the first transaction (a ping at start) */
	AMB_ECHO_ON,   /**< every frame sent comes back first: match it and drop it */
	AMB_ECHO_OFF,  /**< nothing comes back but the servos' answers */
};
/** "auto", "on", "off" to *out. @return 0, or -1 with errno EINVAL. */
AMB_API int amb_bus_echo_from_name(const char *name, int *out);
/** @return "auto", "on" or "off". */
AMB_API const char *amb_bus_echo_name(int echo);

/**
 * The baud rule of a puppet's bus: amb_baud_check(), and a rate that a
 * servo model of the protocol can be set to (its Baud Rate register in the
 * model tables); any other rate talks to no servo of that protocol.
 * @param why  when not NULL, filled on failure with a sentence that lists
 *             the protocol's rates ("57601 is not a baud rate of dxl2
 *             servos (9600, 57600, ...)"), cut to cap bytes.
 * @return 0, or -1 with errno EINVAL (not such a rate) or ENOENT (unknown
 *         protocol).
 */
AMB_API int amb_bus_baud_check(const char *protocol, long baud, char *why, size_t cap);

/** How to open a bus. Start from amb_bus_config_init(). */
struct amb_bus_config {
	const char *protocol;	 /**< codec: "dxl2", "dxl1", "scs", "sts" */
	const char *transport;	 /**< "sim", "pty", "serial" (default amb_transport_default()) */
	const char *port;	 /**< pty and serial: a device path, or a USB identity (ports.h) */
	void *transport_arg;	 /**< "sim": the struct amb_sim * (not owned) */
	uint32_t baud;		 /**< default 1000000 */
	int pace;		 /**< "sim": pace to the wall clock */
	int64_t margin_us;	 /**< timeout margin; < 0: the transport's default */
	int64_t return_delay_us; /**< assumed return delay; < 0: each model's default */
	unsigned retries;	 /**< extra attempts of a unicast transaction (default 2) */
	size_t fault_ring;	 /**< fault records kept until drained (default 256) */
	int no_fast_read;	 /**< read positions by plain sync read even on Protocol 2.0 */
	int echo;		 /**< enum amb_bus_echo (default auto; "sim" never echoes) */
};

/** Fill c with the defaults (amb_transport_default(), 1 Mbps, 2 retries, echo auto, ...). */
AMB_API void amb_bus_config_init(struct amb_bus_config *c);

struct amb_bus;

/**
 * Open a bus. Nothing of c is kept but transport_arg, which the bus does
 * not own: the simulated chain must outlive the bus.
 * @return NULL with errno ENOENT (protocol or transport unknown; or no
 *         port has the USB identity given), EINVAL (baud outside
 *         amb_baud_check(), a malformed identity), ENOTUNIQ (more than one
 *         adapter has that identity) or the transport's error.
 */
AMB_API struct amb_bus *amb_bus_open(const struct amb_bus_config *c);
/** Close the transport and free the bus (NULL allowed). */
AMB_API void amb_bus_close(struct amb_bus *b);

/** @return the codec in use. */
AMB_API const struct amb_proto *amb_bus_proto(const struct amb_bus *b);

/**
 * Declare a servo the bus will drive: id and model (key or name). Servos
 * are indexed in the order added.
 * @return its index, or -1 with errno (ENOENT model, AMB_EINCONSISTENT
 *         model of another protocol, EEXIST id already added, EINVAL id).
 */
AMB_API int amb_bus_add(struct amb_bus *b, int id, const char *model);
/** @return the number of servos added. */
AMB_API int amb_bus_count(const struct amb_bus *b);
/** @return the id of servo index i, or -1. */
AMB_API int amb_bus_id(const struct amb_bus *b, int i);

/**
 * The timeout for a reply of reply_bytes bytes from nreplies servos:
 * bytes at 10 bits each at the baud rate, plus nreplies return delays of
 * return_delay_us each, plus the margin.
 */
AMB_API uint32_t amb_bus_timeout_us(const struct amb_bus *b, size_t reply_bytes, unsigned nreplies,
				    uint32_t return_delay_us);

/* Unicast operations (retried). id may be any id, added or not. */

/** Ping id; *model_number (may be NULL) gets its model number where the protocol tells it. */
AMB_API int amb_bus_ping(struct amb_bus *b, int id, uint16_t *model_number);

/** One servo found by amb_bus_scan(). */
struct amb_bus_found {
	uint8_t id;
	uint16_t model_number;
	const struct amb_model *model; /**< NULL when the number is unknown */
};

/**
 * Find the servos with ids in [first, last] and their model numbers. On
 * Protocol 2.0 one broadcast ping, which every servo answers in turn; on
 * the others one ping per id (no retries) and a read of the model number.
 * @return the number found (at most cap are stored), or -1 with errno.
 */
AMB_API int amb_bus_scan(struct amb_bus *b, int first, int last, struct amb_bus_found *found,
			 size_t cap);

/** Read len raw bytes at addr of servo id. */
AMB_API int amb_bus_read(struct amb_bus *b, int id, uint16_t addr, uint8_t *data, uint16_t len);
/** Write len raw bytes at addr of servo id (waits for the status unless broadcast). */
AMB_API int amb_bus_write(struct amb_bus *b, int id, uint16_t addr, const uint8_t *data,
			  uint16_t len);
/**
 * Read a register by role (AMB_REG(present_position)) of an added servo,
 * decoded: byte order, sign-magnitude, two's complement.
 * @return 0, or -1 with errno (AMB_ENOSERVO: not added; AMB_ENOTSUP: the
 *         model lacks that register).
 */
AMB_API int amb_bus_read_reg(struct amb_bus *b, int id, size_t reg, int32_t *value);
/** Write a register by role of an added servo. */
AMB_API int amb_bus_write_reg(struct amb_bus *b, int id, size_t reg, int32_t value);

/**
 * Torque on or off: one servo (a write), or every added servo in one sync
 * write when id is AMB_ID_BROADCAST.
 */
AMB_API int amb_bus_torque(struct amb_bus *b, int id, int on);
/** Reboot id (clears an alarm). AMB_ENOTSUP where the protocol has no reboot. */
AMB_API int amb_bus_reboot(struct amb_bus *b, int id);
/**
 * Hardware error bits of id: the Hardware Error Status register where the
 * model has one, else the alarm bits of its status error byte.
 */
AMB_API int amb_bus_hw_error(struct amb_bus *b, int id, uint8_t *bits);

/* Cyclic operations (never retried). */

/**
 * Write goal positions of every added servo, goal_ticks[i] for index i,
 * as one sync-write frame. @return 0 or -1.
 */
AMB_API int amb_bus_write_pose(struct amb_bus *b, const int32_t *goal_ticks);
/**
 * Read the present position of every added servo into present_ticks[i]
 * (left unchanged for a servo that did not answer); ok[i] (may be NULL)
 * says which answered.
 * @return the number that answered (compare with amb_bus_count()), or -1
 *         with errno when nothing could be sent.
 */
AMB_API int amb_bus_read_positions(struct amb_bus *b, int32_t *present_ticks, uint8_t *ok);

/**
 * Read one register (by role) of every added servo the way
 * amb_bus_read_positions() does; values[i] for index i.
 * @return the number that answered, or -1 with errno (AMB_ENOTSUP when the
 *         servos do not all have the register at the same place).
 */
AMB_API int amb_bus_read_all(struct amb_bus *b, size_t reg, int32_t *values, uint8_t *ok);
/** Write one register (by role) of every added servo in one sync-write frame. */
AMB_API int amb_bus_write_all(struct amb_bus *b, size_t reg, const int32_t *values);
/** A servo's health, as its registers read, in the field's units. */
struct amb_bus_health {
	double temp_c;	  /**< Present Temperature, deg C */
	double voltage_v; /**< Present Input Voltage, V */
	double load_pct;  /**< Present Load, % of the stall torque (signed: direction) */
};

/**
 * amb_bus_read_positions() and, in the same transfer, every servo's
 * temperature, input voltage and load: one read of the span of registers
 * from the present position (or the load) to the temperature, which lie
 * together on every model (X series 126..146, AX-12A 36..43, Feetech
 * 56..63). So a health read is the cycle's position read made longer, never
 * a transaction of its own: fast sync read on Protocol 2.0, sync read on
 * Feetech, one read per servo on Protocol 1.0. health[i] is left unchanged
 * for a servo that did not answer.
 * @return the number that answered, or -1 with errno.
 */
AMB_API int amb_bus_read_health(struct amb_bus *b, int32_t *present_ticks,
				struct amb_bus_health *health, uint8_t *ok);

/**
 * Leave servo index i out of the cyclic reads (on = 1; 0 takes it back): a
 * servo found lost costs no timeout every cycle. Its goal still goes out in
 * every sync write; it reads as not answered (ok 0), and no fault is
 * recorded for it. @return 0, or -1 with EINVAL.
 */
AMB_API int amb_bus_set_skip(struct amb_bus *b, int i, int on);

/**
 * The end of this cycle's bus time on amb_bus_now_us()'s clock (0: none,
 * the default: cyclic reads are never tried twice). A cyclic read that lost
 * servos tries them again the slower way while the second try still ends
 * before it: after a corrupt or cut fast sync read, a
 * plain sync read of the servos it lost (one status each, so one bad status
 * costs one servo); then one unicast read of each servo still missing.
 */
AMB_API void amb_bus_set_deadline(struct amb_bus *b, uint64_t t_us);

/** @return the model of servo index i, or NULL. */
AMB_API const struct amb_model *amb_bus_model(const struct amb_bus *b, int i);

/* ---- counters and faults ---- */

/** What one servo did so far. */
struct amb_bus_servo_stats {
	uint64_t requests;	/**< transactions expecting its answer, retries included */
	uint64_t replies;	/**< valid answers */
	uint64_t timeouts;	/**< no (complete) answer in time */
	uint64_t crc_errors;	/**< corrupt answers (CRC, length, truncation) */
	uint64_t status_errors; /**< answers with an error byte set */
	uint64_t retries;	/**< attempts after the first */
	uint8_t last_error;	/**< last status error byte */
};
/** Counters of servo id (any id the bus talked to). */
AMB_API int amb_bus_stats(const struct amb_bus *b, int id, struct amb_bus_servo_stats *st);

/** Whole-bus counters. */
struct amb_bus_totals {
	uint64_t bytes_out;	 /**< bytes written */
	uint64_t bytes_in;	 /**< bytes read */
	uint64_t frames_out;	 /**< instruction packets written */
	uint64_t sync_writes;	 /**< of which sync writes */
	uint64_t replies;	 /**< status packets accepted */
	uint64_t reply_delay_us; /**< return delays the accepted replies include */
	uint64_t garbage_bytes;	 /**< bytes skipped while resynchronising */
	uint64_t echo_bytes;	 /**< our own bytes the adapter echoed, matched and dropped */
	uint64_t echo_faults;	 /**< echoes that did not match what was sent, or never came */
	uint64_t fallback_reads; /**< second reads (fast, then plain sync) of servos a fast sync read lost */
	uint64_t salvaged;	 /**< values taken from the whole pieces of corrupt fast sync read replies */
	uint64_t flushes;	 /**< input flushed before a frame: after an open, a timeout or noise only */
};
AMB_API void amb_bus_totals(const struct amb_bus *b, struct amb_bus_totals *t);
/** @return AMB_ECHO_ON or AMB_ECHO_OFF, or AMB_ECHO_AUTO while nothing has been sent. */
AMB_API int amb_bus_echo(const struct amb_bus *b);

/** Kinds of fault records. */
enum amb_bus_fault_kind {
	AMB_FAULT_TIMEOUT = 1, /**< no answer in time */
	AMB_FAULT_CORRUPT,     /**< answer with bad CRC/length/truncated; detail: errno */
	AMB_FAULT_STATUS,      /**< error byte set; detail: the byte */
	AMB_FAULT_HWERR,       /**< alarm raised (alert bit / alarm bits); detail: the byte */
	AMB_FAULT_UNEXPECTED,  /**< a packet nobody asked for; detail: its id */
	AMB_FAULT_ECHO,	       /**< the echo of a frame differed (collision, wiring) or was short; detail: bytes that matched */
	AMB_FAULT_LOST,	       /**< the port went away (adapter unplugged); detail: the errno; recorded once */
};

/** One fault record. */
struct amb_bus_fault {
	uint64_t t_us; /**< the transport's clock */
	int id;	       /**< servo id, -1 when unknown */
	enum amb_bus_fault_kind kind;
	uint32_t detail;
};

/**
 * Take the oldest fault record. @return 1 when *f was filled, 0 when the
 * ring is empty.
 */
AMB_API int amb_bus_fault_pop(struct amb_bus *b, struct amb_bus_fault *f);
/** @return records lost because the ring was full. */
AMB_API uint64_t amb_bus_faults_lost(const struct amb_bus *b);
/** @return a word for a fault kind ("timeout", "corrupt", ...). */
AMB_API const char *amb_bus_fault_name(enum amb_bus_fault_kind kind);

/**
 * 1 once the port went away: a read or write failed with EIO, ENXIO or
 * ENODEV (a USB adapter unplugged, the far end of a pseudo-terminal closed).
 * From then on every operation fails at once with ENODEV, without I/O,
 * until amb_bus_reopen() succeeds.
 */
AMB_API int amb_bus_lost(const struct amb_bus *b);
/** @return the port name the bus was opened with (a path or USB identity); "" for "sim". */
AMB_API const char *amb_bus_port(const struct amb_bus *b);
/** @return the device that name led to when last opened; "" for "sim". */
AMB_API const char *amb_bus_path(const struct amb_bus *b);
/**
 * Open the port again by the name it was opened with: a USB identity is
 * looked up again (the adapter may come back as another /dev node). The
 * servos, counters and fault ring stay; echo auto finds out again.
 * @return 0, or -1 with errno (the transport's or amb_port_resolve()'s;
 *         AMB_ENOTSUP for "sim"). The old link stays until a new one is open.
 */
AMB_API int amb_bus_reopen(struct amb_bus *b);

/** @return the transport clock, microseconds. */
AMB_API uint64_t amb_bus_now_us(const struct amb_bus *b);

/* ---- timing ---- */

/**
 * The return delay servo id really has (read from its Return Delay Time),
 * for its timeouts and amb_bus_cycle_us(). Until told, the bus assumes the
 * model's default (or amb_bus_config.return_delay_us).
 * @return 0, or -1 with AMB_ENOSERVO.
 */
AMB_API int amb_bus_set_return_delay(struct amb_bus *b, int id, uint32_t return_delay_us);
/** @return the return delay the bus assumes for added servo index i, microseconds. */
AMB_API uint32_t amb_bus_return_delay(const struct amb_bus *b, int i);
/**
 * What one control cycle takes on the wire, at least: the sync write of a
 * pose (*write_us) and the read of the present positions as
 * amb_bus_read_positions() does it (*read_us: request, replies and the
 * servos' return delays), without the timeout margin; *delay_us (may be
 * NULL) is the part of *read_us the servos spend waiting out their return
 * delay (one for a fast sync read, where they answer in one packet; each
 * servo's otherwise).
 * @return 0, or -1 with errno (AMB_ENOTSUP when the servos differ in the register).
 */
AMB_API int amb_bus_cycle_us(const struct amb_bus *b, uint32_t *write_us, uint32_t *read_us,
			     uint32_t *delay_us);

#ifdef __cplusplus
}
#endif

#endif
