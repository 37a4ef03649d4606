/* SPDX-License-Identifier: MIT */
/*
 * The bus figures' baselines: a Protocol 2.0 host as a competent engineer
 * would write it straight from the e-manual, without the library. Packets
 * are built byte by byte and checked with the bitwise CRC-16 (no table);
 * the cycle loop sends a sync write and a fast sync read and reads the
 * reply, talking to the chain directly (in-process) or to a pseudo-terminal
 * with plain read()/write()/poll(). It puts the same bytes on the wire as
 * the bus does, so its rates and wire fractions compare one to one.
 */
#include "bench.h"

#include "ambler/sim.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#define INST_STATUS 0x55
#define INST_SYNC_WRITE 0x83
#define INST_FAST_SYNC_READ 0x8A
#define ID_BROADCAST 0xFE
#define PTY_TIMEOUT_MS 100

/* CRC-16/BUYPASS (polynomial 0x8005), one bit at a time as the e-manual gives it. */
static uint16_t plain_crc(const uint8_t *p, size_t n)
{
	uint16_t crc = 0;
	for (size_t i = 0; i < n; i++) {
		crc ^= (uint16_t)(p[i] << 8);
		for (int b = 0; b < 8; b++)
			crc = (uint16_t)(crc & 0x8000 ? (crc << 1) ^ 0x8005 : crc << 1);
	}
	return crc;
}

/* Header, id, length, INST, params (FF FF FD gets an extra FD), CRC. */
static size_t plain_packet(uint8_t *out, uint8_t id, uint8_t instr, const uint8_t *par, size_t n)
{
	size_t k = 7;
	uint16_t crc;
	out[0] = 0xFF;
	out[1] = 0xFF;
	out[2] = 0xFD;
	out[3] = 0x00;
	out[4] = id;
	out[k++] = instr;
	for (size_t i = 0; i < n; i++) {
		out[k++] = par[i];
		if (k >= 10 && out[k - 3] == 0xFF && out[k - 2] == 0xFF && out[k - 1] == 0xFD)
			out[k++] = 0xFD;
	}
	out[5] = (uint8_t)((k - 7 + 2) & 0xFF);
	out[6] = (uint8_t)((k - 7 + 2) >> 8);
	crc = plain_crc(out, k);
	out[k++] = (uint8_t)(crc & 0xFF);
	out[k++] = (uint8_t)(crc >> 8);
	return k;
}

size_t plain_sync_write(uint8_t *out, uint16_t addr, const uint8_t *ids, const uint32_t *values,
			int n)
{
	uint8_t par[4 + 5 * 253];
	size_t k = 0;
	par[k++] = (uint8_t)(addr & 0xFF);
	par[k++] = (uint8_t)(addr >> 8);
	par[k++] = 4;
	par[k++] = 0;
	for (int i = 0; i < n; i++) {
		par[k++] = ids[i];
		for (int b = 0; b < 4; b++)
			par[k++] = (uint8_t)(values[i] >> (8 * b));
	}
	return plain_packet(out, ID_BROADCAST, INST_SYNC_WRITE, par, k);
}

size_t plain_fast_sync_read(uint8_t *out, uint16_t addr, const uint8_t *ids, int n)
{
	uint8_t par[4 + 253];
	size_t k = 0;
	par[k++] = (uint8_t)(addr & 0xFF);
	par[k++] = (uint8_t)(addr >> 8);
	par[k++] = 4;
	par[k++] = 0;
	for (int i = 0; i < n; i++)
		par[k++] = ids[i];
	return plain_packet(out, ID_BROADCAST, INST_FAST_SYNC_READ, par, k);
}

int plain_status(const uint8_t *buf, size_t len, size_t *used, struct plain_status *st)
{
	size_t i = 0, plen, end;
	while (i + 4 <= len &&
	       !(buf[i] == 0xFF && buf[i + 1] == 0xFF && buf[i + 2] == 0xFD && buf[i + 3] == 0))
		i++;
	if (i + 11 > len)
		return -1;
	plen = (size_t)buf[i + 5] | (size_t)buf[i + 6] << 8;
	end = i + 7 + plen;
	if (plen < 4 || end > len || buf[i + 7] != INST_STATUS ||
	    plain_crc(buf + i, 7 + plen - 2) != (buf[end - 2] | buf[end - 1] << 8))
		return -1;
	st->id = buf[i + 4];
	st->error = buf[i + 8];
	st->nparams = 0;
	for (size_t r = i + 9; r < end - 2; r++) {
		/* FF FF FD FD: the second FD is stuffing */
		if (r >= i + 10 && buf[r] == 0xFD && buf[r - 1] == 0xFD && buf[r - 2] == 0xFF &&
		    buf[r - 3] == 0xFF)
			continue;
		if (st->nparams < sizeof st->params)
			st->params[st->nparams++] = buf[r];
	}
	*used = end;
	return 0;
}

/* The fast sync read's one reply: per servo ERR ID DATA[4] CRC. Returns the servos in it. */
static int plain_fast_reply(const uint8_t *buf, size_t len, int n, int32_t *present)
{
	size_t total = 8 + (size_t)n * 8;
	if (len < total || buf[0] != 0xFF || buf[1] != 0xFF || buf[2] != 0xFD || buf[3] != 0 ||
	    buf[4] != ID_BROADCAST || buf[7] != INST_STATUS ||
	    ((size_t)buf[5] | (size_t)buf[6] << 8) != total - 7 ||
	    plain_crc(buf, total - 2) != (buf[total - 2] | buf[total - 1] << 8))
		return 0;
	for (int i = 0; i < n; i++) {
		const uint8_t *d = buf + 8 + 8 * i + 2;
		present[i] = (int32_t)((uint32_t)d[0] | (uint32_t)d[1] << 8 | (uint32_t)d[2] << 16 |
				       (uint32_t)d[3] << 24);
	}
	return n;
}

/* Where the plain host's bytes go: the chain itself, or a pseudo-terminal. */
struct plain_host {
	struct amb_sim *sim;
	int fd, pace;
	uint64_t wall0_ns;
	double sim0_s;
};

/* Paced: the chain's clock never lags the wall clock. */
static void catch_up(struct plain_host *h)
{
	if (h->pace)
		amb_sim_advance(h->sim, h->sim0_s + (double)(bench_now_ns() - h->wall0_ns) * 1e-9);
}

static int host_send(struct plain_host *h, const uint8_t *buf, size_t n)
{
	if (h->sim) {
		catch_up(h);
		/* the servos act once the last byte is in: 10 bits a byte */
		amb_sim_advance(h->sim,
				amb_sim_time(h->sim) + (double)n * 10.0 / amb_sim_baud(h->sim));
		amb_sim_input(h->sim, buf, n);
		return 0;
	}
	while (n > 0) {
		ssize_t w = write(h->fd, buf, n);
		if (w < 0 && errno != EINTR && errno != EAGAIN)
			return -1;
		if (w > 0) {
			buf += w;
			n -= (size_t)w;
		}
	}
	return 0;
}

/* Up to n reply bytes: what the chain has queued, or what the pty gives within its timeout. */
static size_t host_recv(struct plain_host *h, uint8_t *buf, size_t n)
{
	size_t got = 0;
	if (h->sim) {
		double due = amb_sim_due(h->sim, n);
		if (due < 0)
			return 0;
		if (h->pace) { /* sleep until the bytes are in, on the wall clock */
			uint64_t t = h->wall0_ns + (uint64_t)((due - h->sim0_s) * 1e9);
			struct timespec ts = {(time_t)(t / 1000000000u), (long)(t % 1000000000u)};
			while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR)
				;
		}
		amb_sim_advance(h->sim, due);
		return amb_sim_output(h->sim, buf, n);
	}
	while (got < n) {
		struct pollfd pfd = {.fd = h->fd, .events = POLLIN};
		ssize_t r;
		if (poll(&pfd, 1, PTY_TIMEOUT_MS) <= 0)
			break;
		r = read(h->fd, buf + got, n - got);
		if (r <= 0 && errno != EINTR && errno != EAGAIN)
			break;
		if (r > 0)
			got += (size_t)r;
	}
	return got;
}

static int plain_cycles(struct plain_host *h, double run_s, struct bench_cycles *out)
{
	uint8_t ids[BENCH_SERVOS], tx[512], rx[512];
	uint32_t goal[BENCH_SERVOS];
	int32_t present[BENCH_SERVOS];
	size_t want = 8 + BENCH_SERVOS * 8;
	uint64_t start, n = 0;
	double sim_start = h->sim ? amb_sim_time(h->sim) : 0, dt;
	memset(out, 0, sizeof *out);
	for (int i = 0; i < BENCH_SERVOS; i++)
		ids[i] = (uint8_t)(i + 1);
	start = bench_now_ns();
	do {
		size_t got;
		for (int i = 0; i < BENCH_SERVOS; i++)
			goal[i] = 2047 + (uint32_t)((n + (uint64_t)i) % 64);
		if (host_send(h, tx, plain_sync_write(tx, 116, ids, goal, BENCH_SERVOS)) ||
		    host_send(h, tx, plain_fast_sync_read(tx, 132, ids, BENCH_SERVOS)))
			return -1;
		got = host_recv(h, rx, want);
		out->incomplete += BENCH_SERVOS - plain_fast_reply(rx, got, BENCH_SERVOS, present);
		if (got < want && h->fd >= 0)
			tcflush(h->fd, TCIFLUSH); /* a late tail would misalign the next reply */
		n++;
	} while ((dt = (double)(bench_now_ns() - start) * 1e-9) < run_s);
	out->per_s = (double)n / dt;
	/* free-running in-process, the chain's clock moved by exactly the wire time */
	if (h->sim && !h->pace)
		out->wire_s = (amb_sim_time(h->sim) - sim_start) / (double)n;
	return 0;
}

int plain_cycles_inproc(struct amb_sim *sim, int pace, double run_s, struct bench_cycles *out)
{
	struct plain_host h = {.sim = sim, .fd = -1, .pace = pace};
	h.wall0_ns = bench_now_ns();
	h.sim0_s = amb_sim_time(sim);
	return plain_cycles(&h, run_s, out);
}

int plain_cycles_pty(const char *path, double run_s, struct bench_cycles *out)
{
	struct plain_host h = {.fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK)};
	struct termios tio;
	int rc;
	if (h.fd < 0)
		return -1;
	if (tcgetattr(h.fd, &tio) == 0) {
		cfmakeraw(&tio);
		tcsetattr(h.fd, TCSANOW, &tio);
	}
	rc = plain_cycles(&h, run_s, out);
	close(h.fd);
	return rc;
}
