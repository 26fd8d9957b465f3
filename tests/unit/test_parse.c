/* test_parse.c: the number parser (parse.c): ranges, junk, overflow, empty
 * strings, NaN and infinities, and messages that name what was parsed. */
#include "testutil.h"
#include "parse.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void i64_accepts(void **st)
{
    (void)st;
    fs_error e;
    int64_t v = 0;
    assert_int_equal(fs_parse_i64("42", 0, 100, "k", &v, &e), FS_OK);
    assert_int_equal(v, 42);
    assert_int_equal(fs_parse_i64("  -7 \t\n", -10, 10, "k", &v, &e), FS_OK);
    assert_int_equal(v, -7);
    assert_int_equal(fs_parse_i64("+3", 0, 10, "k", &v, &e), FS_OK);
    assert_int_equal(v, 3);
    assert_int_equal(fs_parse_i64("-9223372036854775808", INT64_MIN, INT64_MAX, "k", &v, &e),
                     FS_OK);
    assert_true(v == INT64_MIN);
    assert_int_equal(fs_parse_i64("9223372036854775807", INT64_MIN, INT64_MAX, "k", &v, &e), FS_OK);
    assert_true(v == INT64_MAX);
    /* the bounds themselves are inside */
    assert_int_equal(fs_parse_i64("1", 1, 5, "k", &v, &e), FS_OK);
    assert_int_equal(fs_parse_i64("5", 1, 5, "k", &v, &e), FS_OK);
}

static void i64_rejects(void **st)
{
    (void)st;
    const char *bad[] = {"",
                         "   ",
                         "abc",
                         "12abc",
                         "1 2",
                         "1.5",
                         "1e3",
                         "0x10",
                         "--1",
                         "9223372036854775808",
                         "-9223372036854775809",
                         "99999999999999999999",
                         "0",
                         "6",
                         "-1"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        fs_error e;
        int64_t v = 1234;
        if (fs_parse_i64(bad[i], 1, 5, "--ell", &v, &e) != FS_EINVAL)
            fail_msg("'%s' accepted", bad[i]);
        assert_int_equal(v, 1234); /* untouched */
        assert_non_null(strstr(e.msg, "--ell must be an integer in [1, 5]"));
        char got[64];
        snprintf(got, sizeof got, "got '%s'", bad[i]);
        assert_non_null(strstr(e.msg, got));
    }
    fs_error e;
    int64_t v;
    assert_int_equal(fs_parse_i64(NULL, 1, 5, "x", &v, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "x must be an integer in [1, 5], got ''"));
    /* a NULL error is allowed */
    assert_int_equal(fs_parse_i64("z", 1, 5, "x", &v, NULL), FS_EINVAL);
}

/* Scientific notation is an integer when its value is one, exactly. */
static void sci_integers(void **st)
{
    (void)st;
    const struct {
        const char *s;
        int64_t v;
    } ok[] = {{"1e6", 1000000},
              {"1E6", 1000000},
              {"2.5e3", 2500},
              {"+4e0", 4},
              {"-3e2", -300},
              {"0.001e3", 1},
              {"100e-2", 1},
              {" 1.20e1 ", 12},
              {"1.e3", 1000},
              {".5e1", 5},
              {"0e99999", 0},
              {"-0e0", 0},
              {"9.223372036854775807e18", INT64_MAX},
              {"-9.223372036854775808e18", INT64_MIN}};
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
        int64_t v = 77;
        fs_error e;
        if (fs_parse_i64(ok[i].s, INT64_MIN, INT64_MAX, "n", &v, &e))
            fail_msg("'%s' refused: %s", ok[i].s, e.msg);
        if (v != ok[i].v)
            fail_msg("'%s' read as %lld", ok[i].s, (long long)v);
    }
    const char *bad[] = {"1.5e0", "1e-3",    "2.5e0", "e3",   "1e",
                         "1e+",   "1.2.3e4", "1e3.0", "1e3x", "--1e3"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int64_t v = 77;
        fs_error e;
        if (fs_parse_i64(bad[i], INT64_MIN, INT64_MAX, "n", &v, &e) != FS_EINVAL)
            fail_msg("'%s' accepted as %lld", bad[i], (long long)v);
        assert_int_equal(v, 77);
        assert_non_null(strstr(e.msg, "exact integer"));
    }
    uint64_t u;
    assert_int_equal(fs_parse_u64("1.8446744073709551615e19", 0, UINT64_MAX, "u", &u, NULL), FS_OK);
    assert_true(u == UINT64_MAX);
    assert_int_equal(fs_parse_u64("1.8446744073709551616e19", 0, UINT64_MAX, "u", &u, NULL),
                     FS_EINVAL);
    assert_int_equal(fs_parse_u64("-1e3", 0, UINT64_MAX, "u", &u, NULL), FS_EINVAL);
    /* out of range in scientific notation: the range, as for digits */
    fs_error e;
    int64_t v;
    assert_int_equal(fs_parse_i64("1e3", 1, 5, "--ell", &v, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--ell must be an integer in [1, 5], got '1e3'"));
    /* an integer out of range: the range, without the rule of exact integers,
     * which 1e3, 9.3e18 and 1e400 obey */
    assert_null(strstr(e.msg, "exact integer"));
    const char *big[] = {"9.3e18", "1e400"};
    for (size_t i = 0; i < 2; i++) {
        assert_int_equal(fs_parse_i64(big[i], INT64_MIN, INT64_MAX, "n", &v, &e), FS_EINVAL);
        assert_non_null(strstr(e.msg, "must be an integer in ["));
        assert_null(strstr(e.msg, "exact integer"));
    }
    assert_int_equal(fs_parse_u64("2e19", 0, UINT64_MAX, "--seed", &u, &e), FS_EINVAL);
    assert_null(strstr(e.msg, "exact integer"));
}

static void u64_range(void **st)
{
    (void)st;
    fs_error e;
    uint64_t v = 0;
    assert_int_equal(fs_parse_u64("18446744073709551615", 0, UINT64_MAX, "seed", &v, &e), FS_OK);
    assert_true(v == UINT64_MAX);
    assert_int_equal(fs_parse_u64(" 17 ", 0, UINT64_MAX, "seed", &v, &e), FS_OK);
    assert_true(v == 17);
    const char *bad[] = {"", "-1", "+1", " -0", "18446744073709551616", "1.0", "x", "3"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        v = 99;
        if (fs_parse_u64(bad[i], 0, 2, "seed", &v, &e) != FS_EINVAL)
            fail_msg("'%s' accepted", bad[i]);
        assert_true(v == 99);
        assert_non_null(strstr(e.msg, "seed must be an integer in [0, 2], got '"));
    }
    assert_int_equal(fs_parse_u64("1", 0, UINT64_MAX, "seed", &v, &e), FS_OK);
    assert_int_equal(fs_parse_u64("x", 0, UINT64_MAX, "seed", &v, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "seed must be an integer in [0, 18446744073709551615]"));
}

static void f64_accepts(void **st)
{
    (void)st;
    fs_error e;
    double v = 0;
    assert_int_equal(fs_parse_f64("0.25", 0, 1, "dphi", &v, &e), FS_OK);
    assert_true(v == 0.25);
    assert_int_equal(fs_parse_f64(" -1.5e2 \n", -1e3, 0, "z", &v, &e), FS_OK);
    assert_true(v == -150);
    assert_int_equal(fs_parse_f64("1", 0, 1, "dphi", &v, &e), FS_OK);
    assert_int_equal(fs_parse_f64("1e-300", 0, 1, "dphi", &v, &e), FS_OK);
    /* an unbounded range */
    assert_int_equal(fs_parse_f64("1e300", -INFINITY, INFINITY, "x", &v, &e), FS_OK);
    assert_true(v == 1e300);
    /* what the fast reader leaves to strtod reads as before: hexadecimal, an
     * exact tie, more than 19 digits, the smallest normal's neighbour below */
    assert_int_equal(fs_parse_f64("0x1.8p1", -INFINITY, INFINITY, "x", &v, &e), FS_OK);
    assert_true(v == 3);
    assert_int_equal(fs_parse_f64("9007199254740993", -INFINITY, INFINITY, "x", &v, &e), FS_OK);
    assert_true(v == 9007199254740992.0);
    assert_int_equal(fs_parse_f64("0.12345678901234567890123", 0, 1, "x", &v, &e), FS_OK);
    assert_true(v == 0.12345678901234567890123);
    /* a long fraction with a huge exponent overflows, as strtod says */
    static char t[100040];
    snprintf(t, sizeof t, "0.%0*d1e1000000", 99999, 0); /* (99999 zeros) */
    assert_int_equal(fs_parse_f64(t, -DBL_MAX, DBL_MAX, "x", &v, NULL), FS_EINVAL);
    snprintf(t, sizeof t, "0.%0*d1e99999", 99999, 0);
    assert_int_equal(fs_parse_f64(t, -DBL_MAX, DBL_MAX, "x", &v, &e), FS_OK);
    assert_true(v == 0.1);
    /* a number the fast reader takes but the range refuses: refused */
    assert_int_equal(fs_parse_f64("1.25", 0, 1, "x", &v, &e), FS_EINVAL);
}

static void f64_rejects(void **st)
{
    (void)st;
    const char *bad[] = {"",    " ",    "abc",      "1.5x",  "1 2",    "nan",    "NAN", "-nan",
                         "inf", "-inf", "Infinity", "1e999", "-1e999", "1e-999", "2",   "-0.1"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        fs_error e;
        double v = 7;
        if (fs_parse_f64(bad[i], 0, 1, "--eps-c", &v, &e) != FS_EINVAL)
            fail_msg("'%s' accepted", bad[i]);
        assert_true(v == 7);
        assert_non_null(strstr(e.msg, "--eps-c must be a number in [0, 1], got '"));
    }
    /* NaN and infinities stay refused with an infinite range */
    fs_error e;
    double v;
    assert_int_equal(fs_parse_f64("inf", -INFINITY, INFINITY, "x", &v, &e), FS_EINVAL);
    assert_int_equal(fs_parse_f64("nan", -INFINITY, INFINITY, "x", &v, &e), FS_EINVAL);
    assert_int_equal(fs_parse_f64(NULL, 0, 1, "dphi", &v, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "dphi must be a number in [0, 1], got ''"));
    assert_int_equal(fs_parse_f64("5", 1e-6, 1, "dphi", &v, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "dphi must be a number in [1e-06, 1], got '5'"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(i64_accepts),  cmocka_unit_test(i64_rejects),
        cmocka_unit_test(sci_integers), cmocka_unit_test(u64_range),
        cmocka_unit_test(f64_accepts),  cmocka_unit_test(f64_rejects),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
