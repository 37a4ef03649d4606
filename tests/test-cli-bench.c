/* SPDX-License-Identifier: MIT */
/* `ambler bench` end to end: every documented section can be run. */
#include "testutil.h"

#include "ambler/modbus.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The value of "key" in bench --json output; fails the test when it is missing. */
static double json_value(const char *out, const char *key)
{
	char pat[128];
	const char *at;
	snprintf(pat, sizeof pat, "\"%s\": ", key);
	at = strstr(out, pat);
	if (!at)
		fail_msg("bench --json lacks \"%s\"", key);
	return strtod(at + strlen(pat), NULL);
}

/* A rate or ratio: present, finite and positive (no timing is asserted). */
static void assert_positive(const char *out, const char *key)
{
	double v = json_value(out, key);
	if (!(isfinite(v) && v > 0))
		fail_msg("\"%s\" is %g, not a positive figure", key, v);
}

/* Both core baselines are there; the second computes amb_synth's poses. */
static void test_core_baselines(void **state)
{
	static const char *const keys[] = {
	    "baseline_ns",	     "speedup_changing",	   "competent_ns_fixed",
	    "competent_ns_changing", "speedup_changing_competent", "speedup_fixed_competent",
	};
	char *out = NULL;
	double ratio;
	(void)state;
	assert_int_equal(
	    tu_run(&out, NULL, "%s bench --only core --quick --json", AMBLER_TEST_BINARY), 0);
	for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
		assert_positive(out, keys[i]);
	assert_true(json_value(out, "competent_max_diff_deg") <= 1e-9);
	/* the ratios are what they say: baseline time over ours */
	ratio = json_value(out, "competent_ns_changing") / json_value(out, "pose_ns_changing");
	assert_true(fabs(ratio / json_value(out, "speedup_changing_competent") - 1) < 1e-3);
	free(out);
}

/* Every bus figure has the plain host's beside it, and their ratio. */
static void test_bus_baselines(void **state)
{
	static const char *const keys[] = {
	    "bus_encode_per_s",		  "bus_decode_per_s",
	    "bus_cycles_per_s_inproc",	  "bus_cycles_per_s_pty",
	    "bus_paced_cycles_per_s",	  "bus_paced_fraction_of_wire",
	    "bus_paced_cycles_per_s_pty", "bus_paced_fraction_of_wire_pty",
	    "bus_real_fraction_of_wire_57600", "bus_real_fraction_of_wire_1M",
	    "bus_real_fraction_of_wire_4M", "bus_real_cpu_us_per_cycle_57600",
	    "bus_real_cpu_us_per_cycle_1M", "bus_real_cpu_us_per_cycle_4M",
	};
	char *out = NULL, key[96];
	(void)state;
	/* no target here: this test is about the figures, not this machine's load */
	assert_int_equal(tu_run(&out, NULL, "%s bench --only bus --quick --json --wire-target 0",
				AMBLER_TEST_BINARY),
			 0);
	for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
		double ours = json_value(out, keys[i]), plain, ratio;
		assert_positive(out, keys[i]);
		snprintf(key, sizeof key, "%s_plain", keys[i]);
		assert_positive(out, key);
		plain = json_value(out, key);
		snprintf(key, sizeof key, "%s_vs_plain", keys[i]);
		ratio = json_value(out, key);
		if (!(fabs(ratio * plain / ours - 1) < 1e-3))
			fail_msg("%s: ratio %g is not %g / %g", key, ratio, ours, plain);
	}
	/* a paced run cannot beat the wire it is paced to (a little slack for the clock) */
	assert_true(json_value(out, "bus_paced_fraction_of_wire_plain") < 1.05);
	assert_true(json_value(out, "bus_paced_fraction_of_wire") < 1.05);
	assert_true(json_value(out, "bus_real_fraction_of_wire_1M") < 1.05);
	assert_true(json_value(out, "bus_real_fraction_of_wire_4M") < 1.05);
	assert_true(json_value(out, "bus_real_fraction_of_wire_57600") < 1.05);
	/* 204 bytes a cycle at 10 bits a byte: 28.2 cycles a second at 57600 bps (the limit
	 * counts the bytes that came: higher when a loaded machine made the chain miss answers) */
	if (json_value(out, "bus_real_incomplete_cycles_57600") == 0)
		assert_true(fabs(json_value(out, "bus_real_wire_limit_cycles_per_s_57600") - 28.235) <
			    0.05);
	else
		assert_true(json_value(out, "bus_real_wire_limit_cycles_per_s_57600") > 28.2);
	/* return delay 0: the 4 Mbps cycle's wire limit is about four times the 1 Mbps one
	 * (fewer bytes when a loaded machine made the chain miss answers) */
	assert_true(json_value(out, "bus_real_wire_limit_cycles_per_s_4M") >
		    3.0 * json_value(out, "bus_real_wire_limit_cycles_per_s_1M"));
	free(out);
}

/*
 * The real-transport figures have a target, and missing it fails the bench:
 * no paced run reaches the whole wire limit (the chain paces every byte),
 * and any run reaches a hundredth of it.
 */
static void test_bus_wire_target(void **state)
{
	char *out = NULL, *err = NULL;
	(void)state;
	assert_int_equal(tu_run(&out, &err, "%s bench --only bus --quick --json --wire-target 1",
				AMBLER_TEST_BINARY),
			 1);
	/* which rates fall short is the machine's; that some do and are named is the bench's */
	assert_non_null(strstr(err, "ambler bench: bus_real_fraction_of_wire_"));
	assert_non_null(strstr(err, ", below its target 1.0000\n"));
	assert_non_null(strstr(err, "figures below their target"));
	/* the figures are still all there */
	assert_true(json_value(out, "bus_real_fraction_of_wire_4M") > 0);
	free(out);
	free(err);
	assert_int_equal(tu_run(&out, &err, "%s bench --only bus --quick --json --wire-target 0.01",
				AMBLER_TEST_BINARY),
			 0);
	assert_null(strstr(err, "below its target"));
	free(out);
	free(err);
	assert_int_equal(tu_run(&out, &err, "%s bench --wire-target 1.5", AMBLER_TEST_BINARY), 2);
	assert_non_null(strstr(err, "--wire-target: '1.5' is not a fraction in 0..1"));
	free(out);
	free(err);
}

/* docs/loop.md documents 'ambler bench --only run': the section is reachable. */
static void test_run_section(void **state)
{
	char *out = NULL;
	(void)state;
	assert_int_equal(tu_run(&out, NULL, "%s bench --help", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(out, "Sections: core bus run modbus\n"));
	free(out);
	assert_int_equal(tu_run(&out, NULL, "%s bench --only run --quick --json", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(out, "\"run_rate_hz_100\": "));
	assert_non_null(strstr(out, "\"run_rate_hz_200\": "));
	free(out);
}

/* docs/performance.md's Modbus figures: each with its wire-limit baseline, in one run. */
static void test_modbus_section(void **state)
{
	static const char *const rates[] = {"115200", "1m"};
	char *out = NULL, key[96];
	(void)state;
	if (!amb_modbus_available()) {
		print_message("built without libmodbus: no Modbus figures\n");
		skip();
	}
	assert_int_equal(tu_run(&out, NULL, "%s bench --only modbus --quick --json", AMBLER_TEST_BINARY), 0);
	for (int k = 0; k < 2; k++) {
		double limit, paced;
		snprintf(key, sizeof key, "modbus_wire_limit_cycles_per_s_%s", rates[k]);
		limit = json_value(out, key);
		snprintf(key, sizeof key, "modbus_cycles_per_s_%s", rates[k]);
		paced = json_value(out, key);
		assert_positive(out, key);
		/* replies paced at the baud rate: no faster than the wire allows (a little slack for rounding) */
		assert_true(paced <= limit * 1.05);
		snprintf(key, sizeof key, "modbus_free_cycles_per_s_%s", rates[k]);
		assert_positive(out, key);
	}
	/* 12 drives at 115200: 24 transactions of 21 and 17 bytes (request and reply), each with
	 * two silences of 1.75 ms (Modbus's fixed t3.5 above 19200 baud): about 7.84 a second */
	assert_true(fabs(json_value(out, "modbus_wire_limit_cycles_per_s_115200") - 7.84) < 0.02);
	free(out);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(test_run_section),
	    cmocka_unit_test(test_core_baselines),
	    cmocka_unit_test(test_bus_baselines),
	    cmocka_unit_test(test_bus_wire_target),
	    cmocka_unit_test(test_modbus_section),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
