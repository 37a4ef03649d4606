/* SPDX-License-Identifier: MIT */
/*
 * Gait parameter options shared by every command that plays a gait
 * (angles, analyze, render, run): the motion library, starting parameters,
 * and timed changes. A command appends GAITOPTS_LONG to its getopt_long
 * table and passes unknown options to gaitopts_option().
 */
#ifndef AMBLER_GAITOPTS_H
#define AMBLER_GAITOPTS_H

#include "ambler/synth.h"

#include <getopt.h>
#include <stdio.h>

#define GAITOPTS_MAX 32

enum {
	GO_MOTIONS = 0x1000, GO_GAIT, GO_WEIGHT, GO_AGE, GO_TRAIT, GO_SPEED, GO_PERIOD_WALK,
	GO_PERIOD_TROT, GO_PERIOD_RUN, GO_SPEED_MULT, GO_CHANGE, GO_RAMP, GO_SPEED_MPS, GO_SHAPE,
	GO_END /* one past the last */
};

#define GAITOPTS_LONG                                                                              \
	{ "motions", required_argument, NULL, GO_MOTIONS },                                        \
	{ "gait", required_argument, NULL, GO_GAIT },                                              \
	{ "weight", required_argument, NULL, GO_WEIGHT },                                          \
	{ "age", required_argument, NULL, GO_AGE },                                                \
	{ "trait", required_argument, NULL, GO_TRAIT },                                            \
	{ "speed", required_argument, NULL, GO_SPEED },                                            \
	{ "period-walk", required_argument, NULL, GO_PERIOD_WALK },                                \
	{ "period-trot", required_argument, NULL, GO_PERIOD_TROT },                                \
	{ "period-run", required_argument, NULL, GO_PERIOD_RUN },                                  \
	{ "speed-multiplier", required_argument, NULL, GO_SPEED_MULT },                            \
	{ "change", required_argument, NULL, GO_CHANGE },                                          \
	{ "ramp", required_argument, NULL, GO_RAMP },                                              \
	{ "speed-mps", required_argument, NULL, GO_SPEED_MPS }

/* For a command without a shape of its own (angles, run): --shape gives the
 * creature's size for --speed-mps. */
#define GAITOPTS_SHAPE_LONG { "shape", required_argument, NULL, GO_SHAPE }
#define GAITOPTS_SHAPE_HELP                                                                        \
	"  --shape S                the creature (shipped preset or shape file) whose size\n"      \
	"                           sets the gait for --speed-mps\n"

/* Help text for the options above. */
#define GAITOPTS_HELP                                                                              \
	"Gait parameters:\n"                                                                       \
	"  --motions DIR            motion library (default: the shipped one)\n"                  \
	"  --gait walk|trot|run|G   gait type, G in 0..2 (0 walk, 1 trot, 2 run)\n"               \
	"  --weight W               -50 (light) .. 50 (heavy), default 0\n"                        \
	"  --age A                  -50 (young) .. 50 (old), default 0\n"                          \
	"  --trait AXIS=V           any other trait axis of the library, -50 .. 50\n"              \
	"  --speed auto|locked      period from the traits, or the locked periods below\n"        \
	"  --period-walk S          locked walk stride period, seconds (also -trot, -run)\n"      \
	"  --speed-multiplier X     divides the stride period (default 1)\n"                       \
	"  --change T:NAME=VALUE[/RAMP_S]\n"                                                       \
	"                           at time T, move parameter NAME to VALUE over RAMP_S\n"        \
	"                           (NAME: gait, weight, age, speed, speed-multiplier, ...)\n"    \
	"  --ramp S                 default transition time of a change (0.5; at least 0.1)\n"   \
	"  --speed-mps V            body speed, m/s: the gait and stride period for the\n"       \
	"                           creature's size (Froude number; needs the shape); also\n"    \
	"                           --change T:speed-mps=V\n"

struct gait_setting {
	char name[AMB_NAME_MAX];
	char value[32];
	char origin[320];      /* where it came from ("file:line: preset P"), "" for the command line */
	double time_s, ramp_s; /* changes only */
	int seq;               /* changes only: order given */
};

struct gait_opts {
	const char *motions_dir;
	int n_init, n_change;
	struct gait_setting init[GAITOPTS_MAX];
	struct gait_setting change[GAITOPTS_MAX]; /* sorted by time once built */
	double default_ramp_s;
	int next_change;
	char origin[320];       /* given to the settings added from now on */
	const char *shape_arg;  /* --shape of a command without its own (GAITOPTS_SHAPE_LONG) */
	double hip_m;           /* the creature's hip height for --speed-mps; 0 unknown */
	int speed_gait;         /* gait the last speed-mps chose (hysteresis), -1 none yet */
	struct amb_motion_lib *lib;
	struct amb_synth *synth;
};

void gaitopts_init(struct gait_opts *g);
/* Handle one getopt result: 1 if it was a gait option, 0 if not ours,
 * -1 on a bad value (message printed). */
int gaitopts_option(struct gait_opts *g, int opt, const char *arg);
/* cli_getopt() that takes the gait options itself: returns only the
 * command's own, or 0 or -1 as cli_getopt() (o->status CLI_EXIT_USAGE after a
 * bad gait option). */
struct cli_opts;
int gaitopts_getopt(struct gait_opts *g, int argc, char **argv, struct cli_opts *o);
/* Settings added from now on came from origin (e.g. "horse.yaml:38: preset
 * walk"): their errors name it and count as bad input files. NULL: the
 * command line again. */
void gaitopts_origin(struct gait_opts *g, const char *origin);
/* The creature whose size --speed-mps uses (a command with its own --shape
 * calls this before gaitopts_build()). */
struct amb_shape;
void gaitopts_size(struct gait_opts *g, const struct amb_shape *shape);
/* Load the library and make the synthesizer with the starting parameters.
 * Returns a CLI exit code (0 on success; messages printed). */
int gaitopts_build(struct gait_opts *g);
/* Advance the synthesizer to time t_s, applying every change whose time is
 * passed exactly at that time. Returns -1 (message printed) if a change is
 * invalid. */
int gaitopts_run_to(struct gait_opts *g, double t_s);
void gaitopts_free(struct gait_opts *g);

#endif
