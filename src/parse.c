/* parse.c: whole-string decimal numbers with a range, one success convention
 * (fs_status) and one message form for every caller; and the blank trimming
 * of the `key = value` readers.
 */
#include "parse.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* 1 when only blanks follow end (strtoll and strtod skip leading ones). */
static int only_blanks(const char *end)
{
    while (isspace((unsigned char)*end))
        end++;
    return *end == '\0';
}

fs_status fs_parse_i64(const char *s, int64_t lo, int64_t hi, const char *what, int64_t *out,
                       fs_error *e)
{
    if (s) {
        char *end;
        errno = 0;
        long long x = strtoll(s, &end, 10);
        if (!errno && end != s && only_blanks(end) && x >= lo && x <= hi) {
            *out = (int64_t)x;
            return FS_OK;
        }
    }
    return fs_fail(e, FS_EINVAL, "%s must be an integer in [%" PRId64 ", %" PRId64 "], got '%s'",
                   what, lo, hi, s ? s : "");
}

fs_status fs_parse_u64(const char *s, uint64_t lo, uint64_t hi, const char *what, uint64_t *out,
                       fs_error *e)
{
    if (s) {
        const char *p = s;
        while (isspace((unsigned char)*p))
            p++;
        /* strtoull accepts "-1" as 2^64 - 1: no sign at all */
        if (*p != '-' && *p != '+') {
            char *end;
            errno = 0;
            unsigned long long x = strtoull(p, &end, 10);
            if (!errno && end != p && only_blanks(end) && x >= lo && x <= hi) {
                *out = (uint64_t)x;
                return FS_OK;
            }
        }
    }
    return fs_fail(e, FS_EINVAL, "%s must be an integer in [%" PRIu64 ", %" PRIu64 "], got '%s'",
                   what, lo, hi, s ? s : "");
}

fs_status fs_parse_f64(const char *s, double lo, double hi, const char *what, double *out,
                       fs_error *e)
{
    if (s) {
        char *end;
        errno = 0;
        double x = strtod(s, &end);
        /* errno: overflow and underflow (ERANGE) are refused, as before */
        if (!errno && end != s && only_blanks(end) && isfinite(x) && x >= lo && x <= hi) {
            *out = x;
            return FS_OK;
        }
    }
    return fs_fail(e, FS_EINVAL, "%s must be a number in [%g, %g], got '%s'", what, lo, hi,
                   s ? s : "");
}

char *fs_trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    char *t = s + strlen(s);
    while (t > s && isspace((unsigned char)t[-1]))
        *--t = 0;
    return s;
}

int fs_kv_line(const char **text, char *line, size_t size, int *lineno, char **out)
{
    const char *s = *text;
    while (*s) {
        const char *nl = strchr(s, '\n');
        size_t len = nl ? (size_t)(nl - s) : strlen(s);
        ++*lineno;
        if (len >= size)
            return -1;
        memcpy(line, s, len);
        line[len] = 0;
        s += len + (nl ? 1 : 0);
        *text = s;
        char *l = fs_trim(line);
        if (*l && *l != '#') {
            *out = l;
            return 1;
        }
    }
    return 0;
}
