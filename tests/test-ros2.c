/* SPDX-License-Identifier: MIT */
/*
 * The ROS 2 bridge end to end: this program is a peer in the ROS 2 graph,
 * written against Cyclone DDS with the same IDL as a ROS 2 node's (no ROS 2
 * can be installed here). While `ambler run --bus sim --ros2` runs, it takes
 * /joint_states, /ambler/joint_goals and /diagnostics, and publishes
 * gait parameters; the run's recording is the reference. Discovery runs
 * over loopback unicast (tests/cyclonedds-loopback.xml, set by CTest), on a
 * domain of this process's own so that parallel runs do not meet.
 */
#include "testutil.h"

#include "ambler/puppet.h"
#include "ambler/recording.h"
#include "ros2_interfaces.h"

#include <dds/dds.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define MSGS_MAX 1000
#define N_MAX AMB_PUPPET_MAX_SERVOS

struct joints {
	int n;
	char name[N_MAX][AMB_LABEL_MAX];
	double position[N_MAX];
};

/* Everything the peer heard. */
struct heard {
	int n_states, n_goals, n_diag;
	struct joints state[MSGS_MAX], goal[MSGS_MAX];
	/* from /diagnostics: the servo statuses of the last array, every parameters message */
	int last_n_status, servo_levels_ok;
	char last_first_name[64], last_run_message[64];
	char refusals[4096];
};

static struct heard heard;
static struct amb_puppet puppet;

struct peer {
	dds_entity_t participant, states, goals, diagnostics;
	dds_entity_t gait, weight, age, speed, preset;
};

/* ROS 2's default QoS, as rclcpp and `ros2 topic echo` use it. */
static dds_entity_t endpoint(struct peer *p, const dds_topic_descriptor_t *desc, const char *name,
			     int writer)
{
	dds_qos_t *qos = dds_create_qos();
	dds_entity_t topic, e;
	dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
	dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
	dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
	topic = dds_create_topic(p->participant, desc, name, qos, NULL);
	assert_true(topic > 0);
	e = writer ? dds_create_writer(p->participant, topic, qos, NULL)
		   : dds_create_reader(p->participant, topic, qos, NULL);
	assert_true(e > 0);
	dds_delete_qos(qos);
	return e;
}

static void peer_open(struct peer *p, int domain)
{
	p->participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
	assert_true(p->participant > 0);
	p->states = endpoint(p, &sensor_msgs_msg_dds__JointState__desc, "rt/joint_states", 0);
	p->goals = endpoint(p, &sensor_msgs_msg_dds__JointState__desc, "rt/ambler/joint_goals", 0);
	p->diagnostics =
	    endpoint(p, &diagnostic_msgs_msg_dds__DiagnosticArray__desc, "rt/diagnostics", 0);
	p->gait = endpoint(p, &std_msgs_msg_dds__Float64__desc, "rt/ambler/gait", 1);
	p->weight = endpoint(p, &std_msgs_msg_dds__Float64__desc, "rt/ambler/weight", 1);
	p->age = endpoint(p, &std_msgs_msg_dds__Float64__desc, "rt/ambler/age", 1);
	p->speed = endpoint(p, &std_msgs_msg_dds__Float64__desc, "rt/ambler/speed_multiplier", 1);
	p->preset = endpoint(p, &std_msgs_msg_dds__String__desc, "rt/ambler/preset", 1);
}

static int matched(dds_entity_t writer)
{
	dds_publication_matched_status_t st;
	return dds_get_publication_matched_status(writer, &st) == 0 && st.current_count > 0;
}

static void send_value(dds_entity_t writer, double v)
{
	std_msgs_msg_dds__Float64_ m = {.data = v};
	assert_int_equal(dds_write(writer, &m), 0);
}

static void send_text(dds_entity_t writer, const char *text)
{
	std_msgs_msg_dds__String_ m = {.data = (char *)text};
	assert_int_equal(dds_write(writer, &m), 0);
}

static void take_joints(dds_entity_t reader, struct joints *into, int *count)
{
	void *s[1] = {NULL};
	dds_sample_info_t info[1];
	while (dds_take(reader, s, info, 1, 1) > 0) {
		const sensor_msgs_msg_dds__JointState_ *m = s[0];
		if (info[0].valid_data && *count < MSGS_MAX) {
			struct joints *j = &into[(*count)++];
			j->n = (int)m->name._length;
			assert_int_equal(m->position._length, m->name._length);
			assert_true(j->n <= N_MAX);
			for (int i = 0; i < j->n; i++) {
				snprintf(j->name[i], AMB_LABEL_MAX, "%s", m->name._buffer[i]);
				j->position[i] = m->position._buffer[i];
			}
		}
		dds_return_loan(reader, s, 1);
		s[0] = NULL;
	}
}

static void take_diagnostics(dds_entity_t reader)
{
	void *s[1] = {NULL};
	dds_sample_info_t info[1];
	while (dds_take(reader, s, info, 1, 1) > 0) {
		const diagnostic_msgs_msg_dds__DiagnosticArray_ *m = s[0];
		if (info[0].valid_data) {
			heard.n_diag++;
			heard.last_n_status = (int)m->status._length;
			heard.servo_levels_ok = 0;
			for (uint32_t i = 0; i < m->status._length; i++) {
				const diagnostic_msgs_msg_dds__DiagnosticStatus_ *st =
				    &m->status._buffer[i];
				if (i == 0)
					snprintf(heard.last_first_name,
						 sizeof heard.last_first_name, "%s", st->name);
				if (!strcmp(st->name, "ambler: run"))
					snprintf(heard.last_run_message,
						 sizeof heard.last_run_message, "%s", st->message);
				if (!strncmp(st->name, "ambler: servo ", 14) &&
				    st->level == diagnostic_msgs_msg_DiagnosticStatus_Constants_OK)
					heard.servo_levels_ok++;
				if (!strcmp(st->name, "ambler: parameters") &&
				    st->level ==
					diagnostic_msgs_msg_DiagnosticStatus_Constants_WARN &&
				    strlen(heard.refusals) + strlen(st->message) + 2 <
					sizeof heard.refusals) {
					strcat(heard.refusals, st->message);
					strcat(heard.refusals, "\n");
				}
			}
		}
		dds_return_loan(reader, s, 1);
		s[0] = NULL;
	}
}

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* What the peer does once ambler is up and the gait plays: send its values. */
typedef void (*send_fn)(struct peer *p);

/*
 * Run `ambler run PUPPET --bus sim ARGS` for a few seconds while listening;
 * call send once every writer has matched ambler's readers and a second of
 * joint states came in. Returns ambler's exit status.
 */
static int run_with_peer(struct peer *p, const char *dir, const char *puppet_path,
			 const char *extra, send_fn send)
{
	char cmd[2048];
	pid_t pid;
	int status = -1, sent = 0;
	double t0 = now_s(), first = -1;
	memset(&heard, 0, sizeof heard);
	snprintf(cmd, sizeof cmd,
		 "exec %s run %s --bus sim --quiet --priority 0 --duration 5 --record %s/run.csv "
		 "%s >%s/out.txt 2>%s/err.txt",
		 AMBLER_TEST_BINARY, puppet_path, dir, extra, dir, dir);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
		_exit(127);
	}
	for (;;) {
		struct timespec nap = {0, 5 * 1000000L};
		take_joints(p->states, heard.state, &heard.n_states);
		take_joints(p->goals, heard.goal, &heard.n_goals);
		take_diagnostics(p->diagnostics);
		if (heard.n_states && first < 0)
			first = now_s();
		if (!sent && first >= 0 && now_s() - first > 1.0 && matched(p->gait) &&
		    matched(p->weight) && matched(p->age) && matched(p->speed) &&
		    matched(p->preset)) {
			send(p);
			sent = 1;
		}
		if (waitpid(pid, &status, WNOHANG) == pid)
			break;
		if (now_s() - t0 > 60) {
			kill(pid, SIGKILL);
			waitpid(pid, &status, 0);
			fail_msg("ambler run did not end within 60 s");
		}
		nanosleep(&nap, NULL);
	}
	/* what was on its way when ambler left */
	take_joints(p->states, heard.state, &heard.n_states);
	take_joints(p->goals, heard.goal, &heard.n_goals);
	take_diagnostics(p->diagnostics);
	if (!sent) {
		char path[400];
		snprintf(path, sizeof path, "%s/err.txt", dir);
		fail_msg("the peer never matched ambler's readers (%d joint states heard): %s",
			 heard.n_states, tu_read_file(path, NULL));
	}
	return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/*
 * Every message names the puppet's servos in order and holds, in radians,
 * the positions of a row of the recording (present or goal), rows in order.
 */
static void check_against_recording(const struct joints *msg, int n_msgs,
				    const struct amb_recording *rec, int goals)
{
	long row = 0;
	for (int m = 0; m < n_msgs; m++) {
		const struct joints *j = &msg[m];
		long found = -1;
		assert_int_equal(j->n, puppet.n_servos);
		for (int i = 0; i < j->n; i++)
			assert_string_equal(j->name[i], puppet.servo[i].label);
		for (long r = row; r < rec->n_rows && found < 0; r++) {
			const double *ticks =
			    (goals ? rec->goal : rec->present) + r * rec->n_servos;
			int same = 1;
			for (int i = 0; i < j->n && same; i++)
				same = !isnan(ticks[i]) &&
				       fabs(amb_calib_angle(&puppet.servo[i].calib, ticks[i]) *
						M_PI / 180 -
					    j->position[i]) < 1e-9;
			if (same)
				found = r;
		}
		if (found < 0)
			fail_msg("%s message %d of %d matches no row of the recording from row %ld",
				 goals ? "goal" : "joint state", m, n_msgs, row);
		row = found;
	}
}

static int param_events(const struct amb_recording *rec, const char *prefix)
{
	int n = 0;
	for (int i = 0; i < rec->n_events; i++)
		if (rec->events[i].kind == AMB_EV_PARAM &&
		    !strncmp(rec->events[i].detail, prefix, strlen(prefix)))
			n++;
	return n;
}

static int domain_for(int k)
{
	return 10 + (int)(getpid() % 220) + k;
}

static void send_good(struct peer *p)
{
	send_value(p->weight, 30);
	send_text(p->preset, "trot");
}

/* ambler run --bus sim --ros2: joint states as recorded, changes recorded as a key's are. */
static void joint_states_and_changes_round_trip(void **state)
{
	const char *dir = tu_tmpdir();
	char path[400], dom[16];
	struct peer p;
	struct amb_recording rec;
	struct amb_diag d = {0};
	int rc;
	(void)state;
	snprintf(dom, sizeof dom, "%d", domain_for(0));
	setenv("ROS_DOMAIN_ID", dom, 1);
	peer_open(&p, domain_for(0));
	rc = run_with_peer(&p, dir, AMBLER_TEST_SOURCE_DIR "/config/horse.yaml", "--ros2",
			   send_good);
	unsetenv("ROS_DOMAIN_ID");
	dds_delete(p.participant);
	assert_int_equal(rc, 0);
	snprintf(path, sizeof path, "%s/run.csv", dir);
	assert_int_equal(amb_recording_load(&rec, path, NULL, &d), 0);
	/* 50 Hz for about 5 s of gait and the soft start and stop, less discovery */
	assert_true(heard.n_states >= 150);
	assert_true(heard.n_states <= 600);
	assert_true(heard.n_goals >= 150);
	check_against_recording(heard.state, heard.n_states, &rec, 0);
	check_against_recording(heard.goal, heard.n_goals, &rec, 1);
	/* the same events a key press leaves: the value and its ramp */
	assert_int_equal(param_events(&rec, "weight=30/1.5"), 1);
	assert_int_equal(param_events(&rec, "gait=1/1.5"), 1);		     /* preset trot */
	assert_int_equal(param_events(&rec, "speed-multiplier=0.3/1.5"), 1); /* preset trot */
	assert_int_equal(param_events(&rec, "weight=0/1.5"), 1);	     /* trot's weight */
	amb_recording_release(&rec);
	/* /diagnostics: every servo and the run, and the limits held */
	assert_true(heard.n_diag >= 3);
	assert_int_equal(heard.last_n_status, puppet.n_servos + 2);
	assert_string_equal(heard.last_first_name, "ambler: servo lf.shoulder");
	assert_int_equal(heard.servo_levels_ok, puppet.n_servos);
	assert_string_equal(heard.refusals, "");
	assert_string_equal(heard.last_run_message, "done"); /* the last word, as the loop ended */
	/* the limits held through the changes (timing is the machine's load, not judged here) */
	{
		char *out = NULL;
		tu_run(&out, NULL, "%s check %s --puppet %s", AMBLER_TEST_BINARY, path,
		       AMBLER_TEST_SOURCE_DIR "/config/horse.yaml");
		assert_non_null(out);
		for (const char *const *ok =
			 (const char *const[]){"ok    range", "ok    velocity",
					       "ok    acceleration", "ok    continuity", NULL};
		     *ok; ok++)
			if (!strstr(out, *ok))
				fail_msg("ambler check: no '%s' in\n%s", *ok, out);
		free(out);
	}
}

static void send_bad(struct peer *p)
{
	struct timespec nap = {0, 50 * 1000000L};
	send_value(p->weight, 500);
	send_value(p->age, NAN);
	send_value(p->gait, -1);
	send_text(p->preset, "gallop");
	nanosleep(&nap, NULL);
	send_value(p->speed, 0.35); /* and a good one after them, taken */
}

/* Values out of range, not numbers, or naming no preset: reported and ignored. */
static void invalid_values_are_reported_and_ignored(void **state)
{
	const char *dir = tu_tmpdir();
	char path[400], *text;
	struct peer p;
	struct amb_recording rec;
	struct amb_diag d = {0};
	int rc;
	(void)state;
	/* this time from the puppet file's ros2 section */
	text = tu_read_file(AMBLER_TEST_SOURCE_DIR "/config/horse.yaml", NULL);
	assert_non_null(text);
	snprintf(path, sizeof path, "%s/horse.yaml", dir);
	{
		FILE *f = fopen(path, "w");
		assert_non_null(f);
		fprintf(f, "%s\nros2:\n  domain_id: %d\n  joint_states_hz: 20\n", text,
			domain_for(1));
		assert_int_equal(fclose(f), 0);
	}
	free(text);
	peer_open(&p, domain_for(1));
	rc = run_with_peer(&p, dir, path, "", send_bad);
	dds_delete(p.participant);
	assert_int_equal(rc, 0);
	/* 20 Hz this time */
	assert_true(heard.n_states >= 60);
	assert_true(heard.n_states <= 240);
	assert_non_null(
	    strstr(heard.refusals, "refused /ambler/weight = 500: weight: expected -50..50"));
	assert_non_null(strstr(heard.refusals, "refused /ambler/age = nan: age: expected -50..50"));
	assert_non_null(strstr(heard.refusals, "refused /ambler/gait = -1: gait: expected 0..2"));
	assert_non_null(
	    strstr(heard.refusals, "refused /ambler/preset = 'gallop': the puppet has no preset"));
	snprintf(path, sizeof path, "%s/run.csv", dir);
	assert_int_equal(amb_recording_load(&rec, path, NULL, &d), 0);
	assert_int_equal(param_events(&rec, "weight="), 0);
	assert_int_equal(param_events(&rec, "age="), 0);
	assert_int_equal(param_events(&rec, "gait="), 0);
	assert_int_equal(param_events(&rec, "speed-multiplier=0.35/1.5"), 1);
	amb_recording_release(&rec);
}

/* The bridge refuses a domain ROS 2 does not have, before it starts anything. */
static void a_bad_domain_is_a_usage_error(void **state)
{
	char *err = NULL;
	(void)state;
	assert_int_equal(
	    tu_run(NULL, &err, "ROS_DOMAIN_ID=999 %s run %s --bus sim --ros2 --no-realtime --quiet",
		   AMBLER_TEST_BINARY, AMBLER_TEST_SOURCE_DIR "/config/horse.yaml"),
	    2);
	assert_non_null(strstr(err, "ROS_DOMAIN_ID: '999' is no domain id (0..232)"));
	free(err);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(joint_states_and_changes_round_trip),
	    cmocka_unit_test(invalid_values_are_reported_and_ignored),
	    cmocka_unit_test(a_bad_domain_is_a_usage_error),
	};
	struct amb_diag d = {0};
	if (amb_puppet_load(AMBLER_TEST_SOURCE_DIR "/config/horse.yaml", &puppet, &d) < 0) {
		fprintf(stderr, "config/horse.yaml: %s\n", d.msg);
		return 1;
	}
	return cmocka_run_group_tests(tests, NULL, NULL);
}
