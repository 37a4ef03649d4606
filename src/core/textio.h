/* SPDX-License-Identifier: MIT */
/* Internal: line/token reader with file:line diagnostics, number formatting,
 * and the few file operations the core's parsers need. */
#ifndef AMBLER_CORE_TEXTIO_H
#define AMBLER_CORE_TEXTIO_H

#include "ambler/common.h"
#include "ambler/text.h" /* amb_parse_double, amb_parse_long, amb_read_file, amb_write_file */

#include <stddef.h>

/* Reads text line by line; '#' starts a comment; tokens split on blanks. */
struct amb_lines {
	const char *text, *end, *pos; /* whole text, its end, start of next line */
	const char *name;             /* file name for diagnostics */
	struct amb_diag *diag;
	int line;                     /* number of the current line, 1-based */
	int failed;
	char buf[8192];               /* current line, tokens NUL-split in place */
	char *tok;                    /* next token in buf */
	char *rest;                   /* rest of line after the key, unsplit copy */
	char rest_buf[8192];
};

void amb_lines_init(struct amb_lines *L, const char *text, size_t len, const char *name,
		    struct amb_diag *d);
/* Next non-empty line; returns its first token (the key), or NULL at the end
 * or on an over-long line (then L->failed is set and the diagnostic filled). */
const char *amb_lines_next(struct amb_lines *L);
/* Next token of the current line, or NULL. */
const char *amb_lines_token(struct amb_lines *L);
/* The current line after its key, blanks trimmed (comments removed). */
const char *amb_lines_rest(struct amb_lines *L);
/* Diagnostic at the current line; sets L->failed; returns -1. */
int amb_lines_error(struct amb_lines *L, int err, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* A bounded string builder that counts what it would need (snprintf-style). */
struct amb_strbuf {
	char *buf;
	size_t size, len;
};
void amb_strbuf_init(struct amb_strbuf *b, char *buf, size_t size);
void amb_strbuf_printf(struct amb_strbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Shortest decimal that reads back as exactly the same double. */
void amb_strbuf_double(struct amb_strbuf *b, double v);

/* amb_read_file, and on failure d says "cannot read: REASON" for path (errno kept). */
char *amb_read_file_diag(const char *path, size_t *len, struct amb_diag *d);
/* Names in dir ending with suffix; *names malloc'd. Count, or -1/errno. */
int amb_list_dir(const char *dir, const char *suffix, char ***names);
void amb_list_free(char **names, int n);

#endif
