/* SPDX-License-Identifier: MIT */
/*
 * ambler run, the exhibit's GPIO lines (docs/gpio.md): the e-stop, checked
 * first in every cycle on the loop's thread, whose trip cuts torque at once
 * and waits for its release and a start; the start/next button; the
 * servo-power relay; the status LED. On a simulated bus the lines are
 * simulated too, driven by --sim-gpio.
 */
#include "cli.h"
#include "notify.h"
#include "run.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

/* How long a start after the e-stop waits for the servos to answer (powering up). */
#define RESUME_WAIT_S 3.0

static void note(struct run *r, int kind, double value, const char *detail)
{
	if (r->loop)
		amb_loop_note(r->loop, -1, -1, kind, value, detail);
}

static void say(struct run *r, double t, const char *what)
{
	char line[PRINTER_LINE];
	if (r->quiet || !r->printer.started)
		return;
	snprintf(line, sizeof line, "%.3f s: %s", t, what);
	printer_message(&r->printer, line);
}

static void relay(struct run *r, int on, const char *why)
{
	struct run_gpio *gp = &r->gpio;
	if (gp->relay < 0 || gp->relay_on == on)
		return;
	/* off is tried even when the last write failed: it is the safe side */
	if (amb_gpio_set(gp->g, gp->relay, on) < 0 && on)
		return;
	gp->relay_on = on;
	note(r, AMB_EV_RELAY, on, why);
}

/* How long a simulated exhibit waits, tripped before the start, for its script to release it. */
#define SIM_WAIT_MAX_S 60.0

/*
 * Tripped before the start: torque never goes on, and the run waits, as it
 * does after a trip, for the line's release and then a start (the button).
 * A restart by the service manager must not be a way round the start. Under
 * systemd the wait is the service doing its job: it says READY=1 with a
 * STATUS= that names the e-stop and pings the watchdog while it waits, so
 * that TimeoutStartSec does not restart it again and again until the start
 * limit leaves the exhibit stopped for good. Simulated lines with
 * --no-realtime run the script's time from here without sleeping, and a
 * script that never releases it ends the wait. @return 0 to go on, or an
 * exit code after the message.
 */
static int read_lines(struct run *r, struct amb_loop *l, double t);

static int wait_before_start(struct run *r, int sim)
{
	struct run_gpio *gp = &r->gpio;
	const struct timespec nap = {0, 10 * 1000000L};
	/* a quarter of the watchdog's interval, on the wait's own ten-millisecond ticks */
	double ping_s = (double)notify_watchdog_usec() * 1e-6 / 4, pinged = 0;
	int sleeps = !sim || r->realtime;
	if (gp->start < 0) {
		cli_error("the e-stop is tripped (or cannot be read) and the puppet has no start "
			  "button (gpio.start) to go on after its release: torque never went on");
		return CLI_EXIT_IO;
	}
	cli_warn("the e-stop is tripped (or cannot be read): torque stays off; release it, "
		 "then press start");
	notify_send("READY=1\nSTATUS=e-stop tripped before the start: torque off; release it, "
		    "then press start");
	for (double t = 0; !sim || t <= SIM_WAIT_MAX_S; t += 0.01) {
		int was_released = gp->released;
		/* a press while tripped counts for nothing: the start must come after the release */
		int press = read_lines(r, NULL, t);
		if (gp->led >= 0)
			amb_gpio_set(gp->g, gp->led,
				     amb_led_level(gp->released ? AMB_LED_IDLE : AMB_LED_ESTOP, t));
		if (gp->released && !was_released) {
			cli_info("e-stop released: press start to go on");
			notify_send("STATUS=e-stop released before the start: press start to go on");
		}
		if (press && gp->released) {
			cli_info("start: the run begins");
			notify_send("STATUS=starting after the e-stop");
			gp->tripped = gp->released = 0;
			/* the loop's clock starts at 0: the button, still held, is no second press */
			amb_debounce_init(&gp->start_db, r->rs.puppet.gpio.debounce_s);
			gp->start_db.level = gp->start_db.raw = 1;
			return 0;
		}
		if (ping_s > 0 && t - pinged >= ping_s) {
			notify_send("WATCHDOG=1");
			pinged = t;
		}
		if (sleeps)
			nanosleep(&nap, NULL);
	}
	cli_error("the e-stop is tripped: the simulated lines were not released and started "
		  "within %g s; torque never went on", SIM_WAIT_MAX_S);
	return CLI_EXIT_IO;
}

int run_gpio_open(struct run *r)
{
	static const char *const roles[] = {"estop", "start", "relay", "led"};
	const struct amb_puppet *p = &r->rs.puppet;
	const struct amb_puppet_gpio_line *conf[] = {&p->gpio.estop, &p->gpio.start,
						     &p->gpio.relay, &p->gpio.led};
	struct amb_gpio_line_spec spec[4];
	struct run_gpio *gp = &r->gpio;
	struct amb_diag d = {0};
	int n = 0, sim = r->rs.sim || r->rs.dsim;
	gp->estop = gp->start = gp->relay = gp->led = -1;
	gp->led_pattern = -1;
	amb_debounce_init(&gp->start_db, p->gpio.debounce_s);
	amb_debounce_init(&gp->release_db, p->gpio.debounce_s);
	if (gp->n_sim && !sim)
		return cli_usage_error("--sim-gpio needs the simulated bus (--bus sim)");
	if (!p->gpio.line) {
		if (gp->n_sim)
			return cli_usage_error("--sim-gpio: %s has no gpio section", p->file);
		return 0;
	}
	for (int k = 0; k < 4; k++)
		if (conf[k]->line)
			spec[n++] = (struct amb_gpio_line_spec){roles[k], conf[k], k >= 2};
	/* a simulated exhibit has simulated lines: no chip is opened */
	gp->g = amb_gpio_open(sim ? "sim" : "gpiod", p->file, spec, n, &d);
	if (!gp->g) {
		cli_diag(&d);
		return CLI_EXIT_IO;
	}
	gp->estop = amb_gpio_find(gp->g, "estop");
	gp->start = amb_gpio_find(gp->g, "start");
	gp->relay = amb_gpio_find(gp->g, "relay");
	gp->led = amb_gpio_find(gp->g, "led");
	for (int i = 0; i < gp->n_sim; i++)
		if (amb_gpio_sim_script(gp->g, gp->sim[i], &d) < 0)
			return cli_usage_error("%s", d.msg);
	if (gp->estop >= 0 && amb_gpio_get(gp->g, gp->estop, NULL) != 0)
		return wait_before_start(r, sim);
	return 0;
}

void run_gpio_bus_answers(struct run *r)
{
	relay(r, 1, "the bus answers");
}

/*
 * The trip: torque off first, on this cycle, before anything is noted or
 * said; then the relay; then the records. The time to the wire is the
 * loop's time of this cycle plus what the cycle has taken since its pose
 * evaluation began (the bus write has returned by then).
 */
static void trip(struct run *r, struct amb_loop *l, double t, double changed_s)
{
	struct run_gpio *gp = &r->gpio;
	struct amb_loop_status st;
	struct timespec now;
	double trip_t = isfinite(changed_s) ? changed_s : t, wire_t;
	int rc = amb_loop_estop(l, t);
	clock_gettime(CLOCK_MONOTONIC, &now);
	amb_loop_status(l, &st);
	wire_t = t + ((double)now.tv_sec * 1e9 + (double)now.tv_nsec - (double)st.eval_ns) * 1e-9;
	relay(r, 0, "e-stop");
	gp->tripped = 1;
	gp->released = 0;
	gp->resuming = 0;
	amb_loop_note(l, trip_t, -1, AMB_EV_ESTOP_TRIP, trip_t, "e-stop line active");
	amb_loop_note(l, t, -1, AMB_EV_ESTOP_TORQUE_OFF, wire_t - trip_t,
		      rc == 0 ? "torque off on the bus" : "torque off failed, sent again");
	say(r, t, "e-stop: torque off; release it, then start (button or s key)");
}

/* A start after the e-stop: power, the set-up again (the servos may have rebooted), resume. */
static void resume(struct run *r, struct amb_loop *l, double t)
{
	struct run_gpio *gp = &r->gpio;
	struct amb_diag d = {0};
	if (!gp->resuming) {
		gp->resuming = 1;
		gp->resume_since = t;
		relay(r, 1, "start after the e-stop");
	}
	if (gp->relay >= 0 && run_setup_servos(&r->rs, l, r->read_every, 1) != CLI_EXIT_OK)
		goto later;
	if (amb_loop_estop_resume(l, t, &d) < 0)
		goto later;
	gp->tripped = gp->released = gp->resuming = 0;
	note(r, AMB_EV_BUTTON, 1, "start after the e-stop");
	say(r, t, "start: soft start from the present pose");
	return;
later:
	if (t - gp->resume_since < RESUME_WAIT_S)
		return;
	gp->resuming = 0;
	relay(r, 0, "the servos do not answer");
	say(r, t, "start: the servos do not answer; still stopped");
}

/* A press of start (or the s key) outside an e-stop: a show's start from idle, else its next step. */
static void start_or_next(struct run *r, double t)
{
	struct amb_show_status ss;
	if (r->gpio.tripped) {
		note(r, AMB_EV_BUTTON, 0, "start refused: e-stop tripped");
		say(r, t, "start refused: the e-stop is still tripped");
		return;
	}
	if (!r->player) {
		note(r, AMB_EV_BUTTON, 0, "no show: nothing to start");
		return;
	}
	amb_show_player_status(r->player, &ss);
	if (ss.state == AMB_SHOW_STOPPED || ss.state == AMB_SHOW_ENDED) {
		amb_show_player_start(r->player);
		note(r, AMB_EV_BUTTON, 1, "start: the show");
	} else {
		amb_show_player_next(r->player);
		note(r, AMB_EV_BUTTON, 2, "next step");
	}
}

static int led_pattern(const struct run *r, const struct amb_loop_status *st)
{
	struct amb_show_status ss;
	if (r->gpio.tripped)
		return r->gpio.released ? AMB_LED_IDLE : AMB_LED_ESTOP;
	if (st->state == AMB_LOOP_DONE)
		return AMB_LED_OFF;
	if (st->state == AMB_LOOP_HOLD)
		return AMB_LED_FAULT;
	if (r->player) {
		amb_show_player_status(r->player, &ss);
		if (ss.state != AMB_SHOW_PLAYING)
			return AMB_LED_IDLE;
	}
	return AMB_LED_RUNNING;
}

/*
 * The lines at t: an e-stop that goes active trips (a line that cannot be
 * read counts as tripped; with no loop yet, before the start, torque never
 * went on and only the release starts over); a tripped one is released
 * once stable. @return 1 on a debounced press of start, else 0.
 */
static int read_lines(struct run *r, struct amb_loop *l, double t)
{
	struct run_gpio *gp = &r->gpio;
	amb_gpio_sim_advance(gp->g, t);
	if (gp->estop >= 0) {
		double changed = NAN;
		int v = amb_gpio_get(gp->g, gp->estop, &changed);
		if (v != 0 && (!gp->tripped || gp->released)) {
			if (l)
				trip(r, l, t, v < 0 ? NAN : changed);
			else
				gp->tripped = 1, gp->released = 0;
			amb_debounce_init(&gp->release_db, r->rs.puppet.gpio.debounce_s);
		} else if (gp->tripped && !gp->released && amb_debounce_step(&gp->release_db, !v, t)) {
			gp->released = 1;
			note(r, AMB_EV_ESTOP_RELEASE, 0, "e-stop line released");
			say(r, t, "e-stop released: start (button or s key) to go on");
		}
	}
	if (gp->start < 0)
		return 0;
	return amb_debounce_step(&gp->start_db, amb_gpio_get(gp->g, gp->start, NULL) > 0, t);
}

void run_gpio_cycle(struct run *r, struct amb_loop *l, double t)
{
	struct run_gpio *gp = &r->gpio;
	struct amb_loop_status st;
	int press = 0, pattern;
	gp->last_t = t;
	if (gp->g)
		press = read_lines(r, l, t);
	if (gp->start_key) {
		press = 1;
		gp->start_key = 0;
	}
	if (gp->resuming || (press && gp->tripped && gp->released))
		resume(r, l, t);
	else if (press)
		start_or_next(r, t);
	amb_loop_status(l, &st);
	if (st.state == AMB_LOOP_DONE)
		relay(r, 0, "stop");
	if (!gp->g)
		return;
	pattern = led_pattern(r, &st);
	if (pattern != gp->led_pattern && gp->led >= 0) {
		gp->led_pattern = pattern;
		note(r, AMB_EV_LED, pattern, amb_led_pattern_name(pattern));
	}
	if (gp->led >= 0)
		amb_gpio_set(gp->g, gp->led, amb_led_level(pattern, t));
}

void run_gpio_start_key(struct run *r)
{
	r->gpio.start_key = 1;
}

void run_gpio_close(struct run *r)
{
	struct run_gpio *gp = &r->gpio;
	if (!gp->g)
		return;
	if (gp->relay_on) {
		/* the loop's events are drained by now: this one goes to the recording itself */
		struct amb_event ev = {gp->last_t, -1, AMB_EV_RELAY, 0, "exit"};
		amb_gpio_set(gp->g, gp->relay, 0);
		gp->relay_on = 0;
		if (r->rec)
			amb_recorder_event(r->rec, &ev);
	}
	amb_gpio_close(gp->g); /* every output off */
	gp->g = NULL;
}
