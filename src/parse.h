/* parse.h: the one number parser of the library and the command.  Every
 * function reads a whole decimal string, checks it against [lo, hi] and
 * returns FS_OK or FS_EINVAL with a message naming `what` and the range.
 */
#ifndef FS_PARSE_H
#define FS_PARSE_H

#include "fragsed.h"

#include <stddef.h>
#include <stdint.h>

/* The whole string must be consumed (leading and trailing blanks allowed);
 * s == NULL or empty is an error.  Integers are decimal (an optional sign for
 * fs_parse_i64, none for fs_parse_u64), or in scientific notation when its
 * value is an exact integer (1e6, 2.5e3; not 1.5e0 or 1e-3); doubles are what strtod reads except
 * NaN, infinities and values out of the range of a double.  On error *out is
 * left alone and the message reads "WHAT must be an integer in [LO, HI], got
 * 'S'" (or "a number"). */
fs_status fs_parse_i64(const char *s, int64_t lo, int64_t hi, const char *what, int64_t *out,
                       fs_error *e);
fs_status fs_parse_u64(const char *s, uint64_t lo, uint64_t hi, const char *what, uint64_t *out,
                       fs_error *e);
fs_status fs_parse_f64(const char *s, double lo, double hi, const char *what, double *out,
                       fs_error *e);

/* s without its leading and trailing blanks: the trailing ones are cut off in
 * place (the `key = value` lines of params, config and sweep files). */
char *fs_trim(char *s);
/* The next line of a `key = value` text *text that is neither blank nor a #
 * comment: copied into line[size], trimmed, in *out; *text moves past it and
 * *lineno counts every line read.  1: a line; 0: the text is over; -1: line
 * *lineno does not fit into size - 1 bytes. */
int fs_kv_line(const char **text, char *line, size_t size, int *lineno, char **out);

#endif
