/* SPDX-License-Identifier: MIT */
#include "bvhopt.h"

#include "cli.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int bvhopt_map(const char *path, struct amb_bvh_map *m)
{
	struct amb_diag d = {0};
	char shipped[4096];
	if (!path) {
		const char *dir = cli_data_path("maps");
		if (!dir) {
			cli_error("the shipped maps (data/maps) are not installed; give --map");
			return CLI_EXIT_DATA;
		}
		snprintf(shipped, sizeof shipped, "%s/quadruped.map", dir);
		path = shipped;
	}
	if (amb_bvh_map_load(path, m, &d) < 0) {
		cli_diag(&d);
		return CLI_EXIT_DATA;
	}
	return 0;
}

/* "A:B" -> [a, b) within 0..frames. */
static int parse_range(const char *s, int frames, long *a, long *b)
{
	char buf[64], *colon;
	if (!s || !*s) {
		*a = 0;
		*b = frames;
		return 0;
	}
	if (strlen(s) >= sizeof buf)
		return -1;
	snprintf(buf, sizeof buf, "%s", s);
	colon = strchr(buf, ':');
	if (!colon)
		return -1;
	*colon = '\0';
	if (amb_parse_long(buf, a) < 0 || amb_parse_long(colon + 1, b) < 0)
		return -1;
	return 0;
}

int bvhopt_samples(const char *bvh_path, const char *frames, const char *map_path, double **t_s,
		   double **deg, int have[AMB_JOINTS], int *n)
{
	struct amb_diag d = {0};
	struct amb_bvh_map map;
	struct amb_bvh *b;
	long a, e;
	int rc = bvhopt_map(map_path, &map);
	if (rc)
		return rc;
	b = amb_bvh_load(bvh_path, &d);
	if (!b) {
		cli_diag(&d);
		return CLI_EXIT_DATA;
	}
	if (!frames && amb_bvh_frames(b) < 2) {
		cli_error("%s: %d frame%s of motion; a fit needs at least 2", bvh_path, amb_bvh_frames(b),
			  amb_bvh_frames(b) == 1 ? "" : "s");
		amb_bvh_free(b);
		return CLI_EXIT_DATA;
	}
	if (parse_range(frames, amb_bvh_frames(b), &a, &e) < 0 || a < 0 || e > amb_bvh_frames(b) ||
	    e - a < 2) {
		rc = amb_bvh_frames(b);
		amb_bvh_free(b);
		return cli_usage_error("--frames '%s': expected A:B, 0 <= A < B <= %d (frames A .. B-1), "
				       "at least 2 frames",
				       frames ? frames : "", rc);
	}
	*n = (int)(e - a);
	*t_s = malloc((size_t)*n * sizeof **t_s);
	*deg = malloc((size_t)*n * AMB_JOINTS * sizeof **deg);
	if (!*t_s || !*deg) {
		free(*t_s);
		free(*deg);
		amb_bvh_free(b);
		cli_error("out of memory");
		return CLI_EXIT_FAIL;
	}
	for (int i = 0; i < *n; i++) {
		(*t_s)[i] = i * amb_bvh_frame_time_s(b);
		amb_bvh_angles(b, &map, (int)a + i, *deg + (size_t)i * AMB_JOINTS, have);
	}
	for (int j = 0; j < AMB_JOINTS; j++)
		if (!have[j])
			fprintf(
			    stderr,
			    "%s: %s: the capture lacks it (map or BVH); left at the neutral pose\n",
			    cli_prog, amb_joint_name(j));
	amb_bvh_free(b);
	return 0;
}
