/* SPDX-License-Identifier: MIT */
#include "shapeopt.h"

#include "cli.h"
#include "ambler/retarget.h"
#include "ambler/text.h"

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

/* Same skeleton: retargeting onto it would only add the refit's residual. */
static int same_skeleton(const struct amb_shape *a, const struct amb_shape *b)
{
	return !memcmp(a->leg, b->leg, sizeof a->leg);
}

int shapeopt_retarget(struct amb_motion_lib **lib, const struct amb_shape *to)
{
	int n = amb_motion_lib_count(*lib), n_src = 0, rc = 0;
	struct amb_shape *src = calloc((size_t)n + 1, sizeof *src);
	const struct amb_shape **from = calloc((size_t)n + 1, sizeof *from);
	struct amb_diag d = {0};

	if (!src || !from) {
		cli_error("out of memory");
		rc = CLI_EXIT_FAIL;
		goto out;
	}
	for (int i = 0; i < n; i++) {
		const struct amb_example *ex = amb_motion_lib_get(*lib, i);
		int k;
		if (!ex->made_on[0])
			continue;
		for (k = 0; k < n_src; k++)
			if (!strcmp(src[k].name, ex->made_on))
				break;
		if (k == n_src) {
			const char *dir = cli_data_path("shapes");
			char path[4096];
			FILE *f = NULL;
			if (dir) {
				snprintf(path, sizeof path, "%s/%s.shape", dir, ex->made_on);
				f = fopen(path, "r");
			}
			if (!f) {
				cli_error("the %s %s example (%s) was made on shape '%s', which is not a "
					  "shipped preset (see 'ambler shape list'); give --raw to play "
					  "it as recorded",
					  ex->n_traits ? ex->traits[0].label : "", amb_gait_name(ex->gait),
					  ex->source, ex->made_on);
				rc = CLI_EXIT_DATA;
				goto out;
			}
			fclose(f);
			rc = shapeopt_load(ex->made_on, &src[k]);
			if (rc)
				goto out;
			/* found by the name the example gives, whatever the file calls itself */
			snprintf(src[k].name, sizeof src[k].name, "%s", ex->made_on);
			n_src++;
		}
		if (!same_skeleton(&src[k], to))
			from[i] = &src[k];
	}
	struct amb_motion_lib *re = amb_motion_lib_retarget(*lib, from, to, NULL, &d);
	if (!re) {
		cli_diag(&d);
		rc = CLI_EXIT_DATA;
		goto out;
	}
	amb_motion_lib_free(*lib);
	*lib = re;
out:
	free(src);
	free(from);
	return rc;
}

int shapeopt_save(const struct amb_shape *s, const char *path)
{
	if (amb_shape_save(s, path) < 0) {
		cli_error("cannot write %s: %s", path, strerror(errno));
		return errno == ENOMEM ? CLI_EXIT_FAIL : CLI_EXIT_IO;
	}
	return 0;
}
