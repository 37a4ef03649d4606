/* SPDX-License-Identifier: MIT */
/* ambler run --ros2: the bridge's settings from the puppet file and the environment. */
#ifndef AMBLER_TOOLS_ROS2OPT_H
#define AMBLER_TOOLS_ROS2OPT_H

#include "ambler/puppet.h"
#include "ambler/ros2.h"

/* Default rate of /joint_states, capped at the control rate. */
#define RUN_ROS2_JOINT_STATES_HZ 50.0

/*
 * Open the bridge for puppet p run at period_s: the domain id of the file's
 * ros2 section, else $ROS_DOMAIN_ID, else 0. Returns a CLI exit code (0:
 * *out is open; else a message was printed).
 */
int run_ros2_open(const struct amb_puppet *p, double period_s, struct amb_ros2 **out);

#endif
