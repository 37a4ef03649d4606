/* SPDX-License-Identifier: MIT */
#include "core/textio.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

void amb_lines_init(struct amb_lines *L, const char *text, size_t len, const char *name,
		    struct amb_diag *d)
{
	memset(L, 0, sizeof *L);
	/* an editor's UTF-8 byte order mark is not part of the first line */
	if (len >= 3 && !memcmp(text, "\xef\xbb\xbf", 3)) {
		text += 3;
		len -= 3;
	}
	L->text = L->pos = text;
	L->end = text + len;
	L->name = name;
	L->diag = d;
}

int amb_lines_error(struct amb_lines *L, int err, const char *fmt, ...)
{
	char msg[sizeof L->diag->msg];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	L->failed = 1;
	return amb_diag_set(L->diag, L->name, L->line, err, "%s", msg);
}

static int is_blank(char c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

const char *amb_lines_next(struct amb_lines *L)
{
	while (L->pos < L->end) {
		const char *eol = memchr(L->pos, '\n', (size_t)(L->end - L->pos));
		size_t n = eol ? (size_t)(eol - L->pos) : (size_t)(L->end - L->pos);
		char *hash, *p, *e;
		L->line++;
		if (n >= sizeof L->buf) {
			amb_lines_error(L, AMB_EPARSE, "line longer than %zu characters", sizeof L->buf - 1);
			return NULL;
		}
		memcpy(L->buf, L->pos, n);
		L->buf[n] = '\0';
		L->pos = eol ? eol + 1 : L->end;
		if (memchr(L->buf, '\0', n)) {
			amb_lines_error(L, AMB_EPARSE, "NUL byte in text");
			return NULL;
		}
		hash = strchr(L->buf, '#');
		if (hash)
			*hash = '\0';
		p = L->buf;
		while (*p && is_blank(*p))
			p++;
		if (!*p)
			continue;
		/* copy of the rest after the key, trimmed */
		e = p;
		while (*e && !is_blank(*e))
			e++;
		{
			const char *r = e;
			size_t rl;
			while (*r && is_blank(*r))
				r++;
			rl = strlen(r);
			while (rl && is_blank(r[rl - 1]))
				rl--;
			memcpy(L->rest_buf, r, rl);
			L->rest_buf[rl] = '\0';
			L->rest = L->rest_buf;
		}
		if (*e)
			*e++ = '\0';
		L->tok = e;
		return p;
	}
	return NULL;
}

const char *amb_lines_token(struct amb_lines *L)
{
	char *p = L->tok, *start;
	if (!p)
		return NULL;
	while (*p && is_blank(*p))
		p++;
	if (!*p) {
		L->tok = p;
		return NULL;
	}
	start = p;
	while (*p && !is_blank(*p))
		p++;
	if (*p)
		*p++ = '\0';
	L->tok = p;
	return start;
}

const char *amb_lines_rest(struct amb_lines *L)
{
	return L->rest ? L->rest : "";
}

/* The one number rule (ambler/text.h): whole string, no blanks, finite; an
 * underflow reads as the nearest double so that written numbers read back. */
int amb_parse_double(const char *s, double *out)
{
	char *end;
	double v;
	if (!s || !*s || isspace((unsigned char)*s)) {
		errno = EINVAL;
		return -1;
	}
	errno = 0;
	v = strtod(s, &end);
	if (end == s || *end || isnan(v) || (isinf(v) && errno != ERANGE)) {
		errno = EINVAL;
		return -1;
	}
	if (isinf(v)) {
		errno = ERANGE;
		return -1;
	}
	*out = v == 0.0 ? 0.0 : v; /* -0 reads as 0, so files round-trip bit for bit */
	return 0;
}

int amb_parse_long(const char *s, long *out)
{
	const char *digits = s;
	char *end;
	long v;
	if (!s || !*s || isspace((unsigned char)*s)) {
		errno = EINVAL;
		return -1;
	}
	digits += *digits == '-' || *digits == '+';
	errno = 0;
	/* decimal, or hexadecimal with 0x; never octal: "010" is ten */
	v = strtol(s, &end, digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X') ? 16 : 10);
	if (errno == ERANGE)
		return -1;
	if (end == s || *end || isspace((unsigned char)*digits)) {
		errno = EINVAL;
		return -1;
	}
	*out = v;
	return 0;
}

void amb_strbuf_init(struct amb_strbuf *b, char *buf, size_t size)
{
	b->buf = buf;
	b->size = size;
	b->len = 0;
	if (buf && size)
		buf[0] = '\0';
}

void amb_strbuf_printf(struct amb_strbuf *b, const char *fmt, ...)
{
	va_list ap;
	size_t room = b->len < b->size ? b->size - b->len : 0;
	int n;
	va_start(ap, fmt);
	n = vsnprintf(room ? b->buf + b->len : NULL, room, fmt, ap);
	va_end(ap);
	if (n > 0)
		b->len += (size_t)n;
}

void amb_strbuf_double(struct amb_strbuf *b, double v)
{
	char tmp[40];
	if (v == 0.0)
		v = 0.0; /* no "-0" */
	for (int prec = 6; prec <= 17; prec++) {
		snprintf(tmp, sizeof tmp, "%.*g", prec, v);
		if (strtod(tmp, NULL) == v)
			break;
	}
	amb_strbuf_printf(b, "%s", tmp);
}

char *amb_read_file(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	char *buf = NULL;
	size_t n = 0, cap = 0;
	if (!f)
		return NULL;
	for (;;) {
		size_t r;
		if (cap - n < 4097) {
			char *nb;
			/* no input of ambler is this large: refuse /dev/zero and the like */
			if (cap >= AMB_READ_MAX) {
				free(buf);
				fclose(f);
				errno = EFBIG;
				return NULL;
			}
			cap = cap ? cap * 2 : 8192;
			nb = realloc(buf, cap);
			if (!nb) {
				free(buf);
				fclose(f);
				errno = ENOMEM;
				return NULL;
			}
			buf = nb;
		}
		r = fread(buf + n, 1, 4096, f);
		n += r;
		if (r < 4096) {
			if (ferror(f)) {
				int err = errno;
				free(buf);
				fclose(f);
				errno = err ? err : EIO;
				return NULL;
			}
			break;
		}
	}
	fclose(f);
	buf[n] = '\0';
	if (len)
		*len = n;
	return buf;
}

char *amb_read_file_diag(const char *path, size_t *len, struct amb_diag *d)
{
	char *text = amb_read_file(path, len);
	if (!text)
		amb_diag_set(d, path, 0, errno, "cannot read: %s", amb_strerror(errno));
	return text;
}

/* Straight into an existing file that is not a plain one (a FIFO, /dev/stdout):
 * renaming over it would replace the device. */
static int write_in_place(const char *path, const char *data, size_t len)
{
	FILE *f = fopen(path, "wb");
	int err;
	if (!f)
		return -1;
	if (fwrite(data, 1, len, f) != len || fflush(f) != 0) {
		err = errno;
		fclose(f);
		errno = err;
		return -1;
	}
	return fclose(f);
}

/* The bytes on the disk before the name points at them: a crash leaves the old file or the new. */
static int write_synced(FILE *f, const char *data, size_t len)
{
	if (fwrite(data, 1, len, f) != len || fflush(f) != 0 || fsync(fileno(f)) != 0)
		return -1;
	return 0;
}

int amb_write_file(const char *path, const char *data, size_t len)
{
	char tmp[4096], target[PATH_MAX];
	struct stat st;
	FILE *f;
	int err;
	if (lstat(path, &st) == 0 && S_ISLNK(st.st_mode) && stat(path, &st) == 0 &&
	    S_ISREG(st.st_mode) && realpath(path, target)) {
		path = target; /* a link to a file: replace the file, keep the link */
	} else if (lstat(path, &st) == 0 && !S_ISREG(st.st_mode)) {
		return write_in_place(path, data, len);
	}
	if (snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid()) >= (int)sizeof tmp) {
		errno = ENAMETOOLONG;
		return -1;
	}
	f = fopen(tmp, "wb");
	if (!f)
		return -1;
	if (write_synced(f, data, len) != 0) {
		err = errno;
		fclose(f);
		unlink(tmp);
		errno = err;
		return -1;
	}
	if (fclose(f) != 0 || rename(tmp, path) != 0) {
		err = errno;
		unlink(tmp);
		errno = err;
		return -1;
	}
	return 0;
}

int amb_list_dir(const char *dir, const char *suffix, char ***names)
{
	DIR *d = opendir(dir);
	struct dirent *ent;
	char **list = NULL;
	int n = 0, cap = 0;
	size_t sl = strlen(suffix);
	if (!d)
		return -1;
	while ((ent = readdir(d)) != NULL) {
		size_t l = strlen(ent->d_name);
		if (ent->d_name[0] == '.' || l <= sl || strcmp(ent->d_name + l - sl, suffix))
			continue;
		if (n == cap) {
			char **nl = realloc(list, sizeof *list * (size_t)(cap = cap ? cap * 2 : 16));
			if (!nl)
				goto nomem;
			list = nl;
		}
		if (!(list[n] = strdup(ent->d_name)))
			goto nomem;
		n++;
	}
	closedir(d);
	*names = list;
	return n;
nomem:
	closedir(d);
	amb_list_free(list, n);
	errno = ENOMEM;
	return -1;
}

void amb_list_free(char **names, int n)
{
	for (int i = 0; i < n; i++)
		free(names[i]);
	free(names);
}
