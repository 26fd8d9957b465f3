/* test_figures.c: the figures of `fragsed analyze` (src/analysis/figures.c),
 * checked through the files they leave in REPORT/figures.  On synthetic
 * 2D-lattice series (GSL Mersenne twister, fixed seeds): the collapse data
 * equal m^tau f against m/ell^d_f computed here from groups/.../fm.csv with
 * the exponents of summary.csv and of the chapter; points left out of the
 * fits are flagged in the data and drawn as "not in fit"; the unresolved t_s
 * is left out of the inset, whose range the resolved values set; the
 * chapter's values lie inside every y range written to the scripts; no
 * title or label says nan, and every x axis names its unit; the needle
 * starts join the dense h(t); the dust-range fits are drawn above the data;
 * an empty data block keeps gnuplot's indices.  With gnuplot installed the
 * PNG and SVG files are made and gnuplot prints no warning; without it the
 * scripts and data are still written (the same checks apply). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "analysis/analysis.h"

#include <dirent.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define PATHF(buf, ...)                                                                            \
    do {                                                                                           \
        if ((size_t)snprintf(buf, sizeof buf, __VA_ARGS__) >= sizeof buf)                          \
            fail_msg("path too long");                                                             \
    } while (0)

static const double CH_ALPHA = 0.398, CH_DF = 1.602, CH_TAU = 1.377; /* lattice2d, chapter */

/* ------------------------------------------------- synthetic run dirs */

struct synth {
    int64_t L, N, ell, cycles, seed;
    const char *init;
    double rel, ts, tau, mc;
};

/* A run directory of the 2D lattice: h(t) relaxing to rel h0 with time
 * constant ts (a needle starts N high), and a Poisson-sampled histogram
 * f(m) ~ m^-tau exp(-(m/mc)^2). */
static void write_run(const char *dir, const struct synth *s, gsl_rng *r)
{
    assert_int_equal(mkdir(dir, 0755), 0);
    char p[4200];
    PATHF(p, "%s/params", dir);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fprintf(f,
            "model = lattice2d\nL = %lld\nell = %lld\nN = %lld\ncycles = %lld\nseed = %lld\n"
            "init = %s\n",
            (long long)s->L, (long long)s->ell, (long long)s->N, (long long)s->cycles,
            (long long)s->seed, s->init);
    fclose(f);
    double h0 = (double)s->N / (double)s->L;
    int64_t mmax = (int64_t)(3 * s->mc) + 10;
    double z = 0, cm = 0, cc = 0;
    for (int64_t m = 1; m <= mmax; m++)
        z += pow((double)m, -s->tau) * exp(-pow((double)m / s->mc, 2));
    PATHF(p, "%s/fragments.csv", dir);
    f = fopen(p, "w");
    assert_non_null(f);
    fprintf(f, "m,count\n");
    for (int64_t m = 1; m <= mmax; m++) {
        double mu = 2e5 * pow((double)m, -s->tau) * exp(-pow((double)m / s->mc, 2)) / z;
        unsigned c = gsl_ran_poisson(r, mu);
        if (c) {
            fprintf(f, "%lld,%u\n", (long long)m, c);
            cm += (double)m * c;
            cc += c;
        }
    }
    fclose(f);
    PATHF(p, "%s/cycles.csv", dir);
    f = fopen(p, "w");
    assert_non_null(f);
    fprintf(f, "t,h,phi,fragments\n");
    int needle = !strcmp(s->init, "needle");
    for (int64_t t = 0; t <= s->cycles; t++) {
        double h = needle
                       ? (t == 0 ? (double)s->N : h0 * s->rel * (1 + exp(-(double)(t - 1) / s->ts)))
                       : h0 * s->rel - (h0 * s->rel - 1.02 * h0) * exp(-(double)t / s->ts);
        h *= 1 + gsl_ran_gaussian(r, 0.003);
        fprintf(f, "%lld,%.10g,%.10g,%.0f\n", (long long)t, h, fmin(1, h0 / h),
                floor((double)s->N * cc / cm));
    }
    fclose(f);
}

static char *make_tmp(void)
{
    char *d = strdup("/tmp/fs_test_figures_XXXXXX");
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

/* Runs of a series in root/campaign: each ell of ells with nseed seeds,
 * h_inf/h0 = 1.5 ell^0.4, t_s = 0.5 ell + 1 (0.2 at ell_fast: below a
 * cycle), tau = 1.45 - 1/ell, mc = mc0 ell^1.6; with needle starts at the
 * ell of needles (n_needles of them). */
static void build_series(const char *camp, const int64_t *ells, int nell, int nseed,
                         int64_t ell_fast, double mc0, const int64_t *needles, int n_needles,
                         gsl_rng *r)
{
    char dir[4300];
    for (int i = 0; i < nell + n_needles; i++)
        for (int64_t seed = 1; seed <= nseed; seed++) {
            int needle = i >= nell;
            int64_t ell = needle ? needles[i - nell] : ells[i];
            struct synth s = {256, 20000, ell, 80, seed, needle ? "needle" : "dense", 0, 0, 0, 0};
            s.rel = 1.5 * pow((double)ell, 0.4) * (1 + gsl_ran_gaussian(r, 0.01));
            s.ts = ell == ell_fast && !needle ? 0.2 : 0.5 * (double)ell + 1;
            s.tau = 1.45 - 1.0 / (double)ell;
            s.mc = mc0 * pow((double)ell, 1.6);
            PATHF(dir, "%s/%s_l%lld_s%lld", camp, s.init, (long long)ell, (long long)seed);
            write_run(dir, &s, r);
        }
}

/* ------------------------------------------------------------- readers */

static const char *slurp(const char *path)
{
    static char text[1 << 21];
    FILE *f = fopen(path, "r");
    if (!f)
        fail_msg("cannot open %s", path);
    size_t n = fread(text, 1, sizeof text - 1, f);
    text[n] = 0;
    fclose(f);
    return text;
}

/* Column col of the first data row of a CSV file whose first column is key. */
static double csv_get(const char *path, const char *key, const char *col)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[16384], hdr[16384];
    assert_non_null(fgets(hdr, sizeof hdr, f));
    int ci = -1, k = 0;
    for (char *t = strtok(hdr, ",\n"); t; t = strtok(NULL, ",\n"), k++)
        if (!strcmp(t, col))
            ci = k;
    assert_true(ci >= 0);
    double v = NAN;
    while (fgets(line, sizeof line, f)) {
        char *s = line, *fld[256];
        int n = 0;
        while (n < 256) {
            fld[n++] = s;
            char *c = strchr(s, ',');
            if (!c)
                break;
            *c = 0;
            s = c + 1;
        }
        if (!strcmp(fld[0], key) && ci < n) {
            v = strtod(fld[ci], NULL);
            break;
        }
    }
    fclose(f);
    return v;
}

/* The y ranges of a script, in order ("set yrange [a:b]"). */
static int yranges(const char *gp, double lo[], double hi[], int max)
{
    int n = 0;
    for (const char *p = strstr(gp, "set yrange ["); p && n < max;
         p = strstr(p + 1, "set yrange [")) {
        assert_int_equal(sscanf(p, "set yrange [%lf:%lf]", &lo[n], &hi[n]), 2);
        n++;
    }
    return n;
}

/* The line of text holding the first match of needle (copied into buf). */
static const char *line_of(const char *text, const char *needle, char *buf, size_t n)
{
    const char *p = strstr(text, needle);
    if (!p)
        return NULL;
    while (p > text && p[-1] != '\n')
        p--;
    size_t k = strcspn(p, "\n");
    if (k >= n)
        k = n - 1;
    memcpy(buf, p, k);
    buf[k] = 0;
    return buf;
}

/* Does text hold word, in any case (ASCII)? */
static int has_nocase(const char *text, const char *word)
{
    size_t n = strlen(word);
    for (const char *p = text; *p; p++) {
        size_t k = 0;
        while (k < n && p[k] && (p[k] | 0x20) == (word[k] | 0x20))
            k++;
        if (k == n)
            return 1;
    }
    return 0;
}

static int count_gnuplot_warnings;
static void on_warn(void *ctx, const char *msg)
{
    (void)ctx;
    if (strstr(msg, "gnuplot"))
        count_gnuplot_warnings++;
}

static void analyze(const char *camp, const char *rep, int64_t ell_min)
{
    fs_an_options o;
    fs_an_options_default(&o);
    o.out = rep;
    o.snapshots = 0;
    o.ell_min = ell_min;
    o.warn = on_warn;
    count_gnuplot_warnings = 0;
    const char *paths[1] = {camp};
    fs_error e;
    if (fs_an_analyze(paths, 1, &o, &e) != FS_OK)
        fail_msg("analyze failed: %s", e.msg);
    assert_int_equal(count_gnuplot_warnings, 0);
}

/* ------------------------------------------------------------- checks */

#define SER "lattice2d_standard_dense_L256"

/* The bins with fragments of groups/GROUP/fm.csv: centre and density. */
static size_t load_fm(const char *rep, int64_t ell, double *m, double *f, size_t max)
{
    char p[4400], line[512];
    PATHF(p, "%s/groups/" SER "_ell%lld/fm.csv", rep, (long long)ell);
    FILE *in = fopen(p, "r");
    assert_non_null(in);
    assert_non_null(fgets(line, sizeof line, in));
    size_t n = 0;
    double lo, hi, ce, cnt, de, dee;
    while (n < max && fscanf(in, "%lf,%lf,%lf,%lf,%lf,%lf", &lo, &hi, &ce, &cnt, &de, &dee) == 6)
        if (cnt > 0) {
            m[n] = ce;
            f[n++] = de;
        }
    fclose(in);
    return n;
}

static int close_rel(double a, double b, double tol) { return fabs(a - b) <= tol * fabs(b); }

/* The collapse: per panel and ell a block whose rows are the bins of
 * fm.csv with x = m/ell^df, y = m^tau f, where (df, tau) are the headline
 * d_f and tau of summary.csv in the first panel and the chapter's in the
 * second. */
static void check_collapse(const char *rep, int nell)
{
    char p[4400], line[1024];
    PATHF(p, "%s/summary.csv", rep);
    const double want[2][2] = {{csv_get(p, "lattice2d", "d_f"), csv_get(p, "lattice2d", "tau")},
                               {CH_DF, CH_TAU}};
    assert_true(isfinite(want[0][0]) && isfinite(want[0][1]));
    PATHF(p, "%s/figures/collapse_" SER ".dat", rep);
    FILE *in = fopen(p, "r");
    assert_non_null(in);
    int blocks = 0;
    size_t row = 0, nfm = 0, checked = 0;
    double m[400], f[400], df = NAN, tau = NAN, ell = NAN;
    while (fgets(line, sizeof line, in)) {
        if (!strncmp(line, "# block", 7)) {
            const char *a = strstr(line, ", ell = "), *b = strstr(line, "(df = ");
            assert_non_null(a);
            assert_non_null(b);
            assert_int_equal(sscanf(b, "(df = %lf, tau = %lf)", &df, &tau), 2);
            ell = strtod(a + 8, NULL);
            int panel = blocks++ / nell;
            assert_true(panel < 2);
            assert_true(close_rel(df, want[panel][0], 1e-9) &&
                        close_rel(tau, want[panel][1], 1e-9));
            nfm = load_fm(rep, (int64_t)ell, m, f, 400);
            row = 0;
            continue;
        }
        double x, y, err, mc, fc;
        if (sscanf(line, "%lf %lf %lf %lf %lf", &x, &y, &err, &mc, &fc) != 5)
            continue;
        assert_true(row < nfm);
        assert_true(close_rel(mc, m[row], 1e-9) && close_rel(fc, f[row], 1e-9));
        assert_true(close_rel(x, m[row] / pow(ell, df), 1e-8));
        assert_true(close_rel(y, pow(m[row], tau) * f[row], 1e-8));
        row++;
        checked++;
    }
    fclose(in);
    assert_int_equal(blocks, 2 * nell);
    assert_true(checked > 20 * (size_t)nell);
}

/* h_inf/h0: ell = 4 (below --ell-min) is flagged in_fit 0 and drawn as
 * "not in fit"; its t_s (below a cycle) is NaN in the data, named in the
 * inset, whose y range the resolved t_s set. */
static void check_hinf(const char *rep)
{
    char p[4400], line[1024];
    PATHF(p, "%s/figures/hinf_" SER ".dat", rep);
    FILE *in = fopen(p, "r");
    assert_non_null(in);
    double ts_top = 0;
    int rows = 0;
    while (fgets(line, sizeof line, in)) {
        double ell, rel, re, ts, tse, sr, sre;
        int fit, tsin;
        if (sscanf(line, "%lf %lf %lf %lf %lf %lf %lf %d %d", &ell, &rel, &re, &ts, &tse, &sr, &sre,
                   &fit, &tsin) != 9)
            continue;
        rows++;
        assert_int_equal(fit, ell > 4);
        assert_int_equal(tsin, ell > 4);
        assert_int_equal(isfinite(ts), ell > 4);
        if (isfinite(ts))
            ts_top = fmax(ts_top, ts + tse);
    }
    fclose(in);
    assert_int_equal(rows, 4);
    PATHF(p, "%s/figures/hinf_" SER ".gp", rep);
    const char *gp = slurp(p);
    assert_non_null(strstr(gp, "title \"not in fit\""));
    assert_non_null(strstr(gp, "t_s left out, ℓ = 4 (< 1 cycle)"));
    char want[64];
    snprintf(want, sizeof want, "alpha_ch = %.10g", CH_ALPHA);
    assert_non_null(strstr(gp, want));
    double lo[4], hi[4];
    int n = yranges(gp, lo, hi, 4);
    assert_int_equal(n, 1); /* the inset's */
    assert_true(lo[0] == 0 && hi[0] >= ts_top && hi[0] < 2 * ts_top);
}

/* The chapter's value inside every y range: tau (one range), the local
 * alpha, beta and tau_mom (three, in this order; beta's is d_f (2 - tau)). */
static void check_ranges(const char *rep)
{
    char p[4400];
    double lo[4], hi[4];
    PATHF(p, "%s/figures/tau_" SER ".gp", rep);
    assert_int_equal(yranges(slurp(p), lo, hi, 4), 1);
    assert_true(lo[0] < CH_TAU && CH_TAU < hi[0]);
    PATHF(p, "%s/figures/local_" SER ".gp", rep);
    assert_int_equal(yranges(slurp(p), lo, hi, 4), 3);
    const double ch[3] = {CH_ALPHA, CH_DF * (2 - CH_TAU), CH_TAU};
    for (int k = 0; k < 3; k++)
        if (!(lo[k] < ch[k] && ch[k] < hi[k]))
            fail_msg("local panel %d: chapter %g outside [%g, %g]", k, ch[k], lo[k], hi[k]);
}

/* Every title and label of every script: no nan; every x axis names its
 * unit; the y axes of h(t), t_s and f(m) too.  Returns the scripts seen. */
static int check_text(const char *rep)
{
    char dir[4400], p[4700], line[2048];
    PATHF(dir, "%s/figures", rep);
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    for (struct dirent *de; (de = readdir(d));) {
        size_t k = strlen(de->d_name);
        if (k < 4 || strcmp(de->d_name + k - 3, ".gp"))
            continue;
        n++;
        PATHF(p, "%s/%s", dir, de->d_name);
        FILE *f = fopen(p, "r");
        assert_non_null(f);
        while (fgets(line, sizeof line, f)) {
            if ((strstr(line, "title") || strstr(line, "label")) && has_nocase(line, "nan"))
                fail_msg("%s: nan in a title or label: %s", de->d_name, line);
            if (strstr(line, "set xlabel") && !strstr(line, "(d)") && !strstr(line, "(1/d)") &&
                !strstr(line, "(cycles)") && !strstr(line, "(particles"))
                fail_msg("%s: an x axis without its unit: %s", de->d_name, line);
        }
        fclose(f);
    }
    closedir(d);
    char buf[512];
    PATHF(p, "%s/ht_" SER ".gp", dir);
    assert_non_null(line_of(slurp(p), "set ylabel", buf, sizeof buf));
    assert_non_null(strstr(buf, "h (d)"));
    PATHF(p, "%s/hinf_" SER ".gp", dir);
    assert_non_null(strstr(slurp(p), "set ylabel \"t_s (cycles)\""));
    PATHF(p, "%s/fm_" SER ".gp", dir);
    assert_non_null(line_of(slurp(p), "set ylabel", buf, sizeof buf));
    assert_non_null(strstr(buf, "(1/particles)"));
    return n;
}

/* h(t) of the dense series holds the needle starts (ell = 8 and 16), each
 * drawn in the colour of the dense curve at its ell (lc 2 and lc 3). */
static void check_ht(const char *rep)
{
    char p[4400], buf[1024];
    PATHF(p, "%s/figures/ht_" SER ".dat", rep);
    const char *dat = slurp(p);
    assert_non_null(strstr(dat, "ell = 8 init = needle"));
    assert_non_null(strstr(dat, "ell = 16 init = needle"));
    PATHF(p, "%s/figures/ht_" SER ".gp", rep);
    const char *gp = slurp(p);
    assert_non_null(line_of(gp, "title \"ℓ = 8 (3 runs), needle start\"", buf, sizeof buf));
    assert_non_null(strstr(buf, "lc 2 "));
    assert_non_null(line_of(gp, "title \"ℓ = 16 (3 runs), needle start\"", buf, sizeof buf));
    assert_non_null(strstr(buf, "lc 3 "));
    assert_non_null(strstr(gp, "t = 0 off scale (needle start)"));
}

/* The number at p and half a unit of its last printed digit. */
static double number_at(const char *p, double *half)
{
    char *end;
    double v = strtod(p, &end);
    const char *dot = memchr(p, '.', (size_t)(end - p));
    *half = 0.5 * pow(10, dot ? -(double)(end - dot - 1) : 0);
    return v;
}

/* report.md's dense-versus-needle line gives the steady-state means first:
 * groups.csv's h_steady_over_h0 (11th column) for ell = 8, to the printed
 * digit. */
static void check_dense_needle(const char *rep)
{
    char p[4400], buf[1024];
    PATHF(p, "%s/report.md", rep);
    const char *md = slurp(p);
    assert_non_null(line_of(md, "ℓ = 8: steady-state h/h0 = ", buf, sizeof buf));
    assert_non_null(strstr(buf, "; fitted h∞/h0 = "));
    double hd, hn;
    double dense = number_at(strstr(buf, "h/h0 = ") + 7, &hd);
    double needle = number_at(strstr(buf, "(dense) and ") + 12, &hn);
    PATHF(p, "%s/groups.csv", rep);
    const char *g = slurp(p);
    int seen = 0;
    for (const char *l = strchr(g, '\n'); l && l[1]; l = strchr(l + 1, '\n')) {
        char init[16];
        long long ell;
        double v[5];
        if (sscanf(l + 1, "%*[^,],%*[^,],%15[^,],%lld,%*d,%*d,%*d,%lf,%lf,%lf,%lf,%lf", init, &ell,
                   &v[0], &v[1], &v[2], &v[3], &v[4]) != 7 ||
            ell != 8)
            continue;
        int is_needle = !strcmp(init, "needle");
        assert_true(fabs((is_needle ? needle : dense) - v[3]) <= (is_needle ? hn : hd) * 1.0001);
        seen++;
    }
    assert_int_equal(seen, 2);
}

/* f(m): the m^-tau guide with the chapter's tau; the dust-range fits come
 * after every data curve (drawn on top) in black. */
static void check_fm(const char *rep)
{
    char p[4400], buf[1024], want[64];
    PATHF(p, "%s/figures/fm_" SER ".gp", rep);
    const char *gp = slurp(p);
    snprintf(want, sizeof want, "x**(-%.10g)", CH_TAU);
    assert_non_null(strstr(gp, want));
    assert_non_null(strstr(gp, "chapter τ = 1.377"));
    const char *fits = strstr(gp, "title \"dust-range fits\""), *last = NULL;
    assert_non_null(fits);
    for (const char *q = strstr(gp, "with linespoints"); q; q = strstr(q + 1, "with linespoints"))
        last = q;
    assert_true(last && last < fits);
    assert_non_null(line_of(gp, "title \"dust-range fits\"", buf, sizeof buf));
    assert_non_null(strstr(buf, "lc rgb \"black\""));
}

/* With gnuplot: a PNG and an SVG beside every script, and no warning in
 * gnuplot's logs.  Without: none (the scripts are there all the same). */
static void check_pictures(const char *rep, const char *const *names, size_t n)
{
    int have = fs_plot_have_gnuplot();
    char p[4400];
    struct stat st;
    for (size_t i = 0; i < n; i++) {
        static const char *ext[] = {"gp", "dat", "png", "svg"};
        for (int k = 0; k < 4; k++) {
            PATHF(p, "%s/figures/%s.%s", rep, names[i], ext[k]);
            int there = stat(p, &st) == 0 && st.st_size > 0;
            if (there != (k < 2 || have))
                fail_msg("%s: %s", p, there ? "unexpected" : "missing");
        }
        PATHF(p, "%s/figures/%s.gp.log", rep, names[i]);
        if (have && has_nocase(slurp(p), "warning"))
            fail_msg("gnuplot warned on %s: %s", names[i], slurp(p));
    }
}

/* ----------------------------------------------------------------- tests */

/* ell = 4, 8, 16, 32, three seeds, ell = 4 relaxing within a cycle and left
 * out by --ell-min 8, needle starts at ell = 8 and 16. */
static void test_figures_series(void **state)
{
    (void)state;
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 21);
    char camp[4200], rep[4200];
    PATHF(camp, "%s/campaign", root);
    PATHF(rep, "%s/report", root);
    assert_int_equal(mkdir(camp, 0755), 0);
    const int64_t ells[4] = {4, 8, 16, 32}, needles[2] = {8, 16};
    build_series(camp, ells, 4, 3, 4, 20, needles, 2, r);
    analyze(camp, rep, 8);
    check_collapse(rep, 4);
    check_hinf(rep);
    check_ranges(rep);
    check_ht(rep);
    check_dense_needle(rep);
    check_fm(rep);
    /* 6 figures of the dense series, 4 of the needle series (no local
     * exponents, tau or collapse with ell = 8, 16 and --ell-min 8: the
     * needle series has them too) and 2 dense-against-needle */
    int n = check_text(rep);
    assert_true(n >= 10);
    static const char *names[] = {"ht_" SER,
                                  "hinf_" SER,
                                  "fm_" SER,
                                  "collapse_" SER,
                                  "local_" SER,
                                  "tau_" SER,
                                  "ht_dense_needle_lattice2d_standard_L256_ell8"};
    check_pictures(rep, names, sizeof names / sizeof names[0]);
    /* tau_fit(ell = 4) exists but lies outside the fit: flagged and grey */
    char p[4400];
    PATHF(p, "%s/figures/tau_" SER ".dat", rep);
    const char *dat = slurp(p);
    double inv = 0, t = 0, te = 0, ell = 0, mlo, mhi;
    int in = -1;
    assert_int_equal(sscanf(strchr(dat, '\n') + 1, "%lf %lf %lf %lf %lf %lf %d", &inv, &t, &te,
                            &ell, &mlo, &mhi, &in),
                     7);
    assert_true(ell == 4 && in == 0 && inv == 0.25);
    PATHF(p, "%s/figures/tau_" SER ".gp", rep);
    assert_non_null(strstr(slurp(p), "title \"not in fit\""));
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

/* One ell: the titles say "only one ℓ", never nan. */
static void test_figures_one_ell(void **state)
{
    (void)state;
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 22);
    char camp[4200], rep[4200], p[4400];
    PATHF(camp, "%s/campaign", root);
    PATHF(rep, "%s/report", root);
    assert_int_equal(mkdir(camp, 0755), 0);
    const int64_t ells[1] = {16};
    build_series(camp, ells, 1, 2, 0, 20, NULL, 0, r);
    analyze(camp, rep, 0);
    assert_true(check_text(rep) >= 3);
    PATHF(p, "%s/figures/hinf_" SER ".gp", rep);
    const char *gp = slurp(p);
    assert_non_null(strstr(gp, "α: only one ℓ"));
    assert_non_null(strstr(gp, "headline α: only one ℓ"));
    PATHF(p, "%s/figures/tau_" SER ".gp", rep);
    assert_non_null(strstr(slurp(p), "τ = not determined\\n(only one ℓ)"));
    static const char *names[] = {"ht_" SER, "hinf_" SER, "fm_" SER, "tau_" SER};
    check_pictures(rep, names, sizeof names / sizeof names[0]);
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

/* No dust range at any ell (the chunk peak is near m = 2): the tau figure's
 * first block is empty and holds one row NaN, so that gnuplot counts it and
 * "index 5" is the block of the local tau_mom, as its header says. */
static void test_figures_empty_block(void **state)
{
    (void)state;
    char *root = make_tmp();
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 23);
    char camp[4200], rep[4200], p[4400];
    PATHF(camp, "%s/campaign", root);
    PATHF(rep, "%s/report", root);
    assert_int_equal(mkdir(camp, 0755), 0);
    const int64_t ells[2] = {4, 8};
    build_series(camp, ells, 2, 2, 0, 0.3, NULL, 0, r);
    analyze(camp, rep, 0);
    PATHF(p, "%s/figures/tau_" SER ".dat", rep);
    const char *dat = slurp(p);
    /* gnuplot's blocks: separated by two blank lines; each must hold a row */
    int blocks = 0;
    const char *b = dat;
    for (;;) {
        const char *next = strstr(b, "\n\n\n");
        size_t len = next ? (size_t)(next - b) : strlen(b);
        int rows = 0;
        for (const char *q = b; q < b + len; q = strchr(q, '\n') + 1) {
            if (*q != '#' && *q != '\n')
                rows++;
            if (!strchr(q, '\n') || strchr(q, '\n') >= b + len)
                break;
        }
        if (rows == 0)
            fail_msg("block %d of the tau data has no row", blocks);
        if (blocks == 5)
            assert_non_null(strstr(b, "# block 5: local tau_mom"));
        blocks++;
        if (!next)
            break;
        b = next + 3;
    }
    assert_int_equal(blocks, 6);
    assert_non_null(strstr(dat, "# block 0: tau_fit at each ell; columns: 1/ell tau err ell m_lo "
                                "m_hi in_fit\nNaN\n"));
    PATHF(p, "%s/figures/tau_" SER ".gp", rep);
    const char *gp = slurp(p);
    assert_null(strstr(gp, "index 0 using"));
    assert_non_null(strstr(gp, "index 5 using"));
    static const char *names[] = {"tau_" SER};
    check_pictures(rep, names, 1);
    gsl_rng_free(r);
    remove_tree(root);
    free(root);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_figures_series),
        cmocka_unit_test(test_figures_one_ell),
        cmocka_unit_test(test_figures_empty_block),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
