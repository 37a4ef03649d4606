/* SPDX-License-Identifier: MIT */
/**
 * @file ros2.h
 * @brief A bridge into a ROS 2 graph over DDS (Cyclone DDS), with ROS 2's
 *        own message types and topic names, and no ROS installed.
 *
 * Published: `/joint_states` and `/ambler/joint_goals`
 * (sensor_msgs/msg/JointState: servo labels, present or goal positions in
 * radians) at a set rate, and `/diagnostics`
 * (diagnostic_msgs/msg/DiagnosticArray: one status per servo, one for the
 * run, one for refused parameter values) at 1 Hz and whenever a value is
 * refused. Subscribed: std_msgs/msg/Float64 on `/ambler/gait`,
 * `/ambler/weight`, `/ambler/age`, `/ambler/speed_multiplier`, and
 * std_msgs/msg/String on `/ambler/preset`. docs/ros2.md has the details.
 *
 * Threads: amb_ros2_open() starts a thread of its own (of ordinary
 * priority: call it before the loop asks for real-time priority) that does
 * every DDS call. The loop's side, amb_ros2_cycle(), amb_ros2_event(),
 * amb_ros2_take() and amb_ros2_refuse(), only moves fixed-size records
 * through single-producer, single-consumer rings: it never waits, never
 * allocates and never calls into DDS. Call those four from one thread.
 *
 * Built only when Cyclone DDS is found; without it amb_ros2_open() fails
 * with AMB_ENOTSUP.
 */
#ifndef AMBLER_ROS2_H
#define AMBLER_ROS2_H

#include "ambler/events.h"
#include "ambler/loop.h"
#include "ambler/puppet.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Highest ROS domain id (ROS 2 allows 0..232). */
#define AMB_ROS2_DOMAIN_MAX 232

struct amb_ros2_config {
	int domain_id;		/**< ROS domain id, 0..AMB_ROS2_DOMAIN_MAX (the DDS domain) */
	double joint_states_hz; /**< rate of /joint_states and /ambler/joint_goals, loop time */
};

/** A gait parameter value received from the ROS 2 graph. */
struct amb_ros2_param {
	char topic[32];		 /**< e.g. "/ambler/weight" */
	char name[AMB_NAME_MAX]; /**< the parameter: "gait", "weight", "age",
				      "speed-multiplier", or "preset" */
	int is_text;		 /**< 1: text holds the value (a preset name) */
	double value;
	char text[AMB_NAME_MAX]; /**< a longer name is cut; it then names no preset */
};

struct amb_ros2;

/**
 * Join domain c->domain_id and start the bridge's thread. The puppet is
 * copied. @return NULL with errno (d filled): AMB_ENOTSUP when built
 * without Cyclone DDS, EINVAL for a bad config, EIO when DDS refused.
 */
AMB_API struct amb_ros2 *amb_ros2_open(const struct amb_ros2_config *c, const struct amb_puppet *p,
				       struct amb_diag *d);
/** Publish what is handed over, stop the thread, leave the domain. NULL is fine. */
AMB_API void amb_ros2_close(struct amb_ros2 *b);

/**
 * Loop side, after each cycle at loop time t_s: hands the positions over
 * when the next joint state is due, and the servo and run status once a
 * second. Present positions not read this cycle keep their last value.
 */
AMB_API void amb_ros2_cycle(struct amb_ros2 *b, double t_s, const struct amb_loop_status *st);
/** Loop side: a loop event, for the servo and run status on /diagnostics. */
AMB_API void amb_ros2_event(struct amb_ros2 *b, const struct amb_event *ev);
/** Loop side: take the next value received. @return 1 with *out filled, 0 when none. */
AMB_API int amb_ros2_take(struct amb_ros2 *b, struct amb_ros2_param *out);
/** Loop side: report a value that was refused (why: the reason) on /diagnostics. */
AMB_API void amb_ros2_refuse(struct amb_ros2 *b, const struct amb_ros2_param *p, const char *why);

/** Samples handed to the bridge's thread that it had no room for (it fell behind). */
AMB_API unsigned long amb_ros2_dropped(const struct amb_ros2 *b);

/** "Cyclone DDS 0.10.2", or why the bridge was not built. */
AMB_API const char *amb_ros2_build_info(void);

#ifdef __cplusplus
}
#endif

#endif
