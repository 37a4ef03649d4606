/* SPDX-License-Identifier: MIT */
/* The ROS 2 bridge when ambler is built without Cyclone DDS: it says so. */
#include "ambler/options.h"

#if !AMBLER_HAVE_ROS2
#include "ambler/ros2.h"

#include <errno.h>

struct amb_ros2 *amb_ros2_open(const struct amb_ros2_config *c, const struct amb_puppet *p,
			       struct amb_diag *d)
{
	(void)c;
	(void)p;
	amb_diag_set(d, NULL, 0, AMB_ENOTSUP, "ROS 2 bridge %s", AMBLER_ROS2_INFO);
	return NULL;
}

void amb_ros2_close(struct amb_ros2 *b)
{
	(void)b;
}

/* No bridge is ever opened, so the loop's side is never reached. */
void amb_ros2_cycle(struct amb_ros2 *b, double t_s, const struct amb_loop_status *st)
{
	(void)b;
	(void)t_s;
	(void)st;
}

void amb_ros2_event(struct amb_ros2 *b, const struct amb_event *ev)
{
	(void)b;
	(void)ev;
}

int amb_ros2_take(struct amb_ros2 *b, struct amb_ros2_param *out)
{
	(void)b;
	(void)out;
	return 0;
}

void amb_ros2_refuse(struct amb_ros2 *b, const struct amb_ros2_param *p, const char *why)
{
	(void)b;
	(void)p;
	(void)why;
}

unsigned long amb_ros2_dropped(const struct amb_ros2 *b)
{
	(void)b;
	return 0;
}

const char *amb_ros2_build_info(void)
{
	return AMBLER_ROS2_INFO;
}
#else
/* Built with Cyclone DDS: src/hw/ros2.c is the bridge. */
typedef int amb_ros2_none_unused;
#endif
