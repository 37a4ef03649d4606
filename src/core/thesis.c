/* SPDX-License-Identifier: MIT */
/* Thesis-format (appendix A.1) import; see thesis.h for the formula. */
#include "ambler/thesis.h"

#include "ambler/fit.h"
#include "core/textio.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FPS 24.0 /* the thesis assumes 24 frames per second */
#define FIT_SAMPLES 2048
#define MAX_COMPONENTS 65536 /* a thesis file may hold a whole spectrum */

struct thesis_joint {
	int n_amp, n_phase;
	double *amp, *phase; /* malloc'd, n_amp and n_phase long */
	double bias_init, t_shift, bias_fix, scalar_fix, ts;
	unsigned seen; /* bit per scalar field */
};

enum { F_BIAS_INIT = 1, F_T_SHIFT = 2, F_BIAS_FIX = 4, F_SCALAR_FIX = 8, F_TS = 16, F_ALL = 31 };

int amb_trait_from_word(const char *word, struct amb_trait *t)
{
	static const struct { const char *label, *axis; int high; } known[] = {
		{ "light", "weight", 0 }, { "heavy", "weight", 1 },
		{ "young", "age", 0 },    { "old", "age", 1 },
	};
	const char *eq, *colon;
	memset(t, 0, sizeof *t);
	for (size_t i = 0; i < sizeof known / sizeof known[0]; i++) {
		if (!strcmp(word, known[i].label)) {
			snprintf(t->axis, sizeof t->axis, "%s", known[i].axis);
			snprintf(t->label, sizeof t->label, "%s", known[i].label);
			t->high = known[i].high;
			return 0;
		}
	}
	eq = strchr(word, '=');
	colon = eq ? strchr(eq, ':') : NULL;
	if (!eq || !colon || eq == word || colon == eq + 1 || (size_t)(eq - word) >= AMB_NAME_MAX ||
	    (size_t)(colon - eq - 1) >= AMB_NAME_MAX || (strcmp(colon + 1, "low") && strcmp(colon + 1, "high"))) {
		errno = EINVAL;
		return -1;
	}
	memcpy(t->axis, word, (size_t)(eq - word));
	memcpy(t->label, eq + 1, (size_t)(colon - eq - 1));
	t->high = !strcmp(colon + 1, "high");
	return 0;
}

static int read_list(struct amb_lines *L, const char *field, double **out, int *n)
{
	const char *tok;
	int cap = 0;
	*n = 0;
	while ((tok = amb_lines_token(L)) != NULL) {
		if (*n == MAX_COMPONENTS)
			return amb_lines_error(L, AMB_EPARSE, "%s: more than %d values", field, MAX_COMPONENTS);
		if (*n == cap) {
			double *nv = realloc(*out, sizeof *nv * (size_t)(cap = cap ? cap * 2 : 64));
			if (!nv)
				return amb_lines_error(L, ENOMEM, "%s: out of memory", field);
			*out = nv;
		}
		if (amb_parse_double(tok, &(*out)[*n]) < 0)
			return amb_lines_error(L, AMB_EPARSE, "%s: '%s' is not a finite number", field, tok);
		(*n)++;
	}
	if (*n == 0)
		return amb_lines_error(L, AMB_EPARSE, "%s: no values", field);
	return 0;
}

static int read_one(struct amb_lines *L, const char *field, double *out)
{
	const char *tok = amb_lines_token(L);
	if (!tok || amb_parse_double(tok, out) < 0 || amb_lines_token(L))
		return amb_lines_error(L, AMB_EPARSE, "%s: expected one finite number", field);
	return 0;
}

/* Joint rotation offset of B.5, by joint index within a side. */
static double rot_offset(int j, double blade)
{
	return j == 0 ? 90.0 + blade : j == 4 ? 90.0 : 180.0;
}

static const char *const scalar_names[] = {"bias_init", "t_shift", "bias_fix", "scalar_fix", "Ts"};

/* What the parser of one thesis file has seen so far. */
struct thesis_parser {
	struct amb_lines L;
	struct thesis_joint J[AMB_SIDE_JOINTS];
	int block_line[AMB_SIDE_JOINTS];
	int nj, cur; /* joint blocks opened; the one open, or -1 */
	double gait_speed, side_shift;
	int have_speed, have_shift;
};

/* gaitSpeed or sideShift: one number, once. */
static int parse_once(struct thesis_parser *P, const char *key, double *v, int *have)
{
	if (*have)
		return amb_lines_error(&P->L, AMB_EPARSE, "%s given twice", key);
	if (read_one(&P->L, key, v) < 0)
		return -1;
	*have = 1;
	return 0;
}

/* amp or phase: the open joint block's list of components. */
static int parse_joint_list(struct thesis_parser *P, const char *key)
{
	struct thesis_joint *j = &P->J[P->cur];
	int is_amp = key[0] == 'a', *n = is_amp ? &j->n_amp : &j->n_phase;
	char field[48];
	snprintf(field, sizeof field, "joint %d: %s", P->cur + 1, key);
	if (*n)
		return amb_lines_error(&P->L, AMB_EPARSE, "%s given twice", field);
	return read_list(&P->L, field, is_amp ? &j->amp : &j->phase, n);
}

/* One of the open joint block's scalars (bit is its F_ flag). */
static int parse_joint_scalar(struct thesis_parser *P, const char *key, unsigned bit)
{
	struct thesis_joint *j = &P->J[P->cur];
	double *dst = bit == F_BIAS_INIT    ? &j->bias_init
		      : bit == F_T_SHIFT    ? &j->t_shift
		      : bit == F_BIAS_FIX   ? &j->bias_fix
		      : bit == F_SCALAR_FIX ? &j->scalar_fix
					    : &j->ts;
	char field[48];
	snprintf(field, sizeof field, "joint %d: %s", P->cur + 1, key);
	if (j->seen & bit)
		return amb_lines_error(&P->L, AMB_EPARSE, "%s given twice", field);
	if (read_one(&P->L, field, dst) < 0)
		return -1;
	if (bit == F_TS && !(j->ts > 0))
		return amb_lines_error(&P->L, AMB_EPARSE, "%s: must be positive", field);
	j->seen |= bit;
	return 0;
}

/* A line with a lone name (such as shld_l_JNT) opens the next joint block: blocks map in file
 * order. */
static int open_block(struct thesis_parser *P, const char *key)
{
	if (P->cur >= 0 && P->J[P->cur].seen != F_ALL)
		return amb_lines_error(&P->L, AMB_EPARSE,
				       "joint block %d (line %d) is incomplete before '%s'",
				       P->cur + 1, P->block_line[P->cur], key);
	if (P->nj == AMB_SIDE_JOINTS)
		return amb_lines_error(&P->L, AMB_EPARSE, "more than %d joint blocks",
				       AMB_SIDE_JOINTS);
	P->cur = P->nj++;
	P->block_line[P->cur] = P->L.line;
	return 0;
}

static int parse_line(struct thesis_parser *P, const char *key)
{
	unsigned bit = 0;
	if (!strcmp(key, "gaitSpeed")) {
		if (parse_once(P, key, &P->gait_speed, &P->have_speed) < 0)
			return -1;
		if (!(P->gait_speed > 0))
			return amb_lines_error(&P->L, AMB_EPARSE,
					       "gaitSpeed: frames per stride must be positive");
		return 0;
	}
	if (!strcmp(key, "sideShift"))
		return parse_once(P, key, &P->side_shift, &P->have_shift);
	for (int i = 0; i < 5; i++)
		if (!strcmp(key, scalar_names[i]))
			bit = 1u << i;
	if (bit || !strcmp(key, "amp") || !strcmp(key, "phase")) {
		if (P->cur < 0)
			return amb_lines_error(&P->L, AMB_EPARSE, "'%s' before any joint block",
					       key);
		return bit ? parse_joint_scalar(P, key, bit) : parse_joint_list(P, key);
	}
	if (!amb_lines_token(&P->L))
		return open_block(P, key);
	return amb_lines_error(&P->L, AMB_EPARSE, "unknown field '%s'", key);
}

/* After the last line: every field and block there. Sets *K, the harmonics to keep. */
static int check_complete(const struct thesis_parser *P, const char *name, int *K,
			  struct amb_diag *d)
{
	if (!P->have_speed || !P->have_shift)
		return amb_diag_set(d, name, 0, AMB_EPARSE, "missing %s",
				    !P->have_speed ? "gaitSpeed" : "sideShift");
	if (P->nj != AMB_SIDE_JOINTS)
		return amb_diag_set(d, name, 0, AMB_EPARSE, "%d joint blocks, expected %d", P->nj,
				    AMB_SIDE_JOINTS);
	*K = 0;
	for (int i = 0; i < P->nj; i++) {
		const struct thesis_joint *j = &P->J[i];
		for (int b = 0; b < 5; b++)
			if (!(j->seen & (1u << b)))
				return amb_diag_set(d, name, P->block_line[i], AMB_EPARSE,
						    "joint block %d: missing %s", i + 1,
						    scalar_names[b]);
		if (!j->n_amp || j->n_amp != j->n_phase)
			return amb_diag_set(d, name, P->block_line[i], AMB_EINCONSISTENT,
					    "joint block %d: %d amp and %d phase values", i + 1,
					    j->n_amp, j->n_phase);
		if (j->n_amp > *K)
			*K = j->n_amp;
	}
	/* More components than a native example holds: refit (reported by the caller). */
	if (*K > AMB_MAX_HARMONICS)
		*K = AMB_MAX_HARMONICS;
	return 0;
}

/*
 * Sample one stride of the thesis formula and fit ex->harmonics harmonics;
 * *rms its error. Returns 0, -1 out of memory, or 1 when the fit fails (errno).
 */
static int fit_joint(const struct thesis_joint *j, const struct amb_thesis_opts *o,
		     const struct amb_example *ex, double tau, double gain, double mean,
		     struct amb_series *s, double *rms)
{
	double *ph = malloc(2 * FIT_SAMPLES * sizeof *ph), *ang = ph + FIT_SAMPLES;
	/* Without --npts, B.5's frequency is exactly one cycle per stride. */
	double w = 2.0 * M_PI / (o->npts > 0 ? j->ts * o->npts : ex->period_s);
	int rc;
	if (!ph)
		return -1;
	for (int n = 0; n < FIT_SAMPLES; n++) {
		double t = ex->period_s * n / FIT_SAMPLES, y = 0.0;
		for (int k = 0; k < j->n_amp; k++)
			y += j->amp[k] * cos(w * (k + 1) * (t - tau) + j->phase[k]);
		ph[n] = (double)n / FIT_SAMPLES;
		ang[n] = gain * y + mean;
	}
	rc = amb_fit_series(ph, ang, FIT_SAMPLES, ex->harmonics, s, rms);
	free(ph);
	return rc < 0 ? 1 : 0;
}

/*
 * Joint block i into ex->joint[i]: exact when the thesis series is cyclic per
 * stride and fits in ex->harmonics, otherwise fitted (*rms then its error,
 * else 0). Returns as fit_joint() does.
 */
static int convert_joint(const struct thesis_parser *P, int i, const struct amb_thesis_opts *o,
			 struct amb_example *ex, double *rms)
{
	const struct thesis_joint *j = &P->J[i];
	/* B.5 measures every joint's time from the second block's t_shift. */
	double tau = j->t_shift + P->J[1].t_shift;
	double gain = 0.5 * j->ts * j->scalar_fix * 180.0 / M_PI;
	double mean = -j->bias_fix * j->scalar_fix * 180.0 / M_PI + j->bias_init * 180.0 / M_PI -
		      rot_offset(i, o->shoulder_blade_offset_deg);
	/* Stride-relative frequency of harmonic 1: P / (Ts Npts). */
	double ratio = o->npts > 0 ? ex->period_s / (j->ts * o->npts) : 1.0;
	struct amb_series *s = &ex->joint[i];
	*rms = 0.0;
	if (!(fabs(ratio - 1.0) < 1e-12 && j->n_amp <= ex->harmonics))
		return fit_joint(j, o, ex, tau, gain, mean, s, rms);
	s->mean_deg = mean;
	for (int k = 0; k < j->n_amp; k++) {
		double th = j->phase[k] - 2.0 * M_PI * (k + 1) * tau / ex->period_s;
		s->cos_deg[k] = gain * j->amp[k] * cos(th);
		s->sin_deg[k] = -gain * j->amp[k] * sin(th);
	}
	return 0;
}

/* The right side: the left shifted by sideShift frames, as a phase in [0,1). */
static void mirror_right(const struct thesis_parser *P, struct amb_example *ex)
{
	double off = fmod(P->side_shift / P->gait_speed, 1.0);
	if (off < 0)
		off += 1.0;
	if (off >= 1.0)
		off = 0.0;
	amb_example_mirror_right(ex, off);
}

int amb_thesis_parse(const char *text, size_t len, const char *name, const struct amb_thesis_opts *o,
		     struct amb_example *out, double *max_rms, struct amb_diag *d)
{
	struct thesis_parser *P = calloc(1, sizeof *P);
	struct amb_example *ex = calloc(1, sizeof *ex);
	double worst = 0.0;
	int K = 0, rc = -1;
	const char *key;

	if (!P || !ex) {
		amb_diag_set(d, name, 0, ENOMEM, "out of memory");
		goto out;
	}
	if (o->gait < 0 || o->gait >= AMB_GAITS || o->n_traits < 0 || o->n_traits > AMB_MAX_TRAITS ||
	    !(o->npts >= 0) || !isfinite(o->shoulder_blade_offset_deg)) {
		amb_diag_set(d, name, 0, EINVAL, "invalid import options");
		goto out;
	}
	P->cur = -1;
	amb_lines_init(&P->L, text, len, name, d);
	while ((key = amb_lines_next(&P->L)) != NULL)
		if (parse_line(P, key) < 0)
			goto out;
	if (P->L.failed || check_complete(P, name, &K, d) < 0)
		goto out;

	ex->gait = o->gait;
	ex->n_traits = o->n_traits;
	memcpy(ex->traits, o->traits, sizeof ex->traits);
	ex->period_s = P->gait_speed / FPS;
	ex->harmonics = K;
	snprintf(ex->source, sizeof ex->source, "imported from thesis format: %s", name);
	for (int i = 0; i < P->nj; i++) {
		double rms;
		int conv = convert_joint(P, i, o, ex, &rms);
		if (conv < 0) {
			amb_diag_set(d, name, 0, ENOMEM, "out of memory");
			goto out;
		}
		if (conv > 0) {
			amb_diag_set(d, name, P->block_line[i], errno, "joint block %d: fit failed",
				     i + 1);
			goto out;
		}
		if (rms > worst)
			worst = rms;
	}
	mirror_right(P, ex);
	if (max_rms)
		*max_rms = worst;
	*out = *ex;
	rc = 0;
out:
	for (int i = 0; P && i < AMB_SIDE_JOINTS; i++) {
		free(P->J[i].amp);
		free(P->J[i].phase);
	}
	free(P);
	free(ex);
	return rc;
}
