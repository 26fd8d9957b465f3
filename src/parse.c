/* parse.c: whole-string decimal numbers with a range, one success convention
 * (fs_status) and one message form for every caller; and the blank trimming
 * of the `key = value` readers.
 */
#include "parse.h"

#include "dtoa.h"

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

/* s as an integer in scientific notation: [sign] digits [. digits] e|E [sign]
 * digits, blanks around.  1, with the sign in *neg and the magnitude in *mag,
 * when its value is an exact integer of at most 2^64 - 1 (1e6, 2.5e3); 2 when
 * it is an integer beyond that (1e400); 0 otherwise (1.5e0 and 1e-3 are not
 * integers, 1e3x is not a number). */
static int sci_integer(const char *s, int *neg, uint64_t *mag)
{
    char dig[40];
    int nd = 0, frac = 0, dot = 0, any = 0;
    while (isspace((unsigned char)*s))
        s++;
    *neg = *s == '-';
    s += *s == '-' || *s == '+';
    for (;; s++) {
        if (isdigit((unsigned char)*s)) {
            any = 1;
            frac += dot;
            if (nd == 0 && *s == '0')
                continue; /* leading zeros */
            if (nd == (int)sizeof dig)
                return 0;
            dig[nd++] = *s;
        } else if (*s == '.' && !dot) {
            dot = 1;
        } else {
            break;
        }
    }
    if (!any || (*s != 'e' && *s != 'E'))
        return 0;
    s++;
    int eneg = *s == '-';
    s += *s == '-' || *s == '+';
    if (!isdigit((unsigned char)*s))
        return 0;
    long x = 0;
    for (; isdigit((unsigned char)*s); s++)
        x = x < 100000 ? 10 * x + (*s - '0') : x;
    if (!only_blanks(s))
        return 0;
    long shift = (eneg ? -x : x) - frac; /* the value: the digits times 10^shift */
    while (shift < 0 && nd > 0 && dig[nd - 1] == '0') {
        nd--;
        shift++;
    }
    if (nd > 0 && shift < 0)
        return 0;
    if (nd > 0 && nd + shift > 20)
        return 2;
    uint64_t v = 0;
    for (int i = 0; i < nd; i++) {
        uint64_t d = (uint64_t)(dig[i] - '0');
        if (v > (UINT64_MAX - d) / 10)
            return 2;
        v = 10 * v + d;
    }
    for (; nd > 0 && shift > 0; shift--) {
        if (v > UINT64_MAX / 10)
            return 2;
        v *= 10;
    }
    *mag = v;
    return 1;
}

/* What the integer messages add when the text was written as a fraction or
 * with an exponent and is not an integer (an integer such as 1e10 is out of
 * the range, which the message states): the rule. */
static const char *int_rule(const char *s)
{
    int neg;
    uint64_t m;
    return s && strpbrk(s, ".eE") && !sci_integer(s, &neg, &m)
               ? " (scientific notation is read when its value is an exact integer, as 1e6 or "
                 "2.5e3 are)"
               : "";
}

fs_status fs_parse_i64(const char *s, int64_t lo, int64_t hi, const char *what, int64_t *out,
                       fs_error *e)
{
    if (s) {
        char *end;
        errno = 0;
        long long x = strtoll(s, &end, 10);
        int neg;
        uint64_t m;
        if ((errno || end == s || !only_blanks(end)) && sci_integer(s, &neg, &m) == 1 &&
            m <= (uint64_t)INT64_MAX + neg) {
            errno = 0;
            end = (char *)"";
            x = neg ? (long long)(0 - m) : (long long)m;
        }
        if (!errno && end != s && only_blanks(end) && x >= lo && x <= hi) {
            *out = (int64_t)x;
            return FS_OK;
        }
    }
    return fs_fail(e, FS_EINVAL, "%s must be an integer in [%" PRId64 ", %" PRId64 "], got '%s'%s",
                   what, lo, hi, s ? s : "", int_rule(s));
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
            int neg;
            uint64_t m;
            if ((errno || end == p || !only_blanks(end)) && sci_integer(p, &neg, &m) == 1) {
                errno = 0;
                end = (char *)"";
                x = m;
            }
            if (!errno && end != p && only_blanks(end) && x >= lo && x <= hi) {
                *out = (uint64_t)x;
                return FS_OK;
            }
        }
    }
    return fs_fail(e, FS_EINVAL, "%s must be an integer in [%" PRIu64 ", %" PRIu64 "], got '%s'%s",
                   what, lo, hi, s ? s : "", int_rule(s));
}

fs_status fs_parse_f64(const char *s, double lo, double hi, const char *what, double *out,
                       fs_error *e)
{
    if (s) {
        /* most numbers by the fast exact reader, the rest by strtod (the
         * same value for every number the reader takes) */
        double x;
        const char *fend;
        if (fs_parse_decimal(s, &x, &fend) && only_blanks(fend) && x >= lo && x <= hi) {
            *out = x;
            return FS_OK;
        }
        char *end;
        errno = 0;
        x = strtod(s, &end);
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
