/* SPDX-License-Identifier: MIT */
/*
 * Serial ports from sysfs and port names by USB identity, on a fake sysfs
 * (AMBLER_SYSFS_ROOT) and /dev (AMBLER_DEV_ROOT) whose device nodes are links
 * to `ambler sim`'s pseudo-terminal: `ambler ports`, its latency flag and
 * --fix-latency, and usb:VID:PID / usb-serial:SERIAL in scan and run, with
 * the errors (no such adapter, two of them) and their exit status.
 */
#include "testutil.h"

#include "ambler/bus.h"
#include "ambler/events.h"
#include "ambler/ports.h"
#include "ambler/recording.h"

#include <errno.h>
#include <grp.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static char root[256], sys_root[300], dev_root[300];

static void sh(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void sh(const char *fmt, ...)
{
	char cmd[2048];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(cmd, sizeof cmd, fmt, ap);
	va_end(ap);
	if (system(cmd) != 0)
		fail_msg("failed: %s", cmd);
}

static void attr(const char *dir, const char *name, const char *value)
{
	char path[1024];
	snprintf(path, sizeof path, "%s/%s", dir, name);
	tu_write_file(path, value);
}

/*
 * A USB serial adapter as sysfs shows it: the USB device (ids, strings),
 * its interface, the tty's device under it (driver, FTDI latency timer) and
 * class/tty/NAME/device pointing there.
 */
static void usb_adapter(const char *tty, const char *bus_path, const char *vid, const char *pid,
			const char *serial, const char *product, const char *driver, int latency_ms)
{
	char usb[600], intf[700], dev[800], link[1200], cls[700];
	snprintf(usb, sizeof usb, "%s/devices/pci0000:00/usb1/%s", sys_root, bus_path);
	snprintf(intf, sizeof intf, "%s/%s:1.0", usb, bus_path);
	snprintf(dev, sizeof dev, "%s/%s", intf, tty);
	sh("mkdir -p %s %s", dev, "");
	sh("mkdir -p %s/bus/usb-serial/drivers/%s", sys_root, driver);
	attr(usb, "idVendor", vid);
	attr(usb, "idProduct", pid);
	if (serial)
		attr(usb, "serial", serial);
	attr(usb, "manufacturer", "FTDI\n");
	attr(usb, "product", product);
	attr(intf, "bInterfaceNumber", "00\n");
	snprintf(link, sizeof link, "%s/bus/usb-serial/drivers/%s", sys_root, driver);
	sh("ln -sfn %s %s/driver", link, dev);
	if (latency_ms >= 0) {
		char v[16];
		snprintf(v, sizeof v, "%d\n", latency_ms);
		attr(dev, "latency_timer", v);
	}
	snprintf(cls, sizeof cls, "%s/class/tty/%s", sys_root, tty);
	sh("mkdir -p %s %s", cls, "");
	sh("ln -sfn %s %s/device", dev, cls);
}

static int setup(void **state)
{
	char dir[700];
	(void)state;
	snprintf(root, sizeof root, "%s", tu_tmpdir());
	snprintf(sys_root, sizeof sys_root, "%s/sys", root);
	snprintf(dev_root, sizeof dev_root, "%s/dev", root);
	sh("mkdir -p %s %s", sys_root, dev_root);
	usb_adapter("ttyUSB0", "1-1", "0403\n", "6014\n", "FT4TFDA1\n", "FT232H Single HS USB-UART/FIFO IC\n",
		    "ftdi_sio", 16);
	usb_adapter("ttyACM0", "1-2", "2341\n", "0043\n", "85735313\n", "Arduino Uno\n", "cdc_acm", -1);
	/* a native UART that is there, one the 8250 driver only names, a virtual console */
	snprintf(dir, sizeof dir, "%s/devices/platform/serial8250/tty/ttyS0", sys_root);
	sh("mkdir -p %s %s/class/tty/tty1", dir, sys_root);
	attr(dir, "type", "4\n");
	sh("mkdir -p %s/devices/platform/serial8250/tty/ttyS1 %s", sys_root, "");
	attr(strcat(strcpy((char[800]){0}, sys_root), "/devices/platform/serial8250/tty/ttyS1"), "type", "0\n");
	sh("mkdir -p %s/class/tty/ttyS0 %s", sys_root, "");
	sh("mkdir -p %s/class/tty/ttyS1 %s", sys_root, "");
	sh("ln -sfn %s/devices/platform %s/class/tty/ttyS0/device", sys_root, sys_root);
	sh("ln -sfn %s/devices/platform %s/class/tty/ttyS1/device", sys_root, sys_root);
	/* class/tty/ttyS*: its own attributes live in the entry itself */
	attr(strcat(strcpy((char[800]){0}, sys_root), "/class/tty/ttyS0"), "type", "4\n");
	attr(strcat(strcpy((char[800]){0}, sys_root), "/class/tty/ttyS1"), "type", "0\n");
	setenv("AMBLER_SYSFS_ROOT", sys_root, 1);
	setenv("AMBLER_DEV_ROOT", dev_root, 1);
	return 0;
}

/* The library's list: serial ports with a device behind them, nothing else. */
static void test_list(void **state)
{
	struct amb_port_info p[8];
	char path[400];
	int n;
	(void)state;
	n = amb_ports_list(p, 8);
	assert_int_equal(n, 3);
	assert_string_equal(p[0].name, "ttyACM0");
	assert_string_equal(p[1].name, "ttyS0");
	assert_string_equal(p[2].name, "ttyUSB0");
	assert_true(p[2].usb);
	assert_int_equal(p[2].vid, 0x0403);
	assert_int_equal(p[2].pid, 0x6014);
	assert_int_equal(p[2].interface, 0);
	assert_string_equal(p[2].serial, "FT4TFDA1");
	assert_string_equal(p[2].driver, "ftdi_sio");
	assert_int_equal(p[2].latency_ms, 16);
	snprintf(path, sizeof path, "%s/ttyUSB0", dev_root);
	assert_string_equal(p[2].path, path);
	assert_string_equal(p[0].driver, "cdc_acm");
	assert_int_equal(p[0].latency_ms, -1);
	assert_false(p[1].usb);
	/* identities */
	assert_int_equal(amb_port_resolve("usb:0403:6014", path, sizeof path, NULL), 0);
	assert_non_null(strstr(path, "/dev/ttyUSB0"));
	assert_int_equal(amb_port_resolve("usb-serial:85735313", path, sizeof path, NULL), 0);
	assert_non_null(strstr(path, "/dev/ttyACM0"));
	assert_int_equal(amb_port_resolve("usb:0403:6014:0", path, sizeof path, NULL), 0);
	assert_int_equal(amb_port_resolve("usb:0403:6014:1", path, sizeof path, NULL), -1);
	assert_int_equal(errno, ENOENT);
	assert_int_equal(amb_port_resolve("usb:0403:6015", path, sizeof path, NULL), -1);
	assert_int_equal(errno, ENOENT);
	assert_int_equal(amb_port_resolve("usb:403:6014", path, sizeof path, NULL), -1);
	assert_int_equal(errno, EINVAL);
	assert_int_equal(amb_port_resolve("usb:0403:zz14", path, sizeof path, NULL), -1);
	assert_int_equal(errno, EINVAL);
	assert_int_equal(amb_port_resolve("/dev/ttyUSB7", path, sizeof path, NULL), 0);
	assert_string_equal(path, "/dev/ttyUSB7"); /* a path is its own answer */
}

/* ambler ports: the table, the JSON, and the flag on a slow FTDI timer with its fix. */
static void test_ports_command(void **state)
{
	char *out = NULL, *err = NULL, file[700];
	(void)state;
	assert_int_equal(tu_run(&out, &err, "%s ports", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(out, "port\tusb\tserial\tdriver\tlatency\tdescription\n"));
	assert_non_null(strstr(out, "/dev/ttyUSB0\t0403:6014\tFT4TFDA1\tftdi_sio\t16 ms\tFTDI FT232H Single HS USB-UART/FIFO IC\n"));
	assert_non_null(strstr(out, "/dev/ttyACM0\t2341:0043\t85735313\tcdc_acm\t-\t"));
	assert_non_null(strstr(out, "/dev/ttyS0\t-\t-\t"));
	assert_null(strstr(out, "ttyS1")); /* no UART behind it */
	assert_null(strstr(out, "tty1"));
	assert_non_null(strstr(err, "/dev/ttyUSB0: latency timer 16 ms, above 1 ms"));
	assert_non_null(strstr(err, "ambler ports --fix-latency"));
	assert_non_null(strstr(err, "60-ambler-serial.rules"));
	assert_null(strstr(err, "ttyACM0"));
	free(out);
	free(err);
	assert_int_equal(tu_run(&out, NULL, "%s ports --json", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(out, "\"usb\": \"0403:6014\", \"serial\": \"FT4TFDA1\", \"interface\": 0, "
				    "\"latency_timer_ms\": 16, \"latency_ok\": false}"));
	free(out);
	/* --fix-latency writes 1 where it may */
	assert_int_equal(tu_run(&out, &err, "%s ports --fix-latency", AMBLER_TEST_BINARY), 0);
	assert_non_null(strstr(err, "/dev/ttyUSB0: latency timer 16 ms -> 1 ms"));
	assert_non_null(strstr(out, "\tftdi_sio\t1 ms\t"));
	free(out);
	free(err);
	snprintf(file, sizeof file, "%s/devices/pci0000:00/usb1/1-1/1-1:1.0/ttyUSB0/latency_timer", sys_root);
	out = tu_read_file(file, NULL);
	assert_string_equal(out, "1\n");
	free(out);
	/* and where it may not, says how: the udev rule */
	tu_write_file(file, "16\n");
	assert_int_equal(chmod(file, 0444), 0);
	assert_int_equal(chmod(root, 0755), 0);
	/* root may write a read-only file: ask as nobody */
	assert_int_equal(tu_run(&out, &err, "%s %s ports --fix-latency",
				geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups" : "",
				AMBLER_TEST_BINARY),
			 4);
	assert_non_null(strstr(err, "/dev/ttyUSB0: cannot set the latency timer (Permission denied): "
				    "run as root, or install the udev rule 60-ambler-serial.rules"));
	assert_non_null(strstr(err, "udevadm control --reload"));
	assert_non_null(strstr(out, "\tftdi_sio\t16 ms\t"));
	free(out);
	free(err);
	out = tu_read_file(file, NULL);
	assert_string_equal(out, "16\n");
	free(out);
}

/* A USB identity opens the adapter wherever it is; the errors name what there is. */
static void test_identity_in_scan_and_run(void **state)
{
	struct tu_sim s;
	char *out = NULL, *err = NULL, node[400], puppet[700], text[8192];
	char *base;
	(void)state;
	tu_sim_start(&s, "--protocol sts --model sts3215 --ids 1-12");
	snprintf(node, sizeof node, "%s/ttyUSB0", dev_root);
	sh("ln -sfn %s %s", s.path, node);
	if (tu_run(&out, &err, "%s scan --port usb-serial:FT4TFDA1 --protocol sts --ids 1-3 --margin-us 200000",
		   AMBLER_TEST_BINARY) != 0)
		fail_msg("scan by serial number: %s", err);
	assert_non_null(strstr(out, "1\t"));
	assert_non_null(strstr(out, "3\t"));
	free(out);
	free(err);
	assert_int_equal(tu_run(&out, &err, "%s scan --port usb:0403:6014 --protocol sts --ids 2 --margin-us 200000",
				AMBLER_TEST_BINARY),
			 0);
	assert_non_null(strstr(out, "2\t"));
	free(out);
	free(err);
	/* no adapter has it: the ports there are, from the same enumeration */
	assert_int_equal(tu_run(NULL, &err, "%s scan --port usb-serial:NOSUCH --protocol sts", AMBLER_TEST_BINARY), 4);
	assert_non_null(strstr(err, "ambler scan: usb-serial:NOSUCH: no adapter has that USB identity (serial ports here: "));
	assert_non_null(strstr(err, "/dev/ttyUSB0 (usb:0403:6014, usb-serial:FT4TFDA1)"));
	assert_non_null(strstr(err, "/dev/ttyACM0 (usb:2341:0043, usb-serial:85735313)"));
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s scan --port /dev/ttyNOSUCH3 --protocol sts", AMBLER_TEST_BINARY), 4);
	assert_non_null(strstr(err, "/dev/ttyNOSUCH3: no such port (serial ports here: "));
	assert_non_null(strstr(err, "/dev/ttyUSB0 (usb:0403:6014, usb-serial:FT4TFDA1)"));
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s scan --port usb:0403 --protocol sts", AMBLER_TEST_BINARY), 4);
	assert_non_null(strstr(err, "usb:0403: not a USB identity: expected usb:VID:PID"));
	free(err);
	/* a puppet file names its adapter by identity: run, through the same opening */
	snprintf(puppet, sizeof puppet, "%s/config/pony.yaml", AMBLER_TEST_SOURCE_DIR);
	base = tu_read_file(puppet, NULL);
	assert_non_null(base);
	assert_non_null(strstr(base, "  port: sim\n"));
	{
		char *at = strstr(base, "  port: sim\n");
		snprintf(text, sizeof text, "%.*s  port: usb-serial:FT4TFDA1\n%s", (int)(at - base), base,
			 at + strlen("  port: sim\n"));
	}
	free(base);
	snprintf(puppet, sizeof puppet, "%s/pony-usb.yaml", root);
	tu_write_file(puppet, text);
	/* a latency timer of 250 ms: the margin of every reply on a loaded machine */
	snprintf(text, sizeof text, "%s/devices/pci0000:00/usb1/1-1/1-1:1.0/ttyUSB0/latency_timer", sys_root);
	tu_write_file(text, "250\n");
	if (tu_run(&out, &err, "%s run %s --duration 1 --quiet --priority 0", AMBLER_TEST_BINARY, puppet) != 0)
		fail_msg("run by identity failed:\n%s", err);
	free(out);
	free(err);
	/* two adapters of one kind: usb:VID:PID is ambiguous, and says which there are */
	usb_adapter("ttyUSB1", "1-3", "0403\n", "6014\n", "FT9XYZ02\n", "FT232H\n", "ftdi_sio", 1);
	assert_int_equal(tu_run(NULL, &err, "%s scan --port usb:0403:6014 --protocol sts --ids 1", AMBLER_TEST_BINARY), 4);
	snprintf(text, sizeof text,
		 "ambler scan: usb:0403:6014: more than one adapter has that USB identity: "
		 "%s/ttyUSB0 (usb:0403:6014, usb-serial:FT4TFDA1), %s/ttyUSB1 (usb:0403:6014, "
		 "usb-serial:FT9XYZ02); name one by its serial number",
		 dev_root, dev_root);
	if (!strstr(err, text))
		fail_msg("no \"%s\" in: %s", text, err);
	free(err);
	assert_int_equal(tu_run(NULL, &err, "%s run --bus usb:0403:6014 %s --duration 1 --quiet", AMBLER_TEST_BINARY, puppet), 4);
	assert_non_null(strstr(err, "more than one adapter has that USB identity"));
	free(err);
	sh("rm -rf %s/class/tty/ttyUSB1 %s", sys_root, "");
	tu_sim_stop(&s);
}

/* The pony on the adapter usb-serial:SERIAL, with extra lines after "port:". */
static void pony_on(const char *path, const char *serial, const char *extra)
{
	char src[600], text[8192], *base, *at;
	snprintf(src, sizeof src, "%s/config/pony.yaml", AMBLER_TEST_SOURCE_DIR);
	base = tu_read_file(src, NULL);
	assert_non_null(base);
	at = strstr(base, "  port: sim\n");
	assert_non_null(at);
	snprintf(text, sizeof text, "%.*s  port: usb-serial:%s\n%s%s", (int)(at - base), base, serial,
		 extra, at + strlen("  port: sim\n"));
	free(base);
	tu_write_file(path, text);
}

/* Lines of a file (0 when it is not there yet). */
static long lines_of(const char *path)
{
	size_t n = 0;
	char *text = tu_read_file(path, &n);
	long lines = 0;
	for (size_t i = 0; text && i < n; i++)
		lines += text[i] == '\n';
	free(text);
	return lines;
}

/* Start "ambler run ARGS" in the background, its stderr into err. */
static pid_t run_start(const char *args, const char *err)
{
	char cmd[2048];
	pid_t pid;
	snprintf(cmd, sizeof cmd, "exec %s run %s 2>%s", AMBLER_TEST_BINARY, args, err);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
		_exit(127);
	}
	return pid;
}

static int run_wait(pid_t pid)
{
	int st;
	for (int i = 0; i < 1200; i++) {
		if (waitpid(pid, &st, WNOHANG) == pid)
			return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
		usleep(50000);
	}
	kill(pid, SIGKILL);
	waitpid(pid, &st, 0);
	fail_msg("the run did not end within 60 s");
	return -1;
}

static void wait_rows(const char *rec, long rows)
{
	for (int i = 0; i < 400 && lines_of(rec) < rows; i++)
		usleep(50000);
	assert_true(lines_of(rec) >= rows);
}

/* The next line ambler sim prints: the path of its new pty. */
static void sim_next_path(struct tu_sim *s)
{
	size_t n = 0;
	while (n + 1 < sizeof s->path) {
		struct pollfd p = {.fd = s->out, .events = POLLIN};
		char c = 0;
		if (poll(&p, 1, 10000) != 1 || read(s->out, &c, 1) != 1)
			fail_msg("ambler sim printed no new path");
		if (c == '\n')
			break;
		s->path[n++] = c;
	}
	s->path[n] = '\0';
}

/*
 * The adapter unplugged (the simulator closes its pty, the node goes with
 * it) for away_us, then plugged in again on a new pty behind the same node.
 */
static void unplug_and_replug(struct tu_sim *s, const char *node, useconds_t away_us)
{
	assert_int_equal(kill(s->pid, SIGUSR1), 0);
	unlink(node);
	usleep(away_us);
	assert_int_equal(kill(s->pid, SIGUSR2), 0);
	sim_next_path(s);
	sh("ln -sfn %s %s", s->path, node);
}

/* The index of the first event of kind (by name) with detail containing what, from index from. */
static int find_event(const struct amb_recording *rec, int from, const char *kind, const char *what)
{
	for (int e = from; e < rec->n_events; e++)
		if (!strcmp(amb_event_kind_name(rec->events[e].kind), kind) &&
		    (!what || strstr(rec->events[e].detail, what)))
			return e;
	return -1;
}

/*
 * Unplug and replug mid-run: ambler sim closes its pty (the host's end gets
 * EIO) and opens a new one, which the puppet reaches by the same USB
 * identity (the fake /dev node is pointed at it). The loss is reported
 * within two cycles and the policy holds; with bus.reconnect the run finds
 * the adapter again, resumes with a soft start from the present pose and
 * ends normally.
 */
static void test_unplug_replug(void **state)
{
	struct tu_sim s;
	struct amb_recording rec;
	struct amb_diag d = {0};
	char puppet[400], recpath[400], errpath[400], node[400], events[450], args[1400];
	char *err, *out = NULL, *cerr = NULL;
	int lost, policy, back, resume, gait, last_ok = -1, fault_row = -1;
	pid_t pid;
	(void)state;
	/* a generous latency timer: the margin of every reply on a loaded machine */
	usb_adapter("ttyUSB2", "1-4", "0403\n", "6001\n", "RECON1\n", "FT232R USB UART\n", "ftdi_sio", 250);
	snprintf(node, sizeof node, "%s/ttyUSB2", dev_root);
	tu_sim_start(&s, "--protocol sts --model sts3215 --ids 1-12");
	sh("ln -sfn %s %s", s.path, node);
	snprintf(puppet, sizeof puppet, "%s/pony-replug.yaml", root);
	pony_on(puppet, "RECON1", "  reconnect: true\n");
	snprintf(recpath, sizeof recpath, "%s/replug.csv", root);
	snprintf(errpath, sizeof errpath, "%s/replug.err", root);
	snprintf(args, sizeof args, "%s --duration 4 --priority 0 --record %s", puppet, recpath);
	pid = run_start(args, errpath);
	wait_rows(recpath, 180); /* walking, past the soft start */
	/* unplugged: the node goes with the adapter */
	unplug_and_replug(&s, node, 600000);
	/* the fault was recovered (the adapter found again, the run resumed): a normal end */
	assert_int_equal(run_wait(pid), 0);
	tu_sim_stop(&s);
	err = tu_read_file(errpath, NULL);
	assert_non_null(err);
	if (!strstr(err, "usb-serial:RECON1: adapter lost (unplugged?); holding, looking for it again") ||
	    !strstr(err, "usb-serial:RECON1: adapter back on ") ||
	    !strstr(err, "adapter lost 1 time, reconnected 1") || !strstr(err, "1 faults (1 recovered)"))
		fail_msg("%s", err);
	free(err);

	amb_recording_events_path(recpath, events, sizeof events);
	assert_int_equal(amb_recording_load(&rec, recpath, events, &d), 0);
	/* one mechanism: the reconnect is a try of recover's, and recorded as its recovery */
	assert_true(find_event(&rec, 0, "recover-try", "try ") >= 0);
	lost = find_event(&rec, 0, "fault-bus", "adapter lost");
	assert_true(lost >= 0);
	policy = find_event(&rec, lost, "fault-policy", "hold");
	assert_true(policy >= 0 && rec.events[policy].t_s == rec.events[lost].t_s);
	assert_true(find_event(&rec, lost, "port-lost", "usb-serial:RECON1") >= 0);
	back = find_event(&rec, lost, "reconnect", "usb-serial:RECON1: ");
	assert_true(back >= 0);
	resume = find_event(&rec, back, "soft-start", "resume from the present pose");
	assert_true(resume >= 0);
	gait = find_event(&rec, resume, "gait-start", NULL);
	assert_true(gait >= 0);
	assert_true(find_event(&rec, resume, "recovered", NULL) >= 0);
	assert_true(find_event(&rec, gait, "soft-stop", "end of show") >= 0);
	assert_true(find_event(&rec, gait, "stopped", NULL) >= 0);
	/* detected within two cycles: from the last cycle that read every servo to the fault */
	for (long k = 0; k < rec.n_rows; k++) {
		int all = 1;
		for (int i = 0; i < rec.n_servos; i++)
			all &= !isnan(rec.present[k * rec.n_servos + i]);
		if (rec.t_s[k] < rec.events[lost].t_s - 1e-9 && all)
			last_ok = (int)k;
		if (fault_row < 0 && rec.t_s[k] >= rec.events[lost].t_s - 1e-9)
			fault_row = (int)k;
	}
	assert_true(last_ok >= 0 && fault_row > last_ok);
	assert_true(fault_row - last_ok <= 2);
	/* the resumed soft start leaves from where the servos are: goals = present */
	for (long k = 0; k < rec.n_rows; k++)
		if (fabs(rec.t_s[k] - rec.events[back].t_s) < 1e-9)
			for (int i = 0; i < rec.n_servos; i++)
				assert_true(rec.goal[k * rec.n_servos + i] == rec.present[k * rec.n_servos + i]);
	amb_recording_release(&rec);
	/* the checker: within every limit, continuous, the fault recorded; the timing is the machine's */
	tu_run(&out, &cerr, "%s check %s --puppet %s --allow-faults", AMBLER_TEST_BINARY, recpath, puppet);
	if (!strstr(out, "ok    range") || !strstr(out, "ok    velocity") || !strstr(out, "ok    acceleration") ||
	    !strstr(out, "ok    continuity") || !strstr(out, "ok    soft-start") || !strstr(out, "ok    tracking") ||
	    !strstr(out, "ok    faults"))
		fail_msg("check:\n%s%s", out, cerr);
	free(out);
	free(cerr);
	sh("rm -rf %s/class/tty/ttyUSB2", sys_root);
}

/*
 * The library: a bus opened by USB identity loses its port when ambler sim
 * unplugs (one "lost" record, ENODEV from then on, no I/O), and
 * amb_bus_reopen() finds the adapter by the same identity once it is back.
 */
static void test_bus_lost_and_reopened(void **state)
{
	struct tu_sim s;
	struct amb_bus_config c;
	struct amb_bus *bus;
	struct amb_bus_fault f;
	char node[400], want[450];
	int lost = 0;
	(void)state;
	snprintf(node, sizeof node, "%s/ttyUSB0", dev_root);
	tu_sim_start(&s, "--ids 1-2");
	sh("ln -sfn %s %s", s.path, node);
	amb_bus_config_init(&c);
	c.protocol = "dxl2";
	c.port = "usb-serial:FT4TFDA1";
	c.margin_us = 200000;
	bus = amb_bus_open(&c);
	assert_non_null(bus);
	assert_string_equal(amb_bus_port(bus), "usb-serial:FT4TFDA1");
	assert_string_equal(amb_bus_path(bus), node);
	assert_int_equal(amb_bus_ping(bus, 1, NULL), 0);
	assert_int_equal(amb_bus_lost(bus), 0);
	assert_int_equal(kill(s.pid, SIGUSR1), 0);
	unlink(node);
	usleep(300000);
	assert_int_equal(amb_bus_ping(bus, 1, NULL), -1);
	assert_int_equal(errno, ENODEV);
	assert_int_equal(amb_bus_lost(bus), 1);
	assert_int_equal(amb_bus_ping(bus, 2, NULL), -1);
	assert_int_equal(errno, ENODEV);
	while (amb_bus_fault_pop(bus, &f))
		if (f.kind == AMB_FAULT_LOST) {
			lost++;
			assert_string_equal(amb_bus_fault_name(f.kind), "lost");
		}
	assert_int_equal(lost, 1);
	/* not back yet: the identity names no node */
	assert_int_equal(amb_bus_reopen(bus), -1);
	assert_int_equal(errno, ENOENT);
	assert_int_equal(amb_bus_lost(bus), 1);
	assert_int_equal(kill(s.pid, SIGUSR2), 0);
	sim_next_path(&s);
	sh("ln -sfn %s %s", s.path, node);
	assert_int_equal(amb_bus_reopen(bus), 0);
	assert_int_equal(amb_bus_lost(bus), 0);
	assert_int_equal(amb_bus_ping(bus, 2, NULL), 0);
	snprintf(want, sizeof want, "%s", node);
	assert_string_equal(amb_bus_path(bus), want);
	amb_bus_close(bus);
	tu_sim_stop(&s);
}

/*
 * The example horse arms the Bus Watchdog (500 ms): unplugged for longer,
 * every servo trips and refuses goals. The reconnect runs the set-up again,
 * which clears and re-arms it, and the resumed gait is followed again.
 */
static void test_unplug_replug_watchdog(void **state)
{
	struct tu_sim s;
	char puppet[400], recpath[400], errpath[400], node[400], events[450], args[1400];
	char src[600], text[16384], *base, *at, *ev, *out = NULL, *cerr = NULL;
	pid_t pid;
	(void)state;
	usb_adapter("ttyUSB4", "1-6", "0403\n", "6014\n", "WDOG1\n", "FT232H\n", "ftdi_sio", 250);
	snprintf(node, sizeof node, "%s/ttyUSB4", dev_root);
	tu_sim_start(&s, "--ids 1-16");
	sh("ln -sfn %s %s", s.path, node);
	snprintf(src, sizeof src, "%s/config/horse.yaml", AMBLER_TEST_SOURCE_DIR);
	base = tu_read_file(src, NULL);
	assert_non_null(base);
	assert_non_null(strstr(base, "  watchdog_ms: 500"));
	at = strstr(base, "  port: sim\n");
	assert_non_null(at);
	snprintf(text, sizeof text, "%.*s  port: usb-serial:WDOG1\n  reconnect: true\n%s", (int)(at - base),
		 base, at + strlen("  port: sim\n"));
	free(base);
	at = strstr(text, "\nfault_policy: rest");
	assert_non_null(at);
	memcpy(at, "\nfault_policy: hold", strlen("\nfault_policy: hold"));
	snprintf(puppet, sizeof puppet, "%s/horse-replug.yaml", root);
	tu_write_file(puppet, text);
	snprintf(recpath, sizeof recpath, "%s/wdog.csv", root);
	snprintf(errpath, sizeof errpath, "%s/wdog.err", root);
	snprintf(args, sizeof args, "%s --preset walk --duration 4 --priority 0 --record %s", puppet, recpath);
	pid = run_start(args, errpath);
	wait_rows(recpath, 180);
	unplug_and_replug(&s, node, 1000000); /* twice the watchdog: every servo trips */
	assert_int_equal(run_wait(pid), 0); /* recovered: a normal end */
	tu_sim_stop(&s);
	amb_recording_events_path(recpath, events, sizeof events);
	ev = tu_read_file(events, NULL);
	assert_non_null(ev);
	at = strstr(ev, ",reconnect,");
	if (!at || !strstr(at, ",setup,") || !strstr(strstr(at, ",setup,"), "watchdog_ms") ||
	    !strstr(at, "resume from the present pose") || !strstr(at, ",gait-start,"))
		fail_msg("events:\n%s", ev);
	free(ev);
	/* the servos follow the resumed gait: tracking (and every limit) hold */
	tu_run(&out, &cerr, "%s check %s --puppet %s --allow-faults", AMBLER_TEST_BINARY, recpath, puppet);
	if (!strstr(out, "ok    tracking") || !strstr(out, "ok    acceleration") || !strstr(out, "ok    velocity"))
		fail_msg("check:\n%s%s", out, cerr);
	free(out);
	free(cerr);
	sh("rm -rf %s/class/tty/ttyUSB4", sys_root);
}

/*
 * The same unplug with a recover section instead of bus.reconnect: one
 * mechanism, at recover's waits. A try while the adapter is away says so;
 * the one after it is back reconnects, resumes, recovers: exit 0, and the
 * checker passes the fault as recovered.
 */
static void test_unplug_replug_recover(void **state)
{
	struct tu_sim s;
	char puppet[400], recpath[400], errpath[400], node[400], events[450], args[1400];
	char *err, *ev, *out = NULL, *cerr = NULL, *text, *at;
	pid_t pid;
	(void)state;
	usb_adapter("ttyUSB4", "1-6", "0403\n", "6001\n", "RECOV1\n", "FT232R USB UART\n", "ftdi_sio", 250);
	snprintf(node, sizeof node, "%s/ttyUSB4", dev_root);
	tu_sim_start(&s, "--protocol sts --model sts3215 --ids 1-12");
	sh("ln -sfn %s %s", s.path, node);
	snprintf(puppet, sizeof puppet, "%s/pony-recover.yaml", root);
	pony_on(puppet, "RECOV1", "");
	sh("printf 'recover:\\n  first_wait_s: 0.2\\n  longest_wait_s: 1\\n  jitter: 0\\n  tries: 30\\n' >>%s",
	   puppet);
	snprintf(recpath, sizeof recpath, "%s/recover.csv", root);
	snprintf(errpath, sizeof errpath, "%s/recover.err", root);
	snprintf(args, sizeof args, "%s --duration 4 --priority 0 --record %s", puppet, recpath);
	pid = run_start(args, errpath);
	wait_rows(recpath, 180);
	unplug_and_replug(&s, node, 600000);
	assert_int_equal(run_wait(pid), 0);
	tu_sim_stop(&s);
	err = tu_read_file(errpath, NULL);
	assert_non_null(err);
	if (!strstr(err, "usb-serial:RECOV1: adapter lost (unplugged?); holding, looking for it again") ||
	    !strstr(err, "recover: adapter usb-serial:RECOV1 still away; trying again in ") ||
	    !strstr(err, "usb-serial:RECOV1: adapter back on ") ||
	    !strstr(err, "adapter lost 1 time, reconnected 1") || !strstr(err, "1 faults (1 recovered)"))
		fail_msg("%s", err);
	free(err);
	amb_recording_events_path(recpath, events, sizeof events);
	ev = tu_read_file(events, NULL);
	assert_non_null(ev);
	at = strstr(ev, ",port-lost,");
	assert_non_null(at);
	text = strstr(at, ",recover-missing,1.000000,adapter usb-serial:RECOV1 still away");
	assert_non_null(text);
	text = strstr(text, ",reconnect,");
	assert_non_null(text);
	assert_non_null(strstr(text, "resume from the present pose"));
	assert_non_null(strstr(text, ",recovered,"));
	free(ev);
	tu_run(&out, &cerr, "%s check %s --puppet %s", AMBLER_TEST_BINARY, recpath, puppet);
	if (!strstr(out, "ok    range") || !strstr(out, "ok    velocity") || !strstr(out, "ok    acceleration") ||
	    !strstr(out, "ok    faults        1 servo faults recorded, all recovered"))
		fail_msg("check:\n%s%s", out, cerr);
	free(out);
	free(cerr);
	sh("rm -rf %s/class/tty/ttyUSB4", sys_root);
}

/* Without bus.reconnect the run reports the loss, holds, and ends when the show does. */
static void test_unplug_no_reconnect(void **state)
{
	struct tu_sim s;
	char puppet[400], recpath[400], errpath[400], node[400], events[450], args[1400], *err, *ev;
	pid_t pid;
	(void)state;
	usb_adapter("ttyUSB3", "1-5", "0403\n", "6001\n", "NORECON\n", "FT232R USB UART\n", "ftdi_sio", 250);
	snprintf(node, sizeof node, "%s/ttyUSB3", dev_root);
	tu_sim_start(&s, "--protocol sts --model sts3215 --ids 1-12");
	sh("ln -sfn %s %s", s.path, node);
	snprintf(puppet, sizeof puppet, "%s/pony-noreplug.yaml", root);
	pony_on(puppet, "NORECON", "");
	snprintf(recpath, sizeof recpath, "%s/noreplug.csv", root);
	snprintf(errpath, sizeof errpath, "%s/noreplug.err", root);
	snprintf(args, sizeof args, "%s --duration 2 --priority 0 --record %s", puppet, recpath);
	pid = run_start(args, errpath);
	wait_rows(recpath, 150);
	assert_int_equal(kill(s.pid, SIGUSR1), 0);
	assert_int_equal(run_wait(pid), 4);
	tu_sim_stop(&s);
	err = tu_read_file(errpath, NULL);
	if (!strstr(err, "usb-serial:NORECON: adapter lost (unplugged?)\n") ||
	    !strstr(err, "adapter lost 1 time, reconnected 0"))
		fail_msg("%s", err);
	free(err);
	amb_recording_events_path(recpath, events, sizeof events);
	ev = tu_read_file(events, NULL);
	assert_non_null(strstr(ev, ",fault-bus,19.000000,adapter lost\n"));
	assert_non_null(strstr(ev, ",port-lost,0.000000,usb-serial:NORECON\n"));
	assert_null(strstr(ev, "reconnect"));
	assert_non_null(strstr(ev, ",stopped,"));
	free(ev);
	sh("rm -rf %s/class/tty/ttyUSB3", sys_root);
}

/*
 * Permission denied names the group that owns the device and how to join
 * it: a pty given to group dialout, mode 0660, opened as nobody.
 */
static void test_permission_denied(void **state)
{
	struct tu_sim s;
	struct group *gr = getgrnam("dialout");
	char *err = NULL, want[512];
	(void)state;
	if (geteuid() != 0 || !gr) {
		print_message("needs root and a group dialout to hand a device to: skipped\n");
		skip();
	}
	tu_sim_start(&s, "--ids 1");
	assert_int_equal(chmod(root, 0755), 0); /* nobody reads the fake sysfs */
	assert_int_equal(chown(s.path, 0, gr->gr_gid), 0);
	assert_int_equal(chmod(s.path, 0660), 0);
	assert_int_equal(tu_run(NULL, &err, "setpriv --reuid=65534 --regid=65534 --clear-groups %s scan --port %s --protocol dxl2",
				AMBLER_TEST_BINARY, s.path),
			 4);
	snprintf(want, sizeof want,
		 "ambler scan: %s: permission denied: join the group 'dialout' (sudo usermod -aG dialout $USER, then log in again)",
		 s.path);
	if (!strstr(err, want))
		fail_msg("no \"%s\" in: %s", want, err);
	free(err);
	/* by USB identity the same: the group of the node it names */
	sh("ln -sfn %s %s/ttyUSB0", s.path, dev_root);
	assert_int_equal(tu_run(NULL, &err, "setpriv --reuid=65534 --regid=65534 --clear-groups %s scan --port usb-serial:FT4TFDA1 --protocol dxl2",
				AMBLER_TEST_BINARY),
			 4);
	assert_non_null(strstr(err, "ambler scan: usb-serial:FT4TFDA1: permission denied: join the group 'dialout'"));
	free(err);
	tu_sim_stop(&s);
}

/* bus.reconnect in a puppet file: true or false, and only with the hold policy. */
static void test_reconnect_key(void **state)
{
	char puppet[400], *err = NULL;
	(void)state;
	snprintf(puppet, sizeof puppet, "%s/pony-key.yaml", root);
	pony_on(puppet, "X", "  reconnect: maybe\n");
	assert_int_equal(tu_run(NULL, &err, "%s run %s --duration 1", AMBLER_TEST_BINARY, puppet), 3);
	assert_non_null(strstr(err, "pony-key.yaml:15: bus.reconnect: 'maybe' is not true or false"));
	free(err);
	pony_on(puppet, "X", "  reconnect: true\n");
	sh("sed -i 's/^fault_policy: hold/fault_policy: torque-off/' %s", puppet);
	assert_int_equal(tu_run(NULL, &err, "%s run %s --duration 1", AMBLER_TEST_BINARY, puppet), 3);
	assert_non_null(strstr(err, "pony-key.yaml:15: bus.reconnect: true needs fault_policy: hold"));
	assert_non_null(strstr(err, "not torque-off"));
	free(err);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
	    cmocka_unit_test(test_list),
	    cmocka_unit_test(test_ports_command),
	    cmocka_unit_test(test_identity_in_scan_and_run),
	    cmocka_unit_test(test_bus_lost_and_reopened),
	    cmocka_unit_test(test_unplug_replug),
	    cmocka_unit_test(test_unplug_replug_watchdog),
	    cmocka_unit_test(test_unplug_replug_recover),
	    cmocka_unit_test(test_unplug_no_reconnect),
	    cmocka_unit_test(test_reconnect_key),
	    cmocka_unit_test(test_permission_denied),
	};
	return cmocka_run_group_tests(tests, setup, NULL);
}
