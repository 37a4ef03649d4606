/* SPDX-License-Identifier: MIT */
/*
 * ambler run: coming back after a fault, by itself (the recover section,
 * and bus.reconnect for an unplugged adapter). One mechanism for both: the
 * loop's fault policy acts and the loop waits in AMB_LOOP_HOLD; here the run
 * waits with back-off, and at each try finds the adapter again if it went,
 * asks every servo for its hardware-error status (the probe: a silent servo
 * is named), reboots a servo with a latched error only where the puppet
 * allows it, runs the set-up of the start again and resumes with a soft
 * start from the present pose — only once every servo answers. The fault is
 * recovered when that soft start is done and the gait plays; a fault during
 * it is the same fault still, and the tries go on from where they were.
 * Runs on the loop's thread, in the cycle's hook: nothing here blocks but
 * the probes' own bus time (a few timeouts per try).
 */
#include "cli.h"
#include "run.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* bus.reconnect without a recover section: its waits as they always were */
#define RECONNECT_FIRST_S 0.1
#define RECONNECT_MAX_S 2.0

enum { RECOVER_IDLE, RECOVER_WAITING, RECOVER_RESUMING, RECOVER_GAVE_UP };

/* The recover section's waits, tries and limits. */
static void take_numbers(struct run_recover *rc, const struct amb_recover *pr)
{
	rc->first_s = pr->first_wait_s;
	rc->longest_s = pr->longest_wait_s;
	rc->jitter = pr->jitter;
	rc->tries_max = pr->tries;
	rc->give_up_after_s = pr->give_up_after_s;
	rc->reboot = pr->reboot;
}

int run_recover_init(struct run *r, int service)
{
	const struct amb_puppet *p = &r->rs.puppet;
	const struct amb_recover *pr = &p->recover;
	struct run_recover *rc = &r->rc;
	memset(rc, 0, sizeof *rc);
	rc->servos = pr->enabled == AMB_RECOVER_ON || (pr->enabled == AMB_RECOVER_SERVICE && service);
	/* an explicit bus.reconnect: false keeps the adapter out of it */
	rc->port = p->reconnect || (rc->servos && !p->reconnect_line);
	if (rc->servos) {
		take_numbers(rc, pr);
	} else {
		rc->first_s = RECONNECT_FIRST_S;
		rc->longest_s = RECONNECT_MAX_S;
	}
	/* puppets on one supply must not retry in step: each its own dice */
	rc->rng = ((uint64_t)getpid() << 32) ^ (uint64_t)time(NULL) ^ 0x9e3779b97f4a7c15ULL;
	return rc->servos;
}

void run_recover_retune(struct run *r, const struct amb_recover *pr, char *out, size_t cap)
{
	struct run_recover *rc = &r->rc;
	out[0] = '\0';
	if (!rc->servos)
		return; /* off at the start: recover.enabled is named as needing a restart */
	if (rc->first_s == pr->first_wait_s && rc->longest_s == pr->longest_wait_s &&
	    rc->jitter == pr->jitter && rc->tries_max == pr->tries &&
	    rc->give_up_after_s == pr->give_up_after_s && rc->reboot == pr->reboot)
		return;
	take_numbers(rc, pr);
	snprintf(out, cap, "waits %g..%g s, jitter %g, %d tries%s, give up after %g s%s, reboot %s",
		 rc->first_s, rc->longest_s, rc->jitter, rc->tries_max,
		 rc->tries_max ? "" : " (no limit)", rc->give_up_after_s,
		 rc->give_up_after_s > 0 ? "" : " (no limit)", rc->reboot ? "on" : "off");
}

/* A uniform number in [-1, 1) (xorshift64*). */
static double dice(struct run_recover *rc)
{
	uint64_t x = rc->rng;
	x ^= x >> 12;
	x ^= x << 25;
	x ^= x >> 27;
	rc->rng = x;
	return (double)((x * 2685821657736338717ULL) >> 11) / 4503599627370496.0 - 1.0;
}

static void say(struct run *r, const char *line)
{
	if (!r->quiet)
		printer_message(&r->printer, line);
}

/* No more tries: recorded, told, and the run ends (its stop policy) with exit 4. */
static void give_up(struct run *r, struct amb_loop *l, double t)
{
	struct run_recover *rc = &r->rc;
	char detail[AMB_EVENT_DETAIL_MAX], line[PRINTER_LINE];
	snprintf(detail, sizeof detail, "%d tries in %.1f s", rc->tries, t - rc->since);
	amb_loop_note(l, t, -1, AMB_EV_GAVE_UP, rc->tries, detail);
	snprintf(line, sizeof line, "%.3f s: recover: gave up after %d tr%s in %.1f s%s%s; the run ends",
		 t, rc->tries, rc->tries == 1 ? "y" : "ies", t - rc->since, rc->missing[0] ? ": " : "",
		 rc->missing);
	say(r, line);
	rc->phase = RECOVER_GAVE_UP;
	rc->gave_up = 1;
	amb_loop_stop(l);
}

/* The next try: the wait doubles from the first to the longest, jittered; or give up. */
static void schedule(struct run *r, struct amb_loop *l, double t)
{
	struct run_recover *rc = &r->rc;
	char detail[AMB_EVENT_DETAIL_MAX], line[PRINTER_LINE];
	double wait = rc->first_s * pow(2, rc->tries), left;
	if (rc->tries_max && rc->tries >= rc->tries_max) {
		give_up(r, l, t);
		return;
	}
	wait = fmin(wait, rc->longest_s) * (1 + rc->jitter * dice(rc));
	if (rc->give_up_after_s > 0) {
		left = rc->since + rc->give_up_after_s - t;
		if (left <= 0) {
			give_up(r, l, t);
			return;
		}
		wait = fmin(wait, left); /* the last try at the limit */
	}
	rc->phase = RECOVER_WAITING;
	rc->at = t + wait;
	snprintf(detail, sizeof detail, "try %d in %.2f s", rc->tries + 1, wait);
	amb_loop_note(l, t, -1, AMB_EV_RECOVER_WAIT, wait, detail);
	snprintf(line, sizeof line, "%.3f s: recover: %s%s%strying again in %.1f s (try %d)", t,
		 rc->missing[0] ? rc->missing : "", rc->missing[0] ? "; " : "",
		 rc->tries ? "" : "holding, ", wait, rc->tries + 1);
	say(r, line);
}

/* What a try found wrong: an event each, the first few in the message. */
static void missing(struct run *r, struct amb_loop *l, double t, int servo, const char *what)
{
	struct run_recover *rc = &r->rc;
	const struct amb_puppet *p = &r->rs.puppet;
	char detail[AMB_LABEL_MAX + 128], who[AMB_LABEL_MAX + 24]; /* the ring keeps what fits */
	size_t n = strlen(rc->missing);
	if (servo >= 0)
		snprintf(who, sizeof who, "servo %d (%s)", p->servo[servo].id, p->servo[servo].label);
	else
		snprintf(who, sizeof who, "%s", "");
	snprintf(detail, sizeof detail, "%s%s%s", servo >= 0 ? p->servo[servo].label : "",
		 servo >= 0 ? " " : "", what);
	amb_loop_note(l, t, servo >= 0 ? p->servo[servo].id : -1, AMB_EV_RECOVER_MISSING, rc->tries,
		      detail);
	if (rc->n_missing++ < 3)
		snprintf(rc->missing + n, sizeof rc->missing - n, "%s%s%s%s", n ? ", " : "", who,
			 who[0] ? " " : "", what);
	else if (rc->n_missing == 4)
		snprintf(rc->missing + n, sizeof rc->missing - n, ", ...");
}

/* The adapter, if it went away: open it again by the name it was given. 0 when it is there. */
static int find_adapter(struct run *r, struct amb_loop *l, double t)
{
	struct amb_bus *bus = r->rs.bus;
	char detail[AMB_EVENT_DETAIL_MAX + 300], what[300]; /* the ring keeps what fits */
	if (!r->port_lost || !amb_bus_lost(bus))
		return 0;
	if (!r->rc.port) {
		missing(r, l, t, -1, "adapter away (bus.reconnect: false)");
		return -1;
	}
	if (amb_bus_reopen(bus) < 0) {
		snprintf(what, sizeof what, "adapter %s still away", amb_bus_port(bus));
		missing(r, l, t, -1, what);
		return -1;
	}
	snprintf(detail, sizeof detail, "%s: %s", amb_bus_port(bus), amb_bus_path(bus));
	amb_loop_note(l, t, -1, AMB_EV_RECONNECT, 0, detail);
	return 0;
}

/*
 * Every servo's hardware-error status, one by one (a lost servo is left
 * out of the cyclic reads, not of these): silent ones and latched errors
 * are named. A latched error clears only by a reboot (or a power cycle):
 * with recover.reboot the servo is rebooted — it lets go of its load — and
 * asked again. @return the servos still wrong.
 */
static int probe_servos(struct run *r, struct amb_loop *l, double t)
{
	struct amb_bus *bus = r->rs.bus;
	const struct amb_puppet *p = &r->rs.puppet;
	char what[96];
	int wrong = 0;
	for (int i = 0; i < p->n_servos; i++) {
		uint8_t bits = 0;
		int id = p->servo[i].id;
		if (amb_bus_hw_error(bus, id, &bits) < 0) {
			missing(r, l, t, i, "still silent");
			wrong++;
			continue;
		}
		if (!bits)
			continue;
		if (r->rc.reboot && r->rs.io->reboot && r->rs.io->reboot(r->rs.io->ctx, i) == 0) {
			snprintf(what, sizeof what, "hardware error 0x%02x: rebooted", bits);
			amb_loop_note(l, t, id, AMB_EV_RECOVER_REBOOT, bits, what);
			if (amb_bus_hw_error(bus, id, &bits) == 0 && !bits)
				continue;
			missing(r, l, t, i, "not back from its reboot yet");
		} else {
			snprintf(what, sizeof what, "hardware error 0x%02x latched%s", bits,
				 r->rc.reboot ? "" : " (recover.reboot: false)");
			missing(r, l, t, i, what);
		}
		wrong++;
	}
	return wrong;
}

/* One try: adapter, servos, set-up, resume. */
static void try_once(struct run *r, struct amb_loop *l, double t)
{
	struct run_recover *rc = &r->rc;
	struct amb_diag d = {0};
	char detail[AMB_EVENT_DETAIL_MAX], line[PRINTER_LINE];
	rc->tries++;
	rc->missing[0] = '\0';
	rc->n_missing = 0;
	if (rc->tries_max)
		snprintf(detail, sizeof detail, "try %d of %d", rc->tries, rc->tries_max);
	else
		snprintf(detail, sizeof detail, "try %d", rc->tries);
	amb_loop_note(l, t, -1, AMB_EV_RECOVER_TRY, rc->tries, detail);
	if (r->rs.bus && (find_adapter(r, l, t) < 0 || probe_servos(r, l, t) > 0)) {
		schedule(r, l, t);
		return;
	}
	/*
	 * Every servo answers. It may have lost power (RAM defaults: return
	 * delay, limits, Bus Watchdog) or been rebooted: the set-up of the start
	 * again (its writes are setup events; quiet: this is the loop's thread).
	 */
	if (run_setup_servos(&r->rs, l, r->read_every, 1) != CLI_EXIT_OK) {
		missing(r, l, t, -1, "the set-up failed");
		schedule(r, l, t);
		return;
	}
	if (amb_loop_resume(l, t, &d) < 0) {
		missing(r, l, t, -1, d.msg);
		schedule(r, l, t);
		return;
	}
	rc->phase = RECOVER_RESUMING;
	if (r->port_lost) {
		r->port_lost = 0;
		r->reconnects++;
		snprintf(line, sizeof line,
			 "%.3f s: %s: adapter back on %s; soft start from the present pose", t,
			 amb_bus_port(r->rs.bus), amb_bus_path(r->rs.bus));
	} else {
		snprintf(line, sizeof line,
			 "%.3f s: recover: every servo answers (try %d); soft start from the "
			 "present pose",
			 t, rc->tries);
	}
	say(r, line);
}

/* The adapter went away: recorded and told once, whatever comes after. */
static void note_port_lost(struct run *r, struct amb_loop *l, double t)
{
	struct amb_bus *bus = r->rs.bus;
	char line[PRINTER_LINE], detail[AMB_EVENT_DETAIL_MAX];
	if (r->rs.sim || r->rs.dsim || !bus || r->port_lost || !amb_bus_lost(bus))
		return; /* a simulated device never goes away; other drives report their own faults */
	r->port_lost = 1;
	r->losses++;
	snprintf(detail, sizeof detail, "%s", amb_bus_port(bus));
	amb_loop_note(l, t, -1, AMB_EV_PORT_LOST, 0, detail);
	snprintf(line, sizeof line, "%.3f s: %s: adapter lost (unplugged?)%s", t, amb_bus_port(bus),
		 r->rc.port ? "; holding, looking for it again" : "");
	say(r, line);
}

void run_recover(struct run *r, struct amb_loop *l, double t, int stopping)
{
	struct run_recover *rc = &r->rc;
	struct amb_loop_status st;
	char detail[AMB_EVENT_DETAIL_MAX], line[PRINTER_LINE];
	note_port_lost(r, l, t);
	amb_loop_status(l, &st);
	if (st.state == AMB_LOOP_DONE || rc->phase == RECOVER_GAVE_UP)
		return;
	if (st.faults > rc->faults_seen) {
		if (rc->phase == RECOVER_IDLE) {
			/* a new fault: the loop's policy acts; this is the wait before the first try */
			rc->faults_before = rc->faults_seen;
			rc->since = t;
			rc->tries = 0;
			rc->missing[0] = '\0';
			if (r->port_lost ? rc->port : rc->servos)
				schedule(r, l, t);
			else
				rc->unrecoverable = 1;
		} else if (rc->phase == RECOVER_RESUMING) {
			/* during the resumed soft start: the same fault, the tries go on */
			snprintf(rc->missing, sizeof rc->missing, "a fault during the resumed soft start");
			schedule(r, l, t);
		}
		rc->faults_seen = st.faults;
	}
	if (rc->phase == RECOVER_RESUMING && st.state == AMB_LOOP_GAIT) {
		snprintf(detail, sizeof detail, "after %.1f s, %d tr%s", t - rc->since, rc->tries,
			 rc->tries == 1 ? "y" : "ies");
		amb_loop_note(l, t, -1, AMB_EV_RECOVERED, rc->tries, detail);
		snprintf(line, sizeof line, "%.3f s: recover: recovered %s; the show goes on", t,
			 detail);
		say(r, line);
		rc->faults_recovered += st.faults - rc->faults_before;
		rc->phase = RECOVER_IDLE;
	}
	if (rc->phase == RECOVER_WAITING && st.state == AMB_LOOP_HOLD && t >= rc->at && !stopping)
		try_once(r, l, t);
}

void run_condition(const struct run *r, double t, char *out, size_t cap)
{
	const struct run_recover *rc = &r->rc;
	const char *lost = r->port_lost ? "adapter lost" : "";
	const char *sep = r->port_lost ? ", " : "";
	if (r->gpio.tripped)
		snprintf(out, cap, "%s", r->gpio.released ? "e-stop released, waiting for a start"
							  : "e-stop tripped");
	else if (r->gpio.resuming)
		snprintf(out, cap, "starting after the e-stop");
	else if (rc->phase == RECOVER_WAITING)
		snprintf(out, cap, "%s%srecover: try %d in %.1f s", lost, sep, rc->tries + 1,
			 rc->at > t ? rc->at - t : 0.0);
	else if (rc->phase == RECOVER_RESUMING)
		snprintf(out, cap, "recover: resuming (try %d)", rc->tries);
	else if (rc->phase == RECOVER_GAVE_UP)
		snprintf(out, cap, "%s%srecover: gave up after %d tr%s", lost, sep, rc->tries,
			 rc->tries == 1 ? "y" : "ies");
	else
		snprintf(out, cap, "%s", lost);
}

int run_recover_exit(const struct run *r, unsigned long faults)
{
	const struct run_recover *rc = &r->rc;
	if (!faults)
		return CLI_EXIT_OK;
	/* recovered from every fault, and none left open: a normal end */
	return rc->phase == RECOVER_IDLE && !rc->unrecoverable && rc->faults_recovered == faults
		   ? CLI_EXIT_OK
		   : CLI_EXIT_IO;
}
