/* SPDX-License-Identifier: MIT */
/* ambler run: play gaits on a puppet, on its bus or on the simulated chain. */
#include "cli.h"
#include "commands.h"
#include "gaitopts.h"
#include "ros2opt.h"
#include "runsetup.h"
#include "showsetup.h"
#include "run.h"

#include "ambler/loop.h"
#include "ambler/record.h"
#include "ambler/ros2.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

static void help(void)
{
	printf(
	    "usage: ambler run PUPPET [OPTIONS]\n\n"
	    "Play the gait on the puppet's servos: every cycle the pose is mapped through\n"
	    "each servo's calibration table, clamped and rate-limited, and sent as one\n"
	    "sync write; present positions are read back. The run starts softly from\n"
	    "where the servos are and ends softly at the rest pose (Ctrl-C, SIGTERM, a\n"
	    "closed terminal or pipe: soft stop; a second Ctrl-C or SIGTERM: torque off\n"
	    "at once).\n\n"
	    "  --bus sim|PORT       the puppet's drive simulated in process (servo chain,\n"
	    "                       Maestro), or a serial port; a Maestro also takes\n"
	    "                       usb-maestro[:SERIAL] (default: the puppet's bus.port)\n"
	    "  --preset NAME        start from a preset of the puppet file (default: its\n"
	    "                       default_preset)\n"
	    "  --duration S         gait time before the soft stop (default 10; 0: until stopped)\n"
	    "  --rate HZ            control rate (default: the puppet's rate_hz)\n"
	    "  --read-every N       read present positions every N-th cycle\n"
	    "  --record FILE        write the recording (CSV) and FILE's .events.csv\n"
	    "  --sim-start mid|rest|scatter\n"
	    "                       simulated servos start mid-range, at rest, or where a\n"
	    "                       hand left them (scatter, the default)\n"
	    "  --sim-fault SPEC     inject a simulator fault (e.g. 5:noreply@3s), repeatable\n"
	    "  --sim-gpio SPEC      a change of the simulated gpio lines (e.g. estop:trip@3s,\n"
	    "                       estop:release@5s, start:press@6s), repeatable\n"
	    "  --sim-echo           the simulated chain echoes every byte sent, as a\n"
	    "                       half-duplex adapter without echo cancelling does\n"
	    "  --echo auto|on|off   the adapter echoes what it sends (default: the puppet's\n"
	    "                       bus.echo, else auto: the first frame tells)\n"
	    "  --no-realtime        run the cycles back to back (simulated bus only): t_s is\n"
	    "                       the scheduled time; for tests and previews\n"
	    "  --priority N         real-time priority (SCHED_FIFO) of the loop, when allowed\n"
	    "                       (default 50; 0: an ordinary process)\n");
	printf(
	    "  --show NAME          play a show of the puppet file (docs/shows.md); the run\n"
	    "                       lasts until stopped, or until the show ends when it has\n"
	    "                       no idle preset (--duration still bounds it)\n"
	    "  --start-at TIME      with --show: the show's time 0 at TIME (ISO 8601 with its\n"
	    "                       zone, 2026-05-01T10:00:00Z): its timeline follows the\n"
	    "                       system clock, so puppets on synchronised clocks play in\n"
	    "                       step; a run started later joins in phase\n"
	    "  --sim-clock TIME     with --no-realtime: the wall clock at the run's start\n"
	    "                       (ISO 8601), for schedules and --start-at in tests\n"
	    "  --ros2               join the ROS 2 graph over DDS: publish /joint_states and\n"
	    "                       /diagnostics, take gait parameters from /ambler/* (also\n"
	    "                       on with a ros2 section in the puppet file; docs/ros2.md)\n"
	    "  --status-file PATH   keep the run's status there for `ambler status` (default:\n"
	    "                       $RUNTIME_DIRECTORY or $XDG_RUNTIME_DIR/ambler; docs/service.md)\n"
	    "  --osc PORT           take show control over OSC on UDP PORT (0: a free one),\n"
	    "                       from loopback only unless the puppet file's osc section\n"
	    "                       allows more (docs/osc.md)\n"
	    "  --quiet              no status line or log\n"
	    "  -h, --help\n\n"
	    "Keys on a terminal: w t r walk, trot, run (with the speed of the\n"
	    "puppet's preset of that name, if it has one), h l heavier, lighter,\n"
	    "o y older, younger, + - faster, slower, n the show's next step, s start (as\n"
	    "the start button: after an e-stop, or a show's idle), space or q soft stop.\n"
	    "Without a controlling terminal (a service), SIGHUP reloads the\n"
	    "puppet file: a valid one takes effect at the show's next step, an invalid\n"
	    "one is reported and the show goes on.\n\n" GAITOPTS_HELP
	    GAITOPTS_SHAPE_HELP);
}

/*
 * Signals. Every signal whose default would end the process (a closed
 * terminal's SIGHUP, a closed pipe's SIGPIPE, SIGTERM, SIGQUIT, ...) ends the
 * run as Ctrl-C does: with the soft stop and the stop policy. The handlers go
 * in before torque goes on and stay until the run is over. A second SIGINT or
 * SIGTERM cuts torque at once. Signals raised by a fault of the program
 * itself (SIGSEGV, SIGABRT, ...) are left alone: nothing sane can run then.
 */
enum signal_meaning { SIGNAL_SOFT_STOP, SIGNAL_URGENT_STOP, SIGNAL_RELOAD };

/* 1 when the run has no controlling terminal (a service): decided at the
 * start, since a terminal that closes later takes /dev/tty with it. */
static int service_mode;

/* What a signal asks of a run: the one place to change that. */
static enum signal_meaning signal_meaning(int sig)
{
	switch (sig) {
	case SIGINT:
	case SIGTERM:
		return SIGNAL_URGENT_STOP; /* a second one cuts torque */
	case SIGHUP:
		/* a service's reload (systemctl reload); else the terminal closed:
		 * nobody is watching */
		return service_mode ? SIGNAL_RELOAD : SIGNAL_SOFT_STOP;
	default:
		return SIGNAL_SOFT_STOP;
	}
}

static int no_controlling_terminal(void)
{
	int fd = open("/dev/tty", O_RDONLY | O_NOCTTY);
	if (fd < 0)
		return 1;
	close(fd);
	return 0;
}

/* 1 for a signal that stays ignored if it was when ambler started: nohup's
 * SIGHUP (the run outlives its terminal). Others are caught even then, as a
 * shell ignores SIGINT for its background jobs while `kill -INT` still means stop. */
static int keep_ignored(int sig)
{
	return sig == SIGHUP;
}

static volatile sig_atomic_t stop_signal, urgent_signals, reload_signals;

static void on_signal(int sig)
{
	if (signal_meaning(sig) == SIGNAL_RELOAD) {
		reload_signals++;
		return;
	}
	if (!stop_signal)
		stop_signal = sig;
	if (signal_meaning(sig) == SIGNAL_URGENT_STOP)
		urgent_signals++;
}

/* The signals whose default action ends the process, fault signals aside. */
static int ends_process(int sig)
{
	static const int named[] = {
	    SIGHUP,  SIGINT,  SIGQUIT, SIGTERM,	  SIGPIPE, SIGALRM, SIGUSR1,
	    SIGUSR2, SIGXCPU, SIGXFSZ, SIGVTALRM, SIGPROF,
#ifdef SIGIO
	    SIGIO,
#endif
#ifdef SIGPWR
	    SIGPWR,
#endif
#ifdef SIGSTKFLT
	    SIGSTKFLT,
#endif
	};
	for (size_t i = 0; i < sizeof named / sizeof named[0]; i++)
		if (sig == named[i])
			return 1;
	return sig >= SIGRTMIN && sig <= SIGRTMAX;
}

static void signals_catch(struct signal_guard *g)
{
	struct sigaction sa;
	memset(g, 0, sizeof *g);
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sa.sa_flags = SA_RESTART;
	sigfillset(&sa.sa_mask); /* one handler at a time */
	stop_signal = urgent_signals = reload_signals = 0;
	for (int sig = 1; sig < NSIG; sig++) {
		if (!ends_process(sig) || sigaction(sig, NULL, &g->old[sig]) < 0 ||
		    (g->old[sig].sa_handler == SIG_IGN && keep_ignored(sig)))
			continue;
		g->caught[sig] = sigaction(sig, &sa, NULL) == 0;
	}
}

static void signals_release(struct signal_guard *g)
{
	for (int sig = 1; sig < NSIG; sig++)
		if (g->caught[sig]) {
			sigaction(sig, &g->old[sig], NULL);
			g->caught[sig] = 0;
		}
}

/* The wall clock, ns since the epoch: the system's, or --sim-clock's plus the run's time. */
static int64_t wall_ns(const struct run *r)
{
	struct timespec ts;
	if (r->sim_clock_given)
		return r->sim_clock_ns + llround(r->loop_t * 1e9);
	clock_gettime(CLOCK_REALTIME, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* --start-at: how far the synthesizer may run ahead of or behind the clock's
 * show time before it plays at most 25 % faster or slower, and how fast that
 * rate itself may change (full in 1 s), so catching up never jerks. */
#define SYNC_TAU_S 1.0
#define SYNC_MAX_RATE 0.25
#define SYNC_SLEW_S 1.0

/*
 * The synthesizer time to reach this cycle with --start-at: the clock's show
 * time (now - TIME), approached smoothly. Before TIME the synthesizer holds
 * (the puppet stands in the show's first pose); a run that came late (its
 * soft start took time) catches up by playing a little faster, never by a jump.
 */
static double synced_time(struct run *r, const struct amb_synth *synth, int64_t now_ns)
{
	double show_t = (double)(now_ns - r->start_at_ns) * 1e-9, syn = amb_synth_time_s(synth);
	double dt = amb_loop_period(r->loop), err, want, slew = SYNC_MAX_RATE * dt / SYNC_SLEW_S;
	if (show_t <= 0)
		return syn;
	if (syn == 0 && show_t <= 2 * dt) { /* the start: one cycle's step */
		r->sync_rate = 1;
		return show_t;
	}
	err = show_t - (syn + dt);
	want = 1 + fmax(-SYNC_MAX_RATE, fmin(SYNC_MAX_RATE, err / SYNC_TAU_S));
	r->sync_rate += fmax(-slew, fmin(slew, want - r->sync_rate));
	return syn + r->sync_rate * dt;
}

/* The player's changes, into the recording. */
static void note_show(struct run *r, const struct amb_show_event *ev, int n)
{
	const struct amb_show *s;
	struct amb_show_status st;
	amb_show_player_status(r->player, &st);
	s = st.show;
	for (int i = 0; i < n && i < 4; i++) {
		char detail[96], nm[32]; /* the ring keeps what fits */
		snprintf(detail, sizeof detail, "%s: %s%s", s->name,
			 ev[i].step >= 0 ? amb_show_step_name(s, ev[i].step, nm, sizeof nm)
					 : amb_show_state_name(ev[i].state),
			 ev[i].reloaded ? " (reloaded)" : "");
		amb_loop_note(r->loop, -1, -1, AMB_EV_SHOW, ev[i].step, detail);
	}
}

/* A show's cycle: the player to the gait time, or with --start-at to the clock's. */
static void advance_show(struct run *r, struct amb_synth *synth, double gait_t)
{
	struct amb_show_event ev[4];
	struct amb_show_clock civil;
	int64_t now = wall_ns(r);
	double target = r->start_at_given ? synced_time(r, synth, now) : gait_t;
	int n;
	/* before TIME the show stands as at TIME: a schedule's window open at its opening */
	show_civil(r->start_at_given && now < r->start_at_ns ? r->start_at_ns : now, &civil);
	n = amb_show_player_advance(r->player, synth, target, &civil, ev, 4);
	if (n)
		note_show(r, ev, n);
}

/* Apply --change options due by gait time t, and note each as an event. */
static void advance(void *ctx, struct amb_synth *synth, double gait_t)
{
	struct run *r = ctx;
	int before = r->g.next_change;
	if (r->player) {
		advance_show(r, synth, gait_t);
		return;
	}
	gaitopts_run_to(&r->g, gait_t);
	for (int i = before; i < r->g.next_change; i++) {
		const struct gait_setting *c = &r->g.change[i];
		char detail[96]; /* the ring keeps what fits */
		snprintf(detail, sizeof detail, "%s=%s/%g", c->name, c->value,
			 c->ramp_s >= 0 ? c->ramp_s : r->g.default_ramp_s);
		amb_loop_note(r->loop, -1, -1, AMB_EV_PARAM, c->time_s, detail);
	}
}

/* Reads missed so far, all servos. */
static unsigned long missed_reads(const struct amb_puppet *p, const struct amb_loop_status *st)
{
	unsigned long n = 0;
	for (int i = 0; i < p->n_servos; i++)
		n += st->read_misses[i];
	return n;
}

static void format_status(struct run *r, const struct amb_loop_status *st)
{
	char condition[RUN_CONDITION_MAX];
	struct amb_synth *s = r->g.synth;
	int w = amb_synth_param_find(s, "weight"), a = amb_synth_param_find(s, "age");
	const struct amb_puppet *p = &r->rs.puppet;
	int n = snprintf(r->status, sizeof r->status,
		 "%-10s t %6.2f s  gait %.2f  weight %+4.0f  age %+4.0f  phase %.2f  %5.1f Hz  "
		 "worst %3.0f ticks %-12s faults %lu  missed %lu",
		 amb_loop_state_name(st->state), st->gait_t_s, amb_synth_get(s, AMB_P_GAIT),
		 w >= 0 ? amb_synth_get(s, w) : 0.0, a >= 0 ? amb_synth_get(s, a) : 0.0, st->phase,
		 r->rate_hz, st->worst_error_ticks,
		 st->worst_servo >= 0 ? p->servo[st->worst_servo].label : "-", st->faults,
		 missed_reads(p, st));
	if (r->player && n > 0 && (size_t)n < sizeof r->status) {
		struct amb_show_status ss;
		char nm[32];
		amb_show_player_status(r->player, &ss);
		snprintf(r->status + n, sizeof r->status - (size_t)n, "  show %s: %s%s%s",
			 ss.show->name,
			 ss.step >= 0 ? amb_show_step_name(ss.show, ss.step, nm, sizeof nm)
				      : amb_show_state_name(ss.state),
			 ss.to_next_s >= 0 ? ", next in " : "", "");
		n = (int)strlen(r->status);
		if (ss.to_next_s >= 0 && (size_t)n < sizeof r->status)
			snprintf(r->status + n, sizeof r->status - (size_t)n, "%.1f s%s",
				 ss.to_next_s, ss.pending ? " (reload pending)" : "");
	}
	run_condition(r, r->hook_t, condition, sizeof condition);
	n = (int)strlen(r->status);
	if (condition[0] && (size_t)n < sizeof r->status)
		snprintf(r->status + n, sizeof r->status - (size_t)n, "  [%s]", condition);
}

/* Events: into the recording; faults also to the log, as they happen. */
static void drain(struct run *r)
{
	struct amb_event ev;
	struct amb_event_ring *ring = amb_loop_events(r->loop);
	while (amb_event_pop(ring, &ev)) {
		if (r->rec)
			amb_recorder_event(r->rec, &ev);
		if (r->ros2)
			amb_ros2_event(r->ros2, &ev);
		service_event(r, &ev);
		if (!r->quiet && (ev.kind == AMB_EV_FAULT_TIMEOUT || ev.kind == AMB_EV_FAULT_HWERR ||
				  ev.kind == AMB_EV_FAULT_BUS || ev.kind == AMB_EV_ALARM ||
				  (ev.kind >= AMB_EV_OVERHEAT && ev.kind <= AMB_EV_OVERLOAD) ||
				  ev.kind == AMB_EV_LOST || ev.kind == AMB_EV_BACK)) {
			char line[PRINTER_LINE];
			snprintf(line, sizeof line, "%.3f s: servo %d: %s %s", ev.t_s, ev.servo_id,
				 amb_event_kind_name(ev.kind), ev.detail);
			printer_log(&r->printer, ev.kind == AMB_EV_BACK ? CLI_LOG_NOTICE : CLI_LOG_ERR,
				    line);
		}
	}
	/* the ring is empty now: this records only what the ring or the disk lost */
	if (r->rec)
		amb_recorder_drain(r->rec, ring);
	else
		amb_event_ring_take_dropped(ring);
}

/* A reload's outcome, from the reloader thread: the new shows to the player, or why not. */
static void reload_take(struct run *r)
{
	char line[PRINTER_LINE], retuned[160];
	if (reload_signals != r->reload_seen) {
		r->reload_seen = reload_signals;
		if (!r->player) {
			if (!r->quiet)
				printer_message(&r->printer, "SIGHUP: a reload needs --show; the run goes on");
		} else if (r->reloader_started) {
			atomic_store(&r->reload_want, 1);
			service_reloading(r);
		}
	}
	if (!atomic_load(&r->reload_done))
		return;
	if (r->reload_set) {
		amb_show_player_replace(r->player, r->reload_set);
		r->reload_set = NULL;
		snprintf(line, sizeof line, "reload: %s is valid: it takes effect at the next step",
			 r->puppet_path);
		amb_loop_note(r->loop, -1, -1, AMB_EV_SHOW, -2, "reload accepted");
		run_recover_retune(r, &r->reload_recover, retuned, sizeof retuned);
		if (retuned[0]) {
			char msg[PRINTER_LINE];
			snprintf(msg, sizeof msg, "reload: recover now: %s", retuned);
			amb_loop_note(r->loop, -1, -1, AMB_EV_SHOW, -5, "recover retuned");
			if (!r->quiet)
				printer_message(&r->printer, msg);
		}
		if (r->reload_restart[0]) {
			char msg[PRINTER_LINE], detail[160]; /* the ring keeps what fits */
			snprintf(msg, sizeof msg, "reload: %s also changes the %s: not taken, "
				 "they need a restart of the run", r->puppet_path, r->reload_restart);
			snprintf(detail, sizeof detail, "restart needed: %s", r->reload_restart);
			amb_loop_note(r->loop, -1, -1, AMB_EV_SHOW, -4, detail);
			if (!r->quiet)
				printer_message(&r->printer, msg);
		}
	} else {
		struct amb_problems *pr = &r->reload_problems;
		snprintf(line, sizeof line, "reload refused: %s: %d problem%s; the show goes on",
			 r->puppet_path, pr->n + pr->dropped, pr->n + pr->dropped == 1 ? "" : "s");
		amb_loop_note(r->loop, -1, -1, AMB_EV_SHOW, -3, "reload refused");
		for (int i = 0; i < pr->n && !r->quiet; i++) {
			char msg[PRINTER_LINE];
			if (snprintf(msg, sizeof msg, "%s:%d:%d: %s", pr->p[i].file, pr->p[i].line,
				     pr->p[i].col > 0 ? pr->p[i].col : 1,
				     pr->p[i].msg) >= (int)sizeof msg)
				memcpy(msg + sizeof msg - 4, "...", 4); /* a long path: the end shows it */
			printer_log(&r->printer, CLI_LOG_WARNING, msg);
		}
	}
	if (!r->quiet)
		printer_message(&r->printer, line);
	atomic_store(&r->reload_done, 0);
	service_reloaded(r);
}

static int hook(void *ctx, struct amb_loop *l, double t)
{
	struct run *r = ctx;
	struct amb_loop_status st;
	r->hook_t = t;
	run_gpio_cycle(r, l, t); /* the e-stop first: nothing may hold it up */
	drain(r); /* the cycle's faults told before what recover makes of them */
	run_recover(r, l, t, stop_signal || r->show_over);
	amb_loop_status(l, &st);
	reload_take(r);
	if (r->player && !r->duration_given && !r->show_over) {
		struct amb_show_status ss;
		amb_show_player_status(r->player, &ss);
		/* a show that ends with no idle preset to go on with: the run ends with it */
		if (ss.state == AMB_SHOW_ENDED && !ss.show->idle[0]) {
			r->show_over = 1;
			amb_loop_stop(l);
		}
	}
	r->cycles++;
	if (r->rec && amb_recorder_status_row(r->rec, t, &st) < 0) {
		/* a recording that cannot be written is no reason to drop the puppet */
		amb_loop_stop(l);
	}
	drain(r);
	if (r->ros2) {
		amb_ros2_cycle(r->ros2, t, &st);
		run_ros2_poll(r, t);
	}
	if (urgent_signals >= 2)
		amb_loop_abort(l, t);
	else if (stop_signal)
		amb_loop_stop(l);
	if (r->tty)
		run_keys(r, t);
	run_osc_poll(r, t);
	if (t - r->rate_t0 >= 0.5) {
		r->rate_hz = (double)(r->cycles - r->rate_c0) / (t - r->rate_t0);
		r->rate_t0 = t;
		r->rate_c0 = r->cycles;
	}
	if (!r->quiet &&
	    (r->cycles == 1 || t - r->shown >= (r->tty ? 0.1 : 1.0) || st.state == AMB_LOOP_DONE)) {
		format_status(r, &st);
		if (printer_status(&r->printer, r->status))
			r->shown = t;
	}
	service_cycle(r, &st, t);
	return 0;
}

/*
 * Time one cycle's traffic (a sync write of the goals begin set, a sync
 * read) on the bus's own clock, and say so when the rate asks for more than
 * the bus can carry: every cycle would overrun.
 */
static void warn_if_bus_too_slow(struct run *r, double period_s, int read_every)
{
	struct amb_loop_status st;
	int32_t present[AMB_PUPPET_MAX_SERVOS];
	uint8_t ok[AMB_PUPPET_MAX_SERVOS];
	uint64_t t0, t1, t2;
	double need_s;
	if (!r->rs.bus)
		return; /* a drive of another kind: its own figures are in docs/drives.md */
	amb_loop_status(r->loop, &st);
	t0 = amb_bus_now_us(r->rs.bus);
	if (amb_bus_write_pose(r->rs.bus, st.goal) < 0)
		return;
	t1 = amb_bus_now_us(r->rs.bus);
	if (amb_bus_read_positions(r->rs.bus, present, ok) < 0)
		return;
	t2 = amb_bus_now_us(r->rs.bus);
	need_s = ((double)(t1 - t0) + (double)(t2 - t1) / read_every) * 1e-6;
	if (st.health_every) {
		/* a health cycle's longer read must fit the period on its own */
		struct amb_bus_health h[AMB_PUPPET_MAX_SERVOS];
		uint64_t t3 = amb_bus_now_us(r->rs.bus);
		if (amb_bus_read_health(r->rs.bus, present, h, ok) >= 0 &&
		    ((double)(t1 - t0) + (double)(amb_bus_now_us(r->rs.bus) - t3)) * 1e-6 >
			0.9 * period_s)
			cli_warn("the bus needs %.2f ms for a health cycle (the read of positions, "
				  "temperature, voltage and load %.2f ms): health cycles will overrun",
				  ((double)(t1 - t0) + (double)(amb_bus_now_us(r->rs.bus) - t3)) * 1e-3,
				  (double)(amb_bus_now_us(r->rs.bus) - t3) * 1e-3);
	}
	if (need_s > 0.9 * period_s)
		cli_warn("the bus needs %.2f ms a cycle (sync write %.2f ms, sync read %.2f ms "
			  "every %d): %.0f Hz is more than it carries, cycles will overrun",
			  need_s * 1e3, (double)(t1 - t0) * 1e-3, (double)(t2 - t1) * 1e-3,
			  read_every, 1.0 / period_s);
}

/* A gait option of the command line, kept until the puppet's preset is in. */
struct gait_arg {
	int opt;
	const char *arg;
};

/* The puppet, its preset, then the command line's gait options over it. */
static int load_gait(struct run *r, const struct run_options *ro, const char *preset,
		     const struct gait_arg *gait_args, int n_gait)
{
	if (run_load_puppet(&r->rs, ro->puppet_path) < 0)
		return CLI_EXIT_DATA;
	if (!preset && r->rs.puppet.default_preset[0])
		preset = r->rs.puppet.default_preset;
	if (preset && run_apply_preset(&r->rs.puppet, preset, &r->g) < 0)
		return CLI_EXIT_USAGE;
	for (int i = 0; i < n_gait; i++)
		if (gaitopts_option(&r->g, gait_args[i].opt, gait_args[i].arg) < 0)
			return CLI_EXIT_USAGE;
	return gaitopts_build(&r->g);
}

/* 1 when path is the file st describes (by identity: links and other spellings count). */
static int same_file(const char *path, const struct stat *st)
{
	struct stat in;
	return stat(path, &in) == 0 && in.st_dev == st->st_dev && in.st_ino == st->st_ino;
}

/* The input of this run that out would overwrite, or NULL. what says which. */
static const char *input_at(const struct run *r, const struct run_options *ro,
			    const struct stat *out, const char **what)
{
	static char path[4096];
	const char *dir = r->g.motions_dir ? r->g.motions_dir : cli_data_path("motions");
	DIR *d;
	struct dirent *e;
	if (same_file(ro->puppet_path, out)) {
		*what = "the puppet file";
		return ro->puppet_path;
	}
	d = opendir(dir);
	while (d && (e = readdir(d)) != NULL) {
		snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
		if (e->d_name[0] != '.' && same_file(path, out)) {
			closedir(d);
			*what = "a file of the motion library";
			return path;
		}
	}
	if (d)
		closedir(d);
	return NULL;
}

/*
 * The recording's two files: where they go, and never onto an input of the
 * run (`--record horse.yaml` would replace the puppet file with CSV).
 */
static int check_recording(struct run *r, const struct run_options *ro)
{
	const char *out[2] = {r->record, r->events}, *what, *input;
	struct stat st;
	if (!r->record)
		return 0;
	if ((size_t)amb_recording_events_path(r->record, r->events, sizeof r->events) >=
	    sizeof r->events)
		return cli_usage_error("--record: '%.60s...': the name is too long", r->record);
	for (int k = 0; k < 2; k++) {
		if (stat(out[k], &st) < 0)
			continue; /* a new file: nothing to overwrite */
		input = input_at(r, ro, &st, &what);
		if (input) {
			if (k)
				cli_error("--record %s: its events file %s is %s of this run "
					  "(%s): choose another name",
					  r->record, out[k], what, input);
			else
				cli_error("--record %s: that is %s of this run (%s): choose "
					  "another name",
					  r->record, what, input);
			return CLI_EXIT_USAGE;
		}
	}
	return 0;
}

static int make_loop(struct run *r, const struct run_options *ro)
{
	struct amb_loop_config lc = {0};
	struct amb_diag d = {0};
	lc.puppet = &r->rs.puppet;
	lc.synth = r->g.synth;
	lc.io = r->rs.io;
	lc.rate_hz = ro->rate_hz;
	lc.read_every = ro->read_every;
	lc.duration_s = r->duration_s;
	lc.start_in_s = r->start_at_given ? 0 : -1; /* --start-at: the clock sets the pace */
	lc.advance = advance;
	lc.advance_ctx = r;
	lc.wait_after_fault = run_recover_init(r, service_mode);
	r->loop = amb_loop_new(&lc, &d);
	if (!r->loop) {
		cli_diag(&d);
		return CLI_EXIT_IO;
	}
	return 0;
}

/* Staged: an old recording stays as it was until the run has started. */
static int open_recording(struct run *r)
{
	struct amb_diag d = {0};
	if (!r->record)
		return 0;
	r->rec = amb_recorder_open_staged(r->record, r->events, &r->rs.puppet, &d);
	if (!r->rec) {
		cli_diag(&d);
		return CLI_EXIT_IO;
	}
	return 0;
}

/* Keys come in one at a time, unechoed, without blocking the loop. */
static void terminal_raw(struct run *r)
{
	struct termios raw;
	if (!r->tty || tcgetattr(STDIN_FILENO, &r->saved_termios) < 0)
		return;
	raw = r->saved_termios;
	raw.c_lflag &= ~(tcflag_t)(ICANON | ECHO);
	raw.c_cc[VMIN] = 0;
	raw.c_cc[VTIME] = 0;
	r->have_termios = tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
}

static void terminal_restore(struct run *r)
{
	if (r->have_termios)
		tcsetattr(STDIN_FILENO, TCSANOW, &r->saved_termios);
	r->have_termios = 0;
}

/* A late cycle is a jerk of the puppet: ask for the CPU on time and no paging. */
static void ask_realtime(struct run *r)
{
	struct sched_param sp = {.sched_priority = r->priority};
	if (!r->realtime || r->priority <= 0)
		return;
	if (sched_setscheduler(0, SCHED_FIFO, &sp) < 0 && !r->quiet)
		cli_warn("no real-time priority (%s): cycles may come late", strerror(errno));
	mlockall(MCL_CURRENT | MCL_FUTURE);
}

/* A bus where nothing answers: the baud rate or the protocol may be wrong. */
static void hint_if_silent(const struct run *r, const struct run_options *ro, int err)
{
	if (err == AMB_ETIMEOUT)
		run_nothing_answers(&r->rs, ro);
}

/*
 * The puppet file again, on the reloader's thread: read and checked whole,
 * resolved against the synthesizer (only the library's constants are read),
 * never touching the running show. The result waits in r for the hook.
 */
static void reload_read(struct run *r)
{
	struct amb_puppet *p = malloc(sizeof *p);
	struct amb_problems *pr = &r->reload_problems;
	struct amb_diag d = {0};
	memset(pr, 0, sizeof *pr);
	r->reload_set = NULL;
	if (!p)
		amb_problem_add(pr, r->puppet_path, 0, 0, "out of memory");
	else if (amb_puppet_load(r->puppet_path, p, &d) < 0)
		amb_problem_add(pr, d.file, d.line, 0, "%s", d.msg);
	else
		r->reload_set = show_load(r->puppet_path, p, r->g.synth, r->base, pr);
	if (r->reload_set) {
		run_reload_needs_restart(&r->rs.puppet, p, r->reload_restart, sizeof r->reload_restart);
		r->reload_recover = p->recover;
	}
	if (r->reload_set && !amb_show_find(r->reload_set, r->show_name)) {
		amb_problem_add(pr, r->puppet_path, 0, 0, "no show '%s' any more", r->show_name);
		free(r->reload_set);
		r->reload_set = NULL;
	}
	free(p);
	atomic_store(&r->reload_done, 1);
}

static void *reloader_main(void *arg)
{
	struct run *r = arg;
	struct timespec nap = {0, 20 * 1000000L};
	while (!atomic_load(&r->reloader_stop)) {
		if (!atomic_load(&r->reload_done) && atomic_exchange(&r->reload_want, 0))
			reload_read(r);
		nanosleep(&nap, NULL);
	}
	return NULL;
}

static void reloader_stop(struct run *r)
{
	if (!r->reloader_started)
		return;
	atomic_store(&r->reloader_stop, 1);
	pthread_join(r->reloader, NULL);
	r->reloader_started = 0;
	free(r->reload_set);
	r->reload_set = NULL;
}

/*
 * Torque on: from here until the loop is done, a signal means the soft stop.
 * The recording is put in place only once the run has started.
 */
static int start(struct run *r, const struct run_options *ro)
{
	struct amb_diag d = {0};
	struct amb_loop_status st;
	signals_catch(&r->signals);
	if (stop_signal) {
		cli_error("stopped by signal %d before the start: torque never went on",
			  stop_signal);
		return CLI_EXIT_OK;
	}
	if (amb_loop_begin(r->loop, &d) < 0) {
		int e = errno;
		cli_diag(&d);
		hint_if_silent(r, ro, e);
		return CLI_EXIT_IO;
	}
	if (r->player) { /* where the show begins, in the recording */
		struct amb_show_status ss;
		struct amb_show_event ev;
		amb_show_player_status(r->player, &ss);
		ev = (struct amb_show_event){0, ss.state, ss.step, ss.loop, 0};
		note_show(r, &ev, 1);
	}
	if (r->rec && amb_recorder_commit(r->rec, &d) < 0) {
		amb_loop_abort(r->loop, 0); /* nothing has moved yet */
		cli_diag(&d);
		return CLI_EXIT_IO;
	}
	r->started = 1;
	if (!r->quiet && r->rs.bus && amb_bus_echo(r->rs.bus) == AMB_ECHO_ON) {
		int asked = ro->echo >= 0 ? ro->echo : r->rs.puppet.echo;
		const char *port = ro->bus ? ro->bus : r->rs.puppet.port;
		cli_info("%s echoes every byte sent (%s): the echo is dropped",
			  strcmp(port, "sim") ? port : "the simulated bus", asked == AMB_ECHO_AUTO ? "found by echo auto" : "echo on");
	}
	if (!r->quiet)
		warn_if_bus_too_slow(r, amb_loop_period(r->loop),
				     ro->read_every ? ro->read_every : r->rs.puppet.read_every);
	r->tty = !r->quiet && isatty(STDIN_FILENO) && isatty(STDERR_FILENO);
	terminal_raw(r);
	if (!r->quiet && printer_start(&r->printer, r->tty) < 0)
		r->quiet = 1; /* no thread for the log: run without one rather than block */
	if (r->player && service_mode)
		r->reloader_started = pthread_create(&r->reloader, NULL, reloader_main, r) == 0;
	service_start(r); /* its thread, as the printer's, is not real-time */
	ask_realtime(r);
	if (r->rec) {
		/* begin set every goal to where its servo was: the row at time 0 */
		amb_loop_status(r->loop, &st);
		amb_recorder_status_row(r->rec, 0, &st);
	}
	return 0;
}

/* The cycles, on the clock or (--no-realtime) back to back. */
static void play(struct run *r)
{
	double dt = amb_loop_period(r->loop);
	unsigned long k = 0;
	int state = AMB_LOOP_SOFT_START;
	if (r->realtime) {
		amb_loop_run(r->loop, hook, r, &r->tm);
		return;
	}
	while (state != AMB_LOOP_DONE) {
		k++;
		r->loop_t = (double)k * dt;
		state = amb_loop_cycle(r->loop, (double)k * dt);
		hook(r, r->loop, (double)k * dt);
	}
	r->tm.cycles = k;
	r->tm.period_s = dt;
}

/* Reads each servo missed in the run, for the summary: none is "no missed reads". */
static void report_misses(const struct amb_puppet *p, const struct amb_loop_status *st)
{
	char line[PRINTER_LINE];
	size_t o = 0;
	line[0] = '\0';
	for (int i = 0; i < p->n_servos && o + 1 < sizeof line; i++)
		if (st->read_misses[i])
			o += (size_t)snprintf(line + o, sizeof line - o, "%s %s %lu%s", o ? "," : "",
					      p->servo[i].label, st->read_misses[i],
					      st->lost[i] ? " (lost)" : "");
	if (o)
		cli_warn("missed reads:%s", line);
	else
		cli_info("missed reads: none");
}

/* The loop is done: the last events, the last status line, the summary. */
static int report(struct run *r)
{
	struct amb_loop_status st;
	char recovered[40] = "";
	drain(r);
	amb_loop_status(r->loop, &st);
	if (r->rc.faults_recovered)
		snprintf(recovered, sizeof recovered, " (%lu recovered)", r->rc.faults_recovered);
	if (!r->quiet) {
		/* the last word on the status line, whatever the loop managed to hand over */
		format_status(r, &st);
		pthread_mutex_lock(&r->printer.lock);
		snprintf(r->printer.status, sizeof r->printer.status, "%s", r->status);
		r->printer.status_seq++;
		pthread_mutex_unlock(&r->printer.lock);
	}
	printer_stop(&r->printer);
	terminal_restore(r);
	if (!r->quiet && !r->printer.closed) {
		if (r->tty)
			fputc('\n', stderr);
		cli_info("%lu cycles at %.0f Hz, %lu overruns (%lu cycles skipped), %lu clamps, "
			 "%lu faults%s%s%s%s",
			 r->tm.cycles, 1.0 / r->tm.period_s, r->tm.overruns, r->tm.cycles_skipped,
			 st.clamps, st.faults, recovered, r->rc.gave_up ? " (gave up)" : "",
			r->record ? "; recording " : "", r->record ? r->record : "");
		report_misses(&r->rs.puppet, &st);
		run_osc_report(r);
		if (r->losses)
			cli_warn("adapter lost %lu time%s, reconnected %lu",
				r->losses, r->losses == 1 ? "" : "s", r->reconnects);
		if (stop_signal)
			cli_info("stopped by signal %d (%s)", (int)stop_signal,
				strsignal(stop_signal));
	}
	return run_recover_exit(r, st.faults);
}

/*
 * --start-at with a scheduled show: the schedule decides when it plays, so
 * the show's time 0 is the opening of the window open at TIME (or at the
 * start, when TIME is past), else of the next one. Runs started at different
 * times in a window then play it from the same opening, in phase; a run that
 * came late plays the window up to now before the start, one that came early
 * stands until the window opens.
 */
static int64_t window_opening(const struct run *r, const struct amb_show *show)
{
	int64_t from = wall_ns(r) > r->start_at_ns ? wall_ns(r) : r->start_at_ns;
	struct amb_show_clock civil;
	double since, until;
	show_civil(from, &civil);
	if (amb_show_window(show, &civil, &since, &until))
		return show_local_instant(from, -since);
	return until >= 0 ? show_local_instant(from, until) : from;
}

/* The names of the file's shows, for a message. */
static void show_names(const struct amb_show_set *set, char *buf, size_t size)
{
	size_t n = 0;
	buf[0] = '\0';
	for (int i = 0; i < set->n_shows && n < size; i++)
		n += (size_t)snprintf(buf + n, size - n, "%s%s", i ? ", " : "", set->show[i].name);
}

/*
 * The file's shows, checked whole even without --show (a run never starts
 * on a file with a problem), and with --show the player, set to where the
 * show is at the start: with --start-at, where the clock says it is.
 */
static int load_shows(struct run *r)
{
	static struct amb_problems pr;
	struct amb_show_set *set;
	const struct amb_show *show;
	struct amb_show_clock civil;
	memset(&pr, 0, sizeof pr);
	show_base(r->g.synth, r->base);
	set = show_load(r->puppet_path, &r->rs.puppet, r->g.synth, r->base, &pr);
	if (!set) {
		char prefix[64];
		snprintf(prefix, sizeof prefix, "%sambler run: ", cli_priority(CLI_LOG_ERR));
		show_print_problems(&pr, stderr, prefix);
		cli_error("%s: %d problem%s: nothing was started", r->puppet_path, pr.n + pr.dropped,
			  pr.n + pr.dropped == 1 ? "" : "s");
		return CLI_EXIT_DATA;
	}
	if (!r->show_name) {
		free(set);
		return 0;
	}
	show = amb_show_find(set, r->show_name);
	if (!show) {
		char names[AMB_SHOWS_MAX * (AMB_NAME_MAX + 2)];
		show_names(set, names, sizeof names);
		cli_error("%s: no show '%s' (the file's shows: %s)", r->puppet_path, r->show_name,
			  set->n_shows ? names : "none");
		free(set);
		return CLI_EXIT_USAGE;
	}
	r->player = amb_show_player_new(set);
	if (!r->player) {
		cli_error("out of memory");
		return CLI_EXIT_FAIL;
	}
	amb_show_player_select(r->player, r->show_name);
	if (r->start_at_given && show->n_windows)
		r->start_at_ns = window_opening(r, show);
	if (r->start_at_given) {
		amb_show_player_start_at(r->player, 0);
	} else {
		amb_show_player_start(r->player);
	}
	show_civil(r->start_at_given && wall_ns(r) < r->start_at_ns ? r->start_at_ns : wall_ns(r),
		   &civil);
	amb_show_player_prime(r->player, r->g.synth, &civil);
	r->sync_rate = 1;
	if (r->start_at_given) {
		/* came late: the synthesizer plays the show up to now before the start */
		double late_s = (double)(wall_ns(r) - r->start_at_ns) * 1e-9;
		if (late_s > CLI_MAX_GAIT_TIME_S)
			return cli_usage_error("--start-at: more than %g s ago", CLI_MAX_GAIT_TIME_S);
		if (late_s > 0)
			amb_show_player_advance(r->player, r->g.synth, late_s, &civil, NULL, 0);
	}
	return 0;
}

int cmd_run(int argc, char **argv)
{
	static const struct option longopts[] = {
	    {"bus", required_argument, NULL, 'b'},
	    {"preset", required_argument, NULL, 'P'},
	    {"duration", required_argument, NULL, 'd'},
	    {"rate", required_argument, NULL, 'R'},
	    {"read-every", required_argument, NULL, 'n'},
	    {"record", required_argument, NULL, 'o'},
	    {"sim-start", required_argument, NULL, 'S'},
	    {"sim-fault", required_argument, NULL, 'F'},
	    {"sim-echo", no_argument, NULL, 'E'},
	    {"sim-gpio", required_argument, NULL, 'G'},
	    {"echo", required_argument, NULL, 'e'},
	    {"no-realtime", no_argument, NULL, 'N'},
	    {"quiet", no_argument, NULL, 'q'},
	    {"priority", required_argument, NULL, 'p'},
	    {"ros2", no_argument, NULL, 'D'},
	    {"show", required_argument, NULL, 'w'},
	    {"start-at", required_argument, NULL, 'A'},
	    {"sim-clock", required_argument, NULL, 'C'},
	    {"status-file", required_argument, NULL, 'Z'},
	    {"osc", required_argument, NULL, 'O'},
	    CLI_OPT_HELP,
	    GAITOPTS_LONG,
	    GAITOPTS_SHAPE_LONG, /* a puppet file names no shape: --speed-mps needs one */
	    {NULL, 0, NULL, 0},
	};
	struct cli_opts cl = {.longopts = longopts, .help = help, .operands = 1, .operand = "PUPPET"};
	static struct run r;
	struct run_options ro;
	const char *record = NULL, *preset = NULL;
	int opt, rc, realtime = 1, n_gait = 0, priority = 50, ros2 = 0, osc_port = -1;
	double duration = 10;
	struct gait_arg gait_args[64];

	memset(&r, 0, sizeof r);
	run_options_init(&ro);
	gaitopts_init(&r.g);
	while ((opt = cli_getopt(argc, argv, &cl)) > 0) {
		if (opt >= GO_MOTIONS && opt < GO_END) {
			/* kept until the puppet's preset is in: the command line wins */
			if (n_gait == 64)
				return cli_usage_error("too many gait options");
			gait_args[n_gait].opt = opt;
			gait_args[n_gait++].arg = optarg;
			continue;
		}
		switch (opt) {
		case 'b':
			ro.bus = optarg;
			break;
		case 'P':
			preset = optarg;
			break;
		case 'd':
			/* at most a year: a recording grows with the run */
			if (amb_parse_double(optarg, &duration) < 0 || duration < 0 || duration > CLI_MAX_RUN_S)
				return cli_usage_error("--duration: expected seconds in 0..3.2e7 (a year; 0: until stopped)");
			r.duration_given = 1;
			break;
		case 'w':
			r.show_name = optarg;
			break;
		case 'A':
			if (show_parse_time(optarg, &r.start_at_ns) < 0)
				return cli_usage_error("--start-at '%s': expected an ISO 8601 time with "
						       "its zone, e.g. 2026-05-01T10:00:00Z",
						       optarg);
			r.start_at_given = 1;
			break;
		case 'C':
			if (show_parse_time(optarg, &r.sim_clock_ns) < 0)
				return cli_usage_error("--sim-clock '%s': expected an ISO 8601 time with "
						       "its zone, e.g. 2026-05-01T10:00:00Z",
						       optarg);
			r.sim_clock_given = 1;
			break;
		case 'R':
			if (amb_parse_double(optarg, &ro.rate_hz) < 0 ||
			    !(ro.rate_hz >= CLI_RATE_MIN_HZ && ro.rate_hz <= CLI_RATE_MAX_HZ))
				return cli_usage_error("--rate: expected 1..2000 Hz");
			break;
		case 'n': {
			long n;
			if (amb_parse_long(optarg, &n) < 0 || n < 1 || n > 1000)
				return cli_usage_error("--read-every: expected 1..1000");
			ro.read_every = (int)n;
			break;
		}
		case 'o':
			record = optarg;
			break;
		case 'S':
			if (run_sim_start_from_name(optarg, &ro.sim_start) < 0)
				return cli_usage_error(
				    "--sim-start: expected mid, rest or scatter");
			break;
		case 'F':
			if (ro.n_faults == RUN_MAX_FAULTS)
				return cli_usage_error("too many --sim-fault options");
			ro.faults[ro.n_faults++] = optarg;
			break;
		case 'E':
			ro.sim_echo = 1;
			break;
		case 'G':
			if (r.gpio.n_sim == RUN_MAX_SIM_GPIO)
				return cli_usage_error("too many --sim-gpio options");
			r.gpio.sim[r.gpio.n_sim++] = optarg;
			break;
		case 'e':
			if (amb_bus_echo_from_name(optarg, &ro.echo))
				return cli_usage_error("--echo: '%s' is not auto, on or off", optarg);
			break;
		case 'N':
			realtime = 0;
			break;
		case 'q':
			r.quiet = 1;
			break;
		case 'D':
			ros2 = 1;
			break;
		case 'Z':
			r.svc.status_opt = optarg;
			break;
		case 'O': {
			long n;
			if (amb_parse_long(optarg, &n) < 0 || n < 0 || n > 65535)
				return cli_usage_error("--osc: expected a UDP port, 0..65535 (0: a free one)");
			osc_port = (int)n;
			break;
		}
		case 'p': {
			long n;
			if (amb_parse_long(optarg, &n) < 0 || n < 0 || n > 99)
				return cli_usage_error("--priority: expected 0..99");
			priority = (int)n;
			break;
		}
		}
	}
	if (opt < 0)
		return cl.status;
	ro.puppet_path = argv[optind];
	r.puppet_path = ro.puppet_path;
	if (r.start_at_given && !r.show_name)
		return cli_usage_error("--start-at needs --show");
	if (r.sim_clock_given && realtime)
		return cli_usage_error("--sim-clock needs --no-realtime");
	if (r.show_name) {
		for (int i = 0; i < n_gait; i++)
			if (gait_args[i].opt == GO_CHANGE)
				return cli_usage_error("--change and --show: the show sets the "
						       "parameters; give its steps instead");
		if (!r.duration_given)
			duration = 0; /* until stopped, or the show's end */
	}
	service_mode = no_controlling_terminal();
	r.record = record;
	r.duration_s = duration;
	r.realtime = realtime;
	r.priority = priority;

	rc = load_gait(&r, &ro, preset, gait_args, n_gait);
	if (!rc)
		rc = load_shows(&r);
	if (!rc)
		rc = check_recording(&r, &ro);
	if (!rc)
		rc = run_open_bus(&r.rs, &ro);
	if (!rc && !realtime && !r.rs.dsim)
		rc = cli_usage_error("--no-realtime needs the simulated bus");
	if (!rc)
		rc = run_gpio_open(&r);
	if (!rc)
		rc = make_loop(&r, &ro);
	if (!rc)
		rc = open_recording(&r);
	if (!rc)
		rc = run_osc_open(&r, osc_port); /* before torque: a port in use moves nothing */
	if (!rc && (ros2 || r.rs.puppet.ros2.line))
		rc = run_ros2_open(&r.rs.puppet, amb_loop_period(r.loop), &r.ros2);
	if (!rc) {
		r.read_every = ro.read_every ? ro.read_every : r.rs.puppet.read_every;
		rc = run_setup_servos(&r.rs, r.loop, r.read_every, r.quiet);
		if (rc)
			hint_if_silent(&r, &ro, errno);
		else
			run_gpio_bus_answers(&r);
	}
	if (!rc)
		rc = start(&r, &ro);
	if (!rc && r.started) {
		play(&r);
		run_watchdog_clear(&r.rs); /* at once: a held pose must not stop later */
		rc = report(&r);
	}
	reloader_stop(&r);
	run_gpio_close(&r); /* servo power off, whatever ended the run */
	run_watchdog_clear(&r.rs);
	service_stop(&r, rc);
	printer_stop(&r.printer);
	terminal_restore(&r);
	if (r.rec && amb_recorder_close(r.rec) < 0) {
		cli_error("%s: %s", record, strerror(errno));
		rc = CLI_EXIT_IO;
	}
	amb_ros2_close(r.ros2);
	run_osc_close(&r);
	amb_loop_free(r.loop);
	amb_show_player_free(r.player);
	run_close(&r.rs);
	gaitopts_free(&r.g);
	/* torque is off (or held, by the stop policy) and the recording is closed */
	signals_release(&r.signals);
	return rc;
}
