/* SPDX-License-Identifier: MIT */
#include "shapeopt.h"

#include "cli.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int is_path(const char *arg)
{
	size_t n = strlen(arg);
	return strchr(arg, '/') || (n > 6 && strcmp(arg + n - 6, ".shape") == 0);
}

int shapeopt_load(const char *arg, struct amb_shape *s)
{
	struct amb_diag d = {0};
	char path[4096];
	if (!arg || !*arg) {
		return cli_usage_error("no shape given");
	}
	if (is_path(arg)) {
		snprintf(path, sizeof path, "%s", arg);
	} else {
		const char *dir = cli_data_path("shapes");
		if (strspn(arg,
			   "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
		    strlen(arg)) {
			return cli_usage_error("'%s' is neither a shape file nor a preset name", arg);
		}
		if (!dir) {
			cli_error(
			    "the shipped shapes (data/shapes) are not installed; give a file");
			return CLI_EXIT_DATA;
		}
		snprintf(path, sizeof path, "%s/%s.shape", dir, arg);
		FILE *f = fopen(path, "r");
		if (!f) {
			return cli_usage_error("unknown shape preset '%s' (see 'ambler shape list')", arg);
		}
		fclose(f);
	}
	if (amb_shape_load(path, s, &d) < 0) {
		cli_diag(&d);
		return CLI_EXIT_DATA;
	}
	return 0;
}

int shapeopt_save(const struct amb_shape *s, const char *path)
{
	if (amb_shape_save(s, path) < 0) {
		cli_error("cannot write %s: %s", path, strerror(errno));
		return errno == ENOMEM ? CLI_EXIT_FAIL : CLI_EXIT_IO;
	}
	return 0;
}
