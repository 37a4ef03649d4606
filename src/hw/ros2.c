/* SPDX-License-Identifier: MIT */
/*
 * The ROS 2 bridge over Cyclone DDS (ros2.h): ROS 2's message types from
 * idl/ros2_interfaces.idl, its "rt/" topic names and its default QoS, so
 * that any ROS 2 node on the same domain sees ordinary ROS 2 topics.
 *
 * Two halves. The loop's side fills fixed-size records into
 * single-producer, single-consumer rings and takes received values out of
 * one; the bridge's thread does every DDS call: it converts ticks to
 * radians, publishes, and takes what subscribers received. Everything the
 * thread writes into is allocated in amb_ros2_open(), so after that neither
 * side allocates (Cyclone DDS itself does, on its own threads and on ours).
 */
#include "ambler/ros2.h"

#include "ambler/calib.h"
#include "ambler/options.h"
#include "ros2_interfaces.h"

#include <dds/dds.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define N_MAX AMB_PUPPET_MAX_SERVOS
#define JS_SLOTS 64
#define DIAG_SLOTS 4
#define PARAM_SLOTS 32
#define REFUSAL_SLOTS 16
/* How often the thread looks for samples to publish when nothing arrives. */
#define NAP_MS 5
#define KV_MAX 10
#define TEXT_MAX 192

/* The Float64 topics and the parameter each sets. */
static const struct {
	const char *topic, *param;
} float_topics[] = {
    {"/ambler/gait", "gait"},
    {"/ambler/weight", "weight"},
    {"/ambler/age", "age"},
    {"/ambler/speed_multiplier", "speed-multiplier"},
};
#define N_FLOAT (sizeof float_topics / sizeof float_topics[0])

/* One producer, one consumer: head is written by the one, tail by the other. */
struct ring {
	_Atomic unsigned head, tail;
	unsigned slots;
};

/* The slot to fill next, or -1 when the consumer is that far behind. */
static int put_slot(struct ring *r)
{
	unsigned head = atomic_load_explicit(&r->head, memory_order_relaxed);
	if (head - atomic_load_explicit(&r->tail, memory_order_acquire) >= r->slots)
		return -1;
	return (int)(head % r->slots);
}

static void put_done(struct ring *r)
{
	atomic_fetch_add_explicit(&r->head, 1, memory_order_release);
}

static int get_slot(struct ring *r)
{
	unsigned tail = atomic_load_explicit(&r->tail, memory_order_relaxed);
	if (tail == atomic_load_explicit(&r->head, memory_order_acquire))
		return -1;
	return (int)(tail % r->slots);
}

static void get_done(struct ring *r)
{
	atomic_fetch_add_explicit(&r->tail, 1, memory_order_release);
}

struct joint_sample {
	struct timespec stamp;
	int32_t goal[N_MAX], present[N_MAX];
	uint8_t known[N_MAX];
};

/* What /diagnostics says of a servo, as the loop saw it. */
struct servo_state {
	int32_t present, goal;
	uint8_t known, answering;
	int alarm; /* the last hardware error status, 0: none */
	unsigned long missed, hw_errors, retries, clamps;
};

struct diag_sample {
	struct timespec stamp;
	int state;
	double t_s, gait_t_s;
	unsigned long cycle, faults, clamps;
	int answered;
	struct servo_state servo[N_MAX];
};

struct refusal {
	char topic[32], value[48], why[96];
};

/* One DiagnosticStatus and the storage its strings point into. */
struct status_text {
	char name[TEXT_MAX], message[TEXT_MAX], hardware_id[TEXT_MAX];
	diagnostic_msgs_msg_dds__KeyValue_ kv[KV_MAX];
	char value[KV_MAX][TEXT_MAX];
};

struct amb_ros2 {
	struct amb_puppet puppet;
	double period_s, next_joint_t, next_diag_t;
	/* loop side */
	struct servo_state servo[N_MAX];
	int told_done; /* the status of the finished loop was handed over */
	_Atomic unsigned long dropped;
	/* rings: loop -> thread (joints, diagnostics, refusals), thread -> loop (params) */
	struct ring joint_ring, diag_ring, refusal_ring, param_ring;
	struct joint_sample joint[JS_SLOTS];
	struct diag_sample diag[DIAG_SLOTS];
	struct refusal refusal[REFUSAL_SLOTS];
	struct amb_ros2_param param[PARAM_SLOTS];
	/* the thread's */
	pthread_t thread;
	int started;
	_Atomic int stop;
	dds_entity_t participant, waitset;
	dds_entity_t joint_states, joint_goals, diagnostics;
	dds_entity_t float_reader[N_FLOAT], preset_reader;
	char *names[N_MAX];
	double positions[N_MAX];
	struct diag_sample last_diag;
	int have_diag;
	struct refusal last_refusal;
	unsigned long refusals;
	struct status_text *text; /* n_servos + 2: the servos, the run, the parameters */
	diagnostic_msgs_msg_dds__DiagnosticStatus_ *status;
};

static double radians(const struct amb_puppet_servo *s, int32_t ticks)
{
	return amb_calib_angle(&s->calib, ticks) * (M_PI / 180.0);
}

static void stamp_to(builtin_interfaces_msg_dds__Time_ *to, const struct timespec *ts)
{
	to->sec = (int32_t)ts->tv_sec;
	to->nanosec = (uint32_t)ts->tv_nsec;
}

static void publish_joints(struct amb_ros2 *b, const struct joint_sample *js)
{
	sensor_msgs_msg_dds__JointState_ m;
	uint32_t n = (uint32_t)b->puppet.n_servos;
	memset(&m, 0, sizeof m);
	stamp_to(&m.header.stamp, &js->stamp);
	m.header.frame_id = (char *)"";
	m.name._length = m.name._maximum = n;
	m.name._buffer = b->names;
	m.position._length = m.position._maximum = n;
	m.position._buffer = b->positions;
	for (uint32_t i = 0; i < n; i++)
		b->positions[i] = js->known[i] ? radians(&b->puppet.servo[i], js->present[i]) : NAN;
	dds_write(b->joint_states, &m);
	for (uint32_t i = 0; i < n; i++)
		b->positions[i] = radians(&b->puppet.servo[i], js->goal[i]);
	dds_write(b->joint_goals, &m);
}

static void kv_set(struct status_text *t, diagnostic_msgs_msg_dds__DiagnosticStatus_ *s,
		   const char *key, const char *fmt, ...) __attribute__((format(printf, 4, 5)));

static void kv_set(struct status_text *t, diagnostic_msgs_msg_dds__DiagnosticStatus_ *s,
		   const char *key, const char *fmt, ...)
{
	va_list ap;
	uint32_t k = s->values._length;
	if (k == KV_MAX)
		return;
	va_start(ap, fmt);
	vsnprintf(t->value[k], TEXT_MAX, fmt, ap);
	va_end(ap);
	t->kv[k].key = (char *)key;
	t->kv[k].value = t->value[k];
	s->values._length = k + 1;
}

static void status_init(struct status_text *t, diagnostic_msgs_msg_dds__DiagnosticStatus_ *s)
{
	memset(s, 0, sizeof *s);
	s->name = t->name;
	s->message = t->message;
	s->hardware_id = t->hardware_id;
	s->values._buffer = t->kv;
	s->values._maximum = KV_MAX;
}

static void servo_status(struct amb_ros2 *b, int i, const struct servo_state *ss)
{
	const struct amb_puppet_servo *ps = &b->puppet.servo[i];
	struct status_text *t = &b->text[i];
	diagnostic_msgs_msg_dds__DiagnosticStatus_ *s = &b->status[i];
	status_init(t, s);
	snprintf(t->name, TEXT_MAX, "ambler: servo %s", ps->label);
	snprintf(t->hardware_id, TEXT_MAX, "%s id %d", b->puppet.protocol, ps->id);
	if (ss->known && !ss->answering) {
		s->level = diagnostic_msgs_msg_DiagnosticStatus_Constants_ERROR;
		snprintf(t->message, TEXT_MAX, "no reply");
	} else if (ss->alarm) {
		s->level = diagnostic_msgs_msg_DiagnosticStatus_Constants_ERROR;
		snprintf(t->message, TEXT_MAX, "hardware error, status 0x%02x", ss->alarm);
	} else if (ss->missed || ss->hw_errors) {
		s->level = diagnostic_msgs_msg_DiagnosticStatus_Constants_WARN;
		snprintf(t->message, TEXT_MAX, "answering; faults earlier in the run");
	} else if (!ss->known) {
		s->level = diagnostic_msgs_msg_DiagnosticStatus_Constants_STALE;
		snprintf(t->message, TEXT_MAX, "not read yet");
	} else {
		s->level = diagnostic_msgs_msg_DiagnosticStatus_Constants_OK;
		snprintf(t->message, TEXT_MAX, "ok");
	}
	kv_set(t, s, "id", "%d", ps->id);
	kv_set(t, s, "model", "%s", ps->model);
	if (ss->known) {
		kv_set(t, s, "present_ticks", "%ld", (long)ss->present);
		kv_set(t, s, "present_rad", "%.6f", radians(ps, ss->present));
	}
	kv_set(t, s, "goal_ticks", "%ld", (long)ss->goal);
	kv_set(t, s, "missed_replies", "%lu", ss->missed);
	kv_set(t, s, "hardware_errors", "%lu", ss->hw_errors);
	kv_set(t, s, "retries", "%lu", ss->retries);
	kv_set(t, s, "clamps", "%lu", ss->clamps);
}

static void publish_diagnostics(struct amb_ros2 *b, const struct timespec *stamp)
{
	diagnostic_msgs_msg_dds__DiagnosticArray_ m;
	int n = b->puppet.n_servos, k = 0;
	const struct diag_sample *ds = &b->last_diag;
	struct status_text *t;
	diagnostic_msgs_msg_dds__DiagnosticStatus_ *s;
	memset(&m, 0, sizeof m);
	stamp_to(&m.header.stamp, stamp);
	m.header.frame_id = (char *)"";
	if (b->have_diag)
		for (; k < n; k++)
			servo_status(b, k, &ds->servo[k]);
	t = &b->text[k];
	s = &b->status[k++];
	status_init(t, s);
	snprintf(t->name, TEXT_MAX, "ambler: run");
	snprintf(t->hardware_id, TEXT_MAX, "%s", b->puppet.name);
	if (!b->have_diag) {
		s->level = diagnostic_msgs_msg_DiagnosticStatus_Constants_STALE;
		snprintf(t->message, TEXT_MAX, "not started");
	} else {
		const char *state = amb_loop_state_name(ds->state);
		s->level = ds->state == AMB_LOOP_HOLD || ds->answered < n
			       ? diagnostic_msgs_msg_DiagnosticStatus_Constants_ERROR
			   : ds->faults ? diagnostic_msgs_msg_DiagnosticStatus_Constants_WARN
					: diagnostic_msgs_msg_DiagnosticStatus_Constants_OK;
		snprintf(t->message, TEXT_MAX, "%s", state ? state : "?");
		kv_set(t, s, "t_s", "%.3f", ds->t_s);
		kv_set(t, s, "gait_t_s", "%.3f", ds->gait_t_s);
		kv_set(t, s, "cycle", "%lu", ds->cycle);
		kv_set(t, s, "servos_answering", "%d of %d", ds->answered, n);
		kv_set(t, s, "faults", "%lu", ds->faults);
		kv_set(t, s, "clamps", "%lu", ds->clamps);
		kv_set(t, s, "samples_dropped", "%lu", atomic_load(&b->dropped));
	}
	t = &b->text[k];
	s = &b->status[k++];
	status_init(t, s);
	snprintf(t->name, TEXT_MAX, "ambler: parameters");
	snprintf(t->hardware_id, TEXT_MAX, "%s", b->puppet.name);
	kv_set(t, s, "refused", "%lu", b->refusals);
	if (b->refusals) {
		const struct refusal *rf = &b->last_refusal;
		s->level = diagnostic_msgs_msg_DiagnosticStatus_Constants_WARN;
		snprintf(t->message, TEXT_MAX, "refused %s = %s: %s", rf->topic, rf->value,
			 rf->why);
		kv_set(t, s, "last_topic", "%s", rf->topic);
		kv_set(t, s, "last_value", "%s", rf->value);
		kv_set(t, s, "last_reason", "%s", rf->why);
	} else {
		s->level = diagnostic_msgs_msg_DiagnosticStatus_Constants_OK;
		snprintf(t->message, TEXT_MAX, "no value refused");
	}
	m.status._buffer = b->status;
	m.status._length = m.status._maximum = (uint32_t)k;
	dds_write(b->diagnostics, &m);
}

/* Hand a received value to the loop; counted when the loop is that far behind. */
static void received(struct amb_ros2 *b, const char *topic, const char *param, const double *v,
		     const char *text)
{
	int k = put_slot(&b->param_ring);
	struct amb_ros2_param *p;
	if (k < 0) {
		atomic_fetch_add(&b->dropped, 1);
		return;
	}
	p = &b->param[k];
	memset(p, 0, sizeof *p);
	snprintf(p->topic, sizeof p->topic, "%s", topic);
	snprintf(p->name, sizeof p->name, "%s", param);
	if (text) {
		p->is_text = 1;
		snprintf(p->text, sizeof p->text, "%.*s", (int)sizeof p->text - 1, text);
	} else {
		p->value = *v;
	}
	put_done(&b->param_ring);
}

static void take_received(struct amb_ros2 *b)
{
	void *sample[1];
	dds_sample_info_t info[1];
	for (size_t i = 0; i < N_FLOAT; i++) {
		sample[0] = NULL;
		while (dds_take(b->float_reader[i], sample, info, 1, 1) > 0) {
			if (info[0].valid_data) {
				const std_msgs_msg_dds__Float64_ *f = sample[0];
				received(b, float_topics[i].topic, float_topics[i].param, &f->data,
					 NULL);
			}
			dds_return_loan(b->float_reader[i], sample, 1);
			sample[0] = NULL;
		}
	}
	sample[0] = NULL;
	while (dds_take(b->preset_reader, sample, info, 1, 1) > 0) {
		if (info[0].valid_data) {
			const std_msgs_msg_dds__String_ *s = sample[0];
			received(b, "/ambler/preset", "preset", NULL, s->data ? s->data : "");
		}
		dds_return_loan(b->preset_reader, sample, 1);
		sample[0] = NULL;
	}
}

/* Publish everything the loop handed over. */
static void publish_handed_over(struct amb_ros2 *b)
{
	int k;
	while ((k = get_slot(&b->joint_ring)) >= 0) {
		publish_joints(b, &b->joint[k]);
		get_done(&b->joint_ring);
	}
	while ((k = get_slot(&b->diag_ring)) >= 0) {
		b->last_diag = b->diag[k];
		b->have_diag = 1;
		get_done(&b->diag_ring);
		publish_diagnostics(b, &b->last_diag.stamp);
	}
	while ((k = get_slot(&b->refusal_ring)) >= 0) {
		struct timespec now;
		b->last_refusal = b->refusal[k];
		b->refusals++;
		get_done(&b->refusal_ring);
		/* at once, not at the next second: a sender wants to know now */
		clock_gettime(CLOCK_REALTIME, &now);
		publish_diagnostics(b, &now);
	}
}

static void *bridge_main(void *arg)
{
	struct amb_ros2 *b = arg;
	while (!atomic_load(&b->stop)) {
		take_received(b);
		publish_handed_over(b);
		/* wakes as soon as a value arrives */
		dds_waitset_wait(b->waitset, NULL, 0, DDS_MSECS(NAP_MS));
	}
	publish_handed_over(b);
	return NULL;
}

void amb_ros2_cycle(struct amb_ros2 *b, double t_s, const struct amb_loop_status *st)
{
	int n = b->puppet.n_servos, k;
	for (int i = 0; i < n; i++) {
		struct servo_state *s = &b->servo[i];
		s->goal = st->goal[i];
		if (st->read) {
			s->answering = st->present_ok[i] != 0;
			if (s->answering) {
				s->present = st->present[i];
				s->known = 1;
			}
		}
	}
	if (t_s >= b->next_joint_t) {
		b->next_joint_t += b->period_s;
		if (b->next_joint_t <= t_s)
			b->next_joint_t = t_s + b->period_s; /* late: no burst to catch up */
		k = put_slot(&b->joint_ring);
		if (k < 0) {
			atomic_fetch_add(&b->dropped, 1);
		} else {
			struct joint_sample *js = &b->joint[k];
			clock_gettime(CLOCK_REALTIME, &js->stamp);
			for (int i = 0; i < n; i++) {
				js->goal[i] = b->servo[i].goal;
				js->present[i] = b->servo[i].present;
				js->known[i] = b->servo[i].known;
			}
			put_done(&b->joint_ring);
		}
	}
	/* once a second, and the last word when the loop is done */
	if (t_s >= b->next_diag_t || (st->state == AMB_LOOP_DONE && !b->told_done)) {
		b->next_diag_t = t_s + 1.0;
		b->told_done = st->state == AMB_LOOP_DONE;
		k = put_slot(&b->diag_ring);
		if (k < 0) {
			atomic_fetch_add(&b->dropped, 1);
		} else {
			struct diag_sample *ds = &b->diag[k];
			clock_gettime(CLOCK_REALTIME, &ds->stamp);
			ds->state = st->state;
			ds->t_s = t_s;
			ds->gait_t_s = st->gait_t_s;
			ds->cycle = st->cycle;
			ds->faults = st->faults;
			ds->clamps = st->clamps;
			ds->answered = 0;
			for (int i = 0; i < n; i++)
				ds->answered += b->servo[i].answering;
			memcpy(ds->servo, b->servo, sizeof ds->servo);
			put_done(&b->diag_ring);
		}
	}
}

void amb_ros2_event(struct amb_ros2 *b, const struct amb_event *ev)
{
	struct servo_state *s = NULL;
	for (int i = 0; i < b->puppet.n_servos && ev->servo_id >= 0; i++)
		if (b->puppet.servo[i].id == ev->servo_id)
			s = &b->servo[i];
	if (!s)
		return;
	switch (ev->kind) {
	case AMB_EV_FAULT_TIMEOUT:
		s->missed++;
		s->answering = 0;
		break;
	case AMB_EV_FAULT_HWERR:
		s->hw_errors++;
		s->alarm = (int)ev->value;
		break;
	case AMB_EV_RETRY:
		s->retries += ev->value > 0 ? (unsigned long)ev->value : 1;
		break;
	case AMB_EV_CLAMP_POSITION:
	case AMB_EV_CLAMP_VELOCITY:
	case AMB_EV_CLAMP_ACCEL:
	case AMB_EV_CLAMP_INVALID:
		s->clamps++;
		break;
	default:
		break;
	}
}

int amb_ros2_take(struct amb_ros2 *b, struct amb_ros2_param *out)
{
	int k = get_slot(&b->param_ring);
	if (k < 0)
		return 0;
	*out = b->param[k];
	get_done(&b->param_ring);
	return 1;
}

void amb_ros2_refuse(struct amb_ros2 *b, const struct amb_ros2_param *p, const char *why)
{
	int k = put_slot(&b->refusal_ring);
	struct refusal *rf;
	if (k < 0) {
		atomic_fetch_add(&b->dropped, 1);
		return;
	}
	rf = &b->refusal[k];
	snprintf(rf->topic, sizeof rf->topic, "%s", p->topic);
	if (p->is_text)
		snprintf(rf->value, sizeof rf->value, "'%s'", p->text);
	else
		snprintf(rf->value, sizeof rf->value, "%g", p->value);
	snprintf(rf->why, sizeof rf->why, "%s", why);
	put_done(&b->refusal_ring);
}

unsigned long amb_ros2_dropped(const struct amb_ros2 *b)
{
	return atomic_load(&((struct amb_ros2 *)b)->dropped);
}

const char *amb_ros2_build_info(void)
{
	return AMBLER_ROS2_INFO;
}

/* A topic "rt/<name>" with ROS 2's default QoS: reliable, volatile, keep last 10. */
static dds_entity_t endpoint(struct amb_ros2 *b, const dds_topic_descriptor_t *desc,
			     const char *ros_name, int writer)
{
	char dds_name[64];
	dds_entity_t topic, e;
	dds_qos_t *qos = dds_create_qos();
	if (!qos)
		return -1;
	dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
	dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
	dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
	snprintf(dds_name, sizeof dds_name, "rt%s", ros_name);
	topic = dds_create_topic(b->participant, desc, dds_name, qos, NULL);
	e = topic < 0 ? topic
	    : writer  ? dds_create_writer(b->participant, topic, qos, NULL)
		      : dds_create_reader(b->participant, topic, qos, NULL);
	dds_delete_qos(qos);
	return e;
}

static int watch(struct amb_ros2 *b, dds_entity_t reader)
{
	dds_entity_t cond = dds_create_readcondition(reader, DDS_ANY_STATE);
	return cond < 0 ? -1 : dds_waitset_attach(b->waitset, cond, reader) < 0 ? -1 : 0;
}

struct amb_ros2 *amb_ros2_open(const struct amb_ros2_config *c, const struct amb_puppet *p,
			       struct amb_diag *d)
{
	struct amb_ros2 *b;
	int n = p->n_servos, ok;
	if (c->domain_id < 0 || c->domain_id > AMB_ROS2_DOMAIN_MAX || !(c->joint_states_hz > 0) ||
	    c->joint_states_hz > 10000 || n < 1 || n > N_MAX) {
		amb_diag_set(d, NULL, 0, EINVAL,
			     "ROS 2: domain id 0..%d and a joint state rate above 0 Hz",
			     AMB_ROS2_DOMAIN_MAX);
		return NULL;
	}
	b = calloc(1, sizeof *b);
	if (b)
		b->text = calloc((size_t)n + 2, sizeof *b->text);
	if (b && b->text)
		b->status = calloc((size_t)n + 2, sizeof *b->status);
	if (!b || !b->text || !b->status) {
		if (b)
			free(b->text);
		free(b);
		amb_diag_set(d, NULL, 0, ENOMEM, "out of memory");
		return NULL;
	}
	b->puppet = *p;
	b->period_s = 1.0 / c->joint_states_hz;
	b->joint_ring.slots = JS_SLOTS;
	b->diag_ring.slots = DIAG_SLOTS;
	b->refusal_ring.slots = REFUSAL_SLOTS;
	b->param_ring.slots = PARAM_SLOTS;
	for (int i = 0; i < n; i++)
		b->names[i] = b->puppet.servo[i].label;
	b->participant = dds_create_participant((dds_domainid_t)c->domain_id, NULL, NULL);
	if (b->participant < 0) {
		amb_diag_set(d, NULL, 0, EIO, "ROS 2: cannot join DDS domain %d: %s", c->domain_id,
			     dds_strretcode(b->participant));
		free(b->status);
		free(b->text);
		free(b);
		return NULL;
	}
	b->waitset = dds_create_waitset(b->participant);
	b->joint_states = endpoint(b, &sensor_msgs_msg_dds__JointState__desc, "/joint_states", 1);
	b->joint_goals =
	    endpoint(b, &sensor_msgs_msg_dds__JointState__desc, "/ambler/joint_goals", 1);
	b->diagnostics =
	    endpoint(b, &diagnostic_msgs_msg_dds__DiagnosticArray__desc, "/diagnostics", 1);
	ok = b->waitset >= 0 && b->joint_states >= 0 && b->joint_goals >= 0 && b->diagnostics >= 0;
	for (size_t i = 0; i < N_FLOAT && ok; i++) {
		b->float_reader[i] =
		    endpoint(b, &std_msgs_msg_dds__Float64__desc, float_topics[i].topic, 0);
		ok = b->float_reader[i] >= 0 && watch(b, b->float_reader[i]) == 0;
	}
	if (ok) {
		b->preset_reader =
		    endpoint(b, &std_msgs_msg_dds__String__desc, "/ambler/preset", 0);
		ok = b->preset_reader >= 0 && watch(b, b->preset_reader) == 0;
	}
	/* Made here, before the loop asks for real-time priority: it stays ordinary. */
	if (ok)
		ok = b->started = pthread_create(&b->thread, NULL, bridge_main, b) == 0;
	if (!ok) {
		amb_diag_set(d, NULL, 0, EIO, "ROS 2: cannot make the DDS topics on domain %d",
			     c->domain_id);
		amb_ros2_close(b);
		return NULL;
	}
	return b;
}

void amb_ros2_close(struct amb_ros2 *b)
{
	if (!b)
		return;
	if (b->started) {
		atomic_store(&b->stop, 1);
		pthread_join(b->thread, NULL);
	}
	dds_delete(b->participant); /* and everything made in it */
	free(b->status);
	free(b->text);
	free(b);
}
