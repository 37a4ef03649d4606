/* SPDX-License-Identifier: MIT */
/**
 * @file common.h
 * @brief Export macro, error codes and diagnostics shared by every ambler module.
 *
 * Conventions (all modules): functions return 0 (or a count) on success and
 * -1 with errno set on failure; constructors return NULL with errno set.
 * errno is either a system code (ENOMEM, EINVAL, ENOENT, ...) or one of the
 * AMB_E* codes below, which live in a private range above all system codes.
 * The library never prints: parsers fill a struct amb_diag that the caller
 * reports as "file:line: message".
 */
#ifndef AMBLER_COMMON_H
#define AMBLER_COMMON_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define AMB_API __attribute__((visibility("default")))
#else
#define AMB_API
#endif

/** First ambler-specific errno value; far above any system errno. */
#define AMB_EBASE 0x414d0000

/** ambler-specific errno values (see amb_strerror()). */
enum amb_errno {
	AMB_EPARSE = AMB_EBASE + 1, /**< malformed input file */
	AMB_EINCONSISTENT,          /**< well-formed but contradictory data */
	AMB_EVERSION,               /**< unsupported format version */
	AMB_ECRC,                   /**< packet CRC or checksum mismatch */
	AMB_EHEADER,                /**< packet header not found */
	AMB_ELENGTH,                /**< packet length field impossible */
	AMB_ETRUNC,                 /**< packet truncated */
	AMB_EID,                    /**< reply from an unexpected servo id */
	AMB_EINSTR,                 /**< unexpected instruction in a reply */
	AMB_ETIMEOUT,               /**< servo did not answer in time */
	AMB_ESTATUS,                /**< servo reported an error in its status */
	AMB_EHWERR,                 /**< servo reported a hardware error (alarm) */
	AMB_ENOSERVO,               /**< no such servo on the bus */
	AMB_ERANGE,                 /**< value outside the calibrated range */
	AMB_EFIT,                   /**< fit residual above threshold */
	AMB_ENOTSUP,                /**< not supported by this protocol/model */
	AMB_EECHO,                  /**< the adapter's echo differed from what was sent */
	AMB_ELAST
};

/**
 * Describe an errno value, system or ambler-specific.
 * @return a static string; never NULL.
 */
AMB_API const char *amb_strerror(int errnum);

/** Where and why a file failed to load. line is 0 when not line-specific. */
struct amb_diag {
	char file[256];
	int line;
	char msg[256];
};

/**
 * Record a diagnostic (printf-style) and set errno to err. Returns -1 so
 * parsers can write `return amb_diag_set(d, file, line, AMB_EPARSE, ...)`.
 * d may be NULL.
 */
AMB_API int amb_diag_set(struct amb_diag *d, const char *file, int line, int err,
			 const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 5, 6)))
#endif
	;

#ifdef __cplusplus
}
#endif

#endif
