/* SPDX-License-Identifier: MIT */
/*
 * Transport "serial": a real serial port (USB-to-TTL/RS-485 adapter) through
 * libserialport, 8N1, no flow control. Built only when CMake finds the
 * library.
 */
#include "transport.h"

#include <errno.h>
#include <limits.h>
#include <libserialport.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* What the margin allows beyond the adapter's latency: a scheduling slice. */
#define SERIAL_SLACK_US 1000

struct serial {
	struct sp_port *port;
	uint32_t baud;
	uint32_t margin_us; /* the adapter's latency timer plus slack, or the default */
};

/*
 * An FTDI adapter holds received bytes up to its latency timer (16 ms by
 * default) before it sends them over USB: that, not a guess, is the margin.
 * sysfs has it at class/tty/NAME/device/latency_timer; AMBLER_SYSFS_ROOT
 * and AMBLER_DEV_ROOT (tests only) stand in for /sys and /dev.
 */
static uint32_t latency_margin_us(const char *port)
{
	const char *root = getenv("AMBLER_SYSFS_ROOT");
	const char *dev = getenv("AMBLER_DEV_ROOT");
	const char *name = port;
	char path[PATH_MAX + 64], real[PATH_MAX];
	size_t n_dev = dev && *dev ? strlen(dev) : 0;
	FILE *f;
	unsigned ms;
	int n;
	/* the tty's name: a node of the dev root, or what a link (by-id) leads to */
	if (n_dev && !strncmp(port, dev, n_dev) && port[n_dev] == '/' && !strchr(port + n_dev + 1, '/'))
		name = port + n_dev + 1;
	else if (realpath(port, real))
		name = real;
	if (!strncmp(name, "/dev/", 5))
		name += 5;
	snprintf(path, sizeof path, "%s/class/tty/%s/device/latency_timer",
		 root && *root ? root : "/sys", name);
	f = fopen(path, "r");
	if (!f)
		return 0;
	n = fscanf(f, "%u", &ms);
	fclose(f);
	return n == 1 && ms <= 255 ? ms * 1000u + SERIAL_SLACK_US : 0;
}

/* libserialport fails with its own codes; SP_ERR_FAIL leaves errno set by the OS. */
static int fail(enum sp_return rc)
{
	if (rc == SP_ERR_ARG)
		errno = EINVAL;
	else if (rc == SP_ERR_MEM)
		errno = ENOMEM;
	else if (rc == SP_ERR_SUPP)
		errno = AMB_ENOTSUP;
	else if (rc != SP_ERR_FAIL || !errno)
		errno = EIO;
	return -1;
}

static int serial_set_baud(void *priv, uint32_t baud)
{
	struct serial *s = priv;
	enum sp_return rc = sp_set_baudrate(s->port, (int)baud);
	if (rc != SP_OK)
		return fail(rc);
	s->baud = baud;
	return 0;
}

static void serial_close(void *priv)
{
	struct serial *s = priv;
	if (!s)
		return;
	if (s->port) {
		int fd;
		if (sp_get_port_handle(s->port, &fd) == SP_OK)
			amb_tty_release(fd);
		sp_close(s->port);
		sp_free_port(s->port);
	}
	free(s);
}

static void *serial_open(const char *port, uint32_t baud, void *arg, int flags)
{
	struct serial *s;
	enum sp_return rc;
	char real[PATH_MAX];
	(void)arg;
	(void)flags;
	if (!port || !*port) {
		errno = EINVAL;
		return NULL;
	}
	/* libserialport says only SP_ERR_ARG for a port that does not exist */
	if (access(port, F_OK) < 0)
		return NULL;
	s = calloc(1, sizeof *s);
	if (!s)
		return NULL;
	/*
	 * libserialport 0.1.1 finds a port in sysfs by the name after "/dev/":
	 * a link (/dev/serial/by-id/..., a udev alias) must be followed first
	 */
	rc = sp_get_port_by_name(realpath(port, real) ? real : port, &s->port);
	if (rc == SP_ERR_ARG) {
		/* it exists (checked above), but libserialport knows no port there */
		free(s);
		errno = ENOTTY;
		return NULL;
	}
	if (rc == SP_OK)
		rc = sp_open(s->port, SP_MODE_READ_WRITE);
	if (rc == SP_OK) {
		int fd;
		if (sp_get_port_handle(s->port, &fd) == SP_OK && amb_tty_claim(fd) < 0) {
			int e = errno;
			sp_close(s->port);
			sp_free_port(s->port);
			free(s);
			errno = e;
			return NULL;
		}
		rc = sp_set_bits(s->port, 8);
	}
	if (rc == SP_OK)
		rc = sp_set_parity(s->port, SP_PARITY_NONE);
	if (rc == SP_OK)
		rc = sp_set_stopbits(s->port, 1);
	if (rc == SP_OK)
		rc = sp_set_flowcontrol(s->port, SP_FLOWCONTROL_NONE);
	if (rc == SP_OK)
		rc = sp_set_baudrate(s->port, (int)baud);
	if (rc != SP_OK) {
		int e;
		fail(rc);
		e = errno;
		if (s->port && rc != SP_ERR_ARG)
			sp_close(s->port);
		if (s->port)
			sp_free_port(s->port);
		free(s);
		errno = e;
		return NULL;
	}
	sp_flush(s->port, SP_BUF_BOTH);
	s->baud = baud;
	s->margin_us = latency_margin_us(port);
	if (!s->margin_us)
		s->margin_us = amb_transport_serial.margin_us;
	return s;
}

/*
 * A write's budget is its bytes on the wire plus the link's margin; one that
 * cannot be handed over by then (a stuck adapter whose buffer is full) fails
 * with ETIMEDOUT instead of stalling the control loop. It does not wait for
 * the output queue to drain: the bus counts the reply's time from the
 * frame's wire time (reply_from_us() in bus.c), and a USB adapter's queue
 * empties when its buffer has the bytes, not when the wire does, so the
 * wait would only add a poll's latency to every frame.
 */
static ssize_t serial_write(void *priv, const uint8_t *buf, size_t n)
{
	struct serial *s = priv;
	uint64_t budget = (uint64_t)n * 10u * 1000000u / (s->baud ? s->baud : 1) + s->margin_us;
	unsigned ms = (unsigned)(budget / 1000 + 1);
	enum sp_return rc = sp_blocking_write(s->port, buf, n, ms);
	if (rc < 0)
		return fail(rc);
	if ((size_t)rc != n) {
		errno = ETIMEDOUT;
		return -1;
	}
	return (ssize_t)n;
}

static uint32_t serial_link_margin_us(void *priv)
{
	const struct serial *s = priv;
	return s->margin_us;
}

static ssize_t serial_read(void *priv, uint8_t *buf, size_t n, uint32_t timeout_us)
{
	struct serial *s = priv;
	/*
	 * libserialport counts milliseconds, and 0 would mean "forever". Round up
	 * without timeout_us + 999, which wraps to 0 for the longest timeouts.
	 */
	unsigned ms = timeout_us / 1000 + (timeout_us % 1000 != 0);
	enum sp_return rc = sp_blocking_read(s->port, buf, n, ms ? ms : 1);
	return rc < 0 ? fail(rc) : (ssize_t)rc;
}

static int serial_flush(void *priv)
{
	struct serial *s = priv;
	enum sp_return rc = sp_flush(s->port, SP_BUF_INPUT);
	return rc == SP_OK ? 0 : fail(rc);
}

const struct amb_transport_ops amb_transport_serial = {
    .name = "serial",
    .description = "a serial port through libserialport (USB2Dynamixel, U2D2, URT-1, ...)",
    .version = 1,
    /* USB adapters deliver in latency-timer ticks (FTDI: 16 ms unless lowered) */
    .margin_us = 20000,
    .open = serial_open,
    .close = serial_close,
    .write = serial_write,
    .read = serial_read,
    .flush = serial_flush,
    .set_baud = serial_set_baud,
    .now_us = amb_transport_wall_us,
    .link_margin_us = serial_link_margin_us,
};
