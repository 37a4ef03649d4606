/* SPDX-License-Identifier: MIT */
/*
 * ambler run, inside: the run's state, shared by cmd-run.c (the start, the
 * cycle's hook, the end), run-printer.c (the log and status line, off the
 * loop's thread) and run-live.c (live changes from keys and the ROS 2 graph).
 * Every way of steering a running puppet takes run_live_*(): one validation,
 * one set of ramps and limits, whatever the source.
 */
#ifndef AMBLER_RUN_H
#define AMBLER_RUN_H

#include "gaitopts.h"
#include "runsetup.h"

#include "ambler/gpio.h"
#include "ambler/events.h"
#include "ambler/loop.h"
#include "ambler/osc.h"
#include "ambler/record.h"
#include "ambler/ros2.h"
#include "ambler/show.h"

#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <termios.h>

/*
 * The status line and the fault messages are printed by a thread of ordinary
 * priority: the loop only hands them over, so a slow terminal or a full pipe
 * on standard error can never hold a cycle up.
 */
#define PRINTER_MSGS 64
/* The status line: its fixed text and numbers, the worst servo's label, the show and its step. */
/* run_condition()'s words, at most */
#define RUN_CONDITION_MAX 80
#define STATUS_MAX (200 + AMB_LABEL_MAX + 2 * AMB_NAME_MAX + RUN_CONDITION_MAX + 4)
/* A fault message: time, servo id, kind, and the event's detail. */
#define MESSAGE_MAX (64 + AMB_EVENT_DETAIL_MAX)
#define PRINTER_LINE (STATUS_MAX > MESSAGE_MAX ? STATUS_MAX : MESSAGE_MAX)
_Static_assert(PRINTER_LINE >= STATUS_MAX && PRINTER_LINE >= MESSAGE_MAX,
	       "the printer holds the status line and a fault message whole");

struct printer {
	pthread_t thread;
	int started, tty;
	int closed; /* standard error is gone (closed pipe, hung-up terminal): print nothing */
	_Atomic int stop;
	pthread_mutex_t lock; /* the status line; the loop only ever try-locks it */
	char status[PRINTER_LINE];
	unsigned long status_seq, printed_seq;
	_Atomic unsigned head, tail; /* fault messages: one producer, one consumer */
	char msg[PRINTER_MSGS][PRINTER_LINE];
	unsigned char priority[PRINTER_MSGS]; /* each message's syslog priority (CLI_LOG_*) */
	/* standard error is the journal: the status line only every
	 * PRINTER_JOURNAL_STATUS_S (STATUS= and `ambler status` have it live) */
	int journal;
	double status_printed_s;
};
#define PRINTER_JOURNAL_STATUS_S 60.0

/* A line for the log (dropped when the log fell behind: the recording has it). */
void printer_message(struct printer *p, const char *line);
/* The same with its syslog priority (CLI_LOG_ERR for a fault; printer_message's: notice). */
void printer_log(struct printer *p, int priority, const char *line);
/* The status line. Returns 0 when the printer was busy: try again next cycle. */
int printer_status(struct printer *p, const char *line);
int printer_start(struct printer *p, int tty);
void printer_stop(struct printer *p);

/*
 * A run as a service (tools/run-service.c): sd_notify (readiness, watchdog
 * pings, STATUS=, reload, stop) and the status file `ambler status` reads.
 * Both are done by a thread of ordinary priority; the loop only stores the
 * time of its cycle and, about five times a second, try-locks a copy of
 * what the status says (a view), so neither can ever hold a cycle up.
 */
struct service_view {
	int state;
	unsigned long cycles, faults, clamps, missed;
	double gait_t_s, rate_hz;
	char show[AMB_NAME_MAX], step[AMB_NAME_MAX + 16];
	double to_next_s;
	char condition[RUN_CONDITION_MAX]; /* run_condition(): "" or "e-stop tripped", ... */
	int n_servos;
	struct {
		double temp_c; /* the last health read's; NAN: none yet */
		unsigned long errors, missed;
		int lost;
	} servo[AMB_PUPPET_MAX_SERVOS];
};

struct service {
	const char *status_opt; /* --status-file, or NULL: the default place */
	char status_path[4096]; /* "" : no status file */
	int notify;		/* systemd waits for notifications */
	uint64_t watchdog_usec; /* 0: no watchdog */
	double period_s;
	int64_t started_wall_ns;
	pthread_t thread;
	int started;
	_Atomic int stop;
	_Atomic uint64_t last_cycle_ns;
	_Atomic unsigned long cycles;
	_Atomic unsigned reloads_asked, reloads_done;
	pthread_mutex_t lock; /* the view; the loop only ever try-locks it */
	struct service_view view;
	unsigned long view_seq;
	/* the loop's side: the view being built, its errors and temperatures */
	struct service_view work;
	uint64_t handed_ns;
	int exit_code; /* for the last status file */
};

struct run;
/* Decide the status file and whether systemd listens; start the thread. Call before ask_realtime. */
void service_start(struct run *r);
/* The loop's cycle: its time, and now and then the view. */
void service_cycle(struct run *r, const struct amb_loop_status *st, double t);
/* An event of the loop's ring: a servo's errors are counted. */
void service_event(struct run *r, const struct amb_event *ev);
/* A reload asked for (RELOADING=1) and its outcome (READY=1 again). */
void service_reloading(struct run *r);
void service_reloaded(struct run *r);
/* The run is over with exit code rc: STOPPING=1, the last status file, the thread joined. */
void service_stop(struct run *r, int rc);

/* The signal handlers a run put in, and the ones they replaced. */
struct signal_guard {
	struct sigaction old[NSIG];
	unsigned char caught[NSIG];
};

/*
 * recover (run-recover.c): after a fault, wait with back-off, probe, set up
 * again and resume softly; one fault's tries from the fault to the resumed
 * gait, or to giving up.
 */
struct run_recover {
	int servos; /* servo faults are tried again (the recover section) */
	int port;   /* an unplugged adapter is looked for again (bus.reconnect, or recover) */
	double first_s, longest_s, jitter, give_up_after_s;
	int tries_max, reboot;
	int phase;	 /* idle, waiting, resuming, gave up */
	int unrecoverable; /* a fault came that nothing tries to recover */
	int gave_up;	   /* the tries ran out: the run ended (exit 4) */
	unsigned long faults_seen, faults_before, faults_recovered;
	int tries;	  /* of this fault */
	double since, at; /* the fault's time; the next try's */
	uint64_t rng;	  /* the jitter's dice */
	int n_missing;
	char missing[160]; /* what the last try found wrong, for the messages */
};

/* The exhibit's GPIO lines (run-gpio.c): e-stop, start/next button, relay, LED. */
#define RUN_MAX_SIM_GPIO 32
struct run_gpio {
	struct amb_gpio *g; /* NULL: no gpio section */
	int estop, start, relay, led; /* line indices, -1: not wired */
	struct amb_debounce start_db, release_db;
	int tripped;	 /* the e-stop tripped and no start has come since */
	int released;	 /* ... and its line is released again: a start may come */
	int start_key;	 /* the s key was pressed */
	int resuming;	 /* a start after the e-stop: the servos did not answer yet */
	double resume_since, last_t;
	int relay_on, led_pattern;
	int n_sim;
	const char *sim[RUN_MAX_SIM_GPIO]; /* --sim-gpio scripts */
};

struct run {
	struct printer printer;
	struct run_gpio gpio;
	struct service svc;
	struct gait_opts g;
	struct run_setup rs;
	struct amb_loop *loop;
	struct amb_recorder *rec;
	struct amb_ros2 *ros2; /* NULL: not in a ROS 2 graph */
	char why[96];	       /* why a value was refused */
	int tty, quiet, started;
	double shown, rate_t0;
	unsigned long rate_c0;
	double rate_hz;
	unsigned long cycles, overruns;
	char status[STATUS_MAX];
	/* what the command line asked for */
	const char *record; /* NULL: no recording */
	char events[4096];  /* the recording's events file */
	double duration_s;
	int realtime, priority;
	/* what the start changed, undone at the end */
	struct signal_guard signals;
	struct termios saved_termios;
	int have_termios;
	struct amb_loop_timing tm;
	/* --show: the player, the clock its schedule and --start-at read */
	struct amb_show_player *player;
	const char *show_name;
	int duration_given, show_over;
	double base[AMB_P_COUNT]; /* the starting parameters a show's steps build on */
	int start_at_given, sim_clock_given;
	int64_t start_at_ns, sim_clock_ns;
	double loop_t;	  /* --no-realtime: this cycle's time */
	double hook_t;	  /* the loop's time at the last hook */
	double sync_rate; /* --start-at: show seconds per second of the run */
	/* reload (SIGHUP of a service): read and checked on its own thread */
	const char *puppet_path;
	pthread_t reloader;
	int reloader_started;
	_Atomic int reload_want, reload_done, reloader_stop;
	sig_atomic_t reload_seen;
	struct amb_show_set *reload_set; /* valid: handed to the player */
	struct amb_problems reload_problems;
	char reload_restart[128]; /* what of a valid reload needs a new run: "bus, rates" */
	struct amb_recover reload_recover; /* a valid reload's recover section */
	/* the adapter went away (found again by run_recover, with bus.reconnect) */
	int port_lost;
	int read_every; /* the run's, for the set-up run again */
	unsigned long losses, reconnects;
	/* show control over OSC (run-osc.c); NULL: off */
	struct amb_osc *osc;
	unsigned long osc_taken, osc_refused;
	struct run_recover rc;
};

/*
 * A live change of parameter name: relative steps (absolute 0) are clamped
 * to the parameter's range; an absolute value outside it is refused.
 * @return NULL, or why it was refused.
 */
const char *run_live_change(struct run *r, const char *name, double delta, int absolute, double t);
/* A preset, live: its gait, speed and periods; with traits also the rest. NULL, or why not. */
const char *run_live_preset(struct run *r, const struct amb_preset *pr, int traits, double t);
/* A gait, with the speed of the puppet's preset of that gait's name where it has one. */
void run_live_gait(struct run *r, int gait, double t);
/* Values from the ROS 2 graph; refused ones go back to /diagnostics. */
void run_ros2_poll(struct run *r, double t);
/*
 * recover: from the puppet's recover section and bus.reconnect (service: no
 * controlling terminal, for recover.enabled: service). @return 1 when servo
 * faults are recovered: the loop must then wait after a fault
 * (amb_loop_config.wait_after_fault).
 */
int run_recover_init(struct run *r, int service);
/* Every cycle, in the hook: notice faults, wait, try, resume; stopping: no more tries. */
void run_recover(struct run *r, struct amb_loop *l, double t, int stopping);
/*
 * A reload's recover section: its waits, jitter, tries, time limit and
 * reboot are taken at once (a recovery under way goes on with them);
 * whether faults are recovered at all needs a restart. What changed goes to
 * out ("" : nothing).
 */
void run_recover_retune(struct run *r, const struct amb_recover *pr, char *out, size_t cap);
/*
 * What holds the puppet at time t, in words, for the status line, STATUS=
 * and the status file: "e-stop tripped", "e-stop released, waiting for a
 * start", "recover: try 2 in 1.5 s", "adapter lost", ...; "" when nothing.
 */
void run_condition(const struct run *r, double t, char *out, size_t cap);
/* The run's exit code for faults faults: 0 when every one was recovered. */
int run_recover_exit(const struct run *r, unsigned long faults);
/* The keys waiting on the terminal. */
void run_keys(struct run *r, double t);
/* What of now differs from was that a reload cannot take (bus, servos, ...); "" : nothing. */
void run_reload_needs_restart(const struct amb_puppet *was, const struct amb_puppet *now,
			      char *out, size_t cap);
/* OSC (run-osc.c): listen when the puppet file or --osc PORT (>= 0) asks; an exit code. */
int run_osc_open(struct run *r, int port);
/* The controls waiting, a bounded number a cycle. */
void run_osc_poll(struct run *r, double t);
/* Taken and refused, for the summary. */
void run_osc_report(const struct run *r);
void run_osc_close(struct run *r);

/* The gpio section's lines, simulated on a simulated bus. Returns a CLI exit code. */
int run_gpio_open(struct run *r);
/* Servo power on: the bus answered. */
void run_gpio_bus_answers(struct run *r);
/* Every cycle, first thing in the hook: the e-stop, the start button, relay and LED. */
void run_gpio_cycle(struct run *r, struct amb_loop *l, double t);
/* The s key: a start. */
void run_gpio_start_key(struct run *r);
/* Relay and LED off (recorded), the lines let go: every way out of a run. */
void run_gpio_close(struct run *r);

#endif
