/* SPDX-License-Identifier: MIT */
#include "ros2opt.h"

#include "cli.h"

#include "ambler/text.h"

#include <errno.h>
#include <stdlib.h>

int run_ros2_open(const struct amb_puppet *p, double period_s, struct amb_ros2 **out)
{
	struct amb_ros2_config c = {0};
	struct amb_diag d = {0};
	const char *env = getenv("ROS_DOMAIN_ID");
	if (p->ros2.domain_line) {
		c.domain_id = p->ros2.domain_id;
	} else if (env && *env) {
		/* as ROS 2 reads it: a domain id, nothing else */
		long id;
		if (amb_parse_long(env, &id) < 0 || id < 0 || id > AMB_ROS2_DOMAIN_MAX) {
			cli_error("ROS_DOMAIN_ID: '%s' is no domain id (0..%d)", env,
				  AMB_ROS2_DOMAIN_MAX);
			return CLI_EXIT_USAGE;
		}
		c.domain_id = (int)id;
	}
	c.joint_states_hz =
	    p->ros2.joint_states_hz > 0 ? p->ros2.joint_states_hz : RUN_ROS2_JOINT_STATES_HZ;
	if (c.joint_states_hz > 1.0 / period_s)
		c.joint_states_hz = 1.0 / period_s; /* one joint state a cycle at most */
	*out = amb_ros2_open(&c, p, &d);
	if (!*out) {
		int err = errno;
		cli_diag(&d);
		return err == AMB_ENOTSUP ? CLI_EXIT_USAGE : CLI_EXIT_IO;
	}
	return 0;
}
