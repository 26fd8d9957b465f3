/* test_dtoa.c: the shortest round-trip formatter (src/dtoa.h).  Every output
 * must read back (strtod) to the same bits, have the fewest significant digits
 * that any decimal reading back as v has, and among those be the nearest to v;
 * an independent oracle (printf's correctly rounded P-digit decimal and its
 * neighbour, strtod, bisection over P) decides both, on a million random
 * doubles of the fast path's range, on random bit patterns of the whole range,
 * and on edge cases (zeros, subnormals, powers of two and of ten and their
 * neighbours, the extremes); the layout is checked on literal strings. */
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(t_layout),
        cmocka_unit_test(t_edges),
        cmocka_unit_test(t_random_fast),
        cmocka_unit_test(t_random_all),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
