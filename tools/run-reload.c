/* SPDX-License-Identifier: MIT */
/*
 * ambler run, a reload: what of the new puppet file only a new run can take.
 * A reload swaps the shows and presets and takes the recover section's
 * waits and tries (run_recover_retune()); the bus, the servos, their
 * calibration, the rates, the GPIO lines and whether faults are recovered
 * at all were set up at the start (the port opened, the control tables
 * written, the loop's period fixed, the lines requested), so a change to
 * them is named, not silently dropped. Line numbers are not compared: a
 * comment added above a servo changes nothing.
 */
#include "run.h"

#include <stdio.h>
#include <string.h>

static int bus_differs(const struct amb_puppet *a, const struct amb_puppet *b)
{
	/* not bus.echo: --echo overrides it, and the first frame tells anyway */
	return strcmp(a->protocol, b->protocol) || strcmp(a->port, b->port) || a->baud != b->baud ||
	       a->reconnect != b->reconnect || a->watchdog_ms != b->watchdog_ms ||
	       a->maestro.model != b->maestro.model || a->maestro.protocol != b->maestro.protocol ||
	       a->maestro.device != b->maestro.device;
}

static int calib_differs(const struct amb_calib *a, const struct amb_calib *b)
{
	if (a->n != b->n)
		return 1;
	for (int i = 0; i < a->n; i++)
		if (a->pt[i].angle_deg != b->pt[i].angle_deg || a->pt[i].ticks != b->pt[i].ticks)
			return 1;
	return 0;
}

static int servo_differs(const struct amb_puppet_servo *a, const struct amb_puppet_servo *b)
{
	if (a->id != b->id || strcmp(a->model, b->model) || strcmp(a->label, b->label) ||
	    a->n_terms != b->n_terms || a->min_deg != b->min_deg || a->max_deg != b->max_deg ||
	    a->max_velocity_dps != b->max_velocity_dps || a->max_accel_dps2 != b->max_accel_dps2 ||
	    a->health.every != b->health.every ||
	    a->health.max_temperature_c != b->health.max_temperature_c ||
	    a->health.min_voltage_v != b->health.min_voltage_v ||
	    a->health.max_voltage_v != b->health.max_voltage_v ||
	    a->health.max_load_pct != b->health.max_load_pct || a->n_setup != b->n_setup ||
	    a->maestro.channel != b->maestro.channel)
		return 1;
	for (int i = 0; i < a->n_terms; i++)
		if (a->term[i].joint != b->term[i].joint || a->term[i].weight != b->term[i].weight)
			return 1;
	for (int i = 0; i < a->n_setup; i++)
		if (strcmp(a->setup[i].key, b->setup[i].key) || a->setup[i].raw != b->setup[i].raw)
			return 1;
	return 0;
}

static int gpio_line_differs(const struct amb_puppet_gpio_line *a,
			     const struct amb_puppet_gpio_line *b)
{
	return !a->line != !b->line || strcmp(a->chip, b->chip) || strcmp(a->name, b->name) ||
	       a->offset != b->offset || a->active_low != b->active_low || a->bias != b->bias;
}

static int gpio_differs(const struct amb_puppet *a, const struct amb_puppet *b)
{
	return !a->gpio.line != !b->gpio.line || a->gpio.debounce_s != b->gpio.debounce_s ||
	       gpio_line_differs(&a->gpio.estop, &b->gpio.estop) ||
	       gpio_line_differs(&a->gpio.start, &b->gpio.start) ||
	       gpio_line_differs(&a->gpio.relay, &b->gpio.relay) ||
	       gpio_line_differs(&a->gpio.led, &b->gpio.led);
}

void run_reload_needs_restart(const struct amb_puppet *was, const struct amb_puppet *now, char *out,
			      size_t cap)
{
	int servos = was->n_servos != now->n_servos, calib = 0, rest = 0;
	const char *part[8];
	int n = 0;
	size_t o = 0;
	for (int i = 0; i < was->n_servos && i < now->n_servos; i++) {
		servos |= servo_differs(&was->servo[i], &now->servo[i]);
		calib |= calib_differs(&was->servo[i].calib, &now->servo[i].calib);
	}
	for (int j = 0; j < AMB_JOINTS; j++)
		rest |= was->rest_pose_deg[j] != now->rest_pose_deg[j];
	if (bus_differs(was, now))
		part[n++] = "bus";
	if (servos)
		part[n++] = "servos";
	if (calib)
		part[n++] = "calibration";
	if (was->rate_hz != now->rate_hz || was->read_every != now->read_every)
		part[n++] = "rates";
	if (rest || was->fault_policy != now->fault_policy ||
	    was->stop_policy != now->stop_policy || was->miss_limit != now->miss_limit)
		part[n++] = "rest pose and policies";
	/* the sections' presence and values (both files were read into zeroed puppets) */
	if (!was->ros2.line != !now->ros2.line || was->ros2.domain_id != now->ros2.domain_id ||
	    was->ros2.joint_states_hz != now->ros2.joint_states_hz ||
	    !was->osc.line != !now->osc.line ||
	    memcmp(&was->osc.port, &now->osc.port, sizeof now->osc - sizeof now->osc.line))
		part[n++] = "ros2 and osc";
	if (gpio_differs(was, now))
		part[n++] = "gpio";
	if (was->recover.enabled != now->recover.enabled)
		part[n++] = "recover.enabled";
	out[0] = '\0';
	for (int i = 0; i < n && o + 1 < cap; i++)
		o += (size_t)snprintf(out + o, cap - o, "%s%s", i ? ", " : "", part[i]);
}
