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
	       "  --echo E          auto, on or off: the adapter echoes what it sends\n"
	       "                    (default auto: the first ping tells)\n"
	       "  --margin-us US    added to every reply timeout (default: the transport's)\n"
	       "  -h, --help\n");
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
	    CLI_OPT_HELP,
	    {NULL, 0, NULL, 0},
	};
	struct cli_opts cl = {.longopts = longopts, .help = help};
	struct amb_bus_config c;
	struct amb_bus_found found[254];
	const struct amb_proto *p;
	struct amb_bus *bus;
	const char *port = NULL, *protocol = NULL, *transport = NULL, *ids = NULL;
	int first = 0, last, opt, n, echo = AMB_ECHO_AUTO;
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

	amb_bus_config_init(&c);
	c.protocol = protocol;
	c.transport = transport;
	c.port = port;
	c.baud = (uint32_t)baud;
	c.margin_us = margin;
	c.echo = echo;
	bus = amb_bus_open(&c);
	if (!bus) {
		cli_port_error(port, NULL, errno);
		return CLI_EXIT_IO;
	}
	n = amb_bus_scan(bus, first, last, found,
			 sizeof found / sizeof found[0]);
	if (n < 0) {
		cli_error("%s: %s", port, amb_strerror(errno));
		amb_bus_close(bus);
		return CLI_EXIT_IO;
	}
	if (n > 0)
		printf("id\tmodel\tname\n");
	for (int i = 0; i < n; i++)
		printf("%u\t%u\t%s\n", found[i].id, found[i].model_number,
		       found[i].model ? found[i].model->name : "unknown");
	amb_bus_close(bus);
	if (n == 0) {
		cli_error("no servo answered on %s (%s, %ld bps, ids %d-%d)", port, protocol, baud,
			  first, last);
		return CLI_EXIT_FAIL;
	}
	fprintf(stderr, "%s: %d servo%s on %s\n", cli_prog, n, n == 1 ? "" : "s", port);
	return CLI_EXIT_OK;
}
