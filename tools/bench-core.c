/* SPDX-License-Identifier: MIT */
/*
 * Gait core benchmark: time per full pose with fixed and with changing
 * parameters, against two baselines on the same library: the thesis's
 * compute function as written (appendix B.5: every example evaluated every
 * frame, one cosine per harmonic, then blended), and what a competent
 * engineer would write without our tricks (only the examples with non-zero
 * weight, one sin/cos pair per harmonic term, at the common phase). The
 * second computes the very poses amb_synth does; the bench checks that.
 */
#include "bench.h"
#include "cli.h"

#include "ambler/synth.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DT_S 0.01
#define TRACE 4096     /* frames of parameters replayed by the second baseline */
#define AGREE_DEG 1e-9 /* the second baseline must match amb_synth this closely */

struct baseline_ex {
	int gait, harmonics, axis_end[AMB_MAX_AXES]; /* -1 none, 0 low, 1 high */
	double period_s;
	double mean[AMB_JOINTS], amp[AMB_JOINTS][AMB_MAX_HARMONICS], phase[AMB_JOINTS][AMB_MAX_HARMONICS];
};

/* Gait-type weights, walk 0 .. trot 1 .. run 2 (thesis 4.5.2). */
static void gait_mix(double gait, double gw[AMB_GAITS])
{
	gait = gait < 0 ? 0 : gait > 2 ? 2 : gait;
	gw[0] = gait <= 1 ? 1 - gait : 0;
	gw[1] = gait <= 1 ? gait : 2 - gait;
	gw[2] = gait <= 1 ? 0 : gait - 1;
}

/* B.5 style: each example at its own time scaling, then the interpolations. */
static void baseline_pose(const struct baseline_ex *ex, int n, int n_axes, double t, double gait,
			  const double *trait, double pose[AMB_JOINTS])
{
	double y[64][AMB_JOINTS], gw[AMB_GAITS];
	gait_mix(gait, gw);
	for (int e = 0; e < n; e++) {
		double w = 2.0 * M_PI / ex[e].period_s;
		for (int j = 0; j < AMB_JOINTS; j++) {
			double v = ex[e].mean[j];
			for (int k = 0; k < ex[e].harmonics; k++)
				v += ex[e].amp[j][k] * cos(w * (k + 1) * t + ex[e].phase[j][k]);
			y[e][j] = v;
		}
	}
	for (int j = 0; j < AMB_JOINTS; j++) {
		double r = 0;
		for (int g = 0; g < AMB_GAITS; g++) {
			double sum = 0;
			if (gw[g] == 0)
				continue;
			for (int a = 0; a < n_axes; a++) {
				double u = (trait[a] + 50) / 100, lo = 0, hi = 0;
				for (int e = 0; e < n; e++) {
					if (ex[e].gait != g)
						continue;
					if (ex[e].axis_end[a] == 0)
						lo = y[e][j];
					else if (ex[e].axis_end[a] == 1)
						hi = y[e][j];
				}
				sum += (1 - u) * lo + u * hi;
			}
			r += gw[g] * sum / n_axes;
		}
		pose[j] = r;
	}
}

/* The thesis's amplitude/phase form of every example in the library. */
static void b5_table(const struct amb_motion_lib *lib, struct baseline_ex *bx)
{
	int n_axes = amb_motion_lib_axes(lib);
	for (int e = 0; e < amb_motion_lib_count(lib); e++) {
		const struct amb_example *ex = amb_motion_lib_get(lib, e);
		bx[e].gait = ex->gait;
		bx[e].harmonics = ex->harmonics;
		bx[e].period_s = ex->period_s;
		for (int a = 0; a < n_axes; a++) {
			const struct amb_trait *t =
			    amb_example_trait(ex, amb_motion_lib_axis_name(lib, a));
			bx[e].axis_end[a] = t ? t->high : -1;
		}
		for (int j = 0; j < AMB_JOINTS; j++) {
			bx[e].mean[j] = ex->joint[j].mean_deg;
			for (int k = 0; k < ex->harmonics; k++) {
				double a = ex->joint[j].cos_deg[k], b = ex->joint[j].sin_deg[k];
				bx[e].amp[j][k] = hypot(a, b);
				bx[e].phase[j][k] = atan2(-b, a);
			}
		}
	}
}

/* Time per pose of B.5 as written, the first trait alternating every frame. */
static double b5_ns(const struct baseline_ex *bx, int n, int n_axes, long frames, double *sink)
{
	double pose[AMB_JOINTS], trait[AMB_MAX_AXES] = {0};
	uint64_t t0 = bench_now_ns();
	for (long i = 0; i < frames; i++) {
		trait[0] = (i & 1) ? 40.0 : -40.0;
		baseline_pose(bx, n, n_axes, (double)i * DT_S, 0.5, trait, pose);
		*sink += pose[i & 15];
	}
	return (double)(bench_now_ns() - t0) / (double)frames;
}

/*
 * The second baseline: the thesis's weights (4.5.2) recomputed every frame,
 * only the examples with non-zero weight evaluated, each harmonic term with
 * its own sin/cos pair (gcc makes the pair one sincos call), all at the
 * synthesizer's common phase: the pose amb_synth_pose() gives, the plain way.
 */
struct competent {
	const struct amb_motion_lib *lib;
	int n, n_axes;
	int gait_n[AMB_GAITS], gait_ex[AMB_GAITS][64];
	int low[AMB_GAITS][AMB_MAX_AXES], high[AMB_GAITS][AMB_MAX_AXES]; /* example or -1 */
};

static void competent_init(struct competent *c, const struct amb_motion_lib *lib)
{
	c->lib = lib;
	c->n = amb_motion_lib_count(lib);
	c->n_axes = amb_motion_lib_axes(lib);
	for (int g = 0; g < AMB_GAITS; g++) {
		c->gait_n[g] = 0;
		for (int a = 0; a < AMB_MAX_AXES; a++)
			c->low[g][a] = c->high[g][a] = -1;
	}
	for (int e = 0; e < c->n; e++) {
		const struct amb_example *ex = amb_motion_lib_get(lib, e);
		c->gait_ex[ex->gait][c->gait_n[ex->gait]++] = e;
		for (int a = 0; a < c->n_axes; a++) {
			const struct amb_trait *t =
			    amb_example_trait(ex, amb_motion_lib_axis_name(lib, a));
			if (t && t->high)
				c->high[ex->gait][a] = e;
			else if (t)
				c->low[ex->gait][a] = e;
		}
	}
}

static void competent_pose(const struct competent *c, double gait, const double *trait,
			   double phase, double pose[AMB_JOINTS])
{
	double w[64] = {0}, gw[AMB_GAITS], x = 2.0 * M_PI * phase;
	gait_mix(gait, gw);
	for (int g = 0; g < AMB_GAITS; g++) {
		int active = 0;
		if (gw[g] == 0)
			continue;
		for (int a = 0; a < c->n_axes; a++)
			active += c->low[g][a] >= 0 && c->high[g][a] >= 0;
		if (!active)
			for (int i = 0; i < c->gait_n[g]; i++)
				w[c->gait_ex[g][i]] += gw[g] / c->gait_n[g];
		for (int a = 0; active && a < c->n_axes; a++) {
			double u = (trait[a] + 50) / 100;
			if (c->low[g][a] < 0 || c->high[g][a] < 0)
				continue;
			w[c->low[g][a]] += gw[g] * (1 - u) / active;
			w[c->high[g][a]] += gw[g] * u / active;
		}
	}
	for (int j = 0; j < AMB_JOINTS; j++)
		pose[j] = 0;
	for (int e = 0; e < c->n; e++) {
		const struct amb_example *ex = amb_motion_lib_get(c->lib, e);
		double y[AMB_JOINTS];
		if (w[e] == 0)
			continue;
		for (int j = 0; j < AMB_JOINTS; j++)
			y[j] = ex->joint[j].mean_deg;
		for (int k = 0; k < ex->harmonics; k++) {
			double cs = cos((k + 1) * x), sn = sin((k + 1) * x);
			for (int j = 0; j < AMB_JOINTS; j++)
				y[j] += ex->joint[j].cos_deg[k] * cs + ex->joint[j].sin_deg[k] * sn;
		}
		for (int j = 0; j < AMB_JOINTS; j++)
			pose[j] += w[e] * y[j];
	}
}

/* The synthesizer's parameters and pose, frame by frame, for the second baseline to replay. */
struct trace_frame {
	double gait, phase, trait[AMB_MAX_AXES], pose[AMB_JOINTS];
};

/* Run a fresh synthesizer for TRACE frames (changing: a new weight target every frame). */
static int record_trace(const struct amb_motion_lib *lib, double gait, int changing,
			struct trace_frame *tr, struct amb_diag *d)
{
	struct amb_synth *s = amb_synth_new(lib, d);
	int n_axes = amb_motion_lib_axes(lib), weight;
	if (!s)
		return -1;
	weight = amb_synth_param_find(s, "weight");
	amb_synth_init_param(s, AMB_P_GAIT, gait);
	for (long i = 0; i < TRACE; i++) {
		if (changing)
			amb_synth_set(s, weight, (i & 1) ? 40.0 : -40.0, 0.2);
		amb_synth_advance(s, DT_S);
		amb_synth_pose(s, tr[i].pose);
		tr[i].gait = amb_synth_get(s, AMB_P_GAIT);
		tr[i].phase = amb_synth_phase(s);
		for (int a = 0; a < n_axes; a++)
			tr[i].trait[a] = amb_synth_get(s, AMB_P_TRAIT + a);
	}
	amb_synth_free(s);
	return 0;
}

/* Largest difference, in degrees, between the second baseline and amb_synth over a trace. */
static double competent_disagreement(const struct competent *c, const struct trace_frame *tr)
{
	double worst = 0, pose[AMB_JOINTS];
	for (long i = 0; i < TRACE; i++) {
		competent_pose(c, tr[i].gait, tr[i].trait, tr[i].phase, pose);
		for (int j = 0; j < AMB_JOINTS; j++)
			worst = fmax(worst, fabs(pose[j] - tr[i].pose[j]));
	}
	return worst;
}

/* Time per pose of the second baseline replaying a trace for frames frames. */
static double competent_ns(const struct competent *c, const struct trace_frame *tr, long frames,
			   double *sink)
{
	double pose[AMB_JOINTS];
	uint64_t t0 = bench_now_ns();
	for (long i = 0; i < frames; i++) {
		const struct trace_frame *f = &tr[i % TRACE];
		competent_pose(c, f->gait, f->trait, f->phase, pose);
		*sink += pose[i & 15];
	}
	return (double)(bench_now_ns() - t0) / (double)frames;
}

/*
 * Time per pose of the synthesizer: advance and pose every frame, with a new
 * target for parameter weight every frame (the blend redone each time), or
 * fixed parameters when weight < 0.
 */
static double synth_ns(struct amb_synth *s, long frames, int weight, double *sink)
{
	double pose[AMB_JOINTS];
	uint64_t t0 = bench_now_ns();
	for (long i = 0; i < frames; i++) {
		if (weight >= 0)
			amb_synth_set(s, weight, (i & 1) ? 40.0 : -40.0, 0.2);
		amb_synth_advance(s, DT_S);
		amb_synth_pose(s, pose);
		*sink += pose[i & 15];
	}
	return (double)(bench_now_ns() - t0) / (double)frames;
}

int bench_core(struct bench_report *r, int quick)
{
	struct amb_motion_lib *lib = amb_motion_lib_new();
	struct amb_diag d = { 0 };
	struct amb_synth *s = NULL;
	struct baseline_ex *bx = NULL;
	struct trace_frame *trace_fixed = NULL, *trace_changing = NULL;
	struct competent comp;
	const char *dir = cli_data_path("motions");
	long frames = quick ? 20000 : 400000;
	double sink = 0;
	double fixed_ns, changing_ns, base_ns, run_ns, comp_fixed_ns, comp_changing_ns, disagree;
	int n, n_axes, weight, rc = -1;

	if (!lib || !dir || amb_motion_lib_load_dir(lib, dir, &d) < 0 || !(s = amb_synth_new(lib, &d))) {
		if (d.msg[0])
			cli_diag(&d);
		else
			cli_error("bench: the shipped motion library was not found");
		goto out;
	}
	n = amb_motion_lib_count(lib);
	n_axes = amb_motion_lib_axes(lib);
	weight = amb_synth_param_find(s, "weight");
	bx = calloc((size_t)n, sizeof *bx);
	if (!bx || n > 64 || n_axes < 1 || weight < 0) {
		cli_error("bench: needs a library with a weight axis and at most 64 examples");
		goto out;
	}
	b5_table(lib, bx);
	amb_synth_init_param(s, AMB_P_GAIT, 0.5);

	/* The second baseline is a fair competitor only if it computes the same poses. */
	competent_init(&comp, lib);
	trace_fixed = malloc(TRACE * sizeof *trace_fixed);
	trace_changing = malloc(TRACE * sizeof *trace_changing);
	if (!trace_fixed || !trace_changing || record_trace(lib, 0.5, 0, trace_fixed, &d) < 0 ||
	    record_trace(lib, 0.5, 1, trace_changing, &d) < 0) {
		cli_error("bench: cannot record the synthesizer's poses: %s", strerror(errno));
		goto out;
	}
	disagree = fmax(competent_disagreement(&comp, trace_fixed),
			competent_disagreement(&comp, trace_changing));
	if (!(disagree <= AGREE_DEG)) {
		cli_error("bench: the competent baseline differs from the synthesizer by %g deg",
			  disagree);
		goto out;
	}

	fixed_ns = synth_ns(s, frames, -1, &sink);
	/* A pure gallop: the most harmonics in the shipped library. */
	{
		struct amb_synth *gallop = amb_synth_new(lib, &d);
		if (!gallop) {
			cli_diag(&d);
			goto out;
		}
		amb_synth_init_param(gallop, AMB_P_GAIT, 2.0);
		run_ns = synth_ns(gallop, frames, -1, &sink);
		amb_synth_free(gallop);
	}
	changing_ns = synth_ns(s, frames, weight, &sink);

	base_ns = b5_ns(bx, n, n_axes, frames / 20, &sink);

	comp_fixed_ns = competent_ns(&comp, trace_fixed, frames / 4, &sink);
	comp_changing_ns = competent_ns(&comp, trace_changing, frames / 4, &sink);

	bench_add(r, "pose_ns_fixed", fixed_ns, "ns", "pose, 16 joints, fixed parameters (walk-trot blend)");
	bench_add(r, "pose_ns_fixed_run", run_ns, "ns", "pose, 16 joints, fixed parameters (pure run)");
	bench_add(r, "pose_ns_changing", changing_ns, "ns", "pose, 16 joints, parameters changing every frame");
	bench_add(r, "baseline_ns", base_ns, "ns", "baseline: thesis B.5 formula, every example every frame");
	bench_add(r, "speedup_changing", base_ns / changing_ns, "x", "speed-up over the baseline, changing parameters");
	bench_add(r, "speedup_fixed", base_ns / fixed_ns, "x", "speed-up over the baseline, fixed parameters");
	bench_add(r, "competent_ns_fixed", comp_fixed_ns, "ns",
		  "competent baseline: non-zero weights, sincos per term, fixed");
	bench_add(r, "competent_ns_changing", comp_changing_ns, "ns",
		  "competent baseline: parameters changing every frame");
	bench_add(r, "competent_max_diff_deg", disagree, "deg",
		  "competent baseline: largest difference from amb_synth's pose");
	bench_add(r, "speedup_changing_competent", comp_changing_ns / changing_ns, "x",
		  "speed-up over the competent baseline, changing parameters");
	bench_add(r, "speedup_fixed_competent", comp_fixed_ns / fixed_ns, "x",
		  "speed-up over the competent baseline, fixed parameters");
	bench_add(r, "core_examples", n, "", "examples in the library");
	if (sink == 12345.678) /* keeps the loops from being optimised away */
		cli_error("unlikely");
	rc = 0;
out:
	free(trace_fixed);
	free(trace_changing);
	free(bx);
	amb_synth_free(s);
	amb_motion_lib_free(lib);
	return rc;
}
