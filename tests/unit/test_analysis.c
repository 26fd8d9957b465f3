/* test_analysis.c: the fits, the binning, the tau estimators and the analysis
 * of synthetic (and, when FS_TEST_FRAGSED names the fragsed binary, real
 * small lattice) run directories.  Every random input comes from a GSL
 * Mersenne twister with a fixed seed, so every number checked is reproducible. */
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
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

/* snprintf into a fixed buffer, failing the test instead of truncating. */
#define PATHF(buf, ...)                                                                            \
    do {                                                                                           \
        if ((size_t)snprintf(buf, sizeof buf, __VA_ARGS__) >= sizeof buf)                          \
            fail_msg("path too long");                                                             \
    } while (0)

/* ------------------------------------------------------------- helpers */

static double relax_model(double hinf, double hi, double ts, double t)
{
    return hinf - (hinf - hi) * exp(-t / ts);
}

/* Poisson-sampled histogram of n_frag fragments with
 * f(m) ~ m^-tau exp(-(m/mc)^k), m = 1..mmax. */
static size_t sample_hist(gsl_rng *r, double tau, double mc, double k, double n_frag, int64_t mmax,
                          int64_t *m, double *count)
{
    double z = 0.0;
    for (int64_t i = 1; i <= mmax; i++)
        z += pow((double)i, -tau) * exp(-pow((double)i / mc, k));
    size_t n = 0;
    for (int64_t i = 1; i <= mmax; i++) {
        double mu = n_frag * pow((double)i, -tau) * exp(-pow((double)i / mc, k)) / z;
        unsigned c = gsl_ran_poisson(r, mu);
        if (c > 0) {
            m[n] = i;
            count[n] = c;
            n++;
        }
    }
    return n;
}

/* ----------------------------------------------------------------- fits */

/* h(t) with known parameters and Gaussian noise sigma = 2: each fit recovers
 * the parameters within 4 stated errors, and over 200 seeds the stated errors
 * are honest (the truth lies within 1 error in 55-80 % of the fits; 68 %
 * expected). */
static void test_relax_fit(void **state)
{
    (void)state;
    const double hinf = 300, hi = 100, ts = 12, sigma = 2;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 1);
    double t[101], h[101];
    int within1 = 0, trials = 200;
    for (int k = 0; k < trials; k++) {
        for (int i = 0; i <= 100; i++) {
            t[i] = i;
            h[i] = relax_model(hinf, hi, ts, i) + gsl_ran_gaussian(r, sigma);
        }
        fs_an_relax f;
        fs_error e;
        assert_int_equal(fs_an_fit_relax(t, h, 101, &f, &e), FS_OK);
        /* 4 errors: with 200 fits a 3-error excursion is expected once */
        assert_true(fabs(f.hinf - hinf) < 4 * f.hinf_err);
        assert_true(fabs(f.ts - ts) < 4 * f.ts_err);
        assert_true(fabs(f.hinit - hi) < 4 * f.hinit_err);
        assert_true(f.hinf_err > 0.05 && f.hinf_err < 1.0);
        if (fabs(f.hinf - hinf) < f.hinf_err)
            within1++;
    }
    assert_in_range(within1, 110, 160);
    gsl_rng_free(r);
}

/* A decreasing relaxation (needle start) fits just as well. */
static void test_relax_fit_needle(void **state)
{
    (void)state;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 2);
    double t[60], h[60];
    for (int i = 0; i < 60; i++) {
        t[i] = i;
        h[i] = relax_model(250, 5000, 4, i) + gsl_ran_gaussian(r, 1.0);
    }
    fs_an_relax f;
    fs_error e;
    assert_int_equal(fs_an_fit_relax(t, h, 60, &f, &e), FS_OK);
    assert_true(fabs(f.hinf - 250) < 3 * f.hinf_err);
    assert_true(fabs(f.ts - 4) < 3 * f.ts_err);
    gsl_rng_free(r);
}

/* y = 0.5 + 0.8 x with known errors: both coefficients within 3 errors,
 * the errors match the formula for n equally spaced points. */
static void test_line_fit(void **state)
{
    (void)state;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 3);
    double x[8], y[8], s[8];
    for (int i = 0; i < 8; i++) {
        x[i] = log(4.0 * pow(2.0, i));
        s[i] = 0.01;
        y[i] = 0.5 + 0.8 * x[i] + gsl_ran_gaussian(r, s[i]);
    }
    fs_an_line l;
    fs_error e;
    assert_int_equal(fs_an_fit_line(x, y, s, 8, &l, &e), FS_OK);
    assert_true(fabs(l.c1 - 0.8) < 3 * l.c1_err);
    assert_true(fabs(l.c0 - 0.5) < 3 * l.c0_err);
    /* sigma_slope >= s / sqrt(sum (x - xbar)^2) (equality unless chi2/dof > 1) */
    double xb = 0, sxx = 0;
    for (int i = 0; i < 8; i++)
        xb += x[i] / 8;
    for (int i = 0; i < 8; i++)
        sxx += (x[i] - xb) * (x[i] - xb);
    assert_true(l.c1_err >= 0.01 / sqrt(sxx) * (1 - 1e-9));
    assert_true(l.c1_err < 3 * 0.01 / sqrt(sxx));
    /* bad error bars are refused with a message */
    s[3] = 0;
    assert_int_equal(fs_an_fit_line(x, y, s, 8, &l, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "error of point 3"));
    gsl_rng_free(r);
}

/* Log binning conserves the number of fragments exactly, the density
 * integrates to 1, and masses below 10 get a bin each (density = f(m)). */
static void test_logbin_conserves(void **state)
{
    (void)state;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 4);
    static int64_t m[20000];
    static double c[20000];
    size_t n = sample_hist(r, 1.4, 2000, 2, 1e5, 20000, m, c);
    double total = 0;
    for (size_t i = 0; i < n; i++)
        total += c[i];
    for (int pd = 3; pd <= 20; pd += 17) {
        fs_an_bins b;
        fs_error e;
        assert_int_equal(fs_an_logbin(m, c, n, pd, &b, &e), FS_OK);
        double sc = 0, sd = 0;
        for (size_t k = 0; k < b.n; k++) {
            sc += b.count[k];
            sd += b.density[k] * (b.hi[k] - b.lo[k]);
            assert_true(b.hi[k] > b.lo[k]);
            if (k > 0)
                assert_true(b.lo[k] == b.hi[k - 1]);
        }
        assert_true(sc == total);
        assert_true(fabs(sd - 1.0) < 1e-12);
        assert_true(b.lo[0] == 1 && b.lo[b.n - 1] <= (double)m[n - 1] &&
                    b.hi[b.n - 1] > (double)m[n - 1]);
        if (pd == 20) {
            /* first bins are single masses: density = count(m)/total */
            assert_true(b.hi[0] == 2 && b.hi[1] == 3);
            assert_true(fabs(b.density[1] - c[1] / total) < 1e-15);
        }
        fs_an_bins_free(&b);
    }
    fs_error e;
    fs_an_bins b;
    int64_t bad = 0;
    double one = 1;
    assert_int_equal(fs_an_logbin(&bad, &one, 1, 10, &b, &e), FS_EINVAL);
    gsl_rng_free(r);
}

/* A power law with a cutoff, 10^6 fragments, tau = 1.4: the fit over the
 * default dust range recovers tau within 3 stated errors; the peak of m^2 f
 * lies where it should, mc ((2 - tau)/k)^(1/k). */
static void test_tau_powerlaw(void **state)
{
    (void)state;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 5);
    static int64_t m[40000];
    static double c[40000];
    const double tau = 1.4, mc = 3000, k = 4;
    size_t n = sample_hist(r, tau, mc, k, 1e6, 40000, m, c);
    fs_an_bins b;
    fs_error e;
    assert_int_equal(fs_an_logbin(m, c, n, 10, &b, &e), FS_OK);
    fs_an_dust_rule rule;
    fs_an_dust_rule_default(&rule);
    fs_an_tau t;
    assert_int_equal(fs_an_fit_tau(&b, &rule, &t, &e), FS_OK);
    double peak = mc * pow((2 - tau) / k, 1 / k);
    assert_true(t.m_peak > peak / 1.3 && t.m_peak < peak * 1.3);
    assert_true(fabs(t.tau - tau) < 3 * t.tau_err);
    assert_true(t.tau_err < 0.02);
    assert_true(t.nbins >= 10);
    /* an override that leaves too few bins is refused with advice */
    rule.m_max = 3;
    assert_int_equal(fs_an_fit_tau(&b, &rule, &t, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--dust"));
    fs_an_bins_free(&b);
    gsl_rng_free(r);
}

/* tau(ell) = 1.5 - 2/ell sampled at ell = 8..64: every tau(ell) within 3
 * errors of its truth, and the linear extrapolation in 1/ell gives 1.5 within
 * 3 stated errors. */
static void test_tau_extrapolation(void **state)
{
    (void)state;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 6);
    static int64_t m[60000];
    static double c[60000];
    const double ells[4] = {8, 16, 32, 64};
    double x[4], y[4], s[4];
    for (int i = 0; i < 4; i++) {
        double tau = 1.5 - 2.0 / ells[i];
        double mc = pow(ells[i], 1.6) * 10;
        size_t n = sample_hist(r, tau, mc, 4, 2e6, (int64_t)(mc * 3), m, c);
        fs_an_bins b;
        fs_error e;
        assert_int_equal(fs_an_logbin(m, c, n, 10, &b, &e), FS_OK);
        fs_an_dust_rule rule;
        fs_an_dust_rule_default(&rule);
        fs_an_tau t;
        assert_int_equal(fs_an_fit_tau(&b, &rule, &t, &e), FS_OK);
        assert_true(fabs(t.tau - tau) < 3 * t.tau_err);
        x[i] = 1 / ells[i];
        y[i] = t.tau;
        s[i] = t.tau_err;
        fs_an_bins_free(&b);
    }
    fs_an_line l;
    fs_error e;
    assert_int_equal(fs_an_fit_line(x, y, s, 4, &l, &e), FS_OK);
    assert_true(fabs(l.c0 - 1.5) < 3 * l.c0_err);
    assert_true(fabs(l.c1 + 2.0) < 3 * l.c1_err);
    assert_true(l.c0_err < 0.05);
    gsl_rng_free(r);
}

/* Normalisation of m^-tau exp(-(m/mc)^k) over m = 1..mmax. */
static double norm_z(double tau, double mc, double k, int64_t mmax)
{
    double z = 0.0;
    for (int64_t i = 1; i <= mmax; i++)
        z += pow((double)i, -tau) * exp(-pow((double)i / mc, k));
    return z;
}

/* f(m, ell) = m^-tau g(m / ell^df) / Z(ell) with tau = 1.4, df = 1.6.  The
 * normalisation Z(ell) of a finite distribution changes with ell, a genuine
 * violation of exact scaling that shifts the best collapse by about
 * b = ln(Z(ell_n)/Z(ell_1)) / (df ln(ell_n/ell_1)); tau_col lies within
 * 3 stated errors + |b| of 1.4, its error is small, the noise-free
 * distributions collapse at 1.4 + b within 0.005, and a wrong d_f makes the
 * collapse clearly worse. */
static void test_collapse(void **state)
{
    (void)state;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 7);
    static int64_t m[3][80000];
    static double c[3][80000], mu[3][80000];
    static int64_t mall[80000];
    const double ell[3] = {8, 16, 32};
    double z[3];
    fs_an_bins bins[3], exact[3];
    const fs_an_bins *bp[3], *ep[3];
    for (int i = 0; i < 3; i++) {
        double mc = pow(ell[i], 1.6) * 5;
        int64_t mmax = (int64_t)(mc * 4);
        size_t n = sample_hist(r, 1.4, mc, 2, 1e6, mmax, m[i], c[i]);
        z[i] = norm_z(1.4, mc, 2, mmax);
        for (int64_t j = 1; j <= mmax; j++) {
            mall[j - 1] = j;
            mu[i][j - 1] = 1e6 * pow((double)j, -1.4) * exp(-pow((double)j / mc, 2)) / z[i];
        }
        fs_error e;
        assert_int_equal(fs_an_logbin(m[i], c[i], n, 10, &bins[i], &e), FS_OK);
        assert_int_equal(fs_an_logbin(mall, mu[i], (size_t)mmax, 10, &exact[i], &e), FS_OK);
        bp[i] = &bins[i];
        ep[i] = &exact[i];
    }
    double bias = log(z[2] / z[0]) / (1.6 * log(ell[2] / ell[0]));
    fs_an_collapse col, ex, bad;
    fs_error e;
    assert_int_equal(fs_an_collapse_tau(bp, ell, 3, 1.6, 2, 10, &col, &e), FS_OK);
    assert_int_equal(fs_an_collapse_tau(ep, ell, 3, 1.6, 2, 10, &ex, &e), FS_OK);
    assert_true(fabs(ex.tau - (1.4 + bias)) < 0.005);
    assert_true(fabs(col.tau - 1.4) < 3 * col.tau_err + fabs(bias));
    assert_true(fabs(col.tau - ex.tau) < 3 * col.tau_err);
    assert_true(col.tau_err < 0.02);
    assert_true(col.pairs > 20);
    assert_int_equal(fs_an_collapse_tau(bp, ell, 3, 2.2, 2, 10, &bad, &e), FS_OK);
    assert_true(bad.cost / (double)bad.pairs > 2 * col.cost / (double)col.pairs);
    assert_int_equal(fs_an_collapse_tau(bp, ell, 1, 1.6, 2, 10, &bad, &e), FS_EINVAL);
    for (int i = 0; i < 3; i++) {
        fs_an_bins_free(&bins[i]);
        fs_an_bins_free(&exact[i]);
    }
    gsl_rng_free(r);
}

/* ------------------------------------------------- synthetic run dirs */

struct synth {
    const char *model;
    int64_t L, N, ell, cycles, seed;
    const char *init;
    double rel; /* h_inf / h0 */
    double ts;
    double tau, mc; /* fragment distribution */
    int write_xyz;
};

static void write_file(const char *dir, const char *name, const char *text)
{
    char p[4200];
    PATHF(p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* A complete run directory following the contract of the foundation issue,
 * with an extra cycles.csv column (read by header name) and provenance. */
static void write_run(const char *dir, const struct synth *s, gsl_rng *r)
{
    assert_int_equal(mkdir(dir, 0755), 0);
    char p[4200];
    PATHF(p, "%s/params", dir);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fprintf(f,
            "# version = 0.1.0\n# commit = test\n# host = test\nmodel = %s\nL = %lld\nell = %lld\n"
            "N = %lld\ncycles = %lld\nseed = %lld\ninit = %s\nknife-shift = 0\nsteady-from = -1\n",
            s->model, (long long)s->L, (long long)s->ell, (long long)s->N, (long long)s->cycles,
            (long long)s->seed, s->init);
    fclose(f);
    fs_model_info mi;
    fs_error e;
    assert_int_equal(fs_model_info_get(s->model, &mi, &e), FS_OK);
    double h0 = (double)s->N * mi.particle_volume / pow((double)s->L, mi.dim - 1);
    double hinit = h0 * 1.02;
    static int64_t m[200000];
    static double c[200000];
    int64_t mmax = (int64_t)(s->mc * 3) + 10;
    assert_true(mmax < 200000);
    size_t n = sample_hist(r, s->tau, s->mc, 2, 2e5, mmax, m, c);
    double cm = 0, cc = 0;
    for (size_t i = 0; i < n; i++) {
        cm += (double)m[i] * c[i];
        cc += c[i];
    }
    double mbar = cm / cc;
    PATHF(p, "%s/cycles.csv", dir);
    f = fopen(p, "w");
    assert_non_null(f);
    fprintf(f, "t,h,phi,fragments,mean_mass,coordination,seconds,extra\n");
    int needle = !strcmp(s->init, "needle");
    for (int64_t t = 0; t <= s->cycles; t++) {
        /* A needle: h(0) = N, then (like the real runs) an exponential
         * relaxation from about twice the steady height, starting at t = 1. */
        double h = needle
                       ? (t == 0 ? (double)s->N : h0 * s->rel * (1 + exp(-(double)(t - 1) / s->ts)))
                       : h0 * s->rel - (h0 * s->rel - hinit) * exp(-(double)t / s->ts);
        h *= 1 + gsl_ran_gaussian(r, 0.003);
        double fr = floor((double)s->N / mbar * (1 + gsl_ran_gaussian(r, 0.01)));
        fprintf(f, "%lld,%.10g,%.10g,%.0f,%.10g,%.4f,%.3f,7\n", (long long)t, h, h0 / h, fr,
                (double)s->N / fr, 1.5, 0.01);
    }
    fclose(f);
    PATHF(p, "%s/fragments.csv", dir);
    f = fopen(p, "w");
    assert_non_null(f);
    fprintf(f, "m,count\n");
    for (size_t i = 0; i < n; i++)
        fprintf(f, "%lld,%.0f\n", (long long)m[i], c[i]);
    fclose(f);
    if (s->write_xyz) {
        PATHF(p, "%s/packing.xyz", dir);
        f = fopen(p, "w");
        assert_non_null(f);
        int64_t np = 0;
        for (int64_t z = 0; z < 20; z++)
            for (int64_t x = 0; x < s->L; x++)
                if ((x * 7 + z * 3) % 5 != 0)
                    np++;
        fprintf(f,
                "%lld\nLattice=\"%lld 0 0 0 1 0 0 0 20\" Properties=species:S:1:pos:R:3 pbc=\"T T "
                "F\" model=%s ell=%lld\n",
                (long long)np, (long long)s->L, s->model, (long long)s->ell);
        for (int64_t z = 0; z < 20; z++)
            for (int64_t x = 0; x < s->L; x++)
                if ((x * 7 + z * 3) % 5 != 0)
                    fprintf(f, "X %lld.5 0 %lld.5\n", (long long)x, (long long)z);
        fclose(f);
    }
}

static char *make_tmp(void)
{
    char *d = strdup("/tmp/fs_test_analysis_XXXXXX");
    assert_non_null(d);
    assert_non_null(mkdtemp(d));
    return d;
}

static void remove_tree(const char *d)
{
    char cmd[4200];
    PATHF(cmd, "rm -rf '%s'", d);
    assert_int_equal(system(cmd), 0);
}

static void default_synth(struct synth *s)
{
    s->model = "lattice2d";
    s->L = 256;
    s->N = 20000;
    s->ell = 8;
    s->cycles = 60;
    s->seed = 1;
    s->init = "dense";
    s->rel = 2.0;
    s->ts = 5;
    s->tau = 1.35;
    s->mc = 200;
    s->write_xyz = 1;
}

static int exists(const char *dir, const char *name)
{
    char p[4200];
    PATHF(p, "%s/%s", dir, name);
    struct stat st;
    return stat(p, &st) == 0 && st.st_size > 0;
}

/* A synthetic run directory loads with every field as written. */
static void test_run_load(void **state)
{
    (void)state;
    char *root = make_tmp();
    char dir[4200];
    PATHF(dir, "%s/run", root);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 11);
    struct synth s;
    default_synth(&s);
    write_run(dir, &s, r);
    fs_an_run run;
    fs_error e;
    assert_int_equal(fs_an_run_load(dir, &run, &e), FS_OK);
    assert_string_equal(run.model, "lattice2d");
    assert_int_equal(run.D, 2);
    assert_int_equal(run.ell, 8);
    assert_int_equal(run.nrows, 61);
    assert_int_equal(run.steady_from, 30);
    assert_string_equal(run.variant, "standard");
    assert_true(fabs(run.h0 - 20000.0 / 256.0) < 1e-12);
    /* h0 = N v / L^(D-1) with v of docs/model.md §10 (the volumes: test_model.c) */
    assert_true(run.last_xyz[0] != '\0');
    assert_true(run.first_xyz[0] == '\0');
    assert_true(run.nm > 50);
    fs_an_run_free(&run);
    fs_an_paths l = {0};
    assert_int_equal(fs_an_find_runs(root, &l, &e), FS_OK);
    assert_int_equal(l.n, 1);
    assert_string_equal(l.path[0], dir);
    fs_an_paths_free(&l);
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

/* Each kind of bad directory gives FS_EINVAL and a message naming the
 * directory or file and what is wrong (docs/analysis.md, "Errors"). */
static void test_run_malformed(void **state)
{
    (void)state;
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 12);
    struct synth s;
    default_synth(&s);
    s.write_xyz = 0;
    char dir[4200], p[4300];
    fs_an_run run;
    fs_error e;
    struct {
        const char *what, *file, *text, *expect;
    } cases[] = {
        {"params-missing", "params", NULL, "no readable params"},
        {"no-ell", "params", "model = lattice2d\nL = 256\nN = 20000\ncycles = 60\n",
         "missing key 'ell'"},
        {"bad-model", "params", "model = marbles\nL = 256\nell = 8\nN = 20000\ncycles = 60\n",
         "unknown model 'marbles'"},
        {"bad-L", "params", "model = lattice2d\nL = -3\nell = 8\nN = 20000\ncycles = 60\n",
         "params:2: L must be an integer in [1, "},
        /* the params table's range, before anything is sized by it */
        {"huge-cycles", "params",
         "model = lattice2d\nL = 256\nell = 8\nN = 20000\ncycles = 1000000000000\n",
         "params:5: cycles must be an integer in [0, "},
        {"unknown-key", "params",
         "# version = 0.1.0\nmodel = lattice2d\nL = 256\nell = 8\nN = 20000\ncycles = 60\ncolour = "
         "red\n",
         "params:7: unknown parameter 'colour'"},
        {"late-steady", "params",
         "model = lattice2d\nL = 256\nell = 8\nN = 20000\ncycles = 60\nsteady-from = 61\n",
         "steady-from must be -1 or in [0, cycles = 60]"},
        {"short", "cycles.csv", "t,h,phi\n0,1,1\n1,2,0.5\n2,3,0.3\n",
         "incomplete run (cycles.csv has rows up to t = 2 of 60)"},
        {"bad-number", "cycles.csv", "t,h,phi\n0,1,1\n1,x,0.5\n",
         "cycles.csv:3: h must be a finite number > 0, got 'x'"},
        {"nan-h", "cycles.csv", "t,h,phi\n0,1,1\n1,nan,0.5\n",
         "cycles.csv:3: h must be a finite number > 0, got 'nan'"},
        {"inf-h", "cycles.csv", "t,h,phi\n0,1,1\n1,inf,0.5\n", "cycles.csv:3: h must be"},
        {"negative-h", "cycles.csv", "t,h,phi\n0,1,1\n1,-2,0.5\n", "cycles.csv:3: h must be"},
        {"zero-h", "cycles.csv", "t,h,phi\n0,0,1\n", "cycles.csv:2: h must be"},
        {"big-phi", "cycles.csv", "t,h,phi\n0,1,1.5\n",
         "cycles.csv:2: phi must be a finite number in (0, 1], got '1.5'"},
        {"nan-phi", "cycles.csv", "t,h,phi\n0,1,nan\n", "cycles.csv:2: phi must be"},
        {"inf-fragments", "cycles.csv", "t,h,fragments\n0,1,inf\n",
         "cycles.csv:2: fragments must be an integer in [0, "},
        {"negative-fragments", "cycles.csv", "t,h,fragments\n0,1,-4\n",
         "cycles.csv:2: fragments must be"},
        {"t-not-integer", "cycles.csv", "t,h\n0.5,1\n", "cycles.csv:2: t must be an integer"},
        {"t-repeated", "cycles.csv", "t,h\n0,1\n0,1\n", "cycles.csv:3: t = 0, expected 1"},
        {"t-from-1", "cycles.csv", "t,h\n1,1\n", "cycles.csv:2: t = 1, expected 0"},
        {"no-h", "cycles.csv", "t,height\n0,1\n", "lacks the column 'h'"},
        {"gap-t", "cycles.csv", "t,h\n0,1\n2,1\n", "t = 2, expected 1"},
        {"no-fragments", "fragments.csv", NULL, "has not finished"},
        {"bad-fragments", "fragments.csv", "m,count\n1,10\n0,3\n",
         "fragments.csv:3: m must be an integer in [1, "},
        {"inf-count", "fragments.csv", "m,count\n1,10\n2,inf\n",
         "fragments.csv:3: count must be an integer in [0, "},
        {"nan-count", "fragments.csv", "m,count\n1,nan\n", "fragments.csv:2: count must be"},
        {"huge-count", "fragments.csv", "m,count\n1,1e300\n", "fragments.csv:2: count must be"},
        {"negative-count", "fragments.csv", "m,count\n1,10\n2,-1\n",
         "fragments.csv:3: count must be"},
        {"fraction-count", "fragments.csv", "m,count\n1,2.5\n", "fragments.csv:2: count must be"},
        {"empty-fragments", "fragments.csv", "m,count\n1,0\n", "holds no fragments"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        PATHF(dir, "%s/%s", root, cases[k].what);
        write_run(dir, &s, r);
        PATHF(p, "%s/%s", dir, cases[k].file);
        if (cases[k].text)
            write_file(dir, cases[k].file, cases[k].text);
        else
            assert_int_equal(unlink(p), 0);
        memset(&e, 0, sizeof e);
        assert_int_equal(fs_an_run_load(dir, &run, &e), FS_EINVAL);
        if (!strstr(e.msg, cases[k].expect) || !strstr(e.msg, dir))
            fail_msg("case %s: message '%s' lacks '%s' or the directory", cases[k].what, e.msg,
                     cases[k].expect);
    }
    /* the analysis stops at the first bad one and names it */
    fs_an_options o;
    fs_an_options_default(&o);
    PATHF(p, "%s/report", root);
    o.out = p;
    o.snapshots = 0;
    o.gnuplot = 0;
    const char *paths[1] = {root};
    assert_int_equal(fs_an_analyze(paths, 1, &o, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, root));
    /* with skip_bad and nothing good left: still an error */
    o.skip_bad = 1;
    assert_int_equal(fs_an_analyze(paths, 1, &o, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "no complete run"));
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

/* Files a run directory must not be trusted with: a FIFO or a directory in
 * place of a file is refused at once (never waited on), rows beyond the
 * declared cycles are an error, a declared size the file does not back is
 * not allocated, and a line of any length is read. */
static void test_run_hostile(void **state)
{
    (void)state;
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 16);
    struct synth s;
    default_synth(&s);
    s.write_xyz = 0;
    char dir[4200], p[4300];
    fs_an_run run;
    fs_error e;
    const char *fifos[] = {"params", "cycles.csv", "fragments.csv"};
    for (size_t k = 0; k < 3; k++) {
        PATHF(dir, "%s/fifo%zu", root, k);
        write_run(dir, &s, r);
        PATHF(p, "%s/%s", dir, fifos[k]);
        assert_int_equal(unlink(p), 0);
        assert_int_equal(mkfifo(p, 0644), 0);
        assert_int_equal(fs_an_run_load(dir, &run, &e), FS_EINVAL);
        if (!strstr(e.msg, "not a regular file") || !strstr(e.msg, p))
            fail_msg("fifo %s: '%s'", fifos[k], e.msg);
    }
    PATHF(dir, "%s/dirparams", root);
    write_run(dir, &s, r);
    PATHF(p, "%s/params", dir);
    assert_int_equal(unlink(p), 0);
    assert_int_equal(mkdir(p, 0755), 0);
    assert_int_equal(fs_an_run_load(dir, &run, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "it is a directory"));
    /* one row too many */
    PATHF(dir, "%s/long", root);
    write_run(dir, &s, r);
    write_file(dir, "params", "model = lattice2d\nL = 256\nell = 8\nN = 20000\ncycles = 1\n");
    write_file(dir, "cycles.csv", "t,h\n0,1\n1,1\n2,1\n");
    assert_int_equal(fs_an_run_load(dir, &run, &e), FS_EINVAL);
    if (!strstr(e.msg, "cycles.csv:4: more rows than cycles = 1"))
        fail_msg("'%s'", e.msg);
    /* the largest declared size the table allows, three rows on disk: the
     * arrays follow the rows, the run is incomplete */
    write_file(dir, "params",
               "model = lattice2d\nL = 256\nell = 8\nN = 20000\ncycles = 100000000\n");
    assert_int_equal(fs_an_run_load(dir, &run, &e), FS_EINVAL);
    if (!strstr(e.msg, "incomplete run (cycles.csv has rows up to t = 2 of 100000000)"))
        fail_msg("'%s'", e.msg);
    /* a 1 MB line (an extra column) is read like a short one */
    size_t big = 1 << 20;
    char *text = malloc(big + 64);
    assert_non_null(text);
    int w = snprintf(text, 64, "t,h,extra\n0,1,");
    memset(text + w, 'x', big);
    strcpy(text + w + big, "\n1,2,y\n");
    write_file(dir, "params", "model = lattice2d\nL = 256\nell = 8\nN = 20000\ncycles = 1\n");
    write_file(dir, "cycles.csv", text);
    free(text);
    assert_int_equal(fs_an_run_load(dir, &run, &e), FS_OK);
    assert_int_equal(run.nrows, 2);
    assert_true(run.h[1] == 2);
    fs_an_run_free(&run);
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

/* Read one numeric column of the first data row of a CSV whose first column
 * equals key0 (NULL: first data row). */
static double csv_get(const char *path, const char *key0, const char *col)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[8192], hdr[8192];
    assert_non_null(fgets(hdr, sizeof hdr, f));
    int ci = -1, k = 0;
    for (char *t = strtok(hdr, ",\n"); t; t = strtok(NULL, ",\n"), k++)
        if (!strcmp(t, col))
            ci = k;
    assert_true(ci >= 0);
    double v = NAN;
    while (fgets(line, sizeof line, f)) {
        char *fld[128];
        int n = 0;
        char *s = line;
        while (n < 128) {
            fld[n++] = s;
            char *c = strchr(s, ',');
            if (!c)
                break;
            *c = 0;
            s = c + 1;
        }
        if (key0 && strcmp(fld[0], key0))
            continue;
        if (ci < n)
            v = strtod(fld[ci], NULL);
        break;
    }
    fclose(f);
    return v;
}

/* Read column col of the first data row whose first column is key0 and whose
 * column kcol equals kval (as text). */
static double csv_get_where(const char *path, const char *key0, const char *kcol, const char *kval,
                            const char *col)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[8192], hdr[8192];
    assert_non_null(fgets(hdr, sizeof hdr, f));
    int ci = -1, ki = -1, k = 0;
    for (char *t = strtok(hdr, ",\n"); t; t = strtok(NULL, ",\n"), k++) {
        if (!strcmp(t, col))
            ci = k;
        if (!strcmp(t, kcol))
            ki = k;
    }
    assert_true(ci >= 0 && ki >= 0);
    double v = NAN;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = 0;
        char *fld[128];
        int n = 0;
        char *s = line;
        while (n < 128) {
            fld[n++] = s;
            char *c = strchr(s, ',');
            if (!c)
                break;
            *c = 0;
            s = c + 1;
        }
        if (strcmp(fld[0], key0) || ki >= n || strcmp(fld[ki], kval))
            continue;
        if (ci < n)
            v = strtod(fld[ci], NULL);
        break;
    }
    fclose(f);
    return v;
}

/* Data rows of a CSV file (lines after the header). */
static int csv_rows(const char *path)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[8192];
    int n = -1;
    while (fgets(line, sizeof line, f))
        n++;
    fclose(f);
    return n;
}

/* Build the synthetic campaign: lattice2d, ell = 4..32, 3 seeds each,
 * h_inf/h0 = 1.5 ell^0.4 (1% seed scatter), t_s = 0.5 ell + 1,
 * tau(ell) = 1.45 - 1/ell, mc = 20 ell^1.6; plus needle runs at ell = 8 and
 * one incomplete run. */
static void build_campaign(const char *root, gsl_rng *r)
{
    char dir[4200];
    PATHF(dir, "%s/campaign", root);
    assert_int_equal(mkdir(dir, 0755), 0);
    const int64_t ells[4] = {4, 8, 16, 32};
    for (int i = 0; i < 4; i++)
        for (int64_t seed = 1; seed <= 3; seed++) {
            struct synth s;
            default_synth(&s);
            s.ell = ells[i];
            s.seed = seed;
            s.cycles = 80;
            s.rel = 1.5 * pow((double)s.ell, 0.4) * (1 + gsl_ran_gaussian(r, 0.01));
            s.ts = 0.5 * (double)s.ell + 1;
            s.tau = 1.45 - 1.0 / (double)s.ell;
            s.mc = 20 * pow((double)s.ell, 1.6);
            s.write_xyz = seed == 1;
            PATHF(dir, "%s/campaign/l%lld_s%lld", root, (long long)s.ell, (long long)seed);
            write_run(dir, &s, r);
            if (s.ell == 8) {
                s.init = "needle";
                s.rel = 1.5 * pow(8.0, 0.4) * (1 + gsl_ran_gaussian(r, 0.01));
                PATHF(dir, "%s/campaign/needle_l8_s%lld", root, (long long)seed);
                write_run(dir, &s, r);
            }
        }
    struct synth s;
    default_synth(&s);
    PATHF(dir, "%s/campaign/broken", root);
    write_run(dir, &s, r);
    write_file(dir, "cycles.csv", "t,h\n0,1\n1,2\n");
}

static void check_report_files(const char *rep, int pictures)
{
    static const char *top[] = {"summary.csv", "groups.csv", "report.md"};
    for (size_t i = 0; i < 3; i++)
        if (!exists(rep, top[i]))
            fail_msg("missing %s/%s", rep, top[i]);
    static const char *figs[] = {
        "ht_lattice2d_standard_dense_L256",  "hinf_lattice2d_standard_dense_L256",
        "fm_lattice2d_standard_dense_L256",  "collapse_lattice2d_standard_dense_L256",
        "tau_lattice2d_standard_dense_L256", "ht_dense_needle_lattice2d_standard_L256_ell8",
        "ht_lattice2d_standard_needle_L256"};
    static const char *ext[] = {"gp", "dat", "png", "svg"};
    char name[600];
    for (size_t i = 0; i < sizeof figs / sizeof figs[0]; i++)
        for (size_t k = 0; k < (pictures ? 4u : 2u); k++) {
            PATHF(name, "figures/%s.%s", figs[i], ext[k]);
            if (!exists(rep, name))
                fail_msg("missing %s/%s", rep, name);
        }
    if (!pictures) {
        PATHF(name, "figures/%s.png", figs[0]);
        assert_false(exists(rep, name));
    }
    static const char *gfiles[] = {"h.csv",         "fit.csv", "runs.csv",
                                   "fragments.csv", "fm.csv",  "snapshot_last.png"};
    const int64_t ells[4] = {4, 8, 16, 32};
    for (int i = 0; i < 4; i++)
        for (size_t k = 0; k < sizeof gfiles / sizeof gfiles[0]; k++) {
            PATHF(name, "groups/lattice2d_standard_dense_L256_ell%lld/%s", (long long)ells[i],
                  gfiles[k]);
            if (!exists(rep, name))
                fail_msg("missing %s/%s", rep, name);
        }
}

/* The synthetic campaign: the broken run stops the analysis with its name;
 * with skip_bad every listed file is written, alpha = 0.4, d_f = 1.6,
 * t_s slope 0.5 and tau_inf = 1.45 are recovered within 3 stated errors, and
 * the pooled log bins conserve the fragments of the seeds. */
static void test_analyze_synthetic(void **state)
{
    (void)state;
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 13);
    build_campaign(root, r);
    char rep[4200], camp[4200];
    PATHF(rep, "%s/report", root);
    PATHF(camp, "%s/campaign", root);
    fs_an_options o;
    fs_an_options_default(&o);
    o.out = rep;
    const char *paths[1] = {camp};
    fs_error e;
    assert_int_equal(fs_an_analyze(paths, 1, &o, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "broken"));
    assert_non_null(strstr(e.msg, "incomplete run"));
    o.skip_bad = 1;
    assert_int_equal(fs_an_analyze(paths, 1, &o, &e), FS_OK);
    check_report_files(rep, fs_plot_have_gnuplot());
    char p[4300];
    PATHF(p, "%s/summary.csv", rep);
    double alpha = csv_get(p, "lattice2d", "alpha"), aerr = csv_get(p, "lattice2d", "alpha_err");
    assert_true(fabs(alpha - 0.4) < 3 * aerr);
    assert_true(aerr > 0 && aerr < 0.02);
    assert_true(fabs(csv_get(p, "lattice2d", "d_f") - 1.6) < 3 * aerr);
    double tss = csv_get(p, "lattice2d", "ts_slope"), tse = csv_get(p, "lattice2d", "ts_slope_err");
    assert_true(fabs(tss - 0.5) < 3 * tse);
    double ti = csv_get(p, "lattice2d", "tau_inf"), tie = csv_get(p, "lattice2d", "tau_inf_err");
    assert_true(fabs(ti - 1.45) < 3 * tie);
    assert_true(isfinite(csv_get(p, "lattice2d", "tau_col")));
    assert_true(isfinite(csv_get(p, "lattice2d", "tau_mom")));
    assert_true(fabs(csv_get(p, "lattice2d", "chapter_alpha") - 0.398) < 1e-12);
    assert_true(csv_get(p, "lattice2d", "L") == 256);
    {
        /* L comes right after init */
        FILE *h = fopen(p, "r");
        assert_non_null(h);
        char hdr[4096];
        assert_non_null(fgets(hdr, sizeof hdr, h));
        fclose(h);
        assert_true(!strncmp(hdr, "model,variant,init,L,D,", 23));
    }
    /* the needle group (fit from t = 1): its h_inf/h0, the mean of the seeds'
     * 1.5 8^0.4 (1 + 1% noise), lies within 4.3 errors (Student t, 2 degrees
     * of freedom, 97.5%) of 1.5 8^0.4, and so does the dense group's */
    double needle_rel = NAN, needle_err = NAN, dense_rel = NAN, dense_err = NAN;
    {
        PATHF(p, "%s/groups.csv", rep);
        FILE *g = fopen(p, "r");
        assert_non_null(g);
        char row[4096];
        while (fgets(row, sizeof row, g)) {
            char *fld[40];
            int nf = 0;
            for (char *t = strtok(row, ","); t && nf < 40; t = strtok(NULL, ","))
                fld[nf++] = t;
            if (nf > 9 && !strcmp(fld[3], "8") && !strcmp(fld[2], "needle")) {
                needle_rel = strtod(fld[8], NULL);
                needle_err = strtod(fld[9], NULL);
            }
            if (nf > 9 && !strcmp(fld[3], "8") && !strcmp(fld[2], "dense")) {
                dense_rel = strtod(fld[8], NULL);
                dense_err = strtod(fld[9], NULL);
            }
        }
        fclose(g);
    }
    double truth = 1.5 * pow(8.0, 0.4);
    assert_true(fabs(needle_rel - truth) < 4.3 * needle_err);
    assert_true(fabs(dense_rel - truth) < 4.3 * dense_err);
    assert_true(needle_err < 0.05 && dense_err < 0.05);
    /* report.md names the skipped directory */
    PATHF(p, "%s/report.md", rep);
    FILE *f = fopen(p, "r");
    assert_non_null(f);
    static char text[1 << 20];
    size_t n = fread(text, 1, sizeof text - 1, f);
    text[n] = 0;
    fclose(f);
    assert_non_null(strstr(text, "broken"));
    /* the headline table, with the chapter's value and a verdict beside each
     * number, comes before the other estimators */
    const char *head = strstr(text, "## Headline numbers"),
               *rest = strstr(text, "## Every estimator");
    assert_non_null(head);
    assert_non_null(rest);
    assert_true(head < rest);
    assert_non_null(strstr(text, "| lattice2d_standard_dense_L256 | α | "));
    assert_non_null(strstr(text, "| 0.3980 ± 0.0050 | "));
    assert_non_null(strstr(text, "σ from the chapter"));
    assert_null(strstr(text, "nan ±"));
    assert_null(strstr(text, "± nan"));
    assert_null(strstr(text, "| nan"));
    /* counts conserved: pooled fm.csv counts = the seeds' fragments.csv sums */
    double sum_seeds = 0, sum_bins = 0;
    for (int64_t seed = 1; seed <= 3; seed++) {
        PATHF(p, "%s/l16_s%lld/fragments.csv", camp, (long long)seed);
        f = fopen(p, "r");
        assert_non_null(f);
        char line[256];
        assert_non_null(fgets(line, sizeof line, f));
        long long m;
        double c;
        while (fscanf(f, "%lld,%lf", &m, &c) == 2)
            sum_seeds += c;
        fclose(f);
    }
    PATHF(p, "%s/groups/lattice2d_standard_dense_L256_ell16/fm.csv", rep);
    f = fopen(p, "r");
    assert_non_null(f);
    char line[512];
    assert_non_null(fgets(line, sizeof line, f));
    double lo, hi, ce, cnt, de, dee;
    while (fscanf(f, "%lf,%lf,%lf,%lf,%lf,%lf", &lo, &hi, &ce, &cnt, &de, &dee) == 6)
        sum_bins += cnt;
    fclose(f);
    assert_true(sum_seeds > 0 && sum_bins == sum_seeds);
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

static void count_warning(void *ctx, const char *msg)
{
    if (strstr(msg, "differ in N"))
        ++*(int *)ctx;
}

static char same_seed_msg[2048];

static void count_same_seed(void *ctx, const char *msg)
{
    if (strstr(msg, "same seed 1 and N") && strstr(msg, "/s1") && strstr(msg, "/s1copy")) {
        ++*(int *)ctx;
        snprintf(same_seed_msg, sizeof same_seed_msg, "%s", msg);
    }
}

static const char *slurp_file(const char *path);

/* A group of three runs of which two have seed 1 and the same N (a rerun):
 * one warning names the pair; the third, seed 2, is not named. */
static void test_analyze_repeated_seed(void **state)
{
    (void)state;
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 5);
    const char *names[3] = {"s1", "s1copy", "s2"};
    const int64_t seeds[3] = {1, 1, 2};
    char dir[4200];
    PATHF(dir, "%s/c", root);
    assert_int_equal(mkdir(dir, 0755), 0);
    for (int k = 0; k < 3; k++) {
        struct synth s;
        default_synth(&s);
        s.seed = seeds[k];
        s.cycles = 60;
        s.write_xyz = 0;
        PATHF(dir, "%s/c/%s", root, names[k]);
        write_run(dir, &s, r);
    }
    char rep[4200], camp[4200];
    PATHF(rep, "%s/report", root);
    PATHF(camp, "%s/c", root);
    fs_an_options o;
    fs_an_options_default(&o);
    o.out = rep;
    o.snapshots = 0;
    o.gnuplot = 0;
    int nwarn = 0;
    o.warn = count_same_seed;
    o.ctx = &nwarn;
    const char *paths[1] = {camp};
    fs_error e;
    if (fs_an_analyze(paths, 1, &o, &e) != FS_OK)
        fail_msg("analyze failed: %s", e.msg);
    assert_int_equal(nwarn, 1);
    /* report.md lists it under Warnings, before the headline numbers */
    char p[4300], item[2100];
    PATHF(p, "%s/report.md", rep);
    const char *text = slurp_file(p);
    snprintf(item, sizeof item, "\n## Warnings\n\n- %s\n\n", same_seed_msg);
    const char *at = strstr(text, item);
    assert_non_null(at);
    assert_true(at < strstr(text, "## Headline numbers"));
    /* without the copy there is no warning and no Warnings section */
    PATHF(dir, "%s/c/s1", root);
    PATHF(camp, "%s/c/s2", root);
    const char *two[2] = {dir, camp};
    nwarn = 0;
    if (fs_an_analyze(two, 2, &o, &e) != FS_OK)
        fail_msg("analyze failed: %s", e.msg);
    assert_int_equal(nwarn, 0);
    PATHF(p, "%s/report.md", rep);
    assert_null(strstr(slurp_file(p), "Warnings"));
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

/* Two horizontal periods at the same ell: L = 256 with h_inf/h0 = 1.5
 * ell^0.4 and L = 512 with h_inf/h0 = 1.8 ell^0.3 (each 1% seed scatter),
 * ell = 4..32, 3 seeds.  At L = 512 N differs between the seeds (so does
 * h0).  The runs form 8 groups and 2 series (never pooled over L), each
 * series recovers its own alpha within 3 stated errors, the two alphas are
 * told apart, and a warning names the groups whose runs differ in N. */
static void test_analyze_two_L(void **state)
{
    (void)state;
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 16);
    char dir[4200];
    PATHF(dir, "%s/campaign", root);
    assert_int_equal(mkdir(dir, 0755), 0);
    const int64_t ells[4] = {4, 8, 16, 32};
    const int64_t Ls[2] = {256, 512};
    const double amp[2] = {1.5, 1.8}, alpha_true[2] = {0.4, 0.3};
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 4; i++)
            for (int64_t seed = 1; seed <= 3; seed++) {
                struct synth s;
                default_synth(&s);
                s.L = Ls[j];
                s.N = j == 0 ? 20000 : 36000 + 4000 * seed;
                s.ell = ells[i];
                s.seed = seed;
                s.cycles = 80;
                s.rel = amp[j] * pow((double)s.ell, alpha_true[j]) *
                        (1 + gsl_ran_gaussian(r, 0.01));
                s.ts = 0.5 * (double)s.ell + 1;
                s.tau = 1.45 - 1.0 / (double)s.ell;
                s.mc = 20 * pow((double)s.ell, 1.6);
                s.write_xyz = 0;
                PATHF(dir, "%s/campaign/L%lld_l%lld_s%lld", root, (long long)s.L, (long long)s.ell,
                      (long long)seed);
                write_run(dir, &s, r);
            }
    char rep[4200], camp[4200];
    PATHF(rep, "%s/report", root);
    PATHF(camp, "%s/campaign", root);
    fs_an_options o;
    fs_an_options_default(&o);
    o.out = rep;
    o.snapshots = 0;
    o.gnuplot = 0;
    int nwarn = 0;
    o.warn = count_warning;
    o.ctx = &nwarn;
    const char *paths[1] = {camp};
    fs_error e;
    if (fs_an_analyze(paths, 1, &o, &e) != FS_OK)
        fail_msg("analyze failed: %s", e.msg);
    assert_int_equal(nwarn, 4); /* the 4 groups at L = 512 */
    char p[4300];
    PATHF(p, "%s/summary.csv", rep);
    assert_int_equal(csv_rows(p), 2);
    double a[2], ae[2];
    for (int j = 0; j < 2; j++) {
        char lv[32];
        snprintf(lv, sizeof lv, "%lld", (long long)Ls[j]);
        assert_true(csv_get_where(p, "lattice2d", "L", lv, "n_ell") == 4);
        assert_true(csv_get_where(p, "lattice2d", "L", lv, "n_runs") == 12);
        a[j] = csv_get_where(p, "lattice2d", "L", lv, "alpha");
        ae[j] = csv_get_where(p, "lattice2d", "L", lv, "alpha_err");
        assert_true(ae[j] > 0 && ae[j] < 0.02);
        if (!(fabs(a[j] - alpha_true[j]) < 3 * ae[j]))
            fail_msg("L = %s: alpha = %g +- %g, expected %g", lv, a[j], ae[j], alpha_true[j]);
        assert_true(fabs(csv_get_where(p, "lattice2d", "L", lv, "d_f") - (2 - alpha_true[j])) <
                    3 * ae[j]);
    }
    print_message(
        "two L: alpha = %.4f +- %.4f at L = 256 (true 0.4), %.4f +- %.4f at L = 512 (true 0.3)\n",
        a[0], ae[0], a[1], ae[1]);
    assert_true(fabs(a[0] - a[1]) > 5 * sqrt(ae[0] * ae[0] + ae[1] * ae[1]));
    /* sorted by L: the first row is L = 256 */
    assert_true(csv_get(p, "lattice2d", "L") == 256);
    /* groups: one per (L, ell), with their own h_inf/h0 */
    PATHF(p, "%s/groups.csv", rep);
    assert_int_equal(csv_rows(p), 8);
    assert_true(csv_get_where(p, "lattice2d", "L", "512", "runs") == 3);
    double rel512 = csv_get_where(p, "lattice2d", "L", "512", "h_inf_over_h0");
    double err512 = csv_get_where(p, "lattice2d", "L", "512", "h_inf_over_h0_err");
    assert_true(fabs(rel512 - 1.8 * pow(4.0, 0.3)) < 4.3 * err512); /* Student t, 2 dof */
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 4; i++) {
            char name[600];
            PATHF(name, "groups/lattice2d_standard_dense_L%lld_ell%lld/runs.csv", (long long)Ls[j],
                  (long long)ells[i]);
            if (!exists(rep, name))
                fail_msg("missing %s/%s", rep, name);
        }
    static const char *figs[] = {"figures/hinf_lattice2d_standard_dense_L256.dat",
                                 "figures/hinf_lattice2d_standard_dense_L512.dat",
                                 "figures/ht_lattice2d_standard_dense_L512.gp"};
    for (size_t i = 0; i < sizeof figs / sizeof figs[0]; i++)
        if (!exists(rep, figs[i]))
            fail_msg("missing %s/%s", rep, figs[i]);
    PATHF(p, "%s/report.md", rep);
    FILE *f = fopen(p, "r");
    assert_non_null(f);
    static char text[1 << 20];
    size_t n = fread(text, 1, sizeof text - 1, f);
    text[n] = 0;
    fclose(f);
    assert_non_null(strstr(text, "| lattice2d_standard_dense_L256 | 256 | 12 | 4, 8, 16, 32 |"));
    assert_non_null(strstr(text, "| lattice2d_standard_dense_L512 | 512 | 12 | 4, 8, 16, 32 |"));
    assert_non_null(strstr(text, "## lattice2d_standard_dense_L512"));
    assert_non_null(strstr(text, "| 512 | 4 | 40000–48000 | 3 |"));
    assert_non_null(strstr(text, "| 256 | 4 | 20000 | 3 |"));
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

/* Read a whole file into a static buffer (report.md, a figure script). */
static const char *slurp_file(const char *path)
{
    static char text[1 << 20];
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    size_t n = fread(text, 1, sizeof text - 1, f);
    text[n] = 0;
    fclose(f);
    return text;
}

/* Unresolved quantities say so in words: a series of one ell whose h(t)
 * relaxes within a cycle gives "only one ℓ" and "t_s < 1 cycle" in
 * report.md, in the figure titles and in the flags of summary.csv, and
 * never "nan ± nan". */
static void test_analyze_unresolved(void **state)
{
    (void)state;
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 17);
    char camp[4200], dir[4300], rep[4200], p[4300];
    PATHF(camp, "%s/campaign", root);
    assert_int_equal(mkdir(camp, 0755), 0);
    for (int64_t seed = 1; seed <= 2; seed++) {
        struct synth s;
        default_synth(&s);
        s.seed = seed;
        s.ts = 0.2;
        s.write_xyz = 0;
        PATHF(dir, "%s/s%lld", camp, (long long)seed);
        write_run(dir, &s, r);
    }
    PATHF(rep, "%s/report", root);
    setenv("FRAGSED_GNUPLOT", "none", 1);
    fs_an_options o;
    fs_an_options_default(&o);
    o.out = rep;
    o.snapshots = 0;
    const char *paths[1] = {camp};
    fs_error e;
    assert_int_equal(fs_an_analyze(paths, 1, &o, &e), FS_OK);
    unsetenv("FRAGSED_GNUPLOT");
    PATHF(p, "%s/report.md", rep);
    const char *text = slurp_file(p);
    assert_non_null(strstr(text, "| α | only one ℓ |"));
    assert_non_null(strstr(text, "not determined; only one ℓ"));
    assert_non_null(strstr(text, "| t_s < 1 cycle |"));
    assert_non_null(strstr(text, "Local exponents: only one ℓ."));
    assert_null(strstr(text, "nan ±"));
    assert_null(strstr(text, "± nan"));
    assert_null(strstr(text, "e+"));
    PATHF(p, "%s/figures/hinf_lattice2d_standard_dense_L256.gp", rep);
    text = slurp_file(p);
    assert_non_null(strstr(text, "α: only one ℓ"));
    assert_null(strstr(text, "nan"));
    PATHF(p, "%s/summary.csv", rep);
    text = slurp_file(p);
    assert_non_null(strstr(text, "alpha_few"));
    assert_non_null(strstr(text, "tau_few"));
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

/* Without gnuplot (FRAGSED_GNUPLOT=none) the data and scripts are still
 * written, no picture is, and report.md says how to make them.  Also
 * exercises --ell-min. */
static void test_analyze_no_gnuplot(void **state)
{
    (void)state;
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 14);
    build_campaign(root, r);
    char rep[4200], camp[4200];
    PATHF(rep, "%s/report", root);
    PATHF(camp, "%s/campaign", root);
    setenv("FRAGSED_GNUPLOT", "none", 1);
    fs_an_options o;
    fs_an_options_default(&o);
    o.out = rep;
    o.skip_bad = 1;
    o.ell_min = 8;
    const char *paths[1] = {camp};
    fs_error e;
    assert_int_equal(fs_an_analyze(paths, 1, &o, &e), FS_OK);
    unsetenv("FRAGSED_GNUPLOT");
    check_report_files(rep, 0);
    char p[4300];
    PATHF(p, "%s/report.md", rep);
    FILE *f = fopen(p, "r");
    assert_non_null(f);
    static char text[1 << 20];
    size_t n = fread(text, 1, sizeof text - 1, f);
    text[n] = 0;
    fclose(f);
    assert_non_null(strstr(text, "gnuplot was not found"));
    assert_non_null(strstr(text, "for s in *.gp; do gnuplot"));
    /* --ell-min 8: the fits use ell = 8..32 only, ell = 4 is shown in
     * parentheses, and alpha is still 0.4 within 3 stated errors */
    assert_non_null(strstr(text, "| lattice2d_standard_dense_L256 | 256 | 12 | (4), 8, 16, 32 |"));
    PATHF(p, "%s/summary.csv", rep);
    assert_true(csv_get(p, "lattice2d", "fit_ell_min") == 8);
    assert_true(csv_get(p, "lattice2d", "fit_ell_max") == 32);
    double alpha = csv_get(p, "lattice2d", "alpha"), aerr = csv_get(p, "lattice2d", "alpha_err");
    assert_true(fabs(alpha - 0.4) < 3 * aerr);
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

/* Real small lattice runs with the fragsed binary ($FS_TEST_FRAGSED, else
 * FS_BIN from the build, else ../fragsed): every file is produced, alpha comes out
 * positive with a finite error.  Skipped when the binary is absent. */
static void test_analyze_real_runs(void **state)
{
    (void)state;
    const char *bin = getenv("FS_TEST_FRAGSED");
#ifdef FS_BIN
    if (!bin || !*bin)
        bin = FS_BIN;
#endif
    if (!bin || !*bin)
        bin = "../fragsed";
    if (access(bin, X_OK) != 0)
        skip();
    char *root = make_tmp();
    char cmd[9000];
    const int ells[3] = {4, 8, 16};
    for (int i = 0; i < 3; i++)
        for (int seed = 1; seed <= 2; seed++) {
            PATHF(cmd,
                  "%s run --model lattice2d --L 128 --ell %d --N 8000 --cycles 30 --seed %d "
                  "--out %s/runs/l%d_s%d > /dev/null 2>&1",
                  bin, ells[i], seed, root, ells[i], seed);
            if (i == 0 && seed == 1) {
                char mk[4300];
                PATHF(mk, "%s/runs", root);
                assert_int_equal(mkdir(mk, 0755), 0);
            }
            if (system(cmd) != 0)
                fail_msg("command failed: %s", cmd);
        }
    PATHF(cmd,
          "%s run --model lattice2d --L 128 --ell 8 --N 8000 --cycles 30 --seed 1 --init needle "
          "--out %s/runs/needle_l8 > /dev/null 2>&1",
          bin, root);
    if (system(cmd) != 0)
        fail_msg("command failed: %s", cmd);
    char rep[4200], runs[4200];
    PATHF(rep, "%s/report", root);
    PATHF(runs, "%s/runs", root);
    fs_an_options o;
    fs_an_options_default(&o);
    o.out = rep;
    const char *paths[1] = {runs};
    fs_error e;
    if (fs_an_analyze(paths, 1, &o, &e) != FS_OK)
        fail_msg("analyze failed: %s", e.msg);
    static const char *must[] = {"summary.csv",
                                 "groups.csv",
                                 "report.md",
                                 "figures/hinf_lattice2d_standard_dense_L128.gp",
                                 "figures/ht_dense_needle_lattice2d_standard_L128_ell8.dat",
                                 "groups/lattice2d_standard_dense_L128_ell8/fm.csv",
                                 "groups/lattice2d_standard_dense_L128_ell8/snapshot_last.png"};
    for (size_t i = 0; i < sizeof must / sizeof must[0]; i++)
        if (!exists(rep, must[i]))
            fail_msg("missing %s/%s", rep, must[i]);
    char p[4300];
    PATHF(p, "%s/summary.csv", rep);
    double alpha = csv_get(p, "lattice2d", "alpha");
    assert_true(alpha > 0.1 && alpha < 1.0);
    assert_true(isfinite(csv_get(p, "lattice2d", "alpha_err")));
    remove_tree(root);
    free(root);
}

/* The command: a malformed run directory gives exit status 2 and a message
 * naming it; a directory named twice is read once (the report counts its
 * runs once).  Needs the fragsed binary; skipped without it. */
static void test_command_errors(void **state)
{
    (void)state;
    const char *bin = getenv("FS_TEST_FRAGSED");
#ifdef FS_BIN
    if (!bin || !*bin)
        bin = FS_BIN;
#endif
    if (!bin || !*bin)
        bin = "../fragsed";
    if (access(bin, X_OK) != 0)
        skip();
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 15);
    struct synth s;
    default_synth(&s);
    s.write_xyz = 0;
    char good[4200], bad[4200], cmd[13000], errf[4300];
    PATHF(good, "%s/good", root);
    PATHF(bad, "%s/bad", root);
    write_run(good, &s, r);
    write_run(bad, &s, r);
    write_file(bad, "params", "model = lattice2d\nL = 256\nN = 100\ncycles = 60\n");
    PATHF(errf, "%s/err.txt", root);
    PATHF(cmd, "%s analyze %s %s --out %s/rep --quiet --no-snapshots 2> %s", bin, good, bad, root,
          errf);
    int st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
    FILE *f = fopen(errf, "r");
    assert_non_null(f);
    char line[2048] = "";
    assert_non_null(fgets(line, sizeof line, f));
    fclose(f);
    assert_non_null(strstr(line, bad));
    assert_non_null(strstr(line, "missing key 'ell'"));
    PATHF(
        cmd,
        "%s analyze %s %s/./good --out %s/rep --quiet --no-snapshots --no-gnuplot > /dev/null 2>&1",
        bin, good, root, root);
    st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    char p[4300];
    PATHF(p, "%s/rep/groups.csv", root);
    assert_true(csv_get(p, "lattice2d", "runs") == 1);
    PATHF(cmd, "%s analyze %s --out %s/rep --dust-frac 0 2> %s", bin, good, root, errf);
    st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

/* The path of the fragsed binary for the command tests; NULL: skip. */
static const char *fragsed_bin(void)
{
    const char *bin = getenv("FS_TEST_FRAGSED");
#ifdef FS_BIN
    if (!bin || !*bin)
        bin = FS_BIN;
#endif
    if (!bin || !*bin)
        bin = "../fragsed";
    return access(bin, X_OK) == 0 ? bin : NULL;
}

/* Whether file path holds the text needle. */
static int file_has(const char *path, const char *needle)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return strstr(buf, needle) != NULL;
}

/* A bad value in a run directory's files is bad input: `fragsed analyze`
 * exits 2 naming the file and the line (never exit 0 with NaN in the
 * report); with --skip-bad each is skipped with a warning naming it and the
 * good run is analysed. */
static void test_command_bad_files(void **state)
{
    (void)state;
    const char *bin = fragsed_bin();
    if (!bin)
        skip();
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 17);
    struct synth s;
    default_synth(&s);
    s.write_xyz = 0;
    const char *params = "model = lattice2d\nL = 256\nell = 8\nN = 20000\n";
    char huge[256], unknown[256];
    PATHF(huge, "%scycles = 1000000000000\n", params);
    PATHF(unknown, "%scycles = 60\nknife-shift = 0\ncolor = blue\n", params);
    struct {
        const char *what, *file, *text, *expect;
    } cases[] = {
        {"nan-h", "cycles.csv", "t,h,phi\n0,1,1\n1,nan,0.5\n", "/nan-h/cycles.csv:3: h must"},
        {"negative-h", "cycles.csv", "t,h,phi\n0,1,1\n1,-1,1\n",
         "/negative-h/cycles.csv:3: h must"},
        {"inf-fragments", "cycles.csv", "t,h,fragments\n0,1,inf\n",
         "/inf-fragments/cycles.csv:2: fragments must"},
        {"t-sequence", "cycles.csv", "t,h\n0,1\n2,1\n",
         "/t-sequence/cycles.csv:3: t = 2, expected 1"},
        {"inf-count", "fragments.csv", "m,count\n1,inf\n",
         "/inf-count/fragments.csv:2: count must"},
        {"huge-cycles", "params", huge, "/huge-cycles/params:5: cycles must be an integer in"},
        {"unknown-key", "params", unknown, "/unknown-key/params:7: unknown parameter 'color'"},
    };
    size_t nc = sizeof cases / sizeof cases[0];
    char good[4200], dir[4200], errf[4300], cmd[13000], all[8000] = "";
    PATHF(good, "%s/good", root);
    write_run(good, &s, r);
    PATHF(errf, "%s/err.txt", root);
    for (size_t k = 0; k < nc; k++) {
        PATHF(dir, "%s/%s", root, cases[k].what);
        write_run(dir, &s, r);
        write_file(dir, cases[k].file, cases[k].text);
        size_t used = strlen(all);
        PATHF(all + used, " %s", dir);
        PATHF(cmd, "%s analyze %s %s --out %s/rep --quiet --no-snapshots --no-gnuplot 2> %s", bin,
              good, dir, root, errf);
        int st = system(cmd);
        if (!WIFEXITED(st) || WEXITSTATUS(st) != 2 || !file_has(errf, cases[k].expect))
            fail_msg("case %s: exit %d, stderr lacks '%s'", cases[k].what,
                     WIFEXITED(st) ? WEXITSTATUS(st) : -1, cases[k].expect);
    }
    PATHF(cmd,
          "%s analyze %s%s --out %s/rep --skip-bad --quiet --no-snapshots --no-gnuplot > /dev/null "
          "2> %s",
          bin, good, all, root, errf);
    int st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    for (size_t k = 0; k < nc; k++)
        if (!file_has(errf, cases[k].expect))
            fail_msg("--skip-bad: no warning naming %s", cases[k].what);
    char p[4300];
    PATHF(p, "%s/rep/groups.csv", root);
    assert_true(csv_get(p, "lattice2d", "runs") == 1);
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_relax_fit),
        cmocka_unit_test(test_relax_fit_needle),
        cmocka_unit_test(test_line_fit),
        cmocka_unit_test(test_logbin_conserves),
        cmocka_unit_test(test_tau_powerlaw),
        cmocka_unit_test(test_tau_extrapolation),
        cmocka_unit_test(test_collapse),
        cmocka_unit_test(test_run_load),
        cmocka_unit_test(test_run_malformed),
        cmocka_unit_test(test_run_hostile),
        cmocka_unit_test(test_analyze_synthetic),
        cmocka_unit_test(test_analyze_two_L),
        cmocka_unit_test(test_analyze_repeated_seed),
        cmocka_unit_test(test_analyze_no_gnuplot),
        cmocka_unit_test(test_analyze_unresolved),
        cmocka_unit_test(test_analyze_real_runs),
        cmocka_unit_test(test_command_errors),
        cmocka_unit_test(test_command_bad_files),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
