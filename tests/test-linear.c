/* SPDX-License-Identifier: MIT */
/*
 * Every text parser on large adversarial input: deep nesting, many
 * anchors, keys and tokens, long lines, many joints and rows. Each input
 * is one to a few megabytes, where a parser quadratic in its input would
 * take many minutes to days (the YAML reader took 26 s for 200 KB of nested
 * brackets before it limited the nesting, and 3 s for 30000 anchors): the
 * test's CTest TIMEOUT fails such a parser,
 * and where a parser must stop early the line it names shows how far it
 * read. The CPU time of each is printed for the record.
 */
#include "testutil.h"

#include "ambler/bvh.h"
#include "ambler/motion.h"
#include "ambler/options.h"
#include "ambler/puppet.h"
#include "ambler/recording.h"
#include "ambler/shape.h"
#include "ambler/thesis.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define BIG (4u << 20)

/* A text that grows; text[len] is always '\0'. */
struct text {
	char *s;
	size_t len, cap;
};

static void add(struct text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void add(struct text *t, const char *fmt, ...)
{
	va_list ap;
	int n;
	if (!t->s) {
		t->cap = 256;
		t->s = malloc(t->cap);
		assert_non_null(t->s);
	}
	for (;;) {
		size_t room = t->cap - t->len;
		va_start(ap, fmt);
		n = vsnprintf(t->s + t->len, room, fmt, ap);
		va_end(ap);
		assert_true(n >= 0);
		if ((size_t)n < room)
			break;
		t->cap = (t->len + (size_t)n + 1) * 2;
		t->s = realloc(t->s, t->cap);
		assert_non_null(t->s);
	}
	t->len += (size_t)n;
}

/* Repeat piece until the text holds at least size bytes. */
static void repeat(struct text *t, const char *piece, size_t size)
{
	size_t n = strlen(piece);
	if (t->len + size + n + 1 > t->cap) {
		t->cap = t->len + size + n + 1;
		t->s = realloc(t->s, t->cap);
		assert_non_null(t->s);
	}
	while (t->len < size) {
		memcpy(t->s + t->len, piece, n + 1);
		t->len += n;
	}
}

static double cpu_s(void)
{
	return (double)clock() / CLOCKS_PER_SEC;
}

/* Generous: linear parsers take milliseconds here, quadratic ones hours. */
#define CPU_MAX_S 20.0

static void report(const char *what, size_t len, double t0)
{
	double s = cpu_s() - t0;
	print_message("%-44s %8zu bytes %9.1f ms\n", what, len, s * 1e3);
	if (s > CPU_MAX_S)
		fail_msg("%s: %.1f s of CPU for %zu bytes", what, s, len);
}

/* A puppet parse that must fail at line with msg. */
static void puppet_refused(const char *what, struct text *t, int line, const char *msg)
{
	static struct amb_puppet p;
	struct amb_diag d = {0};
	double t0 = cpu_s();
	int rc = amb_puppet_parse(t->s, t->len, "big.yaml", &p, &d);
	report(what, t->len, t0);
	assert_int_equal(rc, -1);
	if (d.line != line || !strstr(d.msg, msg))
		fail_msg("%s: got line %d: %s; want line %d: %s", what, d.line, d.msg, line, msg);
	free(t->s);
	memset(t, 0, sizeof *t);
}

static void puppet_files(void **state)
{
	struct text t = {0};
	(void)state;
	if (!AMBLER_HAVE_YAML)
		skip();
	/* flow brackets on one line: refused at the 17th, not after the 4 MB */
	repeat(&t, "[", BIG);
	puppet_refused("puppet: 4 MB of '['", &t, 1, "nested deeper than 16 levels");
	/* one bracket a line: the line named is where it stopped reading */
	add(&t, "version: 1\nservos:\n");
	repeat(&t, "  [\n", BIG);
	puppet_refused("puppet: a '[' a line", &t, 2 + 16, "nested deeper than 16 levels");
	repeat(&t, "{a: ", BIG);
	puppet_refused("puppet: 4 MB of '{a: '", &t, 1, "nested deeper than 16 levels");
	/* lists and mappings our reader walks after libyaml loaded them: 1 MB will do */
	add(&t, "version: 1\nbus: {protocol: dxl2}\nservos:\n");
	repeat(&t, "  - block:\n", BIG / 4);
	puppet_refused("puppet: a long block sequence", &t, 4, "a puppet has 1 to 32 servos");
	add(&t, "version: 1\nbus: {protocol: dxl2}\nservos:\n  - {id: 1, calibration: [[0, 1]");
	repeat(&t, ", [0, 1]", BIG / 4);
	add(&t, "]}\n");
	puppet_refused("puppet: a 1 MB flow list", &t, 4, "calibration: needs 2 to 32 points");
	/* libyaml's loader compares every anchor with all before it */
	add(&t, "name:\n");
	for (int i = 0; t.len < BIG; i++)
		add(&t, "- &a%d 1\n", i);
	puppet_refused("puppet: anchors", &t, 258, "more than 256 anchors");
	/* many keys in one mapping: the first unknown one ends it */
	add(&t, "version: 1\nbus: {protocol: dxl2}\nservos:\n  - {id: 1");
	for (int i = 0; t.len < BIG / 4; i++)
		add(&t, ", k%d: 1", i);
	add(&t, "}\n");
	puppet_refused("puppet: 1 MB of keys", &t, 4, "unknown key 'k0'");
	add(&t, "version: 1\nname: ");
	repeat(&t, "x", BIG);
	add(&t, "\n");
	puppet_refused("puppet: a 4 MB name", &t, 2, "name: longer than");
	add(&t, "version: 1\nrest_pose: {lf.elbow: 1");
	repeat(&t, "0", BIG);
	add(&t, "}\n");
	puppet_refused("puppet: a 4 MB number", &t, 2, "is not a finite number");
	/* many aliases of one big node: a walk over each would be quadratic */
	add(&t, "version: 1\nbus: &b {protocol: dxl2}\npresets:\n");
	for (int i = 0; t.len < BIG / 4; i++)
		add(&t, "  p%d: *b\n", i);
	/* (named at the aliased node, where the value is) */
	puppet_refused("puppet: aliases", &t, 2, "presets: more than 16");
}

static void motion_and_thesis_files(void **state)
{
	struct text t = {0};
	struct amb_example ex;
	struct amb_thesis_opts o = {.gait = AMB_WALK};
	struct amb_diag d = {0};
	double t0;
	(void)state;
	/* 4 MB of comment lines, then a line with every token too many */
	add(&t, "ambler-motion 1\ngait walk\ntrait weight light low\nperiod_s 1\nharmonics 32\n");
	repeat(&t, "# a comment line of the kind an editor leaves\n", BIG);
	add(&t, "joint lf.elbow\nmean");
	while (t.len % 8192 < 8000)
		add(&t, " 1");
	add(&t, "\n");
	t0 = cpu_s();
	assert_int_equal(amb_example_parse(t.s, t.len, "big.motion", &ex, &d), -1);
	report("motion: comments, then a long line", t.len, t0);
	{
		/* read through every comment to the joint before the long line */
		int lines = 0;
		for (size_t i = 0; i < t.len; i++)
			lines += t.s[i] == '\n';
		assert_int_equal(d.line, lines - 1);
	}
	free(t.s);
	memset(&t, 0, sizeof t);
	/* a single line of 4 MB */
	add(&t, "ambler-motion 1\nsource ");
	repeat(&t, "x ", BIG);
	t0 = cpu_s();
	assert_int_equal(amb_example_parse(t.s, t.len, "big.motion", &ex, &d), -1);
	report("motion: a 4 MB line", t.len, t0);
	assert_non_null(strstr(d.msg, "line longer than"));
	free(t.s);
	memset(&t, 0, sizeof t);
	/* thesis: every joint with as many components as a line holds (8 KB), refitted */
	add(&t, "gaitSpeed 28\nsideShift 14\n");
	for (int j = 0; j < AMB_SIDE_JOINTS; j++) {
		add(&t, "jnt%d\namp", j);
		for (int k = 0; k < 1000; k++)
			add(&t, " %.2g", 0.1 / (k + 1));
		add(&t, "\nphase");
		for (int k = 0; k < 1000; k++)
			add(&t, " %.3g", 0.3 * k);
		add(&t, "\nbias_init 1.5\nt_shift 0.01\nbias_fix 0.1\nscalar_fix 0.5\nTs 2e-4\n");
	}
	t0 = cpu_s();
	if (amb_thesis_parse(t.s, t.len, "big.txt", &o, &ex, NULL, &d) < 0)
		fail_msg("%d: %s", d.line, d.msg);
	report("thesis: 8 joints x 1000 components", t.len, t0);
	repeat(&t, "# comment\n", BIG);
	add(&t, "jnt9\n");
	t0 = cpu_s();
	assert_int_equal(amb_thesis_parse(t.s, t.len, "big.txt", &o, &ex, NULL, &d), -1);
	report("thesis: then 4 MB of comments", t.len, t0);
	assert_non_null(strstr(d.msg, "more than 8 joint blocks"));
	free(t.s);
}

static void shape_files(void **state)
{
	struct text t = {0};
	struct amb_shape s;
	struct amb_diag d = {0};
	double t0;
	(void)state;
	add(&t, "ambler-shape 1\nname big\n");
	repeat(&t, "   # nothing but comments and blanks\n\n", BIG);
	t0 = cpu_s();
	assert_int_equal(amb_shape_parse(t.s, t.len, "big.shape", &s, &d), -1);
	report("shape: 4 MB of comments", t.len, t0);
	assert_non_null(strstr(d.msg, "missing joint"));
	free(t.s);
	memset(&t, 0, sizeof t);
	/* thesis skeleton: many point headers are refused at the first one too many */
	for (int i = 0; t.len < BIG; i++)
		add(&t, "l|fLeg|%d|0|0\ntx: 1\nty: 2\ntz: 3\n", i % 100);
	t0 = cpu_s();
	assert_int_equal(amb_shape_parse_thesis(t.s, t.len, "big.txt", 0.01, &s, &d), -1);
	report("shape (thesis): many points", t.len, t0);
	assert_non_null(strstr(d.msg, "has more than 6 points"));
	free(t.s);
}

static void bvh_files(void **state)
{
	struct text t = {0};
	struct amb_bvh *b;
	struct amb_bvh_map m;
	struct amb_diag d = {0};
	double t0;
	int depth;
	(void)state;
	/* nested joints: refused at the first one deeper than the limit */
	add(&t, "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 0\n");
	for (depth = 0; t.len < BIG; depth++)
		add(&t, "JOINT j%d\n{\nOFFSET 0 1 0\nCHANNELS 0\n", depth);
	t0 = cpu_s();
	assert_null(amb_bvh_parse(t.s, t.len, "deep.bvh", &d));
	report("bvh: nested joints", t.len, t0);
	assert_non_null(strstr(d.msg, "nested deeper than"));
	assert_true(d.line < 1000);
	free(t.s);
	memset(&t, 0, sizeof t);
	/* as many joints as allowed, side by side, and many frames of their channels */
	add(&t, "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n");
	for (int j = 1; j < AMB_BVH_MAX_JOINTS; j++)
		add(&t, "JOINT j%d\n{\nOFFSET 0 1 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\n", j);
	add(&t, "}\nMOTION\nFrames: 1000\nFrame Time: 0.01\n");
	for (int f = 0; f < 1000; f++) {
		for (int c = 0; c < 3 * AMB_BVH_MAX_JOINTS; c++)
			add(&t, "%d ", (f + c) % 90);
		add(&t, "\n");
	}
	t0 = cpu_s();
	b = amb_bvh_parse(t.s, t.len, "wide.bvh", &d);
	report("bvh: 512 joints x 1000 frames", t.len, t0);
	if (!b)
		fail_msg("%d: %s", d.line, d.msg);
	assert_int_equal(amb_bvh_joints(b), AMB_BVH_MAX_JOINTS);
	amb_bvh_free(b);
	free(t.s);
	memset(&t, 0, sizeof t);
	/* one joint too many: refused at it */
	add(&t, "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 0\n");
	for (int j = 1; t.len < BIG; j++)
		add(&t, "JOINT j%d\n{\nOFFSET 0 1 0\nCHANNELS 0\n}\n", j);
	t0 = cpu_s();
	assert_null(amb_bvh_parse(t.s, t.len, "many.bvh", &d));
	report("bvh: joints beyond the limit", t.len, t0);
	assert_non_null(strstr(d.msg, "more than 512 joints"));
	free(t.s);
	memset(&t, 0, sizeof t);
	/* a map of comments and one key given twice at the end */
	repeat(&t, "# comment\n", BIG);
	add(&t, "lf.elbow a\nlf.elbow b\n");
	t0 = cpu_s();
	assert_int_equal(amb_bvh_map_parse(t.s, t.len, "big.map", &m, &d), -1);
	report("bvh map: comments, then a key twice", t.len, t0);
	assert_non_null(strstr(d.msg, "mapped twice"));
	free(t.s);
}

static void recordings(void **state)
{
	struct text csv = {0}, ev = {0};
	struct amb_recording rec;
	struct amb_diag d = {0};
	double t0;
	(void)state;
	add(&csv, "t_s");
	for (int i = 0; i < AMB_PUPPET_MAX_SERVOS; i++)
		add(&csv, ",s%d.goal,s%d.present", i, i);
	add(&csv, "\n");
	for (int r = 0; csv.len < BIG; r++) {
		add(&csv, "%d.%02d", r / 100, r % 100);
		for (int i = 0; i < AMB_PUPPET_MAX_SERVOS; i++)
			add(&csv, ",%d,%d", 2048 + i, 2047 + i);
		add(&csv, "\n");
	}
	add(&ev, "t_s,servo_id,label,kind,value,detail\n");
	for (int i = 0; ev.len < BIG; i++)
		add(&ev, "%d.000000,3,s3,clamp-velocity,%d.000000,\n", i, i);
	t0 = cpu_s();
	if (amb_recording_parse(&rec, csv.s, csv.len, "big.csv", ev.s, ev.len, "big.events.csv",
				&d) < 0)
		fail_msg("%s:%d: %s", d.file, d.line, d.msg);
	report("recording: 32 servos, and its events", csv.len + ev.len, t0);
	assert_true(rec.n_rows > 10000 && rec.n_events > 10000);
	amb_recording_release(&rec);
	/* a row that never ends */
	csv.len = 0;
	add(&csv, "t_s,a.goal,a.present\n0,1,");
	repeat(&csv, "1", BIG);
	add(&csv, "\n");
	t0 = cpu_s();
	assert_int_equal(amb_recording_parse(&rec, csv.s, csv.len, "long.csv", NULL, 0, NULL, &d),
			 -1);
	report("recording: a 4 MB row", csv.len, t0);
	assert_int_equal(d.line, 2);
	free(csv.s);
	free(ev.s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(puppet_files),
	    cmocka_unit_test(motion_and_thesis_files),
	    cmocka_unit_test(shape_files),
	    cmocka_unit_test(bvh_files),
	    cmocka_unit_test(recordings),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
