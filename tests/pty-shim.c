/* SPDX-License-Identifier: MIT */
/*
 * LD_PRELOAD shim, built for the tests only, that lets libserialport 0.1.1
 * open a pseudo-terminal, so the tests drive the very transport users get on
 * a real port ("serial") against `ambler sim`'s pty.
 *
 * libserialport refuses a pty twice over:
 *  - sp_get_port_by_name() lstat()s /sys/class/tty/NAME and reads the link
 *    (to tell USB from native from Bluetooth); a pty's NAME is "pts/N",
 *    which sysfs does not have. Here that entry is a link into
 *    devices/virtual, as a native port's would be.
 *  - sp_open() and every setting read and set the modem-control lines
 *    (TIOCMGET, TIOCMBIS, ...), which a pty lacks (ENOTTY). Here a pty
 *    answers them from one remembered set of lines.
 * Everything else, and every path or fd that is not a pty, goes to libc.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

static const char sys_pts[] = "/sys/class/tty/pts/";

static int is_pts_entry(const char *path)
{
	return path && !strncmp(path, sys_pts, sizeof sys_pts - 1);
}

static void *next(const char *name)
{
	return dlsym(RTLD_NEXT, name);
}

static int fake_link(struct stat *st)
{
	memset(st, 0, sizeof *st);
	st->st_mode = S_IFLNK | 0777;
	return 0;
}

/* glibc before 2.33 (and libraries built against it, as Debian 12's is) call __lxstat. */
int __lxstat(int ver, const char *path, struct stat *st);
int __lxstat(int ver, const char *path, struct stat *st)
{
	int (*real)(int, const char *, struct stat *);
	if (is_pts_entry(path))
		return fake_link(st);
	*(void **)&real = next("__lxstat");
	return real(ver, path, st);
}

int lstat(const char *restrict path, struct stat *restrict st)
{
	int (*real)(const char *, struct stat *);
	if (is_pts_entry(path))
		return fake_link(st);
	*(void **)&real = next("lstat");
	return real(path, st);
}

ssize_t readlink(const char *restrict path, char *restrict buf, size_t n)
{
	ssize_t (*real)(const char *, char *, size_t);
	if (is_pts_entry(path)) {
		char target[256];
		int k = snprintf(target, sizeof target, "../../devices/virtual/tty/pts%s",
				 path + sizeof sys_pts - 1);
		if (k < 0 || (size_t)k > n) {
			errno = ENAMETOOLONG;
			return -1;
		}
		memcpy(buf, target, (size_t)k); /* readlink does not terminate */
		return k;
	}
	*(void **)&real = next("readlink");
	return real(path, buf, n);
}

/* UNIX 98 pty slaves: majors 136..143 */
static int is_pty(int fd)
{
	struct stat st;
	return fstat(fd, &st) == 0 && S_ISCHR(st.st_mode) && major(st.st_rdev) >= 136 &&
	       major(st.st_rdev) <= 143;
}

int ioctl(int fd, unsigned long request, ...)
{
	static int lines = TIOCM_DTR | TIOCM_RTS;
	int (*real)(int, unsigned long, ...);
	va_list ap;
	void *arg;
	int rc;
	va_start(ap, request);
	arg = va_arg(ap, void *);
	va_end(ap);
	*(void **)&real = next("ioctl");
	rc = real(fd, request, arg);
	if (rc < 0 && errno == ENOTTY &&
	    (request == TIOCMGET || request == TIOCMSET || request == TIOCMBIS ||
	     request == TIOCMBIC) &&
	    is_pty(fd)) {
		int *v = arg;
		if (request == TIOCMGET)
			*v = lines;
		else if (request == TIOCMSET)
			lines = *v;
		else if (request == TIOCMBIS)
			lines |= *v;
		else
			lines &= ~*v;
		return 0;
	}
	return rc;
}
