/* SPDX-License-Identifier: MIT */
/**
 * @file text.h
 * @brief The one number rule and the whole-file reads and writes that every
 * ambler reader and the ambler tool share.
 *
 * A number is the whole string: no blanks around it, nothing after it. It is
 * finite: "nan", "inf" and a value too large for a double (1e999) are
 * refused. A value too small to represent exactly (1e-400, a subnormal such as
 * 5e-324) reads as the nearest double, so every number ambler writes reads back
 * bit for bit. Whole numbers are decimal or 0x hexadecimal, never octal ("010"
 * is ten), and must fit a long.
 */
#ifndef AMBLER_TEXT_H
#define AMBLER_TEXT_H

#include "ambler/common.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Read s as a finite double ("-0" reads as 0, so files round-trip).
 * @return 0, or -1 with errno EINVAL (not a number, trailing text, NaN,
 *         infinity) or ERANGE (too large); *out is then unchanged.
 */
AMB_API int amb_parse_double(const char *s, double *out);

/**
 * Read s as a whole number, decimal or 0x hexadecimal, with an optional sign.
 * @return 0, or -1 with errno EINVAL (not a whole number) or ERANGE (does not
 *         fit a long); *out is then unchanged.
 */
AMB_API int amb_parse_long(const char *s, long *out);

/** Largest file amb_read_file() reads (bytes); larger ones fail with EFBIG. */
#define AMB_READ_MAX ((size_t)128 << 20)

/**
 * Read a whole file.
 * @return the text, NUL-terminated, owned by the caller (free()); its length
 *         in *len (may be NULL). NULL with errno (EFBIG above AMB_READ_MAX).
 */
AMB_API char *amb_read_file(const char *path, size_t *len);

/**
 * Write a file atomically (a temporary file, fsync, then rename), so a reader
 * never sees half of it and a failed or interrupted write leaves the old file
 * as it was. A symbolic link to a file has its file replaced (the link stays);
 * an existing non-regular file (FIFO, device) is written in place. Every file
 * ambler writes whole goes through here. @return 0, or -1 with errno.
 */
AMB_API int amb_write_file(const char *path, const char *data, size_t len);

#ifdef __cplusplus
}
#endif

#endif
