/* SPDX-License-Identifier: MIT */
/* The one number rule (ambler/text.h) the readers and the tool share. */
#include "testutil.h"

#include "ambler/text.h"

#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static void test_double_accepts(void **state)
{
	double v = 0;
	(void)state;
	assert_int_equal(amb_parse_double("1.5", &v), 0);
	assert_true(v == 1.5);
	assert_int_equal(amb_parse_double("-2e3", &v), 0);
	assert_true(v == -2000);
	assert_int_equal(amb_parse_double("+.25", &v), 0);
	assert_true(v == 0.25);
	/* -0 reads as 0, so a file written back holds no "-0" */
	assert_int_equal(amb_parse_double("-0", &v), 0);
	assert_false(signbit(v));
	/* too small to represent exactly: the nearest double, so what is written reads back */
	assert_int_equal(amb_parse_double("4.9406564584124654e-324", &v), 0);
	assert_true(v > 0 && v < DBL_MIN);
	assert_int_equal(amb_parse_double("1e-400", &v), 0);
	assert_true(v == 0 && !signbit(v));
	assert_int_equal(amb_parse_double("1.7976931348623157e308", &v), 0);
	assert_true(v == DBL_MAX);
}

static void test_double_refuses(void **state)
{
	static const char *const bad[] = { "", " 1", "1 ", "1x", "x", "nan", "NaN", "inf", "-infinity", "1e",
					   "--1", "1,5", "0x" };
	double v = 42;
	(void)state;
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		errno = 0;
		assert_int_equal(amb_parse_double(bad[i], &v), -1);
		assert_int_equal(errno, EINVAL);
		assert_true(v == 42); /* left unchanged */
	}
	errno = 0;
	assert_int_equal(amb_parse_double("1e999", &v), -1);
	assert_int_equal(errno, ERANGE);
	assert_int_equal(amb_parse_double("-1e999", &v), -1);
	assert_int_equal(errno, ERANGE);
	assert_int_equal(amb_parse_double(NULL, &v), -1);
	assert_true(v == 42);
}

static void test_long(void **state)
{
	static const char *const bad[] = { "", " 1", "1 ", "1.0", "1e3", "0x", "0xg", "- 1", "+-1", "one", "0b1" };
	char big[64];
	long v = 42;
	(void)state;
	assert_int_equal(amb_parse_long("010", &v), 0);
	assert_int_equal(v, 10); /* never octal */
	assert_int_equal(amb_parse_long("0x1F", &v), 0);
	assert_int_equal(v, 31);
	assert_int_equal(amb_parse_long("-0x10", &v), 0);
	assert_int_equal(v, -16);
	assert_int_equal(amb_parse_long("+7", &v), 0);
	assert_int_equal(v, 7);
	snprintf(big, sizeof big, "%ld", LONG_MAX);
	assert_int_equal(amb_parse_long(big, &v), 0);
	assert_true(v == LONG_MAX);
	v = 42;
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		errno = 0;
		assert_int_equal(amb_parse_long(bad[i], &v), -1);
		assert_int_equal(errno, EINVAL);
		assert_int_equal(v, 42);
	}
	snprintf(big, sizeof big, "%ld0", LONG_MAX);
	errno = 0;
	assert_int_equal(amb_parse_long(big, &v), -1);
	assert_int_equal(errno, ERANGE);
	assert_int_equal(amb_parse_long("-99999999999999999999999", &v), -1);
	assert_int_equal(errno, ERANGE);
	assert_int_equal(v, 42);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_double_accepts),
		cmocka_unit_test(test_double_refuses),
		cmocka_unit_test(test_long),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
