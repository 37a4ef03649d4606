/* SPDX-License-Identifier: MIT */
/* The YAML puppet reader (libyaml). Format: docs/puppet-format.md. */
#include "maestro-proto.h"
#include "puppet-file.h"

#include "ambler/bus.h" /* the baud rules */
#include "ambler/drive.h"
#include "ambler/options.h" /* AMBLER_HAVE_LIBLO: an osc section needs it */
#include "ambler/proto.h"
#include "ambler/show.h" /* amb_problems: every problem, for ambler validate */

#include <arpa/inet.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <yaml.h>

struct reader {
	yaml_document_t *doc;
	struct amb_puppet *p;
	const char *file;
	struct amb_diag *d;
	struct amb_problems *all; /* not NULL: go on after a problem, each one kept here */
	int failed;
};

static int line_of(const yaml_node_t *n)
{
	return (int)n->start_mark.line + 1;
}

static void say(struct reader *r, const yaml_node_t *n, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* A problem at a node; always -1, in a form the compiler sees through. */
#define fail(r, n, ...) (say(r, n, __VA_ARGS__), -1)

/* A problem at a line (and column, 0 when unknown) with its errno. */
static int fail_at(struct reader *r, int line, int col, int err, const char *msg)
{
	if (r->all) {
		amb_problem_add(r->all, r->file, line, col, "%s", msg);
		r->failed = 1;
	}
	return amb_diag_set(r->d, r->file, line, err, "%s", msg);
}

static void say(struct reader *r, const yaml_node_t *n, const char *fmt, ...)
{
	char msg[sizeof ((struct amb_diag *)0)->msg];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	fail_at(r, n ? line_of(n) : 0, n ? (int)n->start_mark.column + 1 : 0, AMB_EPARSE, msg);
}

static yaml_node_t *node(struct reader *r, int index)
{
	return yaml_document_get_node(r->doc, index);
}

static const char *scalar(const yaml_node_t *n)
{
	return n && n->type == YAML_SCALAR_NODE ? (const char *)n->data.scalar.value : NULL;
}

static int get_string(struct reader *r, const char *key, const yaml_node_t *n, char *out,
		      size_t cap)
{
	const char *s = scalar(n);
	if (!s)
		return fail(r, n, "%s: expected a text value", key);
	if (strlen(s) >= cap)
		return fail(r, n, "%s: longer than %zu characters", key, cap - 1);
	if (memchr(n->data.scalar.value, '\0', n->data.scalar.length))
		return fail(r, n, "%s: contains a NUL byte", key);
	memcpy(out, s, strlen(s) + 1);
	return 0;
}

static int get_number(struct reader *r, const char *key, const yaml_node_t *n, double *out)
{
	const char *s = scalar(n);
	char *end;
	double v;
	if (!s || !*s)
		return fail(r, n, "%s: expected a number", key);
	errno = 0;
	v = strtod(s, &end);
	if (errno || *end || !isfinite(v))
		return fail(r, n, "%s: '%.40s' is not a finite number", key, s);
	*out = v;
	return 0;
}

static int get_int(struct reader *r, const char *key, const yaml_node_t *n, long lo, long hi,
		   long *out)
{
	double v;
	if (get_number(r, key, n, &v) < 0)
		return -1;
	if (v != floor(v) || v < (double)lo || v > (double)hi)
		return fail(r, n, "%s: expected a whole number in %ld..%ld", key, lo, hi);
	*out = (long)v;
	return 0;
}

/*
 * Walk a mapping: for every pair call fn(key, value). Refuses duplicate keys
 * (YAML forbids them, libyaml does not check) and keys fn does not know.
 */
typedef int (*pair_fn)(struct reader *r, const char *key, yaml_node_t *value, void *arg);

static int each_pair(struct reader *r, const char *what, yaml_node_t *map, pair_fn fn, void *arg)
{
	int bad = 0, twice;
	if (!map || map->type != YAML_MAPPING_NODE)
		return fail(r, map, "%s: expected a mapping (key: value lines)", what);
	/* collecting every problem (r->all), a bad pair is noted and the next one read */
	for (yaml_node_pair_t *a = map->data.mapping.pairs.start;
	     a < map->data.mapping.pairs.top && !(bad && !r->all); a++) {
		yaml_node_t *k = node(r, a->key), *v = node(r, a->value);
		const char *key = scalar(k);
		int rc;
		if (!key) {
			bad = fail(r, k, "%s: keys must be plain text", what);
			continue;
		}
		twice = 0;
		for (yaml_node_pair_t *b = map->data.mapping.pairs.start; b < a; b++) {
			const char *other = scalar(node(r, b->key));
			twice |= other && !strcmp(other, key);
		}
		if (twice) {
			bad = fail(r, k, "%s: key '%s' appears twice", what, key);
			continue;
		}
		if (!v) {
			bad = fail(r, k, "%s: key '%s' has no value", what, key);
			continue;
		}
		rc = fn(r, key, v, arg);
		if (rc < 0)
			bad = -1;
		else if (rc > 0)
			bad = fail(r, k, "%s: unknown key '%s'", what, key);
	}
	return bad ? -1 : 0;
}

static int seq_len(const yaml_node_t *n)
{
	return (int)(n->data.sequence.items.top - n->data.sequence.items.start);
}

static yaml_node_t *seq_at(struct reader *r, const yaml_node_t *n, int i)
{
	return node(r, n->data.sequence.items.start[i]);
}

static int get_pair(struct reader *r, const char *key, yaml_node_t *n, double *a, double *b)
{
	if (n->type != YAML_SEQUENCE_NODE || seq_len(n) != 2)
		return fail(r, n, "%s: expected a pair [a, b]", key);
	if (get_number(r, key, seq_at(r, n, 0), a) < 0 ||
	    get_number(r, key, seq_at(r, n, 1), b) < 0)
		return -1;
	return 0;
}

/* Append name to the comma-separated list (of the names a key may take). */
static void list_add(char *list, size_t size, const char *name)
{
	size_t n = strlen(list);
	snprintf(list + n, size - n, "%s%s", n ? ", " : "", name);
}

/* bus.maestro: which Maestro, and how to talk to it (docs/drives.md). */
static int maestro_bus_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct amb_puppet *p = r->p;
	long n;
	(void)arg;
	if (!strcmp(key, "model")) {
		if (get_int(r, "bus.maestro.model", v, 0, 24, &n) < 0)
			return -1;
		if (n != 6 && n != 12 && n != 18 && n != 24)
			return fail(r, v, "bus.maestro.model: %ld is not a Maestro (6, 12, 18 or 24 "
					  "channels)", n);
		p->maestro.model = (int)n;
		return 0;
	}
	if (!strcmp(key, "protocol")) {
		char word[16];
		if (get_string(r, "bus.maestro.protocol", v, word, sizeof word) < 0)
			return -1;
		if (strcmp(word, "compact") && strcmp(word, "pololu"))
			return fail(r, v, "bus.maestro.protocol: '%s' is not one of compact, pololu",
				    word);
		p->maestro.protocol = !strcmp(word, "pololu");
		return 0;
	}
	if (!strcmp(key, "device")) {
		if (get_int(r, "bus.maestro.device", v, 0, 127, &n) < 0)
			return -1;
		p->maestro.device = (int)n;
		return 0;
	}
	return 1;
}

static int bus_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct amb_puppet *p = r->p;
	long baud;
	(void)arg;
	if (!strcmp(key, "protocol")) {
		char list[120] = "";
		p->protocol_line = line_of(v);
		if (get_string(r, "bus.protocol", v, p->protocol, sizeof p->protocol) < 0)
			return -1;
		if (amb_drive_find(p->protocol))
			return 0;
		for (size_t i = 0; amb_drive_at(i); i++)
			list_add(list, sizeof list, amb_drive_at(i)->name);
		return fail(r, v, "bus.protocol: '%s' is not one of %s", p->protocol, list);
	}
	if (!strcmp(key, "maestro")) {
		p->maestro.line = line_of(v);
		return each_pair(r, "bus.maestro", v, maestro_bus_pair, NULL);
	}
	if (!strcmp(key, "port"))
		return get_string(r, "bus.port", v, p->port, sizeof p->port);
	if (!strcmp(key, "baud")) {
		/* the rates the protocol's servos know are checked once the protocol is in */
		p->baud_line = line_of(v);
		if (get_int(r, "bus.baud", v, AMB_BAUD_MIN, AMB_BAUD_MAX, &baud) < 0)
			return -1;
		p->baud = baud;
		return 0;
	}
	if (!strcmp(key, "watchdog_ms")) {
		double ms;
		p->watchdog_line = line_of(v);
		if (get_number(r, "bus.watchdog_ms", v, &ms) < 0)
			return -1;
		/* the register counts units of 20 ms: 1..127 of them */
		if (!(ms >= AMB_WATCHDOG_MIN_MS - AMB_WATCHDOG_UNIT_MS / 2.0 &&
		      ms < AMB_WATCHDOG_MAX_MS + AMB_WATCHDOG_UNIT_MS / 2.0))
			return fail(r, v, "bus.watchdog_ms: %g is outside %d..%d ms (1..127 units of %d ms)",
				    ms, AMB_WATCHDOG_MIN_MS, AMB_WATCHDOG_MAX_MS, AMB_WATCHDOG_UNIT_MS);
		p->watchdog_ms = (int)lround(ms / AMB_WATCHDOG_UNIT_MS) * AMB_WATCHDOG_UNIT_MS;
		return 0;
	}
	if (!strcmp(key, "echo")) {
		char name[16];
		if (get_string(r, "bus.echo", v, name, sizeof name) < 0)
			return -1;
		if (amb_bus_echo_from_name(name, &p->echo) < 0)
			return fail(r, v, "bus.echo: '%s' is not auto, on or off", name);
		return 0;
	}
	if (!strcmp(key, "parity")) {
		/* Modbus over Serial Line 2.5.1: even (the default), odd, or none with 2 stop bits */
		static const char *const names[] = {"even", "odd", "none"};
		char word[8];
		p->parity_line = line_of(v);
		if (get_string(r, "bus.parity", v, word, sizeof word) < 0)
			return -1;
		for (int i = 0; i < 3; i++)
			if (!strcmp(word, names[i]))
				p->parity = "EON"[i];
		if (!p->parity)
			return fail(r, v, "bus.parity: '%s' is not even, odd or none", word);
		return 0;
	}
	if (!strcmp(key, "reconnect")) {
		char word[8];
		if (get_string(r, "bus.reconnect", v, word, sizeof word) < 0)
			return -1;
		if (strcmp(word, "true") && strcmp(word, "false"))
			return fail(r, v, "bus.reconnect: '%s' is not true or false", word);
		p->reconnect = !strcmp(word, "true");
		p->reconnect_line = line_of(v);
		return 0;
	}
	return 1;
}

static int rest_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	int j = amb_joint_from_name(key);
	(void)arg;
	if (j < 0)
		return fail(r, v, "rest_pose: '%s' is not a joint (lf.shoulder ... rh.fetlock)",
			    key);
	r->p->rest_line[j] = line_of(v);
	return get_number(r, "rest_pose", v, &r->p->rest_pose_deg[j]);
}

struct servo_arg {
	struct amb_puppet_servo *s;
	unsigned seen; /* bit per required key */
	int from_defaults;
	yaml_node_t *setup[2]; /* the setup sections of servo_defaults and of the servo */
	unsigned modbus_seen;  /* MODBUS_SEEN_*, over servo_defaults and the servo */
};

enum { MODBUS_SEEN_UNIT = 1, MODBUS_SEEN_GOAL = 2, MODBUS_SEEN_ENABLE = 4, MODBUS_SEEN_ALARM = 8 };

/* A register address: 0..65535. */
static int get_register(struct reader *r, const char *key, const yaml_node_t *v, int *out)
{
	long n;
	if (get_int(r, key, v, 0, 65535, &n) < 0)
		return -1;
	*out = (int)n;
	return 0;
}

/* One key of a servo's modbus: map (docs/puppet-format.md, "Modbus RTU drives"). */
static int modbus_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct servo_arg *sa = arg;
	struct amb_modbus_servo *m = &sa->s->modbus;
	char word[16];
	long n;
	if (!strcmp(key, "unit")) {
		if (get_int(r, "modbus.unit", v, 1, AMB_MODBUS_UNIT_MAX, &n) < 0)
			return -1;
		m->unit = (int)n;
		sa->modbus_seen |= MODBUS_SEEN_UNIT;
		return 0;
	}
	if (!strcmp(key, "goal_register")) {
		sa->modbus_seen |= MODBUS_SEEN_GOAL;
		return get_register(r, "modbus.goal_register", v, &m->goal_register);
	}
	if (!strcmp(key, "present_register"))
		return get_register(r, "modbus.present_register", v, &m->present_register);
	if (!strcmp(key, "enable_register")) {
		sa->modbus_seen |= MODBUS_SEEN_ENABLE;
		return get_register(r, "modbus.enable_register", v, &m->enable_register);
	}
	if (!strcmp(key, "alarm_register")) {
		sa->modbus_seen |= MODBUS_SEEN_ALARM;
		return get_register(r, "modbus.alarm_register", v, &m->alarm_register);
	}
	if (!strcmp(key, "enable_value") || !strcmp(key, "disable_value")) {
		char what[32];
		snprintf(what, sizeof what, "modbus.%s", key);
		if (get_int(r, what, v, 0, 65535, &n) < 0)
			return -1;
		*(key[0] == 'e' ? &m->enable_value : &m->disable_value) = (int)n;
		return 0;
	}
	if (!strcmp(key, "width")) {
		if (get_int(r, "modbus.width", v, 16, 32, &n) < 0)
			return -1;
		if (n != 16 && n != 32)
			return fail(r, v, "modbus.width: %ld is not 16 or 32 (bits)", n);
		m->width = (int)n;
		return 0;
	}
	if (!strcmp(key, "word_order")) {
		if (get_string(r, "modbus.word_order", v, word, sizeof word) < 0)
			return -1;
		if (!strcmp(word, "high_first"))
			m->word_order = AMB_MODBUS_HIGH_FIRST;
		else if (!strcmp(word, "low_first"))
			m->word_order = AMB_MODBUS_LOW_FIRST;
		else
			return fail(r, v, "modbus.word_order: '%s' is not high_first or low_first",
				    word);
		return 0;
	}
	if (!strcmp(key, "signed")) {
		if (get_string(r, "modbus.signed", v, word, sizeof word) < 0)
			return -1;
		if (strcmp(word, "true") && strcmp(word, "false"))
			return fail(r, v, "modbus.signed: '%s' is not true or false", word);
		m->is_signed = word[0] == 't';
		return 0;
	}
	if (!strcmp(key, "scale") || !strcmp(key, "offset")) {
		double x;
		char what[32];
		snprintf(what, sizeof what, "modbus.%s", key);
		if (get_number(r, what, v, &x) < 0)
			return -1;
		/* a drive counts at most a million of its units per tick, and no fewer than a millionth */
		if (key[0] == 's' && !(fabs(x) >= 1e-6 && fabs(x) <= 1e6))
			return fail(r, v, "modbus.scale: %g is not 1e-6..1e6 in size (drive units per tick)",
				    x);
		if (key[0] == 'o' && !(fabs(x) <= 4294967295.0))
			return fail(r, v, "modbus.offset: %g is beyond a 32-bit register", x);
		*(key[0] == 's' ? &m->scale : &m->offset) = x;
		return 0;
	}
	if (!strcmp(key, "alarm_bits")) {
		if (v->type != YAML_SEQUENCE_NODE || seq_len(v) < 1)
			return fail(r, v, "modbus.alarm_bits: expected a list of bit numbers 0..15");
		m->alarm_mask = 0;
		for (int i = 0; i < seq_len(v); i++) {
			if (get_int(r, "modbus.alarm_bits", seq_at(r, v, i), 0, 15, &n) < 0)
				return -1;
			m->alarm_mask |= 1u << n;
		}
		return 0;
	}
	return 1;
}

enum {
	SEEN_ID = 1,
	SEEN_MODEL = 2,
	SEEN_JOINT = 4,
	SEEN_CALIB = 8,
	SEEN_LIMITS = 16,
	SEEN_VEL = 32,
	SEEN_ACC = 64,
	SEEN_NAME = 128
};

/* A servo's maestro: keys. */
static int maestro_servo_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct amb_puppet_servo *s = arg;
	long n;
	if (!strcmp(key, "channel")) {
		if (get_int(r, "maestro.channel", v, 0, 23, &n) < 0)
			return -1;
		s->maestro.channel = (int)n;
		return 0;
	}
	return 1;
}

/* health: {every, max_temperature_c, min_voltage_v, max_voltage_v, max_load_pct} */
static int health_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	static const struct {
		const char *key;
		size_t at;
		double lo, hi;
	} limits[] = {
	    {"max_temperature_c", offsetof(struct amb_health_limits, max_temperature_c), 1, 150},
	    {"min_voltage_v", offsetof(struct amb_health_limits, min_voltage_v), 0.1, 30},
	    {"max_voltage_v", offsetof(struct amb_health_limits, max_voltage_v), 0.1, 30},
	    {"max_load_pct", offsetof(struct amb_health_limits, max_load_pct), 1, 100},
	};
	struct amb_health_limits *h = arg;
	if (!strcmp(key, "every")) {
		long n;
		if (get_int(r, "health.every", v, 1, 100000, &n) < 0)
			return -1;
		h->every = (int)n;
		return 0;
	}
	for (size_t k = 0; k < sizeof limits / sizeof limits[0]; k++) {
		double *x = (double *)((char *)h + limits[k].at);
		char what[40];
		if (strcmp(key, limits[k].key))
			continue;
		snprintf(what, sizeof what, "health.%s", key);
		if (get_number(r, what, v, x) < 0)
			return -1;
		if (!(*x >= limits[k].lo && *x <= limits[k].hi))
			return fail(r, v, "health.%s: %g is not in %g..%g", key, *x, limits[k].lo,
				    limits[k].hi);
		return 0;
	}
	return 1;
}

static int servo_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct servo_arg *sa = arg;
	struct amb_puppet_servo *s = sa->s;
	if (!strcmp(key, "id")) {
		long id;
		if (get_int(r, "id", v, 0, 252, &id) < 0)
			return -1;
		s->id = (int)id;
		sa->seen |= SEEN_ID;
		return 0;
	}
	if (!strcmp(key, "model")) {
		char list[80] = "";
		sa->seen |= SEEN_MODEL;
		s->model_line = line_of(v);
		if (get_string(r, "model", v, s->model, sizeof s->model) < 0)
			return -1;
		if (amb_model_find(s->model) || maestro_servo_find(s->model) ||
		    !strcmp(s->model, AMB_MODBUS_MODEL))
			return 0;
		for (size_t i = 0; amb_model_at(i); i++)
			list_add(list, sizeof list, amb_model_at(i)->key);
		for (size_t i = 0; maestro_servo_at(i); i++)
			list_add(list, sizeof list, maestro_servo_at(i)->key);
		return fail(r, v, "model: '%s' is not one of %s", s->model, list);
	}
	if (!strcmp(key, "name")) {
		sa->seen |= SEEN_NAME;
		return get_string(r, "name", v, s->label, sizeof s->label);
	}
	if (!strcmp(key, "joint")) {
		const char *why = NULL, *text = scalar(v);
		if (!text)
			return fail(r, v, "joint: expected a joint name or a mix");
		s->n_terms = amb_mix_parse(text, s->term, AMB_MIX_MAX, &why);
		if (s->n_terms < 0)
			return fail(r, v, "joint: '%.60s': %s", text, why);
		sa->seen |= SEEN_JOINT;
		return 0;
	}
	if (!strcmp(key, "calibration")) {
		int n;
		if (v->type != YAML_SEQUENCE_NODE)
			return fail(r, v,
				    "calibration: expected a list of [angle_deg, ticks] pairs");
		n = seq_len(v);
		if (n < 2 || n > AMB_CALIB_MAX_POINTS)
			return fail(r, v, "calibration: needs 2 to %d points, has %d",
				    AMB_CALIB_MAX_POINTS, n);
		for (int i = 0; i < n; i++) {
			struct amb_calib_point *pt = &s->calib.pt[i];
			if (get_pair(r, "calibration", seq_at(r, v, i), &pt->angle_deg,
				     &pt->ticks) < 0)
				return -1;
		}
		s->calib.n = n;
		s->calib_line = line_of(v);
		sa->seen |= SEEN_CALIB;
		return 0;
	}
	if (!strcmp(key, "limits_deg")) {
		s->limits_line = line_of(v);
		sa->seen |= SEEN_LIMITS;
		return get_pair(r, "limits_deg", v, &s->min_deg, &s->max_deg);
	}
	if (!strcmp(key, "max_velocity_dps")) {
		sa->seen |= SEEN_VEL;
		s->velocity_line = line_of(v);
		return get_number(r, "max_velocity_dps", v, &s->max_velocity_dps);
	}
	if (!strcmp(key, "health")) {
		s->health.line = line_of(v);
		if (each_pair(r, "health", v, health_pair, &s->health) < 0)
			return -1;
		if (s->health.min_voltage_v > 0 && s->health.max_voltage_v > 0 &&
		    !(s->health.min_voltage_v < s->health.max_voltage_v))
			return fail(r, v, "health: min_voltage_v %g is not below max_voltage_v %g",
				    s->health.min_voltage_v, s->health.max_voltage_v);
		if (!s->health.every)
			return fail(r, v, "health: missing key 'every' (read every n-th cycle)");
		return 0;
	}
	if (!strcmp(key, "setup")) {
		/* read once the model is known: the keys map to its registers */
		if (v->type != YAML_MAPPING_NODE)
			return fail(r, v, "setup: expected a mapping (key: value lines)");
		sa->setup[sa->from_defaults ? 0 : 1] = v;
		return 0;
	}
	if (!strcmp(key, "max_accel_dps2")) {
		sa->seen |= SEEN_ACC;
		s->accel_line = line_of(v);
		return get_number(r, "max_accel_dps2", v, &s->max_accel_dps2);
	}
	if (!strcmp(key, "maestro")) {
		s->maestro.line = line_of(v);
		return each_pair(r, "maestro", v, maestro_servo_pair, s);
	}
	if (!strcmp(key, "modbus")) {
		if (strcmp(r->p->protocol, AMB_MODBUS_PROTOCOL))
			return fail(r, v, "modbus: only a bus.protocol %s puppet has Modbus registers",
				    AMB_MODBUS_PROTOCOL);
		if (!sa->from_defaults || !s->modbus.line)
			s->modbus.line = line_of(v);
		return each_pair(r, "modbus", v, modbus_pair, sa);
	}
	return 1;
}

/* A Modbus servo's map: what it must have, and that its ticks fit its register. */
static int finish_modbus(struct reader *r, const yaml_node_t *n, struct servo_arg *sa)
{
	struct amb_puppet_servo *s = sa->s;
	struct amb_modbus_servo *m = &s->modbus;
	double lo = 0, hi = 0;
	char why[160];
	int line = m->line ? m->line : s->line;
	if (!sa->modbus_seen && !m->line)
		return fail(r, n, "servo %d: missing key 'modbus' (its unit and registers)", s->id);
	m->line = line;
	if (!(sa->modbus_seen & MODBUS_SEEN_UNIT))
		return amb_diag_set(r->d, r->file, line, AMB_EPARSE,
				    "servo %d: modbus: missing key 'unit'", s->id);
	if (!(sa->modbus_seen & MODBUS_SEEN_GOAL))
		return amb_diag_set(r->d, r->file, line, AMB_EPARSE,
				    "servo %d: modbus: missing key 'goal_register'", s->id);
	if ((sa->modbus_seen & MODBUS_SEEN_ALARM) && !m->alarm_mask)
		return amb_diag_set(r->d, r->file, line, AMB_EPARSE,
				    "servo %d: modbus: alarm_register needs alarm_bits (the bits "
				    "that mean fault)",
				    s->id);
	if (!(sa->modbus_seen & MODBUS_SEEN_ALARM) && m->alarm_mask)
		return amb_diag_set(r->d, r->file, line, AMB_EPARSE,
				    "servo %d: modbus: alarm_bits without alarm_register", s->id);
	for (int i = 0; i < s->calib.n; i++) {
		double t = s->calib.pt[i].ticks;
		lo = i ? fmin(lo, t) : t;
		hi = i ? fmax(hi, t) : t;
	}
	if (amb_modbus_servo_check(m, lo, hi, why, sizeof why) < 0)
		return amb_diag_set(r->d, r->file, line, AMB_ERANGE, "servo %d: modbus: %s", s->id,
				    why);
	return 0;
}

/* ---- the setup section: control-table values, each mapped through the model's table ---- */

struct setup_arg {
	struct amb_puppet_servo *s;
	const struct amb_model *m;
};

/* The register value of a word (or a list of words, OR-ed) of sr. */
static int setup_words(struct reader *r, const char *key, const struct amb_setup_reg *sr,
		       const struct amb_model *m, yaml_node_t *v, int32_t *raw)
{
	char list[160] = "";
	int n = sr->mask ? (v->type == YAML_SEQUENCE_NODE ? seq_len(v) : -1) : 1;
	for (unsigned w = 0; w < sr->nwords; w++)
		list_add(list, sizeof list, sr->words[w].name);
	if (n < 0)
		return fail(r, v, "setup.%s: expected a list of %s", key, list);
	*raw = 0;
	for (int i = 0; i < n; i++) {
		yaml_node_t *item = sr->mask ? seq_at(r, v, i) : v;
		const char *word = scalar(item);
		unsigned w = 0;
		while (word && w < sr->nwords && strcmp(sr->words[w].name, word))
			w++;
		if (!word || w == sr->nwords)
			return fail(r, item, "setup.%s: '%.40s' is not one of %s (model %s)", key,
				    word ? word : "", list, m->key);
		*raw |= sr->words[w].value;
	}
	return 0;
}

/* A number in the key's unit, rounded to the register's, inside its range. */
static int setup_number(struct reader *r, const char *key, const struct amb_setup_reg *sr,
			const struct amb_model *m, yaml_node_t *v, int32_t *raw)
{
	char name[AMB_SETUP_KEY_MAX + 8];
	double x, units;
	snprintf(name, sizeof name, "setup.%s", key);
	if (get_number(r, name, v, &x) < 0)
		return -1;
	units = x / sr->unit;
	if (sr->unit == 1 && x != floor(x))
		return fail(r, v, "setup.%s: %g is not a whole number", key, x);
	if (units < sr->min - 0.5)
		return fail(r, v, "setup.%s: %g is below %g, the least %s of model %s holds", key, x,
			    sr->min * sr->unit, sr->name, m->key);
	if (units >= sr->max + 0.5)
		return fail(r, v, "setup.%s: %g is above %g, the most %s of model %s holds (%d x %g)",
			    key, x, sr->max * sr->unit, sr->name, m->key, (int)sr->max, sr->unit);
	*raw = (int32_t)lround(units);
	return 0;
}

static int setup_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct setup_arg *sa = arg;
	struct amb_puppet_servo *s = sa->s;
	const struct amb_setup_reg *sr = amb_model_setup_reg(sa->m, key);
	struct amb_setup_value *val;
	int32_t raw = 0;
	int i;
	if (!sr) {
		char list[300] = "";
		if (amb_setup_key_known(key))
			return fail(r, v, "setup.%s: model %s (%s) has no such register (servo %d)",
				    key, sa->m->key, sa->m->name, s->id);
		for (unsigned k = 0; k < sa->m->nsetup; k++)
			list_add(list, sizeof list, sa->m->setup[k].key);
		return fail(r, v, "setup: unknown key '%.40s' (model %s takes %s)", key, sa->m->key,
			    list);
	}
	if ((sr->unit > 0 ? setup_number(r, key, sr, sa->m, v, &raw)
			  : setup_words(r, key, sr, sa->m, v, &raw)) < 0)
		return -1;
	/* a servo that stops answering writes (or reads) cannot be driven */
	if (!strcmp(key, "status_return_level") && raw != sr->max)
		return fail(r, v,
			    "setup.status_return_level: %d: ambler needs every instruction answered "
			    "(%d on model %s)",
			    (int)raw, (int)sr->max, sa->m->key);
	/* the servo's own value overrides servo_defaults' */
	for (i = 0; i < s->n_setup && strcmp(s->setup[i].key, key); i++)
		;
	if (i == AMB_SETUP_MAX)
		return fail(r, v, "setup: more than %d keys", AMB_SETUP_MAX);
	val = &s->setup[i];
	snprintf(val->key, sizeof val->key, "%s", key);
	val->raw = raw;
	val->line = line_of(v);
	if (i == s->n_setup)
		s->n_setup++;
	return 0;
}

static int read_servo(struct reader *r, yaml_node_t *defaults, yaml_node_t *n,
		      struct amb_puppet_servo *s)
{
	static const struct {
		unsigned bit;
		const char *key;
	} required[] = {
	    {SEEN_ID, "id"},
	    {SEEN_MODEL, "model"},
	    {SEEN_JOINT, "joint"},
	    {SEEN_CALIB, "calibration"},
	    {SEEN_LIMITS, "limits_deg"},
	    {SEEN_VEL, "max_velocity_dps"},
	    {SEEN_ACC, "max_accel_dps2"},
	};
	struct servo_arg sa = {s, 0, 1, {NULL, NULL}, 0};
	int modbus = !strcmp(r->p->protocol, AMB_MODBUS_PROTOCOL);
	memset(s, 0, sizeof *s);
	amb_modbus_servo_init(&s->modbus);
	s->line = line_of(n);
	if (modbus) {
		/* a Modbus drive's model is its register map: "modbus" */
		snprintf(s->model, sizeof s->model, "%s", AMB_MODBUS_MODEL);
		sa.seen |= SEEN_MODEL;
	}
	if (defaults && each_pair(r, "servo_defaults", defaults, servo_pair, &sa) < 0 && !r->all)
		return -1;
	if (sa.modbus_seen & MODBUS_SEEN_GOAL)
		return fail(r, defaults, "servo_defaults: modbus.goal_register belongs to each servo");
	/* the servo's own modbus key, where it has one, is the line its map errors name */
	s->modbus.line = 0;
	sa.from_defaults = 0;
	if (sa.seen & (SEEN_ID | SEEN_JOINT | SEEN_NAME))
		return fail(r, defaults, "servo_defaults: id, joint and name belong to each servo");
	if (each_pair(r, "servo", n, servo_pair, &sa) < 0 || (r->all && r->failed))
		return -1; /* collecting: past a problem, no missing keys of a half-read servo */
	for (size_t i = 0; i < sizeof required / sizeof required[0]; i++)
		if (!(sa.seen & required[i].bit))
			return fail(r, n, "servo: missing key '%s'", required[i].key);
	if (maestro_servo_find(s->model) && strcmp(r->p->protocol, "maestro"))
		return amb_diag_set(r->d, r->file, s->model_line ? s->model_line : s->line,
				    AMB_EINCONSISTENT,
				    "servo %d: model: %s is a hobby servo for a Maestro, but "
				    "bus.protocol is %s",
				    s->id, s->model, r->p->protocol);
	if (modbus && strcmp(s->model, AMB_MODBUS_MODEL))
		return amb_diag_set(r->d, r->file, s->model_line ? s->model_line : s->line,
				    AMB_EINCONSISTENT,
				    "servo %d: model: a %s drive's model is '%s' (its registers say "
				    "the rest), not '%s'",
				    s->id, AMB_MODBUS_PROTOCOL, AMB_MODBUS_MODEL, s->model);
	if (modbus && finish_modbus(r, n, &sa) < 0)
		return -1;
	{
		const struct amb_model *m = amb_model_find(s->model);
		if (m && strcasecmp(m->protocol, r->p->protocol)) {
			char msg[200];
			snprintf(msg, sizeof msg,
				 "servo %d: model: %s (%s) speaks %s, but bus.protocol is %s", s->id,
				 s->model, m->name, m->protocol, r->p->protocol);
			return fail_at(r, s->model_line ? s->model_line : s->line, 0,
				       AMB_EINCONSISTENT, msg);
		}
		for (int k = 0; k < 2; k++) {
			struct setup_arg st = {s, m};
			if (sa.setup[k] && each_pair(r, "setup", sa.setup[k], setup_pair, &st) < 0)
				return -1;
		}
	}
	if (!s->calib_line)
		s->calib_line = s->line;
	if (!s->limits_line)
		s->limits_line = s->line;
	if (!(sa.seen & SEEN_NAME)) {
		if (s->n_terms == 1 && s->term[0].weight == 1)
			snprintf(s->label, sizeof s->label, "%s", amb_mix_term_name(s->term[0].joint));
		else
			snprintf(s->label, sizeof s->label, "servo%d", s->id);
	}
	for (const char *c = s->label; *c; c++)
		if (*c == ',' || *c == '"' || *c == '\n' || *c == ' ')
			return fail(r, n, "name: '%s' must not hold spaces, commas or quotes",
				    s->label);
	return 0;
}

static int preset_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct amb_preset *pr = arg;
	if (pr->n == AMB_PRESET_PARAMS_MAX)
		return fail(r, v, "preset %s: more than %d parameters", pr->name,
			    AMB_PRESET_PARAMS_MAX);
	if (strlen(key) >= AMB_NAME_MAX)
		return fail(r, v, "preset %s: parameter name too long", pr->name);
	snprintf(pr->key[pr->n], AMB_NAME_MAX, "%s", key);
	if (get_string(r, key, v, pr->value[pr->n], AMB_NAME_MAX) < 0)
		return -1;
	pr->n++;
	return 0;
}

static int presets_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct amb_puppet *p = r->p;
	struct amb_preset *pr;
	(void)arg;
	if (p->n_presets == AMB_PRESETS_MAX)
		return fail(r, v, "presets: more than %d", AMB_PRESETS_MAX);
	if (strlen(key) >= AMB_NAME_MAX)
		return fail(r, v, "presets: name '%.40s' too long", key);
	pr = &p->preset[p->n_presets++];
	snprintf(pr->name, sizeof pr->name, "%s", key);
	pr->line = line_of(v);
	return each_pair(r, pr->name, v, preset_pair, pr);
}

/* An IPv4 address, or a net "ADDRESS/BITS", into addr (host order) and bits. */
static int osc_net(const char *text, uint32_t *addr, int *bits)
{
	char a[48];
	const char *slash = strchr(text, '/');
	struct in_addr in;
	long n = 32;
	char *end;
	if (strlen(text) >= sizeof a)
		return -1;
	snprintf(a, sizeof a, "%.*s", slash ? (int)(slash - text) : (int)strlen(text), text);
	if (slash) {
		errno = 0;
		n = strtol(slash + 1, &end, 10);
		if (errno || end == slash + 1 || *end || n < 0 || n > 32)
			return -1;
	}
	if (inet_pton(AF_INET, a, &in) != 1)
		return -1;
	*bits = (int)n;
	*addr = ntohl(in.s_addr) & (n ? ~(uint32_t)0 << (32 - n) : 0);
	return 0;
}

static int osc_address(struct reader *r, const char *key, yaml_node_t *v, char *out, size_t cap)
{
	uint32_t a;
	int bits;
	if (get_string(r, key, v, out, cap) < 0)
		return -1;
	if (osc_net(out, &a, &bits) < 0 || strchr(out, '/'))
		return fail(r, v, "%s: '%s' is not an IPv4 address", key, out);
	return 0;
}

static int osc_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct amb_puppet_osc *o = &r->p->osc;
	long n;
	(void)arg;
	if (!strcmp(key, "port") || !strcmp(key, "reply_port")) {
		if (get_int(r, !strcmp(key, "port") ? "osc.port" : "osc.reply_port", v, 0, 65535,
			    &n) < 0)
			return -1;
		*(!strcmp(key, "port") ? &o->port : &o->reply_port) = (int)n;
		return 0;
	}
	if (!strcmp(key, "listen"))
		return osc_address(r, "osc.listen", v, o->listen, sizeof o->listen);
	if (!strcmp(key, "reply_host"))
		return osc_address(r, "osc.reply_host", v, o->reply_host, sizeof o->reply_host);
	if (!strcmp(key, "error_replies")) {
		const char *word = scalar(v);
		if (!word || (strcmp(word, "true") && strcmp(word, "false")))
			return fail(r, v, "osc.error_replies: expected true or false");
		o->error_replies = !strcmp(word, "true");
		return 0;
	}
	if (!strcmp(key, "allow")) {
		if (v->type != YAML_SEQUENCE_NODE)
			return fail(r, v, "osc.allow: expected a list of addresses and nets "
					  "([127.0.0.1, 192.168.1.0/24])");
		if (seq_len(v) > AMB_OSC_ALLOW_MAX)
			return fail(r, v, "osc.allow: more than %d entries", AMB_OSC_ALLOW_MAX);
		for (int i = 0; i < seq_len(v); i++) {
			yaml_node_t *e = seq_at(r, v, i);
			const char *s = scalar(e);
			if (!s || osc_net(s, &o->allow_addr[o->n_allow], &o->allow_bits[o->n_allow]) < 0)
				return fail(r, e, "osc.allow: '%.40s' is not an IPv4 address or net "
						  "(ADDRESS/BITS)", s ? s : "");
			o->n_allow++;
		}
		return 0;
	}
	return 1;
}

static int ros2_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct amb_puppet *p = r->p;
	long n;
	(void)arg;
	if (!strcmp(key, "domain_id")) {
		if (get_int(r, "ros2.domain_id", v, 0, 232, &n) < 0)
			return -1;
		p->ros2.domain_id = (int)n;
		p->ros2.domain_line = line_of(v);
		return 0;
	}
	if (!strcmp(key, "joint_states_hz")) {
		if (get_number(r, "ros2.joint_states_hz", v, &p->ros2.joint_states_hz) < 0)
			return -1;
		if (!(p->ros2.joint_states_hz >= 0.1 && p->ros2.joint_states_hz <= 1000))
			return fail(r, v, "ros2.joint_states_hz: expected 0.1..1000 Hz");
		return 0;
	}
	return 1;
}

/* A true or false key (of the recover section). */
static int get_bool(struct reader *r, const char *key, const yaml_node_t *v, int *out)
{
	char word[8];
	if (get_string(r, key, v, word, sizeof word) < 0)
		return -1;
	if (strcmp(word, "true") && strcmp(word, "false"))
		return fail(r, v, "%s: '%s' is not true or false", key, word);
	*out = !strcmp(word, "true");
	return 0;
}

static int recover_wait(struct reader *r, const char *key, const yaml_node_t *v, double *out)
{
	if (get_number(r, key, v, out) < 0)
		return -1;
	if (!(*out >= AMB_RECOVER_WAIT_MIN_S && *out <= AMB_RECOVER_WAIT_MAX_S))
		return fail(r, v, "%s: expected %g..%g s", key, AMB_RECOVER_WAIT_MIN_S,
			    AMB_RECOVER_WAIT_MAX_S);
	return 0;
}

static int recover_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct amb_recover *rc = &r->p->recover;
	long n;
	(void)arg;
	if (!strcmp(key, "enabled")) {
		const char *s = scalar(v);
		if (s && !strcmp(s, "service")) {
			rc->enabled = AMB_RECOVER_SERVICE;
			return 0;
		}
		if (s && (!strcmp(s, "true") || !strcmp(s, "false"))) {
			rc->enabled = !strcmp(s, "true") ? AMB_RECOVER_ON : AMB_RECOVER_OFF;
			return 0;
		}
		return fail(r, v, "recover.enabled: '%.40s' is not true, false or service",
			    s ? s : "");
	}
	if (!strcmp(key, "first_wait_s"))
		return recover_wait(r, "recover.first_wait_s", v, &rc->first_wait_s);
	if (!strcmp(key, "longest_wait_s"))
		return recover_wait(r, "recover.longest_wait_s", v, &rc->longest_wait_s);
	if (!strcmp(key, "jitter")) {
		if (get_number(r, "recover.jitter", v, &rc->jitter) < 0)
			return -1;
		if (!(rc->jitter >= 0 && rc->jitter <= 0.5))
			return fail(r, v, "recover.jitter: expected a fraction in 0..0.5");
		return 0;
	}
	if (!strcmp(key, "tries")) {
		if (get_int(r, "recover.tries", v, 0, AMB_RECOVER_TRIES_MAX, &n) < 0)
			return -1;
		rc->tries = (int)n;
		return 0;
	}
	if (!strcmp(key, "give_up_after_s")) {
		if (get_number(r, "recover.give_up_after_s", v, &rc->give_up_after_s) < 0)
			return -1;
		if (!(rc->give_up_after_s >= 0 && rc->give_up_after_s <= 3.2e7))
			return fail(r, v, "recover.give_up_after_s: expected 0..3.2e7 s (0: never)");
		return 0;
	}
	if (!strcmp(key, "reboot"))
		return get_bool(r, "recover.reboot", v, &rc->reboot);
	return 1;
}

/*
 * gpio: the exhibit's lines (docs/gpio.md). Each role is a mapping of chip,
 * line (a name, or a plain whole number: the offset), active_low and bias.
 */
static const char *const gpio_roles[] = {"estop", "start", "relay", "led"};

static struct amb_puppet_gpio_line *gpio_role(struct amb_puppet *p, const char *key)
{
	struct amb_puppet_gpio_line *lines[] = {&p->gpio.estop, &p->gpio.start, &p->gpio.relay,
						 &p->gpio.led};
	for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++)
		if (!strcmp(key, gpio_roles[i]))
			return lines[i];
	return NULL;
}

struct gpio_arg {
	struct amb_puppet_gpio_line *gl;
	char what[32]; /* "gpio.estop" */
	int have_chip, have_line;
};

static int gpio_line_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct gpio_arg *ga = arg;
	struct amb_puppet_gpio_line *gl = ga->gl;
	char name[80], word[16];
	snprintf(name, sizeof name, "%s.%s", ga->what, key);
	if (!strcmp(key, "chip")) {
		ga->have_chip = 1;
		if (get_string(r, name, v, gl->chip, sizeof gl->chip) < 0)
			return -1;
		if (!gl->chip[0])
			return fail(r, v, "%s: expected a chip (gpiochip0, /dev/gpiochip0 or its label)",
				    name);
		return 0;
	}
	if (!strcmp(key, "line")) {
		const char *s = scalar(v);
		long n;
		ga->have_line = 1;
		/* a plain whole number is an offset; a quoted one, or any other text, a name */
		if (s && v->data.scalar.style == YAML_PLAIN_SCALAR_STYLE && *s >= '0' && *s <= '9') {
			if (get_int(r, name, v, 0, 1023, &n) < 0)
				return -1;
			gl->offset = (int)n;
			gl->name[0] = '\0';
			return 0;
		}
		if (get_string(r, name, v, gl->name, sizeof gl->name) < 0)
			return -1;
		if (!gl->name[0])
			return fail(r, v, "%s: expected a line name or an offset", name);
		gl->offset = -1;
		return 0;
	}
	if (!strcmp(key, "active_low")) {
		if (get_string(r, name, v, word, sizeof word) < 0)
			return -1;
		if (!strcmp(word, "true") || !strcmp(word, "false")) {
			gl->active_low = word[0] == 't';
			return 0;
		}
		return fail(r, v, "%s: expected true or false", name);
	}
	if (!strcmp(key, "bias")) {
		static const char *const biases[] = {"as-is", "disabled", "pull-up", "pull-down"};
		if (get_string(r, name, v, word, sizeof word) < 0)
			return -1;
		for (int b = 0; b < 4; b++)
			if (!strcmp(word, biases[b])) {
				gl->bias = b;
				return 0;
			}
		return fail(r, v, "%s: '%s' is not one of as-is, disabled, pull-up, pull-down",
			    name, word);
	}
	return 1;
}

/* The chip as written, without /dev/: two spellings of one chip are one chip. */
static const char *gpio_chip_key(const char *chip)
{
	return strncmp(chip, "/dev/", 5) ? chip : chip + 5;
}

static int gpio_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct amb_puppet *p = r->p;
	struct amb_puppet_gpio_line *gl = gpio_role(p, key);
	struct gpio_arg ga = {gl, "", 0, 0};
	(void)arg;
	if (!strcmp(key, "debounce_ms")) {
		double ms;
		if (get_number(r, "gpio.debounce_ms", v, &ms) < 0)
			return -1;
		if (!(ms >= 1 && ms <= 1000))
			return fail(r, v, "gpio.debounce_ms: expected 1..1000 ms");
		p->gpio.debounce_s = ms * 1e-3;
		return 0;
	}
	if (!gl)
		return 1;
	snprintf(ga.what, sizeof ga.what, "gpio.%s", key);
	gl->line = line_of(v);
	gl->offset = -1;
	if (each_pair(r, ga.what, v, gpio_line_pair, &ga) < 0)
		return -1;
	if (!ga.have_chip || !ga.have_line)
		return fail(r, v, "%s: missing key '%s'", ga.what, ga.have_chip ? "line" : "chip");
	/* one line, one role: the relay on the e-stop's line would be no e-stop */
	for (size_t i = 0; i < sizeof gpio_roles / sizeof gpio_roles[0]; i++) {
		const struct amb_puppet_gpio_line *o = gpio_role(p, gpio_roles[i]);
		char which[AMB_GPIO_NAME_MAX];
		if (o == gl || !o->line || strcmp(gpio_chip_key(o->chip), gpio_chip_key(gl->chip)) ||
		    o->offset != gl->offset || strcmp(o->name, gl->name))
			continue;
		if (gl->name[0])
			snprintf(which, sizeof which, "%s", gl->name);
		else
			snprintf(which, sizeof which, "%d", gl->offset);
		return fail(r, v, "%s: %s line %s is gpio.%s's already (line %d)", ga.what, gl->chip,
			    which, gpio_roles[i], o->line);
	}
	return 0;
}

struct top_arg {
	yaml_node_t *servos, *defaults;
	int have_bus;
};

static int top_pair(struct reader *r, const char *key, yaml_node_t *v, void *arg)
{
	struct top_arg *ta = arg;
	struct amb_puppet *p = r->p;
	char word[24];
	if (!strcmp(key, "version")) {
		long ver;
		if (get_int(r, "version", v, 0, 1000, &ver) < 0)
			return -1;
		if (ver != 1) {
			char msg[80];
			snprintf(msg, sizeof msg, "version: %ld is not supported (this ambler reads 1)",
				 ver);
			return fail_at(r, line_of(v), (int)v->start_mark.column + 1, AMB_EVERSION,
				       msg);
		}
		return 0;
	}
	if (!strcmp(key, "name"))
		return get_string(r, "name", v, p->name, sizeof p->name);
	if (!strcmp(key, "bus")) {
		ta->have_bus = 1;
		return each_pair(r, "bus", v, bus_pair, NULL);
	}
	if (!strcmp(key, "rate_hz")) {
		p->rate_line = line_of(v);
		return get_number(r, "rate_hz", v, &p->rate_hz);
	}
	if (!strcmp(key, "read_every")) {
		p->read_every_line = line_of(v);
		long n;
		if (get_int(r, "read_every", v, 1, 1000, &n) < 0)
			return -1;
		p->read_every = (int)n;
		return 0;
	}
	if (!strcmp(key, "miss_limit")) {
		long n;
		if (get_int(r, "miss_limit", v, 1, 100, &n) < 0)
			return -1;
		p->miss_limit = (int)n;
		return 0;
	}
	if (!strcmp(key, "fault_policy") || !strcmp(key, "stop_policy")) {
		int fault = key[0] == 'f', k;
		if (get_string(r, key, v, word, sizeof word) < 0)
			return -1;
		for (k = 0; k < 3; k++) {
			const char *nm = fault ? amb_fault_policy_name(k) : amb_stop_policy_name(k);
			if (nm && !strcmp(nm, word))
				break;
		}
		if (k == 3 || !(fault ? amb_fault_policy_name(k) : amb_stop_policy_name(k)))
			return fail(r, v, "%s: '%s' is not one of %s", key, word,
				    fault ? "hold, rest, torque-off" : "torque-off, hold");
		if (fault)
			p->fault_policy = k;
		else
			p->stop_policy = k;
		return 0;
	}
	if (!strcmp(key, "default_preset")) {
		p->default_preset_line = line_of(v);
		return get_string(r, "default_preset", v, p->default_preset,
				  sizeof p->default_preset);
	}
	if (!strcmp(key, "rest_pose"))
		return each_pair(r, "rest_pose", v, rest_pair, NULL);
	if (!strcmp(key, "presets"))
		return each_pair(r, "presets", v, presets_pair, NULL);
	if (!strcmp(key, "ros2")) {
		p->ros2.line = line_of(v);
		if (v->type == YAML_SCALAR_NODE && !v->data.scalar.length)
			return 0; /* "ros2:" alone: on, with the defaults */
		return each_pair(r, "ros2", v, ros2_pair, NULL);
	}
	if (!strcmp(key, "osc")) {
		r->p->osc.line = line_of(v);
		r->p->osc.port = 9000;
#if !AMBLER_HAVE_LIBLO
		return fail(r, v, "osc: ambler was built without liblo (Debian: liblo-dev): no show "
				  "control over OSC");
#endif
		if (v->type == YAML_SCALAR_NODE && !v->data.scalar.length)
			return 0; /* "osc:" alone: on, with the defaults */
		return each_pair(r, "osc", v, osc_pair, NULL);
	}
	if (!strcmp(key, "recover")) {
		int rc;
		p->recover.line = line_of(v);
		p->recover.enabled = AMB_RECOVER_ON; /* the section alone turns it on */
		if (v->type == YAML_SCALAR_NODE && !v->data.scalar.length)
			return 0;
		rc = each_pair(r, "recover", v, recover_pair, NULL);
		if (!rc && p->recover.longest_wait_s < p->recover.first_wait_s)
			return fail(r, v, "recover: longest_wait_s %g is less than first_wait_s %g",
				    p->recover.longest_wait_s, p->recover.first_wait_s);
		return rc;
	}
	if (!strcmp(key, "gpio")) {
		p->gpio.line = line_of(v);
		return each_pair(r, "gpio", v, gpio_pair, NULL);
	}
	if (!strcmp(key, "servo_defaults")) {
		if (v->type != YAML_MAPPING_NODE)
			return fail(r, v, "servo_defaults: expected a mapping");
		ta->defaults = v;
		return 0;
	}
	if (!strcmp(key, "shows") || !strcmp(key, "include"))
		return 0; /* the show reader's (yaml-show.c) */
	if (!strcmp(key, "servos")) {
		if (v->type != YAML_SEQUENCE_NODE)
			return fail(r, v, "servos: expected a list of servos");
		ta->servos = v;
		return 0;
	}
	return 1;
}

/* bus.watchdog_ms: every servo has the register, and it outlasts a late cycle or two. */
static int check_watchdog(struct reader *r)
{
	const struct amb_puppet *p = r->p;
	double least_ms = AMB_WATCHDOG_MIN_PERIODS * 1000.0 / p->rate_hz;
	if (!p->watchdog_ms)
		return 0;
	for (int i = 0; i < p->n_servos; i++) {
		const struct amb_model *m = amb_model_find(p->servo[i].model);
		if (m && !m->regs.bus_watchdog.size)
			return amb_diag_set(r->d, r->file, p->watchdog_line, AMB_EINCONSISTENT,
					    "bus.watchdog_ms: model %s (%s, servo %d) has no Bus "
					    "Watchdog (the X series has it, address 98)",
					    m->key, m->name, p->servo[i].id);
	}
	if (p->rate_hz > 0 && p->watchdog_ms < least_ms)
		return amb_diag_set(r->d, r->file, p->watchdog_line, AMB_ERANGE,
				    "bus.watchdog_ms: %d ms is less than %d control periods at %g Hz "
				    "(%g ms): a late cycle would stop the servos",
				    p->watchdog_ms, AMB_WATCHDOG_MIN_PERIODS, p->rate_hz, least_ms);
	return 0;
}

/* The maestro: keys belong to a Maestro puppet, and name each channel once, on the model. */
static int check_maestro(struct reader *r)
{
	struct amb_puppet *p = r->p;
	int maestro = !strcmp(p->protocol, "maestro");
	if (!maestro && p->maestro.line)
		return amb_diag_set(r->d, r->file, p->maestro.line, AMB_EINCONSISTENT,
				    "bus.maestro: only for bus.protocol maestro, not %s", p->protocol);
	for (int i = 0; i < p->n_servos; i++) {
		const struct amb_puppet_servo *s = &p->servo[i];
		if (!maestro && s->maestro.line)
			return amb_diag_set(r->d, r->file, s->maestro.line, AMB_EINCONSISTENT,
					    "servo %d: maestro: only for bus.protocol maestro", s->id);
		if (!maestro)
			continue;
		if (!s->maestro.line)
			return amb_diag_set(r->d, r->file, s->line, AMB_EPARSE,
					    "servo %d: missing key 'maestro' (maestro: {channel: N})",
					    s->id);
		if (s->maestro.channel >= p->maestro.model)
			return amb_diag_set(r->d, r->file, s->maestro.line, AMB_ERANGE,
					    "servo %d: maestro.channel %d: a Maestro %d has channels "
					    "0..%d",
					    s->id, s->maestro.channel, p->maestro.model,
					    p->maestro.model - 1);
		for (int j = 0; j < i; j++)
			if (p->servo[j].maestro.channel == s->maestro.channel)
				return amb_diag_set(r->d, r->file, s->maestro.line,
						    AMB_EINCONSISTENT,
						    "servo %d: maestro.channel %d is servo %d's too",
						    s->id, s->maestro.channel, p->servo[j].id);
	}
	return 0;
}

static int read_puppet(struct reader *r)
{
	yaml_node_t *root = yaml_document_get_root_node(r->doc);
	struct top_arg ta = {0};
	if (!root)
		return amb_diag_set(r->d, r->file, 0, AMB_EPARSE, "empty file");
	/* with r->all, every section is read whatever the one before it held */
	if (each_pair(r, "puppet", root, top_pair, &ta) < 0 && !r->all)
		return -1;
	if (!ta.have_bus)
		return fail(r, root, "missing key 'bus'");
	{
		char why[200], msg[220];
		int maestro = !strcmp(r->p->protocol, "maestro");
		if (maestro && !r->p->baud_line)
			r->p->baud = MAESTRO_BAUD_DEFAULT;
		char why_mb[80];
		/* a Modbus drive's rate is its own: any rate a serial port can be set to */
		int bad = 0;
		if (!strcmp(r->p->protocol, AMB_MODBUS_PROTOCOL)) {
			if (amb_baud_check(r->p->baud) < 0) {
				snprintf(why_mb, sizeof why_mb, "%ld is not in %d..%d", r->p->baud,
					 AMB_BAUD_MIN, AMB_BAUD_MAX);
				snprintf(why, sizeof why, "%s", why_mb);
				bad = 1;
			}
		} else if (maestro ? maestro_baud_check(r->p->baud, why, sizeof why)
			    : amb_bus_baud_check(r->p->protocol, r->p->baud, why, sizeof why) < 0)
			bad = 1;
		if (bad) {
			snprintf(msg, sizeof msg, "bus.baud: %s", why);
			if (fail_at(r, r->p->baud_line, 0, AMB_ERANGE, msg) < 0 && !r->all)
				return -1;
		}
		/* servo buses and the Maestro are 8N1: only Modbus RTU has a parity to choose */
		if (r->p->parity_line && strcmp(r->p->protocol, AMB_MODBUS_PROTOCOL) &&
		    fail_at(r, r->p->parity_line, 0, AMB_EINCONSISTENT,
			    "bus.parity: only a modbus-rtu bus has a parity (this one is 8N1)") < 0 &&
		    !r->all)
			return -1;
	}
	if (!ta.servos)
		return fail(r, root, "missing key 'servos'");
	if (seq_len(ta.servos) < 1 || seq_len(ta.servos) > AMB_PUPPET_MAX_SERVOS)
		return fail(r, ta.servos, "servos: a puppet has 1 to %d servos, this one %d",
			    AMB_PUPPET_MAX_SERVOS, seq_len(ta.servos));
	/* Servos last, so servo_defaults and rest_pose may come in any order. */
	r->p->n_servos = seq_len(ta.servos);
	for (int i = 0; i < r->p->n_servos; i++)
		if (read_servo(r, ta.defaults, seq_at(r, ta.servos, i), &r->p->servo[i]) < 0 &&
		    !r->all)
			return -1;
	if (!strcmp(r->p->protocol, AMB_MODBUS_PROTOCOL)) {
		struct amb_modbus_servo maps[AMB_PUPPET_MAX_SERVOS];
		char why[120];
		int a, b;
		for (int i = 0; i < r->p->n_servos; i++)
			maps[i] = r->p->servo[i].modbus;
		if (amb_modbus_maps_check(maps, r->p->n_servos, &a, &b, why, sizeof why) < 0) {
			char msg[220];
			snprintf(msg, sizeof msg, "servo %d: modbus: %s (servo %d, line %d)",
				 r->p->servo[b].id, why, r->p->servo[a].id, r->p->servo[a].modbus.line);
			if (fail_at(r, r->p->servo[b].modbus.line, 0, AMB_EINCONSISTENT, msg) < 0 &&
			    !r->all)
				return -1;
		}
	}
	if (check_watchdog(r) < 0)
		return -1;
	if (check_maestro(r) < 0) {
		/* validate lists this one too, after the problems found before it */
		if (r->all) {
			amb_problem_add(r->all, r->file, r->d->line, 0, "%s", r->d->msg);
			r->failed = 1;
		}
		return -1;
	}
	return r->failed ? -1 : 0;
}

/*
 * libyaml's scanner looks through its whole stack of flow levels for every
 * token, and its loader compares every anchor with all the ones before:
 * both quadratic ('[' nested 100000 deep took minutes). A first pass over
 * the events stops at the first collection nested deeper than a puppet can
 * use or at one anchor too many, so the loader only ever sees text on which
 * it is linear. A puppet nests 5 deep (servos, servo, calibration, point).
 */
#define NESTING_MAX 16
#define ANCHORS_MAX 256

static int yaml_error(yaml_parser_t *parser, const char *name, struct amb_diag *d)
{
	return amb_diag_set(d, name, (int)parser->problem_mark.line + 1, AMB_EPARSE, "YAML: %s%s%s",
			    parser->problem ? parser->problem : "syntax error",
			    parser->context ? " " : "", parser->context ? parser->context : "");
}

static int check_shape(const char *text, size_t len, const char *name, struct amb_diag *d)
{
	yaml_parser_t parser;
	yaml_event_t ev;
	int depth = 0, anchors = 0, rc = 0, done = 0;
	if (!yaml_parser_initialize(&parser))
		return amb_diag_set(d, name, 0, ENOMEM, "out of memory");
	yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
	while (!done && rc == 0) {
		const char *anchor = NULL;
		int line;
		if (!yaml_parser_parse(&parser, &ev)) {
			rc = yaml_error(&parser, name, d);
			break;
		}
		line = (int)ev.start_mark.line + 1;
		switch (ev.type) {
		case YAML_SEQUENCE_START_EVENT:
		case YAML_MAPPING_START_EVENT:
			anchor = ev.type == YAML_SEQUENCE_START_EVENT
				     ? (const char *)ev.data.sequence_start.anchor
				     : (const char *)ev.data.mapping_start.anchor;
			if (++depth > NESTING_MAX)
				rc = amb_diag_set(d, name, line, AMB_EPARSE,
						  "nested deeper than %d levels (a puppet file needs 5)",
						  NESTING_MAX);
			break;
		case YAML_SEQUENCE_END_EVENT:
		case YAML_MAPPING_END_EVENT:
			depth--;
			break;
		case YAML_SCALAR_EVENT:
			anchor = (const char *)ev.data.scalar.anchor;
			break;
		case YAML_DOCUMENT_END_EVENT: /* the loader reads the first document only */
		case YAML_STREAM_END_EVENT:
			done = 1;
			break;
		default:
			break;
		}
		if (rc == 0 && anchor && ++anchors > ANCHORS_MAX)
			rc = amb_diag_set(d, name, line, AMB_EPARSE, "more than %d anchors (&name)",
					  ANCHORS_MAX);
		yaml_event_delete(&ev);
	}
	yaml_parser_delete(&parser);
	return rc;
}

/* Check the shape, then load the first document (also for the show reader, yaml-show.c). */
int amb_hw_yaml_load(const char *text, size_t len, const char *name, yaml_parser_t *parser,
		     yaml_document_t *doc, struct amb_diag *d)
{
	if (check_shape(text, len, name, d) < 0)
		return -1;
	if (!yaml_parser_initialize(parser))
		return amb_diag_set(d, name, 0, ENOMEM, "out of memory");
	yaml_parser_set_input_string(parser, (const unsigned char *)text, len);
	if (!yaml_parser_load(parser, doc)) {
		int rc = yaml_error(parser, name, d);
		yaml_parser_delete(parser);
		return rc;
	}
	return 0;
}

/* amb_puppet_parse(); with all, every problem goes there too (and reading goes on). */
static int parse(const char *text, size_t len, const char *name, struct amb_puppet *p,
		 struct amb_diag *d, struct amb_problems *all)
{
	yaml_parser_t parser;
	yaml_document_t doc;
	struct amb_puppet *tmp;
	struct reader r;
	int rc;
	if (amb_hw_yaml_load(text, len, name, &parser, &doc, d) < 0)
		return -1;
	/* Fill a scratch copy so a failure leaves *p as it was. */
	tmp = malloc(sizeof *tmp);
	if (!tmp) {
		yaml_document_delete(&doc);
		yaml_parser_delete(&parser);
		return amb_diag_set(d, name, 0, ENOMEM, "out of memory");
	}
	amb_hw_puppet_defaults(tmp);
	snprintf(tmp->file, sizeof tmp->file, "%s", name ? name : "");
	r = (struct reader){&doc, tmp, name, d, all, 0};
	rc = read_puppet(&r);
	if (rc == 0)
		rc = amb_puppet_finish_models(tmp, amb_hw_model_limits, NULL, d);
	if (rc < 0 && all && d && !r.failed) /* the checks of the whole puppet, or no reading at all */
		amb_problem_add(all, d->file, d->line, 0, "%s", d->msg);
	if (rc == 0)
		*p = *tmp;
	{
		int err = errno;
		free(tmp);
		yaml_document_delete(&doc);
		yaml_parser_delete(&parser);
		errno = err;
	}
	return rc;
}

int amb_puppet_parse(const char *text, size_t len, const char *name, struct amb_puppet *p,
		     struct amb_diag *d)
{
	return parse(text, len, name, p, d, NULL);
}

int amb_puppet_parse_all(const char *text, size_t len, const char *name, struct amb_puppet *p,
			 struct amb_problems *all)
{
	struct amb_diag d = {0};
	int before = all->n + all->dropped, rc;
	rc = parse(text, len, name, p, &d, all);
	if (rc < 0 && all->n + all->dropped == before) /* the YAML itself, or memory */
		amb_problem_add(all, d.file, d.line, 0, "%s", d.msg);
	return rc;
}

/* Byte offset of a mark: libyaml counts characters, the text is UTF-8. */
static size_t byte_offset(const char *text, size_t len, const yaml_mark_t *m)
{
	size_t i = 0, chars = 0;
	while (i < len && chars < m->index) {
		i++;
		while (i < len && ((unsigned char)text[i] & 0xc0) == 0x80)
			i++;
		chars++;
	}
	return i;
}

int amb_puppet_calib_edit(const char *text, size_t len, int servo, struct amb_text_edit *e)
{
	yaml_parser_t parser;
	yaml_document_t doc;
	struct reader r = {&doc, NULL, NULL, NULL, NULL, 0};
	yaml_node_t *root, *servos = NULL, *sv, *value = NULL, *first_scalar = NULL;
	int rc = -1, err = AMB_EPARSE;
	memset(e, 0, sizeof *e);
	if (amb_hw_yaml_load(text, len, NULL, &parser, &doc, NULL) < 0)
		return -1;
	root = yaml_document_get_root_node(&doc);
	if (!root || root->type != YAML_MAPPING_NODE)
		goto out;
	for (yaml_node_pair_t *a = root->data.mapping.pairs.start; a < root->data.mapping.pairs.top;
	     a++) {
		const char *k = scalar(node(&r, a->key));
		if (k && !strcmp(k, "servos"))
			servos = node(&r, a->value);
	}
	if (!servos || servos->type != YAML_SEQUENCE_NODE)
		goto out;
	if (servo < 0 || servo >= seq_len(servos)) {
		err = ENOENT;
		goto out;
	}
	sv = seq_at(&r, servos, servo);
	if (!sv || sv->type != YAML_MAPPING_NODE)
		goto out;
	for (yaml_node_pair_t *a = sv->data.mapping.pairs.start; a < sv->data.mapping.pairs.top;
	     a++) {
		yaml_node_t *k = node(&r, a->key), *v = node(&r, a->value);
		if (scalar(k) && !strcmp(scalar(k), "calibration"))
			value = v;
		if (!first_scalar && scalar(v))
			first_scalar = v;
	}
	if (value) {
		e->start = byte_offset(text, len, &value->start_mark);
		e->end = byte_offset(text, len, &value->end_mark);
		/* a block list ends where the next key starts: keep that line's indentation */
		while (e->end > e->start && (text[e->end - 1] == ' ' || text[e->end - 1] == '\n' ||
					     text[e->end - 1] == '\r' || text[e->end - 1] == '\t'))
			e->end--;
	} else if (sv->data.mapping.style == YAML_FLOW_MAPPING_STYLE) {
		/* before the closing brace */
		e->start = e->end = byte_offset(text, len, &sv->end_mark);
		while (e->start > 0 && text[e->start - 1] != '}')
			e->start--;
		e->end = --e->start;
		snprintf(e->prefix, sizeof e->prefix, ", calibration: ");
	} else if (first_scalar) {
		/* a new line after the first key with a plain value, at its indentation */
		size_t at = byte_offset(text, len, &first_scalar->end_mark);
		yaml_node_pair_t *a = sv->data.mapping.pairs.start;
		int col = (int)node(&r, a->key)->start_mark.column;
		while (at < len && text[at] != '\n')
			at++;
		e->start = e->end = at;
		snprintf(e->prefix, sizeof e->prefix, "\n%*scalibration: ", col > 60 ? 60 : col,
			 "");
	} else {
		goto out;
	}
	rc = 0;
out:
	yaml_document_delete(&doc);
	yaml_parser_delete(&parser);
	if (rc < 0)
		errno = err;
	return rc;
}
