/* test_dtoa.c: the shortest round-trip formatter (src/dtoa.h).  Every output
 * must read back (strtod) to the same bits, have the fewest significant digits
 * that any decimal reading back as v has, and among those be the nearest to v;
 * an independent oracle (printf's correctly rounded P-digit decimal and its
 * neighbour, strtod, bisection over P) decides both, on a million random
 * doubles of the fast path's range, on random bit patterns of the whole range,
 * and on edge cases (zeros, subnormals, powers of two and of ten and their
 * neighbours, the extremes); the layout is checked on literal strings.
 *
 * The reader (fs_parse_decimal): every number it takes must give strtod's
 * bits and end, on the formatter's texts, %.17g, random decimals of 1 to 19
 * digits over the whole exponent range, decimals next to the midpoints
 * between doubles (where rounding is hardest) and fixed notation; it must take
 * nearly all of the formatter's texts, and refuse what it cannot decide or
 * does not read (subnormals, overflow, hexadecimal, inf, nan, too many
 * digits, malformed text). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "dtoa.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint64_t sm_state = 0x9e3779b97f4a7c15ULL;
static uint64_t next64(void)
{
    uint64_t z = (sm_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static double from_bits(uint64_t b)
{
    double x;
    memcpy(&x, &b, sizeof x);
    return x;
}

static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* A decimal as digits D (no trailing zeros) and exponent E of the last digit. */
typedef struct dec {
    uint64_t D;
    int E;
} dec;

static dec normalise(uint64_t D, int E)
{
    while (D && D % 10 == 0) {
        D /= 10;
        E++;
    }
    return (dec){D, E};
}

static int reads_as(uint64_t D, int E, double x)
{
    char t[48];
    snprintf(t, sizeof t, "%llue%d", (unsigned long long)D, E);
    return same_bits(strtod(t, NULL), x);
}

/* Is there a P-digit decimal reading back as a (> 0)?  If so, *out gets the
 * nearest one: printf's rounding to P digits, or failing that its neighbour
 * on the other side of a. */
static int oracle_p(double a, int P, dec *out)
{
    char t[48];
    snprintf(t, sizeof t, "%.*e", P - 1, a);
    uint64_t D = 0;
    const char *c = t;
    for (; *c != 'e'; c++)
        if (*c != '.')
            D = 10 * D + (uint64_t)(*c - '0');
    int E = atoi(c + 1) - (P - 1);
    if (same_bits(strtod(t, NULL), a)) {
        *out = normalise(D, E);
        return 1;
    }
    uint64_t lo = 1;
    for (int i = 1; i < P; i++)
        lo *= 10;
    uint64_t N = D;
    int eN = E;
    if (strtod(t, NULL) < a) {
        if (++N == 10 * lo) {
            N = lo;
            eN++;
        }
    } else if (--N < lo) {
        N = 10 * lo - 1;
        eN--;
    }
    if (reads_as(N, eN, a)) {
        *out = normalise(N, eN);
        return 1;
    }
    return 0;
}

/* The shortest (then nearest) decimal reading back as a > 0: "some P-digit
 * decimal reads back" is monotone in P, so bisect. */
static dec oracle(double a)
{
    int lo = 1, hi = 17;
    dec best = {0, 0}, d;
    assert_true(oracle_p(a, 17, &best));
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (oracle_p(a, mid, &d)) {
            hi = mid;
            best = d;
        } else {
            lo = mid + 1;
        }
    }
    if (hi < 17 && oracle_p(a, hi, &d))
        best = d;
    return best;
}

/* The digits and exponent of the formatter's text (sign and layout removed). */
static dec parse_text(const char *t)
{
    uint64_t D = 0;
    int E = 0, frac = 0, seen_point = 0;
    const char *c = t;
    if (*c == '-')
        c++;
    for (; *c && *c != 'e'; c++) {
        if (*c == '.') {
            seen_point = 1;
            continue;
        }
        assert_true(*c >= '0' && *c <= '9');
        D = 10 * D + (uint64_t)(*c - '0');
        frac += seen_point;
    }
    if (*c == 'e')
        E = atoi(c + 1);
    return normalise(D, E - frac);
}

static long checked = 0;

static void check_one(double v)
{
    char buf[32];
    int n = fs_fmt_double(v, buf);
    assert_int_equal(n, (int)strlen(buf));
    assert_true(n <= 24);
    if (!same_bits(strtod(buf, NULL), v)) {
        fprintf(stderr, "%.17g -> \"%s\" does not read back\n", v, buf);
        fail();
    }
    if (v == 0 || !isfinite(v))
        return;
    dec want = oracle(fabs(v)), got = parse_text(buf);
    if (want.D != got.D || want.E != got.E) {
        fprintf(stderr, "%.17g -> \"%s\", want %llue%d\n", v, buf, (unsigned long long)want.D,
                want.E);
        fail();
    }
    checked++;
}

static void t_layout(void **st)
{
    (void)st;
    static const struct {
        double v;
        const char *txt;
    } cases[] = {
        {0.5, "0.5"},
        {30, "30"},
        {-2.25, "-2.25"},
        {0.1, "0.1"},
        {1.0 / 3, "0.3333333333333333"},
        {2.0 / 3, "0.6666666666666666"},
        {0.0001, "0.0001"},
        {1.5e-5, "1.5e-05"},
        {123.456, "123.456"},
        {1e16, "10000000000000000"},
        {1e17, "1e+17"},
        {9007199254740992.0, "9007199254740992"},
        {1e23, "1e+23"},
        {1e100, "1e+100"},
        {5e-324, "5e-324"},
        {DBL_MIN, "2.2250738585072014e-308"},
        {DBL_MAX, "1.7976931348623157e+308"},
        {0.30000000000000004, "0.30000000000000004"},
        {17.341234123412341, "17.34123412341234"},
        {0.0, "0"},
        {-0.0, "-0"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char buf[32];
        fs_fmt_double(cases[i].v, buf);
        if (strcmp(buf, cases[i].txt) != 0)
            fprintf(stderr, "%.17g: got \"%s\", want \"%s\"\n", cases[i].v, buf, cases[i].txt);
        assert_string_equal(buf, cases[i].txt);
        check_one(cases[i].v);
    }
    char buf[32];
    fs_fmt_double(INFINITY, buf);
    assert_string_equal(buf, "inf");
    fs_fmt_double(-INFINITY, buf);
    assert_string_equal(buf, "-inf");
    fs_fmt_double(NAN, buf);
    assert_true(isnan(strtod(buf, NULL)));
}

static void t_edges(void **st)
{
    (void)st;
    /* subnormals: the smallest ones, the largest, and random ones */
    for (uint64_t b = 1; b < 2000; b++)
        check_one(from_bits(b));
    for (uint64_t b = (UINT64_C(1) << 52) - 1000; b < (UINT64_C(1) << 52) + 1000; b++)
        check_one(from_bits(b));
    for (int i = 0; i < 20000; i++)
        check_one(from_bits(next64() & ((UINT64_C(1) << 52) - 1)));
    /* powers of two and ten and their neighbours, both signs */
    for (int e = -1074; e <= 1023; e++) {
        double x = ldexp(1, e);
        check_one(x);
        check_one(-nextafter(x, 0));
        check_one(nextafter(x, INFINITY));
    }
    for (int e = -323; e <= 308; e++) {
        char t[16];
        snprintf(t, sizeof t, "1e%d", e);
        double x = strtod(t, NULL);
        check_one(x);
        check_one(nextafter(x, 0));
        check_one(-nextafter(x, INFINITY));
    }
    check_one(DBL_MAX);
    check_one(nextafter(DBL_MAX, 0));
    /* integers, halves and short decimals, as packings are full of */
    for (int i = 1; i < 100000; i++) {
        check_one(i);
        check_one(i + 0.5);
        check_one(i * 0.001);
        check_one(i * 1e-7);
    }
}

static void t_random_fast(void **st)
{
    (void)st;
    /* a million bit patterns with exponents of the fast path (1e-4 .. 1e16)
     * and just beyond, and coordinates in [0, 1000) */
    for (int i = 0; i < 700000; i++) {
        uint64_t r = next64();
        uint64_t be = 1023 - 16 + (r >> 12) % 74;
        check_one(from_bits((r & (UINT64_C(1) << 63)) | be << 52 | (next64() >> 12)));
    }
    for (int i = 0; i < 300000; i++)
        check_one(1000.0 * (double)(next64() >> 11) / 9007199254740992.0);
}

static void t_random_all(void **st)
{
    (void)st;
    /* bit patterns over the whole range (the slow path, mostly) */
    for (int i = 0; i < 100000; i++) {
        double x = from_bits(next64());
        if (isfinite(x))
            check_one(x);
    }
    fprintf(stderr, "test_dtoa: %ld doubles checked against the oracle\n", checked);
}

/* ------------------------------------------------------------ reading */

static long read_taken, read_tried;

/* When the reader takes t, its value and end are strtod's; returns whether
 * it took it. */
static int read_one(const char *t)
{
    double a = 0;
    const char *end = NULL;
    read_tried++;
    if (!fs_parse_decimal(t, &a, &end))
        return 0;
    char *e2;
    double b = strtod(t, &e2);
    if (!same_bits(a, b) || end != e2)
        fprintf(stderr, "read \"%s\": %.17g (end %td), strtod %.17g (end %td)\n", t, a, end - t, b,
                e2 - t);
    assert_true(same_bits(a, b));
    assert_ptr_equal(end, e2);
    read_taken++;
    return 1;
}

static void t_read_random(void **st)
{
    (void)st;
    char t[64];
    /* the formatter's own texts of coordinates: nearly all taken */
    long taken = 0, n = 300000;
    for (long i = 0; i < n; i++) {
        double x = 1000.0 * (double)(next64() >> 11) / 9007199254740992.0;
        fs_fmt_double(i % 2 ? x : -x / 7, t);
        taken += read_one(t);
    }
    fprintf(stderr, "test_dtoa: the reader took %ld of %ld formatted coordinates\n", taken, n);
    assert_true(taken >= n - n / 1000);
    for (long i = 0; i < 1000000; i++) {
        uint64_t r = next64();
        double x = from_bits(r);
        switch (i % 5) {
        case 0: /* whole range, shortest and 17 digits */
            if (!isfinite(x))
                continue;
            fs_fmt_double(x, t);
            read_one(t);
            snprintf(t, sizeof t, "%.17g", x);
            break;
        case 1: /* 1 to 19 digits, any exponent */
            snprintf(t, sizeof t, "%llue%d",
                     (unsigned long long)((next64() % 10000000000000000000ULL) >> (r % 64)),
                     (int)(r >> 8 & 1023) - 360);
            break;
        case 2: /* next to the midpoint between x and the next double up */
            if (!isfinite(x) || x == 0 || !isfinite(nextafter(x, INFINITY)))
                continue;
            snprintf(t, sizeof t, "%.*Le", 14 + (int)(r % 5),
                     ((long double)x + (long double)nextafter(x, INFINITY)) / 2);
            break;
        case 3: /* fixed notation */
            snprintf(t, sizeof t, "%.*f", (int)(r % 20),
                     300.0 * (double)(next64() >> 11) / 9007199254740992.0);
            break;
        default: /* signs, blanks, leading zeros, exponent forms */
            snprintf(t, sizeof t, "%s%s00%llu.%03lluE%+d", r & 1 ? " \t" : "", r & 2 ? "-" : "+",
                     (unsigned long long)(next64() % 1000000000ULL),
                     (unsigned long long)(next64() % 1000), (int)(r >> 20 & 63) - 32);
            break;
        }
        read_one(t);
    }
    fprintf(stderr, "test_dtoa: the reader took %ld of %ld texts, each as strtod\n", read_taken,
            read_tried);
}

static void t_read_edges(void **st)
{
    (void)st;
    /* taken: each as strtod reads it */
    static const char *yes[] = {"0",
                                "-0",
                                "+0.0",
                                "0.000",
                                "1",
                                "-1",
                                "1.",
                                ".5",
                                "  \t12.5",
                                "12.5 ",
                                "0.1",
                                "3.0",
                                "1e22",
                                "1e-22",
                                "1.5e-5",
                                "1E+3",
                                "9007199254740991",
                                "9007199254740992",
                                "2.2250738585072014e-308",
                                "1.7976931348623157e308",
                                "1234567890123456789",
                                "0.000000000000000000000000001",
                                "7.2057594037927933e16"};
    for (size_t i = 0; i < sizeof yes / sizeof *yes; i++) {
        if (!read_one(yes[i]))
            fprintf(stderr, "the reader did not take \"%s\"\n", yes[i]);
        assert_true(read_one(yes[i]));
    }
    double z = 1;
    const char *end;
    assert_true(fs_parse_decimal("-0", &z, &end) && z == 0 && signbit(z));
    /* refused (strtod decides): beyond the normal range, not decimal, too
     * many digits, malformed, and an exact tie */
    static const char *no[] = {"",
                               "-",
                               ".",
                               "e5",
                               "1e",
                               "1e+",
                               "0x10",
                               "inf",
                               "nan",
                               "-inf",
                               "1.5f",
                               "1,5",
                               "1.8e308",
                               "1e400",
                               "4.9e-324",
                               "2.2250738585072011e-308",
                               "1e-400",
                               "12345678901234567890",
                               "9007199254740993",
                               "2.2250738585072013e-308",
                               "1e1000000",
                               "0e999999999"};
    for (size_t i = 0; i < sizeof no / sizeof *no; i++) {
        if (read_one(no[i]))
            fprintf(stderr, "the reader took \"%s\"\n", no[i]);
        assert_false(read_one(no[i]));
    }
    /* a fraction of 10^5 digits and an exponent of 10^6 or more (the exponent
     * must not be capped into range: 0.0...01e1000000 overflows) */
    static const char *tail[] = {"1e1000000", "15e1000001", "1e99999"};
    static char t[100040];
    for (int i = 0; i < 3; i++) {
        snprintf(t, sizeof t, "0.%0*d%s", 99999, 0, tail[i]); /* 99999 zeros */
        if (i < 2)
            assert_false(read_one(t));
        else
            read_one(t); /* (0.1: when taken, strtod's bits) */
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(t_layout),      cmocka_unit_test(t_edges),
        cmocka_unit_test(t_random_fast), cmocka_unit_test(t_random_all),
        cmocka_unit_test(t_read_random), cmocka_unit_test(t_read_edges),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
