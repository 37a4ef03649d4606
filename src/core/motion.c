/* SPDX-License-Identifier: MIT */
/* Motion examples: names, evaluation, the native text format, the library. */
#include "ambler/motion.h"

#include "core/textio.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const joint_names[AMB_JOINTS] = {
	"lf.shoulder", "lf.elbow", "lf.carpus", "lf.fetlock",
	"lh.hip", "lh.stifle", "lh.hock", "lh.fetlock",
	"rf.shoulder", "rf.elbow", "rf.carpus", "rf.fetlock",
	"rh.hip", "rh.stifle", "rh.hock", "rh.fetlock",
};
static const char *const gait_names[AMB_GAITS] = { "walk", "trot", "run" };
static const char *const leg_names[AMB_LEGS] = { "lf", "lh", "rf", "rh" };

const char *amb_joint_name(int joint)
{
	return joint >= 0 && joint < AMB_JOINTS ? joint_names[joint] : NULL;
}

int amb_joint_from_name(const char *name)
{
	for (int j = 0; j < AMB_JOINTS; j++)
		if (name && strcmp(name, joint_names[j]) == 0)
			return j;
	return -1;
}

const char *amb_gait_name(int gait)
{
	return gait >= 0 && gait < AMB_GAITS ? gait_names[gait] : NULL;
}

int amb_gait_from_name(const char *name)
{
	for (int g = 0; g < AMB_GAITS; g++)
		if (name && strcmp(name, gait_names[g]) == 0)
			return g;
	return -1;
}

const char *amb_leg_name(int leg)
{
	return leg >= 0 && leg < AMB_LEGS ? leg_names[leg] : NULL;
}

double amb_series_eval(const struct amb_series *s, int harmonics, double phase)
{
	double x = 2.0 * M_PI * (phase - floor(phase));
	double c1 = cos(x), s1 = sin(x), ck = c1, sk = s1, y = s->mean_deg;
	for (int k = 0; k < harmonics; k++) {
		double cn;
		y += s->cos_deg[k] * ck + s->sin_deg[k] * sk;
		cn = ck * c1 - sk * s1;
		sk = sk * c1 + ck * s1;
		ck = cn;
	}
	return y;
}

/* Shift a curve in phase: out(phase) = in(phase + offset). */
static void series_shift(const struct amb_series *in, int harmonics, double offset,
			 struct amb_series *out)
{
	struct amb_series r = { .mean_deg = in->mean_deg };
	for (int k = 0; k < harmonics; k++) {
		double x = 2.0 * M_PI * (k + 1) * offset, c = cos(x), s = sin(x);
		/* a cos(u + x) + b sin(u + x) = (a c + b s) cos u + (b c - a s) sin u */
		r.cos_deg[k] = in->cos_deg[k] * c + in->sin_deg[k] * s;
		r.sin_deg[k] = in->sin_deg[k] * c - in->cos_deg[k] * s;
	}
	*out = r;
}

void amb_example_mirror_right(struct amb_example *ex, double offset)
{
	for (int j = 0; j < AMB_SIDE_JOINTS; j++)
		series_shift(&ex->joint[j], ex->harmonics, offset, &ex->joint[j + AMB_SIDE_JOINTS]);
	ex->has_right_offset = 1;
	ex->right_offset = offset;
}

const struct amb_trait *amb_example_trait(const struct amb_example *ex, const char *axis)
{
	for (int i = 0; i < ex->n_traits; i++)
		if (strcmp(ex->traits[i].axis, axis) == 0)
			return &ex->traits[i];
	return NULL;
}

/* ---- native text format ------------------------------------------------ */

#define FORMAT_MAGIC "ambler-motion"
#define FORMAT_VERSION 2
/* Version 1 is version 2 without `made-on`; it is still read, and written
 * when an example names no shape, so such files stay readable by older
 * versions. */
#define FORMAT_VERSION_1 1

static int valid_name(const char *s)
{
	size_t n = strlen(s);
	if (n == 0 || n >= AMB_NAME_MAX)
		return 0;
	for (size_t i = 0; i < n; i++) {
		char c = s[i];
		if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-'))
			return 0;
	}
	return 1;
}

/* Parse exactly n finite numbers from the remaining tokens. */
static int parse_values(struct amb_lines *L, const char *field, double *out, int n)
{
	int got = 0;
	const char *tok;
	while ((tok = amb_lines_token(L)) != NULL) {
		double v;
		if (amb_parse_double(tok, &v) < 0)
			return amb_lines_error(L, AMB_EPARSE, "%s: '%s' is not a finite number", field, tok);
		if (got < n)
			out[got] = v;
		got++;
	}
	if (got != n)
		return amb_lines_error(L, AMB_EPARSE, "%s: expected %d value%s, got %d", field, n,
				       n == 1 ? "" : "s", got);
	return 0;
}

int amb_example_parse(const char *text, size_t len, const char *name, struct amb_example *out,
		      struct amb_diag *d)
{
	struct amb_lines L;
	struct amb_example *ex = calloc(1, sizeof *ex);
	int seen_joint[AMB_JOINTS] = { 0 };
	int got_mean = 1, got_cos = 1, got_sin = 1; /* for the current joint */
	int cur = -1, have_magic = 0, have_gait = 0, have_period = 0, have_harm = 0, right_mode = 0;
	int footfall_seen[AMB_LEGS] = { 0 }, n_footfalls = 0, rc = -1;
	const char *key;

	if (!ex)
		return amb_diag_set(d, name, 0, ENOMEM, "out of memory");
	amb_lines_init(&L, text, len, name, d);
	while ((key = amb_lines_next(&L)) != NULL) {
		if (!have_magic) {
			double v;
			const char *tok = amb_lines_token(&L);
			if (strcmp(key, FORMAT_MAGIC) != 0) {
				amb_lines_error(&L, AMB_EPARSE, "not an ambler motion file (expected '%s %d' first)",
						FORMAT_MAGIC, FORMAT_VERSION);
				goto out;
			}
			if (!tok || amb_parse_double(tok, &v) < 0 || amb_lines_token(&L)) {
				amb_lines_error(&L, AMB_EPARSE, "%s: expected a version number", FORMAT_MAGIC);
				goto out;
			}
			if (v != FORMAT_VERSION && v != FORMAT_VERSION_1) {
				amb_lines_error(&L, AMB_EVERSION, "version %g not supported (this is version %d)", v,
						FORMAT_VERSION);
				goto out;
			}
			have_magic = (int)v;
			continue;
		}
		/* Joint body lines must follow their joint line; anything else closes it. */
		if (!strcmp(key, "mean") || !strcmp(key, "cos") || !strcmp(key, "sin")) {
			int *flag = key[0] == 'm' ? &got_mean : key[0] == 'c' ? &got_cos : &got_sin;
			char field[64];
			if (cur < 0) {
				amb_lines_error(&L, AMB_EPARSE, "'%s' outside a joint block", key);
				goto out;
			}
			snprintf(field, sizeof field, "joint %s: %s", amb_joint_name(cur), key);
			if (*flag) {
				amb_lines_error(&L, AMB_EPARSE, "%s given twice", field);
				goto out;
			}
			if (!have_harm) {
				amb_lines_error(&L, AMB_EPARSE, "%s: 'harmonics' must come before the joints", field);
				goto out;
			}
			{
				double *v = key[0] == 'm' ? &ex->joint[cur].mean_deg
					  : key[0] == 'c' ? ex->joint[cur].cos_deg : ex->joint[cur].sin_deg;
				int n = key[0] == 'm' ? 1 : ex->harmonics;
				if (parse_values(&L, field, v, n) < 0)
					goto out;
				for (int k = 0; k < n; k++)
					if (fabs(v[k]) > AMB_COEF_MAX_DEG) {
						amb_lines_error(&L, AMB_EPARSE, "%s: value %d (%g) is beyond +-%g degrees",
								field, k + 1, v[k], AMB_COEF_MAX_DEG);
						goto out;
					}
			}
			*flag = 1;
			continue;
		}
		if (cur >= 0 && !(got_mean && got_cos && got_sin)) {
			amb_lines_error(&L, AMB_EPARSE, "joint %s: missing %s before '%s'", amb_joint_name(cur),
					!got_mean ? "mean" : !got_cos ? "cos" : "sin", key);
			goto out;
		}
		if (!strcmp(key, "gait")) {
			const char *tok = amb_lines_token(&L);
			if (have_gait) {
				amb_lines_error(&L, AMB_EPARSE, "gait given twice");
				goto out;
			}
			if (!tok || (ex->gait = amb_gait_from_name(tok)) < 0 || amb_lines_token(&L)) {
				amb_lines_error(&L, AMB_EPARSE, "gait: expected walk, trot or run");
				goto out;
			}
			have_gait = 1;
		} else if (!strcmp(key, "trait")) {
			const char *axis = amb_lines_token(&L), *label = amb_lines_token(&L);
			const char *end = amb_lines_token(&L);
			struct amb_trait *t;
			if (!axis || !label || !end || amb_lines_token(&L) ||
			    (strcmp(end, "low") && strcmp(end, "high"))) {
				amb_lines_error(&L, AMB_EPARSE, "trait: expected 'trait AXIS LABEL low|high'");
				goto out;
			}
			if (!valid_name(axis) || !valid_name(label)) {
				amb_lines_error(&L, AMB_EPARSE, "trait: names use a-z, 0-9, '-', '_' (at most %d chars)",
						AMB_NAME_MAX - 1);
				goto out;
			}
			if (amb_example_trait(ex, axis)) {
				amb_lines_error(&L, AMB_EPARSE, "trait: axis '%s' given twice", axis);
				goto out;
			}
			if (ex->n_traits == AMB_MAX_TRAITS) {
				amb_lines_error(&L, AMB_EPARSE, "trait: at most %d traits", AMB_MAX_TRAITS);
				goto out;
			}
			t = &ex->traits[ex->n_traits++];
			snprintf(t->axis, sizeof t->axis, "%s", axis);
			snprintf(t->label, sizeof t->label, "%s", label);
			t->high = !strcmp(end, "high");
		} else if (!strcmp(key, "period_s")) {
			if (have_period) {
				amb_lines_error(&L, AMB_EPARSE, "period_s given twice");
				goto out;
			}
			if (parse_values(&L, "period_s", &ex->period_s, 1) < 0)
				goto out;
			if (!(ex->period_s >= AMB_PERIOD_MIN_S && ex->period_s <= AMB_PERIOD_MAX_S)) {
				amb_lines_error(&L, AMB_EPARSE, "period_s: %g s: must be positive and within %g .. %g s",
						ex->period_s, AMB_PERIOD_MIN_S, AMB_PERIOD_MAX_S);
				goto out;
			}
			have_period = 1;
		} else if (!strcmp(key, "harmonics")) {
			double v;
			if (have_harm) {
				amb_lines_error(&L, AMB_EPARSE, "harmonics given twice");
				goto out;
			}
			if (parse_values(&L, "harmonics", &v, 1) < 0)
				goto out;
			if (v != floor(v) || v < 1 || v > AMB_MAX_HARMONICS) {
				amb_lines_error(&L, AMB_EPARSE, "harmonics: expected a whole number 1..%d", AMB_MAX_HARMONICS);
				goto out;
			}
			ex->harmonics = (int)v;
			have_harm = 1;
		} else if (!strcmp(key, "source")) {
			snprintf(ex->source, sizeof ex->source, "%s", amb_lines_rest(&L));
		} else if (!strcmp(key, "made-on")) {
			const char *shape = amb_lines_token(&L);
			if (have_magic < FORMAT_VERSION) {
				amb_lines_error(&L, AMB_EPARSE, "made-on needs '%s %d'", FORMAT_MAGIC, FORMAT_VERSION);
				goto out;
			}
			if (ex->made_on[0]) {
				amb_lines_error(&L, AMB_EPARSE, "made-on given twice");
				goto out;
			}
			/* a shipped preset's name: letters, digits, '_' and '-' */
			if (!shape || amb_lines_token(&L) || strlen(shape) >= sizeof ex->made_on ||
			    strspn(shape, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
				    strlen(shape)) {
				amb_lines_error(&L, AMB_EPARSE,
						"made-on: expected one shape preset name (letters, digits, '_', '-'; "
						"at most %d characters)",
						(int)sizeof ex->made_on - 1);
				goto out;
			}
			snprintf(ex->made_on, sizeof ex->made_on, "%s", shape);
		} else if (!strcmp(key, "footfall")) {
			const char *leg = amb_lines_token(&L);
			double v[2];
			int l;
			for (l = 0; l < AMB_LEGS; l++)
				if (leg && !strcmp(leg, leg_names[l]))
					break;
			if (l == AMB_LEGS) {
				amb_lines_error(&L, AMB_EPARSE, "footfall: expected a leg (lf, lh, rf, rh)");
				goto out;
			}
			if (footfall_seen[l]) {
				amb_lines_error(&L, AMB_EPARSE, "footfall %s given twice", leg);
				goto out;
			}
			if (parse_values(&L, "footfall", v, 2) < 0)
				goto out;
			if (v[0] < 0 || v[0] >= 1 || v[1] <= 0 || v[1] >= 1) {
				amb_lines_error(&L, AMB_EPARSE, "footfall %s: strike phase must be in [0,1), duty factor in (0,1)",
						leg);
				goto out;
			}
			ex->footfall[l].strike_phase = v[0];
			ex->footfall[l].duty_factor = v[1];
			footfall_seen[l] = 1;
			n_footfalls++;
		} else if (!strcmp(key, "right")) {
			const char *mode = amb_lines_token(&L);
			if (right_mode) {
				amb_lines_error(&L, AMB_EPARSE, "right given twice");
				goto out;
			}
			if (mode && !strcmp(mode, "offset")) {
				if (parse_values(&L, "right offset", &ex->right_offset, 1) < 0)
					goto out;
				if (ex->right_offset < 0 || ex->right_offset >= 1) {
					amb_lines_error(&L, AMB_EPARSE, "right offset: must be in [0,1)");
					goto out;
				}
				right_mode = 1;
			} else if (mode && !strcmp(mode, "explicit") && !amb_lines_token(&L)) {
				right_mode = 2;
			} else {
				amb_lines_error(&L, AMB_EPARSE, "right: expected 'offset PHASE' or 'explicit'");
				goto out;
			}
		} else if (!strcmp(key, "joint")) {
			const char *jn = amb_lines_token(&L);
			int j = jn ? amb_joint_from_name(jn) : -1;
			if (j < 0 || amb_lines_token(&L)) {
				amb_lines_error(&L, AMB_EPARSE, "joint: expected a joint name such as lf.elbow");
				goto out;
			}
			if (!right_mode) {
				amb_lines_error(&L, AMB_EPARSE, "joint %s: 'right offset|explicit' must come before the joints", jn);
				goto out;
			}
			if (right_mode == 1 && j >= AMB_SIDE_JOINTS) {
				amb_lines_error(&L, AMB_EINCONSISTENT,
						"joint %s: right side is made from the left by 'right offset'", jn);
				goto out;
			}
			if (seen_joint[j]) {
				amb_lines_error(&L, AMB_EPARSE, "joint %s given twice", jn);
				goto out;
			}
			seen_joint[j] = 1;
			cur = j;
			got_mean = got_cos = got_sin = 0;
		} else {
			amb_lines_error(&L, AMB_EPARSE, "unknown field '%s'", key);
			goto out;
		}
	}
	if (L.failed)
		goto out;
	if (!have_magic) {
		amb_diag_set(d, name, 0, AMB_EPARSE, "empty file: expected '%s %d'", FORMAT_MAGIC, FORMAT_VERSION);
		goto out;
	}
	if (cur >= 0 && !(got_mean && got_cos && got_sin)) {
		amb_lines_error(&L, AMB_EPARSE, "joint %s: missing %s at end of file", amb_joint_name(cur),
				!got_mean ? "mean" : !got_cos ? "cos" : "sin");
		goto out;
	}
	{
		const char *missing = !have_gait ? "gait" : !have_period ? "period_s" : !have_harm ? "harmonics"
				    : !right_mode ? "right" : NULL;
		if (missing) {
			amb_diag_set(d, name, 0, AMB_EPARSE, "missing field '%s'", missing);
			goto out;
		}
	}
	for (int j = 0; j < (right_mode == 1 ? AMB_SIDE_JOINTS : AMB_JOINTS); j++) {
		if (!seen_joint[j]) {
			amb_diag_set(d, name, 0, AMB_EPARSE, "missing joint %s", amb_joint_name(j));
			goto out;
		}
	}
	if (n_footfalls != 0 && n_footfalls != AMB_LEGS) {
		amb_diag_set(d, name, 0, AMB_EINCONSISTENT, "footfall: give all four legs or none");
		goto out;
	}
	ex->has_footfalls = n_footfalls == AMB_LEGS;
	if (right_mode == 1)
		amb_example_mirror_right(ex, ex->right_offset);
	*out = *ex;
	rc = 0;
out:
	free(ex);
	return rc;
}

int amb_example_load(const char *path, struct amb_example *ex, struct amb_diag *d)
{
	size_t len;
	char *text = amb_read_file(path, &len);
	int rc;
	if (!text)
		return amb_diag_set(d, path, 0, errno, "cannot read: %s", amb_strerror(errno));
	rc = amb_example_parse(text, len, path, ex, d);
	free(text);
	return rc;
}

size_t amb_example_format(const struct amb_example *ex, char *buf, size_t size)
{
	struct amb_strbuf b;
	int nj = ex->has_right_offset ? AMB_SIDE_JOINTS : AMB_JOINTS;
	amb_strbuf_init(&b, buf, size);
	amb_strbuf_printf(&b, "%s %d\n", FORMAT_MAGIC, ex->made_on[0] ? FORMAT_VERSION : FORMAT_VERSION_1);
	amb_strbuf_printf(&b, "gait %s\n", amb_gait_name(ex->gait));
	for (int i = 0; i < ex->n_traits; i++)
		amb_strbuf_printf(&b, "trait %s %s %s\n", ex->traits[i].axis, ex->traits[i].label,
				  ex->traits[i].high ? "high" : "low");
	amb_strbuf_printf(&b, "period_s ");
	amb_strbuf_double(&b, ex->period_s);
	amb_strbuf_printf(&b, "\nharmonics %d\n", ex->harmonics);
	if (ex->source[0])
		amb_strbuf_printf(&b, "source %s\n", ex->source);
	if (ex->made_on[0])
		amb_strbuf_printf(&b, "made-on %s\n", ex->made_on);
	if (ex->has_footfalls)
		for (int l = 0; l < AMB_LEGS; l++) {
			amb_strbuf_printf(&b, "footfall %s ", leg_names[l]);
			amb_strbuf_double(&b, ex->footfall[l].strike_phase);
			amb_strbuf_printf(&b, " ");
			amb_strbuf_double(&b, ex->footfall[l].duty_factor);
			amb_strbuf_printf(&b, "\n");
		}
	if (ex->has_right_offset) {
		amb_strbuf_printf(&b, "right offset ");
		amb_strbuf_double(&b, ex->right_offset);
		amb_strbuf_printf(&b, "\n");
	} else {
		amb_strbuf_printf(&b, "right explicit\n");
	}
	for (int j = 0; j < nj; j++) {
		const struct amb_series *s = &ex->joint[j];
		amb_strbuf_printf(&b, "joint %s\n  mean ", amb_joint_name(j));
		amb_strbuf_double(&b, s->mean_deg);
		amb_strbuf_printf(&b, "\n  cos ");
		for (int k = 0; k < ex->harmonics; k++) {
			amb_strbuf_double(&b, s->cos_deg[k]);
			amb_strbuf_printf(&b, k + 1 < ex->harmonics ? " " : "\n");
		}
		amb_strbuf_printf(&b, "  sin ");
		for (int k = 0; k < ex->harmonics; k++) {
			amb_strbuf_double(&b, s->sin_deg[k]);
			amb_strbuf_printf(&b, k + 1 < ex->harmonics ? " " : "\n");
		}
	}
	return b.len;
}

int amb_example_save(const struct amb_example *ex, const char *path)
{
	size_t n = amb_example_format(ex, NULL, 0);
	char *buf = malloc(n + 1);
	int rc;
	if (!buf)
		return -1;
	amb_example_format(ex, buf, n + 1);
	rc = amb_write_file(path, buf, n);
	free(buf);
	return rc;
}

/* ---- the library ------------------------------------------------------- */

#define LIB_MAX_EXAMPLES 64

struct amb_motion_lib {
	int n;
	struct amb_example *ex[LIB_MAX_EXAMPLES];
	int n_axes;
	char axis[AMB_MAX_AXES][AMB_NAME_MAX];
	char label[AMB_MAX_AXES][2][AMB_NAME_MAX]; /* [axis][high] */
};

struct amb_motion_lib *amb_motion_lib_new(void)
{
	return calloc(1, sizeof(struct amb_motion_lib));
}

void amb_motion_lib_free(struct amb_motion_lib *lib)
{
	if (!lib)
		return;
	for (int i = 0; i < lib->n; i++)
		free(lib->ex[i]);
	free(lib);
}

int amb_motion_lib_axis_find(const struct amb_motion_lib *lib, const char *name)
{
	for (int a = 0; a < lib->n_axes; a++)
		if (strcmp(lib->axis[a], name) == 0)
			return a;
	return -1;
}

int amb_motion_lib_add(struct amb_motion_lib *lib, const struct amb_example *ex, struct amb_diag *d)
{
	const char *name = ex->source[0] ? ex->source : "example";
	int new_axes = 0;
	char new_axis[AMB_MAX_TRAITS][AMB_NAME_MAX];

	if (lib->n == LIB_MAX_EXAMPLES)
		return amb_diag_set(d, NULL, 0, AMB_EINCONSISTENT, "at most %d examples", LIB_MAX_EXAMPLES);
	if (ex->gait < 0 || ex->gait >= AMB_GAITS || ex->harmonics < 1 || ex->harmonics > AMB_MAX_HARMONICS ||
	    !(ex->period_s > 0) || ex->n_traits < 0 || ex->n_traits > AMB_MAX_TRAITS)
		return amb_diag_set(d, NULL, 0, EINVAL, "%s: invalid example", name);
	for (int i = 0; i < ex->n_traits; i++) {
		const struct amb_trait *t = &ex->traits[i];
		int a = amb_motion_lib_axis_find(lib, t->axis);
		if (a < 0) {
			int seen = 0;
			for (int k = 0; k < new_axes; k++)
				seen |= !strcmp(new_axis[k], t->axis);
			if (!seen) {
				if (lib->n_axes + new_axes == AMB_MAX_AXES)
					return amb_diag_set(d, NULL, 0, AMB_EINCONSISTENT, "at most %d trait axes",
							    AMB_MAX_AXES);
				snprintf(new_axis[new_axes++], AMB_NAME_MAX, "%s", t->axis);
			}
			continue;
		}
		if (lib->label[a][t->high][0] && strcmp(lib->label[a][t->high], t->label))
			return amb_diag_set(d, NULL, 0, AMB_EINCONSISTENT,
					    "trait %s: the %s end is '%s' in other examples, not '%s'", t->axis,
					    t->high ? "high" : "low", lib->label[a][t->high], t->label);
		if (!strcmp(lib->label[a][!t->high], t->label))
			return amb_diag_set(d, NULL, 0, AMB_EINCONSISTENT,
					    "trait %s: '%s' is the %s end in other examples", t->axis, t->label,
					    t->high ? "low" : "high");
		for (int e = 0; e < lib->n; e++) {
			const struct amb_trait *o = amb_example_trait(lib->ex[e], t->axis);
			if (lib->ex[e]->gait == ex->gait && o && o->high == t->high)
				return amb_diag_set(d, NULL, 0, AMB_EINCONSISTENT,
						    "two %s examples for %s %s", amb_gait_name(ex->gait), t->axis,
						    t->label);
		}
	}
	lib->ex[lib->n] = malloc(sizeof *ex);
	if (!lib->ex[lib->n])
		return amb_diag_set(d, NULL, 0, ENOMEM, "out of memory");
	*lib->ex[lib->n++] = *ex;
	for (int k = 0; k < new_axes; k++)
		memcpy(lib->axis[lib->n_axes++], new_axis[k], AMB_NAME_MAX);
	for (int i = 0; i < ex->n_traits; i++) {
		int a = amb_motion_lib_axis_find(lib, ex->traits[i].axis);
		snprintf(lib->label[a][ex->traits[i].high], AMB_NAME_MAX, "%s", ex->traits[i].label);
	}
	return 0;
}

static int cmp_str(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

int amb_motion_lib_load_dir(struct amb_motion_lib *lib, const char *dir, struct amb_diag *d)
{
	char **names = NULL;
	int n = amb_list_dir(dir, ".motion", &names);
	struct amb_motion_lib *tmp;
	int rc = -1;

	if (n < 0)
		return amb_diag_set(d, dir, 0, errno, "cannot read directory: %s", amb_strerror(errno));
	if (n == 0) {
		amb_list_free(names, n);
		return amb_diag_set(d, dir, 0, ENOENT, "no *.motion files");
	}
	qsort(names, (size_t)n, sizeof *names, cmp_str);
	/* Load into a scratch copy so a failure leaves lib as it was. */
	tmp = malloc(sizeof *tmp);
	if (!tmp)
		goto out;
	*tmp = *lib;
	for (int i = 0; i < lib->n; i++)
		tmp->ex[i] = NULL;
	for (int i = 0; i < lib->n; i++) {
		tmp->ex[i] = malloc(sizeof *lib->ex[i]);
		if (!tmp->ex[i]) {
			amb_diag_set(d, dir, 0, ENOMEM, "out of memory");
			goto out_tmp;
		}
		*tmp->ex[i] = *lib->ex[i];
	}
	for (int i = 0; i < n; i++) {
		struct amb_example ex;
		char path[4096];
		snprintf(path, sizeof path, "%s/%s", dir, names[i]);
		if (amb_example_load(path, &ex, d) < 0)
			goto out_tmp;
		if (!ex.source[0])
			snprintf(ex.source, sizeof ex.source, "%s", names[i]);
		if (amb_motion_lib_add(tmp, &ex, d) < 0) {
			int err = errno;
			char msg[sizeof d->msg];
			snprintf(msg, sizeof msg, "%s", d ? d->msg : "");
			amb_diag_set(d, path, 0, err, "%s", msg);
			goto out_tmp;
		}
	}
	for (int i = 0; i < lib->n; i++)
		free(lib->ex[i]);
	*lib = *tmp;
	free(tmp);
	tmp = NULL;
	rc = 0;
out_tmp:
	if (tmp) {
		for (int i = 0; i < tmp->n; i++)
			free(tmp->ex[i]);
		free(tmp);
	}
out:
	amb_list_free(names, n);
	return rc;
}

int amb_motion_lib_check(const struct amb_motion_lib *lib, struct amb_diag *d)
{
	for (int g = 0; g < AMB_GAITS; g++) {
		int count = 0;
		for (int e = 0; e < lib->n; e++)
			count += lib->ex[e]->gait == g;
		if (!count)
			return amb_diag_set(d, NULL, 0, AMB_EINCONSISTENT, "no %s example", amb_gait_name(g));
		for (int a = 0; a < lib->n_axes; a++) {
			int ends[2] = { 0, 0 };
			for (int e = 0; e < lib->n; e++) {
				const struct amb_trait *t = amb_example_trait(lib->ex[e], lib->axis[a]);
				if (lib->ex[e]->gait == g && t)
					ends[t->high] = 1;
			}
			if (ends[0] != ends[1])
				return amb_diag_set(d, NULL, 0, AMB_EINCONSISTENT, "%s: trait %s has no '%s' example",
						    amb_gait_name(g), lib->axis[a],
						    ends[0] ? (lib->label[a][1][0] ? lib->label[a][1] : "high")
							    : (lib->label[a][0][0] ? lib->label[a][0] : "low"));
		}
	}
	return 0;
}

int amb_motion_lib_count(const struct amb_motion_lib *lib)
{
	return lib->n;
}

const struct amb_example *amb_motion_lib_get(const struct amb_motion_lib *lib, int i)
{
	return i >= 0 && i < lib->n ? lib->ex[i] : NULL;
}

int amb_motion_lib_axes(const struct amb_motion_lib *lib)
{
	return lib->n_axes;
}

const char *amb_motion_lib_axis_name(const struct amb_motion_lib *lib, int axis)
{
	return axis >= 0 && axis < lib->n_axes ? lib->axis[axis] : NULL;
}
