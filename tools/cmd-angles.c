/* SPDX-License-Identifier: MIT */
/* ambler angles: the synthesizer's joint angles over time, as CSV or a table. */
#include "cli.h"
#include "commands.h"
#include "gaitopts.h"
#include "svgplot.h"

#include <errno.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void help(void)
{
	printf("usage: ambler angles [OPTIONS]\n\n"
	       "Print one row per time step: t_s, then the 16 joint angles in degrees\n"
	       "(lf.shoulder .. lh.fetlock, then rf.* and rh.*), relative to the neutral pose.\n\n"
	       "  --from T          first time, seconds (default 0; at most 1e6)\n"
	       "  --to T            last time, seconds (default 2; at most 1e6)\n"
	       "  --step DT         time step, seconds (default 0.01; at most 10^7 rows)\n"
	       "  --format csv|table\n"
	       "  --plot FILE.svg   also draw the joint curves as an SVG chart\n"
	       "  -h, --help\n\n" GAITOPTS_HELP GAITOPTS_SHAPE_HELP);
}

int cmd_angles(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "from", required_argument, NULL, 'f' }, { "to", required_argument, NULL, 't' },
		{ "step", required_argument, NULL, 's' }, { "format", required_argument, NULL, 'F' },
		{ "plot", required_argument, NULL, 'p' }, CLI_OPT_HELP,
		GAITOPTS_LONG, GAITOPTS_SHAPE_LONG, { NULL, 0, NULL, 0 },
	};
	struct cli_opts cl = { .longopts = longopts, .help = help };
	struct gait_opts g;
	double from = 0.0, to = 2.0, step = 0.01, pose[AMB_JOINTS];
	int table = 0, opt, rc;
	const char *plot = NULL, *step_arg = "0.01";
	double *curve = NULL; /* [rows][1 + AMB_JOINTS] for the plot */
	long rows;

	gaitopts_init(&g);
	while ((opt = gaitopts_getopt(&g, argc, argv, &cl)) > 0) {
		switch (opt) {
		case 'f':
			if (amb_parse_double(optarg, &from) < 0 || from < 0 || from > CLI_MAX_GAIT_TIME_S)
				return cli_usage_error("--from: expected seconds in 0 .. 1e6");
			break;
		case 't':
			if (amb_parse_double(optarg, &to) < 0 || to < 0 || to > CLI_MAX_GAIT_TIME_S)
				return cli_usage_error("--to: expected seconds in 0 .. 1e6");
			break;
		case 's':
			if (amb_parse_double(optarg, &step) < 0 || !(step > 0))
				return cli_usage_error("--step: expected seconds > 0");
			step_arg = optarg;
			break;
		case 'F':
			if (!strcmp(optarg, "table"))
				table = 1;
			else if (strcmp(optarg, "csv"))
				return cli_usage_error("--format: expected csv or table");
			break;
		case 'p':
			plot = optarg;
			break;
		}
	}
	if (opt < 0)
		return cl.status;
	if (to < from)
		return cli_usage_error("--to must not be before --from");
	/* counted as a double: a tiny step must not overflow the row count */
	{
		double n = floor((to - from) / step + 1e-9) + 1;
		if (!(n <= CLI_MAX_ROWS))
			return cli_usage_error("--step %s: %.3g rows from %g to %g s, more than 10^7; "
					       "use a larger --step", step_arg, n, from, to);
		rows = (long)n;
	}
	rc = gaitopts_build(&g);
	if (rc) {
		gaitopts_free(&g);
		return rc;
	}
	if (plot && !(curve = malloc(sizeof *curve * (size_t)rows * (1 + AMB_JOINTS)))) {
		cli_error("out of memory for the plot");
		gaitopts_free(&g);
		return CLI_EXIT_FAIL;
	}
	printf(table ? "%9s" : "%s", "t_s");
	for (int j = 0; j < AMB_JOINTS; j++)
		printf(table ? " %11s" : ",%s", amb_joint_name(j));
	putchar('\n');
	for (long i = 0; i < rows; i++) {
		double t = from + (double)i * step;
		if (gaitopts_run_to(&g, t) < 0) {
			free(curve);
			gaitopts_free(&g);
			return CLI_EXIT_USAGE;
		}
		amb_synth_pose(g.synth, pose);
		printf(table ? "%9.4f" : "%.9g", t);
		for (int j = 0; j < AMB_JOINTS; j++)
			printf(table ? " %11.4f" : ",%.9f", pose[j]);
		putchar('\n');
		if (curve) {
			curve[(size_t)i] = t;
			for (int j = 0; j < AMB_JOINTS; j++)
				curve[(size_t)rows * (size_t)(1 + j) + (size_t)i] = pose[j];
		}
	}
	rc = CLI_EXIT_OK;
	if (fflush(stdout) != 0) {
		cli_error("writing the output failed");
		rc = CLI_EXIT_IO;
	}
	if (curve) {
		static const char *const colour[AMB_SIDE_JOINTS] = { "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
								     "#9467bd", "#8c564b", "#e377c2", "#17becf" };
		struct svgplot *p = svgplot_new("Joint angles", "time", "s", "angle", "deg");
		int ok = p != NULL;
		for (int j = 0; ok && j < AMB_JOINTS; j++) {
			int sidx = svgplot_add(p, amb_joint_name(j), curve, curve + (size_t)rows * (size_t)(1 + j), (int)rows);
			ok = sidx >= 0;
			/* one colour per joint, right side dashed */
			if (ok)
				svgplot_style(p, sidx, colour[j % AMB_SIDE_JOINTS], j >= AMB_SIDE_JOINTS);
		}
		if (!ok || svgplot_write(p, plot) < 0) {
			cli_error("%s: %s", plot, strerror(errno));
			rc = CLI_EXIT_IO;
		}
		svgplot_free(p);
		free(curve);
	}
	gaitopts_free(&g);
	return rc;
}
