/* SPDX-License-Identifier: MIT */
/* ambler scan: which servos answer on a port, and what they are. */
#include "cli.h"
#include "commands.h"

#include "ambler/bus.h"
#include "ambler/proto.h"

#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void help(void)
{
	printf("usage: ambler scan --port PATH --protocol P [OPTIONS]\n\n"
	       "Ping every id and list the servos that answer, with their model.\n"
	       "PATH is a serial device or the pseudo-terminal of 'ambler sim'.\n\n"
	       "  --port PATH       device to open\n"
	       "  --protocol P      dxl2, dxl1, scs or sts\n"
	       "  --baud B          baud rate, 1200..20000000 (default 1000000)\n"
	       "  --ids A-B         ids to try, within the protocol's (default: all of them)\n"
	       "  --transport T     pty (termios) or serial (libserialport); default: serial\n"
	       "                    when built with libserialport, else pty\n"
	       "  --all-bauds       try every standard rate of the protocol, not just --baud\n"
	       "  --echo E          auto, on or off: the adapter echoes what it sends\n"
	       "                    (default auto: the first ping tells)\n"
	       "  --margin-us US    added to every reply timeout (default: the transport's)\n"
	       "  -h, --help\n");
}

/*
 * The rates a servo of the protocol can be set to, its factory rate first
 * (the e-manuals' baud rate tables: Protocol 2.0 X series, the AX-12A's
 * common settings, Feetech's SMS/STS and SCS tables).
 */
static const long *standard_bauds(const char *protocol)
{
	static const long dxl2[] = {57600, 1000000, 115200, 2000000, 3000000, 4000000, 4500000, 9600, 0};
	static const long dxl1[] = {1000000, 500000, 400000, 250000, 200000, 117647, 57600, 9600, 0};
	static const long feetech[] = {1000000, 500000, 250000, 128000, 115200, 76800, 57600, 38400, 0};
	return !strcmp(protocol, "dxl2") ? dxl2 : !strcmp(protocol, "dxl1") ? dxl1 : feetech;
}

int cmd_scan(int argc, char **argv)
{
	static const struct option longopts[] = {
	    {"port", required_argument, NULL, 'p'},
	    {"protocol", required_argument, NULL, 'P'},
	    {"baud", required_argument, NULL, 'b'},
	    {"ids", required_argument, NULL, 'i'},
	    {"transport", required_argument, NULL, 't'},
	    {"margin-us", required_argument, NULL, 'm'},
	    {"echo", required_argument, NULL, 'e'},
	    {"all-bauds", no_argument, NULL, 'A'},
	    CLI_OPT_HELP,
	    {NULL, 0, NULL, 0},
	};
	struct cli_opts cl = {.longopts = longopts, .help = help};
	struct amb_bus_config c;
	struct amb_bus_found found[254];
	const struct amb_proto *p;
	struct amb_bus *bus;
	const char *port = NULL, *protocol = NULL, *transport = NULL, *ids = NULL;
	int first = 0, last, opt, n = 0, echo = AMB_ECHO_AUTO, all_bauds = 0;
	const long *bauds;
	long baud = 1000000, margin = -1;

	while ((opt = cli_getopt(argc, argv, &cl)) > 0) {
		switch (opt) {
		case 'p':
			port = optarg;
			break;
		case 'P':
			protocol = optarg;
			break;
		case 'b':
			if (cli_parse_baud(optarg, &baud))
				return CLI_EXIT_USAGE;
			break;
		case 'i':
			ids = optarg;
			break;
		case 't':
			transport = optarg;
			break;
		case 'A':
			all_bauds = 1;
			break;
		case 'e':
			if (amb_bus_echo_from_name(optarg, &echo))
				return cli_usage_error("--echo: '%s' is not auto, on or off", optarg);
			break;
		case 'm':
			if (amb_parse_long(optarg, &margin) || margin < 0 || margin > 10000000)
				return cli_usage_error("--margin-us: '%s' is not microseconds in 0..10000000",
						       optarg);
			break;
		}
	}
	if (opt < 0)
		return cl.status;
	if (!port)
		return cli_usage_error("--port is required");
	if (!protocol)
		return cli_usage_error("--protocol is required (%s)", cli_protocol_names());
	p = amb_proto_find(protocol);
	if (!p)
		return cli_usage_error("--protocol: unknown protocol '%s' (%s)", protocol,
				       cli_protocol_names());
	/* the ids the protocol can address, as 'ambler sim --ids' takes them */
	last = p->max_id;
	if (ids && cli_parse_id_range("--ids", ids, p->max_id, &first, &last))
		return CLI_EXIT_USAGE;
	if (!transport)
		transport = amb_transport_default();
	if (!amb_transport_find(transport) || !strcmp(transport, "sim"))
		return cli_usage_error("--transport: '%s' is not pty or serial", transport);

	bauds = all_bauds ? standard_bauds(protocol) : (const long[]){baud, 0};
	for (const long *b = bauds; *b; b++) {
		int k;
		amb_bus_config_init(&c);
		c.protocol = protocol;
		c.transport = transport;
		c.port = port;
		c.baud = (uint32_t)*b;
		c.margin_us = margin;
		c.echo = echo;
		bus = amb_bus_open(&c);
		if (!bus) {
			cli_port_error(port, NULL, errno);
			return CLI_EXIT_IO;
		}
		k = amb_bus_scan(bus, first, last, found, sizeof found / sizeof found[0]);
		if (k < 0) {
			cli_error("%s: %s", port, amb_strerror(errno));
			amb_bus_close(bus);
			return CLI_EXIT_IO;
		}
		if (k > 0 && n == 0)
			printf(all_bauds ? "baud\tid\tmodel\tname\n" : "id\tmodel\tname\n");
		for (int i = 0; i < k; i++) {
			if (all_bauds)
				printf("%ld\t", *b);
			printf("%u\t%u\t%s\n", found[i].id, found[i].model_number,
			       found[i].model ? found[i].model->name : "unknown");
		}
		n += k;
		amb_bus_close(bus);
	}
	if (n == 0 && all_bauds) {
		cli_error("no servo answered on %s (%s, any standard rate, ids %d-%d): check power, "
			  "wiring and --protocol",
			  port, protocol, first, last);
		return CLI_EXIT_FAIL;
	}
	if (n == 0) {
		cli_error("no servo answered on %s (%s, %ld bps, ids %d-%d); try 'ambler scan --port "
			  "%s --protocol %s --all-bauds'",
			  port, protocol, baud, first, last, port, protocol);
		return CLI_EXIT_FAIL;
	}
	fprintf(stderr, "%s: %d servo%s on %s\n", cli_prog, n, n == 1 ? "" : "s", port);
	return CLI_EXIT_OK;
}
