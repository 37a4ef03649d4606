/* SPDX-License-Identifier: MIT */
/* ambler bench: every module's speed figures, each with its baseline. */
#include "bench.h"
#include "cli.h"
#include "commands.h"

#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_FIGURES 128

struct bench_report {
	int n;
	int missed; /* figures below their target */
	double wire_target;
	struct {
		char key[48], unit[16], label[96];
		double value;
	} fig[MAX_FIGURES];
};

void bench_add(struct bench_report *r, const char *key, double value, const char *unit, const char *label)
{
	if (r->n == MAX_FIGURES)
		return;
	snprintf(r->fig[r->n].key, sizeof r->fig[r->n].key, "%s", key);
	snprintf(r->fig[r->n].unit, sizeof r->fig[r->n].unit, "%s", unit);
	snprintf(r->fig[r->n].label, sizeof r->fig[r->n].label, "%s", label);
	r->fig[r->n].value = value;
	r->n++;
}

void bench_add_target(struct bench_report *r, const char *key, double value, double target,
		      const char *unit, const char *label)
{
	bench_add(r, key, value, unit, label);
	if (value < target) {
		r->missed++;
		cli_error("%s is %.4f, below its target %.4f", key, value, target);
	}
}

double bench_wire_target(const struct bench_report *r)
{
	return r->wire_target;
}

uint64_t bench_now_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static const struct {
	const char *name;
	int (*run)(struct bench_report *r, int quick);
} sections[] = {
	{ "core", bench_core },
	{ "bus", bench_bus },
	{ "run", bench_run },
	{ "modbus", bench_modbus },
};

static void help(void)
{
	printf("usage: ambler bench [--json] [--quick] [--only SECTION] [--wire-target F]\n\n"
	       "Measure speed; every figure is measured in this run, with its baseline.\n"
	       "Sections:");
	for (size_t i = 0; i < sizeof sections / sizeof sections[0]; i++)
		printf(" %s", sections[i].name);
	printf("\n\n  --json           machine-readable output\n"
	       "  --quick          shorter runs (less precise)\n"
	       "  --only SECTION   run one section\n"
	       "  --wire-target F  fraction of the wire limit the bus's real-transport\n"
	       "                   cycles must reach (default 0.95; 0: no target)\n"
	       "  -h, --help\n");
}

int cmd_bench(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "json", no_argument, NULL, 'j' }, { "quick", no_argument, NULL, 'q' },
		{ "only", required_argument, NULL, 'o' },
		{ "wire-target", required_argument, NULL, 'w' }, CLI_OPT_HELP,
		{ NULL, 0, NULL, 0 },
	};
	struct cli_opts cl = { .longopts = longopts, .help = help };
	static struct bench_report report;
	int json = 0, quick = 0, opt, found = 0;
	const char *only = NULL;

	report.wire_target = 0.95;

	while ((opt = cli_getopt(argc, argv, &cl)) > 0) {
		switch (opt) {
		case 'j':
			json = 1;
			break;
		case 'q':
			quick = 1;
			break;
		case 'o':
			only = optarg;
			break;
		case 'w': {
			char *end;
			report.wire_target = strtod(optarg, &end);
			if (end == optarg || *end || !(report.wire_target >= 0 && report.wire_target <= 1))
				return cli_usage_error("--wire-target: '%s' is not a fraction in 0..1",
						       optarg);
			break;
		}
		}
	}
	if (opt < 0)
		return cl.status;
	for (size_t i = 0; i < sizeof sections / sizeof sections[0]; i++) {
		if (only && strcmp(only, sections[i].name))
			continue;
		found = 1;
		if (sections[i].run(&report, quick) < 0)
			return CLI_EXIT_FAIL;
	}
	if (!found) {
		struct cli_list names = {0};
		for (size_t i = 0; i < sizeof sections / sizeof sections[0]; i++)
			cli_list_add(&names, sections[i].name);
		return cli_usage_error("--only: no section '%s' (%s)", only, names.text);
	}
	if (json) {
		printf("{");
		for (int i = 0; i < report.n; i++)
			printf("%s\n  \"%s\": %.6g", i ? "," : "", report.fig[i].key, report.fig[i].value);
		printf("\n}\n");
	} else {
		for (int i = 0; i < report.n; i++)
			printf("%-58s %14.4g %s\n", report.fig[i].label, report.fig[i].value, report.fig[i].unit);
	}
	if (report.missed) {
		cli_error("%d figure%s below %s target", report.missed,
			  report.missed == 1 ? "" : "s", report.missed == 1 ? "its" : "their");
		return CLI_EXIT_FAIL;
	}
	return CLI_EXIT_OK;
}
