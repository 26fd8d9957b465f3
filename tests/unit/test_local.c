/* test_local.c: the local exponents and their extrapolation (local.c):
 * synthetic series with known curvature whose local exponents converge to a
 * known limit are recovered within the stated errors, the honesty of the
 * extrapolation with two and with one point, the verdict against the
 * chapter, and the words for unresolved quantities.  Random inputs come from
 * a GSL Mersenne twister with a fixed seed. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "analysis/analysis.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#define NELL 6
#define NSEED 4

/* The truth: h_inf/h0 = 1.5 ell^a (1 + ch/ell), mbar = 1.4 ell^b (1 + cm/ell);
 * the local exponents approach a and b like 1/ell, and tau_mom approaches
 * 2 - b/(2 - a) (D = 2). */
static const double A_TRUE = 0.38, B_TRUE = 1.0, CH = -0.25, CM = 0.3;

struct curved {
    double ell[NELL], q[2][NELL], qe[2][NELL];
};

/* Per ell the mean over NSEED seeds with relative noise sd, and its
 * standard error (the scatter between seeds), as the analysis makes them. */
static void make_series(gsl_rng *r, double sd, struct curved *s)
{
    for (int i = 0; i < NELL; i++) {
        double l = 4.0 * pow(2.0, i);
        s->ell[i] = l;
        double truth[2] = {1.5 * pow(l, A_TRUE) * (1 + CH / l),
                           1.4 * pow(l, B_TRUE) * (1 + CM / l)};
        for (int k = 0; k < 2; k++) {
            double v[NSEED], m = 0, ss = 0;
            for (int j = 0; j < NSEED; j++) {
                v[j] = truth[k] * (1 + gsl_ran_gaussian(r, sd));
                m += v[j] / NSEED;
            }
            for (int j = 0; j < NSEED; j++)
                ss += (v[j] - m) * (v[j] - m);
            s->q[k][i] = m;
            s->qe[k][i] = sqrt(ss / (NSEED - 1) / NSEED);
        }
    }
}

/* Local alpha and tau_mom of a series and their extrapolations. */
static void local_limits(const struct curved *s, fs_an_extrap *xa, fs_an_extrap *xt)
{
    double mid[NELL - 1], a[NELL - 1], ae[NELL - 1], t[NELL - 1], te[NELL - 1];
    for (int i = 0; i + 1 < NELL; i++) {
        double b, be;
        mid[i] = sqrt(s->ell[i] * s->ell[i + 1]);
        fs_an_local_slope(s->ell[i], s->q[0][i], s->qe[0][i], s->ell[i + 1], s->q[0][i + 1],
                          s->qe[0][i + 1], &a[i], &ae[i]);
        fs_an_local_slope(s->ell[i], s->q[1][i], s->qe[1][i], s->ell[i + 1], s->q[1][i + 1],
                          s->qe[1][i + 1], &b, &be);
        fs_an_tau_mom(b, be, 2 - a[i], ae[i], &t[i], &te[i]);
    }
    fs_error e;
    assert_int_equal(fs_an_extrapolate(mid, a, ae, NELL - 1, xa, &e), FS_OK);
    assert_int_equal(fs_an_extrapolate(mid, t, te, NELL - 1, xt, &e), FS_OK);
}

/* One fixed-seed series: alpha and tau_mom recovered within 3 stated errors,
 * while the straight line through all ell (the old default) is more than 3
 * of its errors off.  Over 200 series the stated errors cover the truth as
 * errors should: at least 85% within 2 errors, none beyond 5. */
static void test_curvature_recovered(void **state)
{
    (void)state;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 21);
    const double tau_true = 2 - B_TRUE / (2 - A_TRUE);
    struct curved s;
    fs_an_extrap xa, xt;
    make_series(r, 0.005, &s);
    local_limits(&s, &xa, &xt);
    assert_int_equal(xa.kind, FS_AN_X_FIT);
    assert_int_equal(xa.n, NELL - 1);
    print_message("alpha_inf = %.4f +- %.4f (true %.2f), tau_mom_inf = %.4f +- %.4f (true %.4f)\n",
                  xa.value, xa.value_err, A_TRUE, xt.value, xt.value_err, tau_true);
    assert_true(fabs(xa.value - A_TRUE) < 3 * xa.value_err);
    assert_true(xa.value_err > 0 && xa.value_err < 0.02);
    /* the model y0 + c/ell holds: not against the trend */
    assert_false(xa.against_trend);
    assert_false(xt.against_trend);
    assert_true(fabs(xt.value - tau_true) < 3 * xt.value_err);
    assert_true(xt.value_err > 0 && xt.value_err < 0.02);
    double lx[NELL], ly[NELL], ls[NELL];
    for (int i = 0; i < NELL; i++) {
        lx[i] = log(s.ell[i]);
        ly[i] = log(s.q[0][i]);
        ls[i] = s.qe[0][i] / s.q[0][i];
    }
    fs_an_line l;
    fs_error e;
    assert_int_equal(fs_an_fit_line(lx, ly, ls, NELL, &l, &e), FS_OK);
    assert_true(fabs(l.c1 - A_TRUE) > 3 * l.c1_err);
    int in2 = 0, in5 = 0, trials = 200;
    for (int k = 0; k < trials; k++) {
        make_series(r, 0.005, &s);
        local_limits(&s, &xa, &xt);
        double z = fabs(xa.value - A_TRUE) / xa.value_err;
        in2 += z < 2;
        in5 += z < 5;
    }
    print_message("alpha_inf within 2 stated errors in %d of %d series\n", in2, trials);
    assert_true(in2 >= 0.85 * trials);
    assert_int_equal(in5, trials);
    gsl_rng_free(r);
}

/* Local values that rise by the same step at every doubling of ell (linear
 * in ln ell: no limit), with errors growing with ell as in real series: the
 * weighted line in 1/ell, pinned by the precise small-ell points, lands
 * below the last value, and the extrapolation is flagged against the trend.
 * Values that converge like 1/ell, or that do not move one way, are not. */
static void test_against_trend(void **state)
{
    (void)state;
    const double mid[4] = {5.66, 11.3, 22.6, 45.3};
    const double lin[4] = {0.316, 0.335, 0.356, 0.3735}, le[4] = {0.0004, 0.0006, 0.0014, 0.0021};
    fs_an_extrap x;
    fs_error e;
    assert_int_equal(fs_an_extrapolate(mid, lin, le, 4, &x, &e), FS_OK);
    assert_int_equal(x.kind, FS_AN_X_FIT);
    assert_true(x.value < lin[3] - sqrt(x.value_err * x.value_err + le[3] * le[3]));
    assert_true(x.against_trend);
    assert_true(x.last == lin[3] && x.last_err == le[3]);
    /* falling the same way (mirror image): flagged too */
    double fall[4];
    for (int i = 0; i < 4; i++)
        fall[i] = 1 - lin[i];
    assert_int_equal(fs_an_extrapolate(mid, fall, le, 4, &x, &e), FS_OK);
    assert_true(x.against_trend);
    /* exactly 0.4 - 0.5/ell: the extrapolation is beyond the last value */
    double conv[4];
    for (int i = 0; i < 4; i++)
        conv[i] = 0.4 - 0.5 / mid[i];
    assert_int_equal(fs_an_extrapolate(mid, conv, le, 4, &x, &e), FS_OK);
    assert_true(fabs(x.value - 0.4) < 1e-9);
    assert_false(x.against_trend);
    /* not monotone: no trend to go against */
    const double wig[4] = {0.316, 0.335, 0.330, 0.3735};
    assert_int_equal(fs_an_extrapolate(mid, wig, le, 4, &x, &e), FS_OK);
    assert_false(x.against_trend);
    /* the points not in order of increasing ell: not judged */
    const double rmid[4] = {45.3, 22.6, 11.3, 5.66}, rlin[4] = {0.3735, 0.356, 0.335, 0.316},
                 rle[4] = {0.0021, 0.0014, 0.0006, 0.0004};
    assert_int_equal(fs_an_extrapolate(rmid, rlin, rle, 4, &x, &e), FS_OK);
    assert_false(x.against_trend);
    assert_true(x.last == rlin[0]);
    /* two points never: their line continues the trend */
    assert_int_equal(fs_an_extrapolate(mid + 2, lin + 2, le + 2, 2, &x, &e), FS_OK);
    assert_false(x.against_trend);
}

/* Two points: the line through them, its error propagated from theirs;
 * one point: no extrapolation; none: nothing; three scattered points: the
 * error grows with the scatter (chi2/dof > 1). */
static void test_extrapolate_kinds(void **state)
{
    (void)state;
    fs_an_extrap x;
    fs_error e;
    const double ell[3] = {4, 8, 16}, y[3] = {1, 2, 2.5}, s[3] = {0.1, 0.1, 0.1};
    assert_int_equal(fs_an_extrapolate(ell, y, s, 0, &x, &e), FS_OK);
    assert_int_equal(x.kind, FS_AN_X_NONE);
    assert_true(isnan(x.value));
    assert_int_equal(fs_an_extrapolate(ell, y, s, 1, &x, &e), FS_OK);
    assert_int_equal(x.kind, FS_AN_X_ONE);
    assert_true(isnan(x.value));
    assert_int_equal(fs_an_extrapolate(ell, y, s, 2, &x, &e), FS_OK);
    assert_int_equal(x.kind, FS_AN_X_TWO);
    /* y = 3 - 8/ell through (1/4, 1) and (1/8, 2); sigma^2 of the intercept
     * = ((x2 s1)^2 + (x1 s2)^2) / (x2 - x1)^2 = 0.05 */
    assert_true(fabs(x.value - 3) < 1e-9);
    assert_true(fabs(x.slope + 8) < 1e-9);
    assert_true(fabs(x.value_err - sqrt(0.05)) < 1e-9);
    assert_true(isnan(x.chi2_dof));
    const double ys[3] = {1, 2.6, 2.4}, tiny[3] = {0.001, 0.001, 0.001};
    fs_an_extrap loose, tight;
    assert_int_equal(fs_an_extrapolate(ell, ys, s, 3, &loose, &e), FS_OK);
    assert_int_equal(fs_an_extrapolate(ell, ys, tiny, 3, &tight, &e), FS_OK);
    assert_int_equal(tight.kind, FS_AN_X_FIT);
    assert_true(tight.chi2_dof > 1);
    /* errors 100 times smaller, yet the scaled error is the same: it is set
     * by the scatter of the points, not by their stated errors */
    assert_true(fabs(tight.value_err - loose.value_err) < 1e-6 * loose.value_err);
    /* a point with a NaN value is left out; one without a usable error is refused */
    const double yn[3] = {1, NAN, 2.5}, sz[3] = {0.1, 0.1, 0};
    assert_int_equal(fs_an_extrapolate(ell, yn, s, 3, &x, &e), FS_OK);
    assert_int_equal(x.kind, FS_AN_X_TWO);
    assert_int_equal(fs_an_extrapolate(ell, y, sz, 3, &x, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "no usable error"));
}

/* Inside and outside 2 sigma (combined errors), fewer than three ell, one
 * ell, no value, no chapter value. */
static void test_verdict(void **state)
{
    (void)state;
    fs_an_verdict v;
    fs_an_verdict_make(0.40, 0.01, 0.398, 0.005, 4, &v);
    assert_true(fabs(v.z - 0.002 / sqrt(1.25e-4)) < 1e-9);
    assert_false(v.far);
    assert_false(v.few);
    assert_non_null(strstr(v.text, "0.2σ from the chapter"));
    /* the old default's alpha against the chapter: 3.5 sigma */
    fs_an_verdict_make(0.423, 0.005, 0.398, 0.005, 4, &v);
    assert_true(v.far);
    assert_true(fabs(v.z - 3.5355) < 1e-3);
    assert_non_null(strstr(v.text, "> 2σ from the chapter"));
    assert_null(strstr(v.text, "fewer"));
    fs_an_verdict_make(0.385, 0.008, 0.398, 0.005, 2, &v);
    assert_false(v.far);
    assert_true(v.few);
    assert_non_null(strstr(v.text, "rests on fewer than three ℓ"));
    fs_an_verdict_make(NAN, NAN, 0.398, 0.005, 1, &v);
    assert_true(isnan(v.z));
    assert_non_null(strstr(v.text, "not determined"));
    assert_non_null(strstr(v.text, "only one ℓ"));
    /* the relation: the chapter states no error, ours alone counts */
    fs_an_verdict_make(0.985, 0.01, 1.0, 0, 4, &v);
    assert_true(fabs(v.z - 1.5) < 1e-9);
    assert_false(v.far);
    fs_an_verdict_make(0.97, 0.01, 1.0, 0, 4, &v);
    assert_true(v.far);
    fs_an_verdict_make(0.97, 0.01, NAN, NAN, 4, &v);
    assert_non_null(strstr(v.text, "no chapter value"));
}

/* Local slopes: exact for a pure power law; an unusable value gives NaN. */
static void test_local_slope(void **state)
{
    (void)state;
    double s, e;
    fs_an_local_slope(4, 2 * pow(4, 0.4), 0.01, 8, 2 * pow(8, 0.4), 0.02, &s, &e);
    assert_true(fabs(s - 0.4) < 1e-12);
    double want = sqrt(pow(0.01 / (2 * pow(4, 0.4)), 2) + pow(0.02 / (2 * pow(8, 0.4)), 2)) /
                  log(2);
    assert_true(fabs(e - want) < 1e-12);
    fs_an_local_slope(4, 0, 0.01, 8, 1, 0.01, &s, &e);
    assert_true(isnan(s));
    double t, te;
    fs_an_tau_mom(1.0, 0.01, 1.6, 0.02, &t, &te);
    assert_true(fabs(t - 1.375) < 1e-12);
    assert_true(fabs(te - sqrt(pow(0.01 / 1.6, 2) + pow(0.02 / 2.56, 2))) < 1e-12);
}

/* t_s in words: below a cycle, unresolved (the report once printed
 * 0.0118 ± 4.2e31), no fit; a resolved one as a number. */
static void test_ts_words(void **state)
{
    (void)state;
    char b[128];
    fs_an_fmt_ts(b, sizeof b, 0.0118, 4.2e31);
    assert_string_equal(b, "t_s < 1 cycle");
    assert_false(fs_an_ts_resolved(0.0118, 4.2e31));
    fs_an_fmt_ts(b, sizeof b, 5, 40);
    assert_non_null(strstr(b, "unresolved"));
    assert_null(strstr(b, "e+"));
    fs_an_fmt_ts(b, sizeof b, 5, NAN);
    assert_non_null(strstr(b, "unresolved"));
    fs_an_fmt_ts(b, sizeof b, NAN, NAN);
    assert_string_equal(b, "no fit");
    fs_an_fmt_ts(b, sizeof b, 9.878, 0.5);
    assert_string_equal(b, "9.878 ± 0.5");
    assert_true(fs_an_ts_resolved(9.878, 0.5));
}

/* An empty dust range (the rule's upper end below its lower end) says "no
 * dust range" and never prints the range backwards. */
static void test_empty_dust_range(void **state)
{
    (void)state;
    /* a narrow distribution: the chunk peak at m = 11, 0.1 x 11 < 2 */
    int64_t m[20];
    double c[20];
    for (int i = 0; i < 20; i++) {
        m[i] = i + 1;
        c[i] = 1000 * exp(-pow((i + 1 - 11) / 3.0, 2));
    }
    fs_an_bins b;
    fs_error e;
    assert_int_equal(fs_an_logbin(m, c, 20, 10, &b, &e), FS_OK);
    fs_an_dust_rule rule;
    fs_an_dust_rule_default(&rule);
    fs_an_tau t;
    assert_int_equal(fs_an_fit_tau(&b, &rule, &t, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "no dust range"));
    assert_null(strstr(e.msg, "2.."));
    fs_an_bins_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_curvature_recovered), cmocka_unit_test(test_extrapolate_kinds),
        cmocka_unit_test(test_against_trend),       cmocka_unit_test(test_verdict),
        cmocka_unit_test(test_local_slope),         cmocka_unit_test(test_ts_words),
        cmocka_unit_test(test_empty_dust_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
