/* test_compare.c: fs_cmp_read_expected and fs_cmp_eval on hand-made
 * summary.csv, groups.csv and expected.tsv: PASS within the tolerance, MISS
 * beyond it, the size's tolerance column, the series pattern (largest L,
 * ambiguity), the derived quantities against hand calculations, and clear
 * errors for a missing quantity or a malformed expected.tsv. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "analysis/analysis.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[64];

static void put(const char *name, const char *text)
{
    char path[128];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* Two L of one series, and a dust-free series: alpha at L = 256 is
 * 0.40 +- 0.01, at L = 128 0.30 (so the largest L must be taken). */
static const char summary[] =
    "model,variant,init,L,D,alpha,alpha_err,tau,tau_err,flags\n"
    "lattice2d,standard,dense,128,2,0.30,0.01,1.30,0.01,\n"
    "lattice2d,standard,dense,256,2,0.40,0.01,1.38,0.004,alpha_few tau_two_points\n"
    "lattice2d,dust-free,dense,256,2,0.45,0.02,nan,nan,\n";

/* Dense and needle at ell = 8 and 16 (L = 256); dense also at L = 128
 * (ell = 16, 32) and L = 64 (ell = 32, 64): large_over_small_L takes ell = 32,
 * the largest with two L, and there L = 256 over L = 128 (not 64): 5.0/4.8,
 * error 5/4.8 sqrt(0.01^2 + 0.01^2); t_s resolved at 8, 16, 32
 * but not at 4 (below a cycle).  needle/dense (steady means) at ell = 16: 4.2/4.0 = 1.05,
 * error 1.05 sqrt(0.02^2 + 0.01^2) (relative 0.08/4 and 0.042/4.2).
 * ts_exponent from ell = 16 -> 32, t_s = 3 -> 6.6: ln 2.2 / ln 2 = 1.137504,
 * error sqrt((0.3/3)^2 + (0.33/6.6)^2) / ln 2 = 0.161298. */
static const char groups[] =
    "model,variant,init,ell,runs,L,h_steady_over_h0,h_steady_over_h0_err,t_s,t_s_err\n"
    "lattice2d,standard,dense,4,3,256,2.0,0.01,0.5,0.1\n"
    "lattice2d,standard,dense,8,3,256,3.0,0.01,1.5,0.2\n"
    "lattice2d,standard,dense,16,3,256,4.0,0.08,3.0,0.3\n"
    "lattice2d,standard,dense,32,3,256,5.0,0.05,6.6,0.33\n"
    "lattice2d,standard,needle,8,3,256,3.1,0.01,2.0,0.2\n"
    "lattice2d,standard,needle,16,3,256,4.2,0.042,3.5,0.3\n"
    "lattice2d,standard,dense,16,3,128,3.9,0.039,2.9,0.3\n"
    "lattice2d,standard,dense,32,3,128,4.8,0.048,6.0,0.6\n"
    "lattice2d,standard,dense,32,3,64,4.0,0.04,5.0,0.5\n"
    "lattice2d,standard,dense,64,3,64,5.5,0.05,9.0,0.9\n";

#define HEAD                                                                                       \
    "series\tquantity\tchapter_value\tchapter_err\ttolerance_quick\ttolerance_full\tsource\n"

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/fragsed-compare-XXXXXX");
    assert_non_null(mkdtemp(dir));
    put("summary.csv", summary);
    put("groups.csv", groups);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

/* Read expected (as text) with the size full, evaluate against dir. */
static fs_status run(const char *expected, int full, fs_cmp *c, fs_error *e)
{
    put("expected.tsv", expected);
    char path[128];
    snprintf(path, sizeof path, "%s/expected.tsv", dir);
    fs_status st = fs_cmp_read_expected(path, full, c, e);
    if (!st && (st = fs_cmp_eval(dir, path, c, e)))
        fs_cmp_free(c);
    return st;
}

static void test_pass_and_miss(void **state)
{
    (void)state;
    fs_cmp c;
    fs_error e;
    /* alpha 0.40 against 0.398 +- 0.005: distance 0.002 <= 0.01 (quick) PASS;
     * tau 1.38 against 1.30 +- 0.02: distance 0.08 > 0.05 MISS. */
    assert_int_equal(run("# a comment line\n" HEAD
                         "lattice2d/standard/dense\talpha\t0.398\t0.005\t0.01\t0.001\tTable 1\n"
                         "\n"
                         "lattice2d/standard/dense\ttau\t1.30\t0.02\t0.05\t0.2\tTable 1\n",
                         0, &c, &e),
                     FS_OK);
    assert_int_equal(c.n, 2);
    assert_int_equal(c.npass, 1);
    assert_int_equal(c.nmiss, 1);
    assert_true(c.row[0].pass);
    assert_false(c.row[1].pass);
    assert_float_equal(c.row[0].value, 0.40, 1e-12);
    assert_float_equal(c.row[0].err, 0.01, 1e-12);
    assert_string_equal(c.row[0].matched, "lattice2d/standard/dense/256");
    assert_string_equal(c.row[0].note, "alpha_few");
    assert_string_equal(c.row[1].note, "tau_two_points");
    /* z = 0.002 / sqrt(0.01^2 + 0.005^2) */
    assert_float_equal(c.row[0].z, 0.002 / sqrt(1.25e-4), 1e-9);
    assert_float_equal(c.row[1].z, 0.08 / sqrt(0.004 * 0.004 + 0.02 * 0.02), 1e-9);
    fs_cmp_free(&c);
    /* The full size: alpha's tolerance 0.001 < 0.002 MISS, tau's 0.2 PASS. */
    assert_int_equal(run(HEAD "lattice2d/standard/dense\talpha\t0.398\t0.005\t0.01\t0.001\tx\n"
                              "lattice2d/standard/dense\ttau\t1.30\t0.02\t0.05\t0.2\tx\n",
                         1, &c, &e),
                     FS_OK);
    assert_false(c.row[0].pass);
    assert_true(c.row[1].pass);
    fs_cmp_free(&c);
}

static void test_series_pattern(void **state)
{
    (void)state;
    fs_cmp c;
    fs_error e;
    /* An explicit L picks that series; a NaN value is a MISS, "not measured". */
    assert_int_equal(run(HEAD "lattice2d/standard/dense/128\talpha\t0.30\t-\t0.001\t0.001\tx\n"
                              "lattice2d/dust-free/*\ttau\t1.46\t0.03\t1\t1\tx\n",
                         0, &c, &e),
                     FS_OK);
    assert_true(c.row[0].pass);
    assert_float_equal(c.row[0].value, 0.30, 1e-12);
    assert_false(c.row[1].pass);
    assert_string_equal(c.row[1].note, "not measured");
    fs_cmp_free(&c);
    /* lattice2d/ * / * at L = 256 matches two series. */
    assert_int_equal(run(HEAD "lattice2d/*/*\talpha\t0.4\t-\t1\t1\tx\n", 0, &c, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "matches 2 series at L = 256"));
    assert_int_equal(
        run(HEAD "lattice3d/standard/dense\talpha\t0.876\t0.007\t1\t1\tx\n", 0, &c, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "no series of the report matches 'lattice3d/standard/dense'"));
    assert_int_equal(run(HEAD "lattice2d/standard\talpha\t0.4\t-\t1\t1\tx\n", 0, &c, &e),
                     FS_EINVAL);
    assert_non_null(strstr(e.msg, "series must be MODEL/VARIANT/INIT"));
}

static void test_derived(void **state)
{
    (void)state;
    fs_cmp c;
    fs_error e;
    assert_int_equal(run(HEAD "lattice2d/standard/*\tneedle_over_dense\t1\t-\t0.1\t0.1\tx\n"
                              "lattice2d/standard/dense\tts_exponent\t1\t-\t0.1\t0.5\tx\n",
                         0, &c, &e),
                     FS_OK);
    assert_float_equal(c.row[0].value, 1.05, 1e-12);
    assert_float_equal(c.row[0].err, 1.05 * sqrt(0.02 * 0.02 + 0.01 * 0.01), 1e-12);
    assert_string_equal(c.row[0].note, "at ell = 16");
    assert_true(c.row[0].pass);
    assert_float_equal(c.row[1].value, 1.137504, 1e-6);
    assert_float_equal(c.row[1].err, 0.161298, 1e-6);
    assert_false(c.row[1].pass); /* 0.1375 > 0.1 */
    fs_cmp_free(&c);
    assert_int_equal(run(HEAD "lattice2d/standard/dense\tlarge_over_small_L\t1\t-\t0.05\t0.01\tx\n"
                              "lattice2d/standard/needle\tlarge_over_small_L\t1\t-\t1\t1\tx\n",
                         0, &c, &e),
                     FS_OK);
    assert_float_equal(c.row[0].value, 5.0 / 4.8, 1e-12);
    assert_float_equal(c.row[0].err, 5.0 / 4.8 * sqrt(2e-4), 1e-12);
    assert_string_equal(c.row[0].matched, "lattice2d/standard/dense/128,256");
    assert_string_equal(c.row[0].note, "at ell = 32: L = 256 over L = 128");
    assert_true(c.row[0].pass);  /* 0.0417 <= 0.05 */
    assert_false(c.row[1].pass); /* the needle start ran at one L only */
    assert_string_equal(c.row[1].note, "no ell at two L");
    fs_cmp_free(&c);
}

/* Each malformed expected.tsv: FS_EINVAL and a message with these words. */
static void test_malformed(void **state)
{
    (void)state;
    static const char *const cases[][2] = {
        {HEAD "lattice2d/standard/dense\tbeta_typo\t1\t-\t1\t1\tx\n",
         "quantity 'beta_typo' is neither a column of summary.csv"},
        {"series\tquantity\tchapter_value\tchapter_err\ttolerance_quick\n",
         "lacks the column 'tolerance_full'"},
        {HEAD, "no rows below the header"},
        {"", "is empty"},
        {HEAD "lattice2d/standard/dense\talpha\t0.398\t0.005\t0.01\n", "expected.tsv:2: 5"},
        {HEAD "lattice2d/standard/dense\talpha\tx\t0.005\t0.01\t0.01\tx\n", "chapter_value must"},
        {HEAD "lattice2d/standard/dense\talpha\t0.4\t-1\t0.01\t0.01\tx\n", "chapter_err must"},
        {HEAD "lattice2d/standard/dense\talpha\t0.4\t0\t0\t0.01\tx\n", "tolerance_quick must"},
        {HEAD "lattice2d/standard/dense alpha 0.4 0 1 1 x\n", "fields, the header has 7"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        fs_cmp c;
        fs_error e;
        e.msg[0] = '\0';
        assert_int_equal(run(cases[k][0], 0, &c, &e), FS_EINVAL);
        if (!strstr(e.msg, cases[k][1]))
            fail_msg("case %zu: '%s' lacks '%s'", k, e.msg, cases[k][1]);
        assert_null(c.row);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pass_and_miss),
        cmocka_unit_test(test_series_pattern),
        cmocka_unit_test(test_derived),
        cmocka_unit_test(test_malformed),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
