/* SPDX-License-Identifier: MIT */
/*
 * ambler run as a service: sd_notify and the status file, on a thread of
 * their own (tools/run.h, struct service). docs/service.md tells what is sent when.
 */
#include "cli.h"
#include "notify.h"
#include "run.h"
#include "statusfile.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* How often the loop hands over a view, the status file is written, STATUS= may change. */
#define SERVICE_VIEW_NS 200000000ull
#define SERVICE_FILE_S 1.0
#define SERVICE_STATUS_S 1.0
/*
 * The watchdog: a ping every quarter of WATCHDOG_USEC, and only when in the
 * time since the last one the loop ran at least half the cycles its rate
 * asks for and its last cycle is recent: a loop that is stuck, or so late
 * that it skips every other deadline, is left to systemd's restart.
 */
#define SERVICE_WATCHDOG_SHARE 4
#define SERVICE_MIN_RATE_SHARE 0.5

static uint64_t mono_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static int64_t wall_now_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_REALTIME, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* An event kind that is a servo's error, for the status's per-servo count. */
static int is_error(int kind)
{
	return kind == AMB_EV_FAULT_TIMEOUT || kind == AMB_EV_FAULT_HWERR ||
	       kind == AMB_EV_ALARM || (kind >= AMB_EV_OVERHEAT && kind <= AMB_EV_OVERLOAD) ||
	       kind == AMB_EV_LOST;
}

void service_event(struct run *r, const struct amb_event *ev)
{
	const struct amb_puppet *p = &r->rs.puppet;
	if (!r->svc.started || !is_error(ev->kind))
		return;
	for (int i = 0; i < p->n_servos; i++)
		if (p->servo[i].id == ev->servo_id) {
			r->svc.work.servo[i].errors++;
			return;
		}
}

void service_reloading(struct run *r)
{
	atomic_fetch_add(&r->svc.reloads_asked, 1);
}

void service_reloaded(struct run *r)
{
	atomic_fetch_add(&r->svc.reloads_done, 1);
}

void service_cycle(struct run *r, const struct amb_loop_status *st, double t)
{
	struct service *s = &r->svc;
	struct service_view *w = &s->work;
	const struct amb_puppet *p = &r->rs.puppet;
	uint64_t now;
	if (!s->started)
		return;
	now = mono_ns();
	atomic_store_explicit(&s->last_cycle_ns, now, memory_order_relaxed);
	atomic_fetch_add_explicit(&s->cycles, 1, memory_order_relaxed);
	if (st->health_read && st->health && st->health_ok)
		for (int i = 0; i < p->n_servos; i++)
			if (st->health_ok[i])
				w->servo[i].temp_c = st->health[i].temp_c;
	if (now - s->handed_ns < SERVICE_VIEW_NS && st->state == w->state)
		return;
	run_condition(r, t, w->condition, sizeof w->condition);
	w->state = st->state;
	w->cycles = st->cycle;
	w->faults = st->faults;
	w->clamps = st->clamps;
	w->gait_t_s = st->gait_t_s;
	w->rate_hz = r->rate_hz;
	w->missed = 0;
	w->n_servos = p->n_servos;
	for (int i = 0; i < p->n_servos; i++) {
		w->servo[i].missed = st->read_misses ? st->read_misses[i] : 0;
		w->servo[i].lost = st->lost ? st->lost[i] : 0;
		w->missed += w->servo[i].missed;
	}
	w->show[0] = w->step[0] = '\0';
	w->to_next_s = -1;
	if (r->player) {
		struct amb_show_status ss;
		char nm[32];
		amb_show_player_status(r->player, &ss);
		snprintf(w->show, sizeof w->show, "%s", ss.show->name);
		snprintf(w->step, sizeof w->step, "%s",
			 ss.step >= 0 ? amb_show_step_name(ss.show, ss.step, nm, sizeof nm)
				      : amb_show_state_name(ss.state));
		w->to_next_s = ss.to_next_s;
	}
	if (pthread_mutex_trylock(&s->lock) != 0)
		return; /* the thread is reading the last one: the next cycle hands it */
	s->view = *w;
	s->view_seq++;
	pthread_mutex_unlock(&s->lock);
	s->handed_ns = now;
}

/* The loop's state by name; before its first cycle, "starting". */
static const char *state_name(int state)
{
	const char *name = amb_loop_state_name(state);
	return name ? name : "starting";
}

/* The STATUS= text: the show and its step (or the preset's gait), the state, the faults. */
static void status_text(const struct service_view *v, char *out, size_t size)
{
	const char *sep = v->condition[0] ? "; " : "";
	if (v->show[0])
		snprintf(out, size, "show %s: %s; %s, %lu faults, %lu missed reads%s%s", v->show,
			 v->step, state_name(v->state), v->faults, v->missed, sep, v->condition);
	else
		snprintf(out, size, "%s, %lu faults, %lu missed reads%s%s", state_name(v->state),
			 v->faults, v->missed, sep, v->condition);
}

/* Replace the status file whole: a temporary file beside it, renamed over it. */
static void write_status_file(const struct run *r, const struct service_view *v, int stopped)
{
	const struct service *s = &r->svc;
	const struct amb_puppet *p = &r->rs.puppet;
	char tmp[sizeof s->status_path + 32], canon[PATH_MAX];
	FILE *f;
	int ok;
	if (!s->status_path[0])
		return;
	snprintf(tmp, sizeof tmp, "%s.%ld.tmp", s->status_path, (long)getpid());
	f = fopen(tmp, "w");
	if (!f)
		return;
	fprintf(f, STATUSFILE_MAGIC "\npid %ld\npuppet %s\n", (long)getpid(),
		realpath(r->puppet_path, canon) ? canon : r->puppet_path);
	fprintf(f, "started %.3f\nupdated %.3f\n", (double)s->started_wall_ns * 1e-9,
		(double)wall_now_ns() * 1e-9);
	fprintf(f, "state %s\n", stopped ? "stopped" : state_name(v->state));
	if (stopped)
		fprintf(f, "exit %d\n", s->exit_code);
	fprintf(f, "show %s\nstep %s\n", v->show[0] ? v->show : "-", v->step[0] ? v->step : "-");
	fprintf(f, "condition %s\n", v->condition[0] ? v->condition : "-");
	fprintf(f, "gait_t %.3f\ncycles %lu\nrate_hz %.1f\nfaults %lu\nclamps %lu\nmissed %lu\n",
		v->gait_t_s, v->cycles, v->rate_hz, v->faults, v->clamps, v->missed);
	for (int i = 0; i < v->n_servos && i < p->n_servos; i++) {
		char temp[16] = "-";
		if (!isnan(v->servo[i].temp_c))
			snprintf(temp, sizeof temp, "%.1f", v->servo[i].temp_c);
		fprintf(f, "servo %d %s %lu %lu %d %s\n", p->servo[i].id, temp,
			v->servo[i].errors, v->servo[i].missed, v->servo[i].lost, p->servo[i].label);
	}
	fputs("end\n", f);
	ok = fflush(f) == 0 && !ferror(f);
	ok = (fclose(f) == 0) && ok;
	if (!ok || rename(tmp, s->status_path) < 0)
		unlink(tmp);
}

/* What the thread keeps between its looks. */
struct service_seen {
	struct service_view view;
	unsigned long view_seq;
	int ready, stopping;
	unsigned reloads_asked, reloads_done;
	uint64_t ping_ns, window_ns;
	unsigned long window_cycles;
	double file_t, status_t;
	char status[256];
};

static void send_state(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void send_state(const char *fmt, ...)
{
	char msg[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	notify_send(msg);
}

/* The loop's health since the last ping: a recent cycle, and at least half of the rate. */
static int loop_healthy(struct service *s, struct service_seen *k, uint64_t now)
{
	unsigned long cycles = atomic_load_explicit(&s->cycles, memory_order_relaxed);
	uint64_t last = atomic_load_explicit(&s->last_cycle_ns, memory_order_relaxed);
	double window_s = (double)(now - k->window_ns) * 1e-9;
	double want = window_s / s->period_s;
	int ok = cycles > 0 && now - last < s->watchdog_usec * 1000u / SERVICE_WATCHDOG_SHARE &&
		 (double)(cycles - k->window_cycles) >= SERVICE_MIN_RATE_SHARE * want;
	k->window_ns = now;
	k->window_cycles = cycles;
	return ok;
}

static void service_look(struct run *r, struct service_seen *k, int last)
{
	struct service *s = &r->svc;
	uint64_t now = mono_ns();
	double t = (double)now * 1e-9;
	unsigned asked, done;
	char text[256];
	pthread_mutex_lock(&s->lock);
	if (s->view_seq != k->view_seq) {
		k->view = s->view;
		k->view_seq = s->view_seq;
	}
	pthread_mutex_unlock(&s->lock);
	status_text(&k->view, text, sizeof text);
	if (s->notify) {
		if (!k->ready && k->view_seq) {
			/* the servos answered, torque is on and the first cycle has run */
			send_state("READY=1\nSTATUS=%s", text);
			k->ready = 1;
			k->status_t = t;
			snprintf(k->status, sizeof k->status, "%s", text);
		}
		asked = atomic_load(&s->reloads_asked);
		done = atomic_load(&s->reloads_done);
		if (asked != k->reloads_asked) {
			send_state("RELOADING=1\nMONOTONIC_USEC=%llu\nSTATUS=reloading %s",
				   (unsigned long long)(now / 1000u), r->puppet_path);
			k->reloads_asked = asked;
		}
		/* two SIGHUPs may make one reload: READY=1 once a reload is done */
		if (done != k->reloads_done) {
			send_state("READY=1");
			k->reloads_done = done;
			k->status[0] = '\0'; /* say the status again */
		}
		if (!k->stopping && k->ready &&
		    (k->view.state == AMB_LOOP_SOFT_STOP || k->view.state == AMB_LOOP_DONE || last)) {
			send_state("STOPPING=1\nSTATUS=%s", text);
			k->stopping = 1;
			snprintf(k->status, sizeof k->status, "%s", text);
			k->status_t = t;
		}
		if (k->ready && strcmp(text, k->status) && t - k->status_t >= SERVICE_STATUS_S) {
			send_state("STATUS=%s", text);
			snprintf(k->status, sizeof k->status, "%s", text);
			k->status_t = t;
		}
		if (s->watchdog_usec &&
		    now - k->ping_ns >= s->watchdog_usec * 1000u / SERVICE_WATCHDOG_SHARE) {
			/* once stopping, the stop has its own time limit (TimeoutStopSec) */
			if (loop_healthy(s, k, now) || k->stopping)
				send_state("WATCHDOG=1");
			k->ping_ns = now;
		}
	}
	if (!last && k->view_seq && t - k->file_t >= SERVICE_FILE_S) {
		write_status_file(r, &k->view, 0);
		k->file_t = t;
	}
}

static void *service_main(void *arg)
{
	struct run *r = arg;
	struct service *s = &r->svc;
	struct service_seen k;
	struct timespec nap = {0, 50 * 1000000L};
	memset(&k, 0, sizeof k);
	k.ping_ns = k.window_ns = mono_ns();
	while (!atomic_load(&s->stop)) {
		service_look(r, &k, 0);
		nanosleep(&nap, NULL);
	}
	service_look(r, &k, 1);
	pthread_mutex_lock(&s->lock);
	k.view = s->view;
	pthread_mutex_unlock(&s->lock);
	write_status_file(r, &k.view, 1);
	return NULL;
}

void service_start(struct run *r)
{
	struct service *s = &r->svc;
	s->notify = notify_wanted();
	s->watchdog_usec = s->notify ? notify_watchdog_usec() : 0;
	s->period_s = amb_loop_period(r->loop);
	s->started_wall_ns = wall_now_ns();
	if (s->status_opt) {
		snprintf(s->status_path, sizeof s->status_path, "%s", s->status_opt);
	} else if (statusfile_path_for_run(r->puppet_path, s->status_path,
					   sizeof s->status_path) < 0) {
		s->status_path[0] = '\0'; /* nowhere to keep one: `ambler status` says not running */
	}
	if (!s->notify && !s->status_path[0])
		return;
	for (int i = 0; i < AMB_PUPPET_MAX_SERVOS; i++)
		s->work.servo[i].temp_c = NAN;
	s->work.state = -1;
	s->view = s->work;
	pthread_mutex_init(&s->lock, NULL);
	s->started = pthread_create(&s->thread, NULL, service_main, r) == 0;
	if (!s->started)
		pthread_mutex_destroy(&s->lock);
}

void service_stop(struct run *r, int rc)
{
	struct service *s = &r->svc;
	if (!s->started)
		return;
	s->exit_code = rc;
	/* the last word of the loop, whatever it managed to hand over */
	pthread_mutex_lock(&s->lock);
	s->work.state = AMB_LOOP_DONE;
	s->view = s->work;
	s->view_seq++;
	pthread_mutex_unlock(&s->lock);
	atomic_store(&s->stop, 1);
	pthread_join(s->thread, NULL);
	pthread_mutex_destroy(&s->lock);
	s->started = 0;
}
