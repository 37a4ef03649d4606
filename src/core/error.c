/* SPDX-License-Identifier: MIT */
#include "ambler/common.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static const char *const amb_messages[] = {
	[AMB_EPARSE - AMB_EBASE] = "malformed input",
	[AMB_EINCONSISTENT - AMB_EBASE] = "inconsistent data",
	[AMB_EVERSION - AMB_EBASE] = "unsupported format version",
	[AMB_ECRC - AMB_EBASE] = "packet CRC or checksum mismatch",
	[AMB_EHEADER - AMB_EBASE] = "packet header not found",
	[AMB_ELENGTH - AMB_EBASE] = "impossible packet length",
	[AMB_ETRUNC - AMB_EBASE] = "packet truncated",
	[AMB_EID - AMB_EBASE] = "reply from unexpected servo id",
	[AMB_EINSTR - AMB_EBASE] = "unexpected instruction in reply",
	[AMB_ETIMEOUT - AMB_EBASE] = "servo did not answer in time",
	[AMB_ESTATUS - AMB_EBASE] = "servo reported an error",
	[AMB_EHWERR - AMB_EBASE] = "servo hardware error",
	[AMB_ENOSERVO - AMB_EBASE] = "no such servo",
	[AMB_ERANGE - AMB_EBASE] = "value outside calibrated range",
	[AMB_EFIT - AMB_EBASE] = "fit residual above threshold",
	[AMB_ENOTSUP - AMB_EBASE] = "not supported by this protocol or model",
	[AMB_EECHO - AMB_EBASE] = "the adapter's echo differs from what was sent (bus collision or wiring)",
};

const char *amb_strerror(int errnum)
{
	if (errnum > AMB_EBASE && errnum < AMB_ELAST) {
		const char *m = amb_messages[errnum - AMB_EBASE];
		return m ? m : "unknown ambler error";
	}
	return strerror(errnum);
}

int amb_diag_set(struct amb_diag *d, const char *file, int line, int err, const char *fmt, ...)
{
	if (d) {
		va_list ap;
		snprintf(d->file, sizeof d->file, "%s", file ? file : "");
		d->line = line;
		va_start(ap, fmt);
		vsnprintf(d->msg, sizeof d->msg, fmt, ap);
		va_end(ap);
	}
	errno = err;
	return -1;
}
