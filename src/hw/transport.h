/* SPDX-License-Identifier: MIT */
/* The transports compiled into the library; bus.c lists them by name. */
#ifndef AMBLER_HW_TRANSPORT_H
#define AMBLER_HW_TRANSPORT_H

#include "ambler/bus.h"

#include <stdint.h>

extern const struct amb_transport_ops amb_transport_sim;    /* src/sim/transport.c */
extern const struct amb_transport_ops amb_transport_pty;    /* src/hw/tty.c */
extern const struct amb_transport_ops amb_transport_serial; /* src/hw/serialport.c */

/* CLOCK_MONOTONIC in microseconds. */
uint64_t amb_mono_us(void);
/* The now_us of a transport on the wall clock (pty, serial): amb_mono_us(). */
uint64_t amb_transport_wall_us(void *priv);

/*
 * Claim fd for this process alone: flock (honoured by every ambler, root
 * or not) and TIOCEXCL (refuses other openers but root).
 * @return 0, or -1 with errno EBUSY when another process holds the port.
 */
int amb_tty_claim(int fd);
/* Undo TIOCEXCL before closing: a pty's far end keeps the flag alive. */
void amb_tty_release(int fd);

#endif
