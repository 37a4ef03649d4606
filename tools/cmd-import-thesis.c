/* SPDX-License-Identifier: MIT */
/* ambler import-thesis: a thesis-format motion file -> a native example. */
#include "cli.h"
#include "commands.h"

#include "ambler/thesis.h"
#include "ambler/text.h"

#include <errno.h>
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

static void help(void)
{
	printf("usage: ambler import-thesis --gait G --trait T[,T...] FILE -o OUT\n\n"
	       "Convert a motion file in the thesis's format (gaitSpeed, sideShift, per joint\n"
	       "amp, phase, bias_init, t_shift, bias_fix, scalar_fix, Ts) into a native example.\n"
	       "Joint blocks map in file order to shoulder, elbow, carpus, fetlock, hip, stifle,\n"
	       "hock, fetlock; the right side is the left shifted by sideShift.\n\n"
	       "  --gait walk|trot|run\n"
	       "  --trait T[,T...]         light, heavy, young, old, or AXIS=LABEL:low|high\n"
	       "  --npts N                 the thesis's Npts (default gaitSpeed/(24 Ts), the only\n"
	       "                           value under which the example repeats every stride)\n"
	       "  --shoulder-blade-offset DEG   as the thesis's shldBladeOffset (default 0)\n"
	       "  -o, --output OUT\n"
	       "  -h, --help\n");
}

int cmd_import_thesis(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "gait", required_argument, NULL, 'g' },  { "trait", required_argument, NULL, 't' },
		{ "npts", required_argument, NULL, 'n' },  { "shoulder-blade-offset", required_argument, NULL, 'b' },
		{ "output", required_argument, NULL, 'o' }, CLI_OPT_HELP,
		{ NULL, 0, NULL, 0 },
	};
	struct cli_opts cl = { .shortopts = "o:h", .longopts = longopts, .help = help, .operands = 1,
			       .operand = "thesis motion FILE" };
	struct amb_thesis_opts o = { .gait = -1 };
	struct amb_diag d = { 0 };
	struct amb_example ex;
	const char *out = NULL;
	double rms = 0;
	size_t len;
	char *text;
	int opt, rc;

	while ((opt = cli_getopt(argc, argv, &cl)) > 0) {
		switch (opt) {
		case 'g':
			if (cli_parse_gait(optarg, &o.gait))
				return CLI_EXIT_USAGE;
			break;
		case 't':
			if (cli_parse_traits(optarg, o.traits, &o.n_traits) < 0)
				return CLI_EXIT_USAGE;
			break;
		case 'n':
			if (amb_parse_double(optarg, &o.npts) < 0 || !(o.npts > 0))
				return cli_usage_error("--npts: expected a positive number");
			break;
		case 'b':
			if (amb_parse_double(optarg, &o.shoulder_blade_offset_deg) < 0)
				return cli_usage_error("--shoulder-blade-offset: expected degrees");
			break;
		case 'o':
			out = optarg;
			break;
		}
	}
	if (opt < 0)
		return cl.status;
	if (o.gait < 0 || !out)
		return cli_usage_error("--gait and -o are required");
	text = amb_read_file(argv[optind], &len);
	if (!text) {
		cli_error("%s: %s", argv[optind], strerror(errno));
		return CLI_EXIT_DATA;
	}
	rc = amb_thesis_parse(text, len, argv[optind], &o, &ex, &rms, &d);
	free(text);
	if (rc < 0) {
		cli_diag(&d);
		return CLI_EXIT_DATA;
	}
	if (rms > 0)
		fprintf(stderr, "%s: joints not cyclic per stride (--npts) or with more than %d components "
				"were refitted; worst RMS %.4f deg\n",
			cli_prog, AMB_MAX_HARMONICS, rms);
	return cli_save_example(&ex, argv[optind], out);
}
