/* analysis.h: turning run directories into the chapter's numbers and figures.
 *
 * Owns: reading run directories (the contract of the foundation issue), the
 * fits (relaxation of h(t), weighted straight lines, power laws), logarithmic
 * binning of fragment-size histograms, the three tau estimators (docs/model.md §11),
 * the hopper numbers (docs/model.md §12) and the gnuplot driver.  Like the rest of
 * the library, nothing here prints or exits: errors come back as fs_status
 * with a sentence in fs_error, progress and warnings through callbacks.
 */
#ifndef FS_ANALYSIS_H
#define FS_ANALYSIS_H

#include "fragsed.h"

#include <stddef.h>
#include <stdint.h>

/* ------------------------------------------------------------ run dirs */

/* One run directory, read and checked.  Invariants after a successful
 * fs_an_run_load: nrows == cycles + 1 and t[i] == i; nm >= 0; m[] strictly
 * increasing and >= 1; count[] >= 0; D is 2 or 3; h0 > 0. */
typedef struct fs_an_run {
    char dir[FS_PATH_MAX];
    char model[FS_NAME_MAX];
    char init[FS_PATH_MAX];
    char variant[FS_NAME_MAX]; /* "standard" or "dust-free" */
    int D;
    int64_t L, ell, N, cycles, seed, steady_from;
    double h0; /* N v / L^(D-1) */
    int64_t nrows;
    double *t, *h, *fragments; /* cycles.csv columns, one entry per row */
    int64_t nm;
    int64_t *m; /* fragments.csv */
    double *count;
    char first_xyz[FS_PATH_MAX]; /* initial packing if one is found, else "" */
    char last_xyz[FS_PATH_MAX];  /* packing.xyz if present, else "" */
} fs_an_run;

/* Read dir/params, dir/cycles.csv and dir/fragments.csv.  FS_EINVAL with a
 * message naming the directory, the file and what is wrong when the directory
 * is not a complete run. */
fs_status fs_an_run_load(const char *dir, fs_an_run *r, fs_error *e);
void fs_an_run_free(fs_an_run *r);

/* A growable list of paths. */
typedef struct fs_an_paths {
    char **path;
    size_t n, cap;
} fs_an_paths;
void fs_an_paths_free(fs_an_paths *l);

/* Append root if it holds a `params` file, else every directory below it that
 * does (depth first, names sorted, so the order is reproducible). */
fs_status fs_an_find_runs(const char *root, fs_an_paths *out, fs_error *e);

/* ----------------------------------------------------------------- fits */

/* h(t) = hinf - (hinf - hinit) exp(-t/ts).  Errors: square roots of the
 * diagonal of the covariance (J^T J)^-1 scaled by chi2/(n-3). */
typedef struct fs_an_relax {
    double hinf, hinf_err;
    double hinit, hinit_err;
    double ts, ts_err;
    double chi2;
    size_t n;
} fs_an_relax;
fs_status fs_an_fit_relax(const double *t, const double *h, size_t n, fs_an_relax *out,
                          fs_error *e);
double fs_an_relax_eval(const fs_an_relax *f, double t);

/* Straight line y = c0 + c1 x.  sigma NULL: ordinary least squares, errors
 * from the residuals.  sigma given: weights 1/sigma^2 (gsl_fit_wlinear); the
 * covariance is scaled by chi2/(n-2) when that exceeds 1 (n > 2), so that the
 * errors are never smaller than the scatter of the points shows. */
typedef struct fs_an_line {
    double c0, c1, c0_err, c1_err, cov01;
    double chi2;
    size_t n;
} fs_an_line;
fs_status fs_an_fit_line(const double *x, const double *y, const double *sigma, size_t n,
                         fs_an_line *out, fs_error *e);

/* ------------------------------------------------------- log binning */

/* Bins [lo, hi) of integer masses; lower edges round(10^(k/per_decade)),
 * duplicates removed, so small masses get one bin each.  count is the number
 * of fragments in the bin (conserved: sum count == total), density the number
 * per unit mass divided by the total (an estimate of f(m)), density_err its
 * Poisson error, center the geometric mean of the smallest and largest mass
 * in the bin.  Only bins up to the largest mass present are made. */
typedef struct fs_an_bins {
    size_t n;
    double *lo, *hi, *center, *count, *density, *density_err;
    double total;
} fs_an_bins;
fs_status fs_an_logbin(const int64_t *m, const double *count, size_t n, int per_decade,
                       fs_an_bins *out, fs_error *e);
void fs_an_bins_free(fs_an_bins *b);

/* --------------------------------------------------------------- tau */

/* The dust range: bins with center in [m_min, m_max]; m_max <= 0 means
 * frac * m_peak, m_peak the position of the maximum of m^2 f(m) over the bins
 * holding at least peak_min_count fragments (the chunk peak / cutoff). */
typedef struct fs_an_dust_rule {
    double m_min;          /* default 2 */
    double frac;           /* default 0.1 */
    double m_max;          /* default 0: use frac * m_peak */
    double peak_min_count; /* default 10 */
} fs_an_dust_rule;
void fs_an_dust_rule_default(fs_an_dust_rule *r);
double fs_an_peak_mass(const fs_an_bins *b, double min_count);

typedef struct fs_an_tau {
    double tau, tau_err;
    double m_lo, m_hi, m_peak; /* range actually fitted, and the peak */
    double ln_amp;             /* fitted f(m) = exp(ln_amp) m^-tau over the range */
    size_t nbins;
} fs_an_tau;
/* Weighted fit of ln density vs ln m over the dust range (weights: counts).
 * FS_EINVAL when fewer than 3 bins with counts lie in the range. */
fs_status fs_an_fit_tau(const fs_an_bins *b, const fs_an_dust_rule *rule, fs_an_tau *out,
                        fs_error *e);

/* tau_col: the tau minimising the mismatch S(tau) between the curves
 * ln(m^tau f) versus ln(m / ell^df) of n distributions (each curve
 * interpolated linearly at the other curves' points, squared differences over
 * the summed variances).  Bins with fewer than min_count fragments or centre
 * below m_min are left out.  Error: sqrt(4/S'') (each pair is compared in
 * both directions, chi2 = S/2) times sqrt(S_min/(P-1)) when
 * that exceeds 1 (P compared pairs). */
typedef struct fs_an_collapse {
    double tau, tau_err;
    double cost;
    size_t pairs;
} fs_an_collapse;
fs_status fs_an_collapse_tau(const fs_an_bins *const *b, const double *ell, size_t n, double df,
                             double m_min, double min_count, fs_an_collapse *out, fs_error *e);

/* ----------------------------------------------------- local exponents */

/* The slope of ln q between two values of ell, and its error propagated from
 * the errors of q (independent): sqrt((e1/q1)^2 + (e2/q2)^2) / ln(ell2/ell1).
 * NaN when a value or an error is unusable. */
void fs_an_local_slope(double ell1, double q1, double e1, double ell2, double q2, double e2,
                       double *slope, double *err);
/* tau_mom = 2 - beta/d_f and its error propagated from beta and d_f
 * (treated as independent). */
void fs_an_tau_mom(double beta, double beta_err, double df, double df_err, double *tau,
                   double *err);

/* The extrapolation of y(ell) to ell -> infinity, linear in 1/ell:
 * y = value + slope/ell.  How honest it can be depends on the points:
 *   FS_AN_X_NONE  no point;
 *   FS_AN_X_ONE   one point: no extrapolation (value NaN);
 *   FS_AN_X_TWO   the line through two points, its error propagated from
 *                 theirs (no residual to check it against);
 *   FS_AN_X_FIT   weighted least squares (gsl_fit_wlinear), the covariance
 *                 scaled by chi2/(n - 2) when that exceeds 1.
 * against_trend (FS_AN_X_FIT only, ell increasing): the points rise (or fall)
 * at every step, yet the value at 1/ell = 0 lies below (above) the point of
 * the largest ell by more than their combined error: the model y0 + c/ell does not
 * follow how they approach their limit, and that last point (last, last_err)
 * bounds the limit better than the extrapolation. */
enum { FS_AN_X_NONE, FS_AN_X_ONE, FS_AN_X_TWO, FS_AN_X_FIT };
typedef struct fs_an_extrap {
    int kind;
    size_t n;                /* points */
    double value, value_err; /* at 1/ell = 0 */
    double slope, slope_err;
    double chi2_dof; /* NaN unless FS_AN_X_FIT */
    int against_trend;
    double last, last_err; /* the point of the largest ell */
} fs_an_extrap;
/* Points with a non-finite value are left out; errors must be > 0 (else
 * FS_EINVAL).  ell is where each point belongs (for a local exponent the
 * geometric mean of its two ell). */
fs_status fs_an_extrapolate(const double *ell, const double *y, const double *err, size_t n,
                            fs_an_extrap *out, fs_error *e);

/* A number compared with the chapter's: z = |v - ch| / sqrt(err^2 + ch_err^2)
 * (a missing error counts as 0); far when z > 2, few when it rests on fewer
 * than three ell.  text says it in words, e.g. "0.8σ from the chapter" or
 * "3.4σ: > 2σ from the chapter; rests on fewer than three ℓ". */
typedef struct fs_an_verdict {
    double z;
    int far, few;
    char text[200];
} fs_an_verdict;
void fs_an_verdict_make(double v, double err, double ch, double ch_err, int n_ell,
                        fs_an_verdict *out);

/* t_s for a reader: "t_s < 1 cycle" below one cycle, "unresolved" when the
 * error exceeds the value or is missing, "no fit" without a value, else
 * "v ± err".  fs_an_ts_resolved is 1 only in the last case. */
int fs_an_ts_resolved(double ts, double err);
void fs_an_fmt_ts(char *buf, size_t n, double ts, double err);

/* ------------------------------------------------------------ analyze */

typedef struct fs_an_options {
    const char *out; /* report directory (created; may exist) */
    int skip_bad;    /* 1: skip bad run directories with a warning */
    int per_decade;  /* log bins per decade, default 10 */
    fs_an_dust_rule dust;
    int snapshots;            /* 1: render first/last packings */
    int snapshot_width;       /* pixels, default 800 */
    int gnuplot;              /* 1: run gnuplot when found */
    int64_t ell_min, ell_max; /* fits over ell use ell_min <= ell <= ell_max
                                 * (ell_max 0: no upper limit); default all */
    const char *command;      /* the command line, for the report's provenance
                                 * (NULL: not stated) */
    int fit_from;             /* first cycle of the h(t) fits; -1: 1 for needle
                                 * starts (their first cycle is a transient of
                                 * another kind), 0 otherwise */
    void (*progress)(void *ctx, const char *stage, size_t done, size_t total);
    void (*warn)(void *ctx, const char *msg);
    void *ctx;
} fs_an_options;
void fs_an_options_default(fs_an_options *o);

/* Analyse the run directories found under paths and write the report. */
fs_status fs_an_analyze(const char *const *paths, size_t npaths, const fs_an_options *o,
                        fs_error *e);

/* -------------------------------------------------------------- hopper */

#define FS_HOP_G 9.81 /* m/s^2 */
#define FS_HOP_ALPHA_DEFAULT 0.79

typedef struct fs_hop_in {
    double hamaker;  /* A, J */
    double density;  /* rho, kg/m^3 */
    double gap;      /* a, m */
    double diameter; /* d, m */
    double alpha;    /* h_inf/h0 ~ ell^alpha */
} fs_hop_in;
typedef struct fs_hop_out {
    double bo;  /* Bond number */
    double ell; /* fragmentation length d max(Bo,1), m */
    double ell_over_d;
    double dc;         /* critical diameter, m */
    double rel_height; /* h_inf / h_inf(d >= dc) = max(Bo,1)^alpha */
} fs_hop_out;
/* Check ranges (all positive and finite, 0 <= alpha <= 3) and compute. */
fs_status fs_hop_check(const fs_hop_in *in, fs_error *e);
fs_status fs_hop_eval(const fs_hop_in *in, fs_hop_out *out, fs_error *e);
/* alpha of the first row of REPORT/summary.csv with a finite alpha whose model
 * is `model` (any model when NULL; offlattice3d preferred, then lattice3d). */
fs_status fs_hop_alpha_from_report(const char *report, const char *model, double *alpha,
                                   double *alpha_err, char *source, size_t nsource, fs_error *e);
/* The largest ell/d of the simulations that measured alpha (the chapter's
 * lattice runs; its off-lattice runs reached 32): beyond it ell^alpha is an
 * extrapolation. */
#define FS_HOP_ELL_SIMULATED 128
/* The default largest plausible fragmentation length, m: the size of a
 * laboratory hopper's opening; a fragment cannot be larger than the flow. */
#define FS_HOP_ELL_MAX_DEFAULT 0.01
/* The cautions about the prediction o of in, each a line ending in '\n', into
 * buf[n]; returns their number: ell above ell_max (m); ell/d above
 * FS_HOP_ELL_SIMULATED; alpha taken from a model (alpha_model, NULL: not
 * known) of another dimension than the hopper's three. */
int fs_hop_cautions(const fs_hop_in *in, const fs_hop_out *o, double ell_max,
                    const char *alpha_model, char *buf, size_t n);
/* The model named in the source text of fs_hop_alpha_from_report ("(model M,")
 * into out[n]; 0 when there is none. */
int fs_hop_source_model(const char *source, char *out, size_t n);

/* Tabulate over points log-spaced diameters d1..d2 into dir/hopper.csv and
 * write dir/hopper.gp (+ .dat); run gnuplot when found (*plotted = 1). */
fs_status fs_hop_table(const fs_hop_in *in, double d1, double d2, int points, const char *dir,
                       int *plotted, fs_error *e);

/* ------------------------------------------------------------- compare */

/* One row of an expected.tsv (tab-separated; a header naming series,
 * quantity, chapter_value, chapter_err, tolerance_quick, tolerance_full and
 * optionally source; '#' lines are comments) and, after fs_cmp_eval, its
 * outcome.  series: MODEL/VARIANT/INIT[/L], '*' for any part; of several
 * matching series the one with the largest L is compared.  quantity: a
 * column of summary.csv (error: its QUANTITY_err column when there is one),
 * or needle_over_dense, ts_exponent or large_over_small_L (from groups.csv,
 * docs/analysis.md). */
typedef struct fs_cmp_row {
    char series[FS_NAME_MAX], quantity[FS_NAME_MAX], source[256];
    double chapter, chapter_err; /* chapter_err 0 when given as - */
    double tol;                  /* the tolerance of the size chosen */
    size_t line;                 /* in expected.tsv */
    /* out: the measured value and error (NaN: not measured), the series it
     * came from, |value - chapter| / sqrt(err^2 + chapter_err^2), PASS when
     * |value - chapter| <= tol, and a note (flags, the ell used, why not
     * measured) */
    double value, err, z;
    char matched[4 * FS_NAME_MAX];
    char note[256];
    int pass;
} fs_cmp_row;
typedef struct fs_cmp {
    fs_cmp_row *row;
    size_t n;
    size_t npass, nmiss; /* out of fs_cmp_eval */
} fs_cmp;
/* Read expected.tsv; full selects tolerance_full, else tolerance_quick.
 * FS_EINVAL naming the file and line for a missing column, a short row or a
 * bad number (tolerances > 0, chapter_err >= 0 or -). */
fs_status fs_cmp_read_expected(const char *path, int full, fs_cmp *out, fs_error *e);
/* Evaluate every row against REPORT (a directory written by `fragsed analyze
 * --out`, or its summary.csv).  FS_EINVAL when a quantity is not a column,
 * no series matches, or a pattern matches two series at the same L;
 * expected names the expected.tsv in messages. */
fs_status fs_cmp_eval(const char *report, const char *expected, fs_cmp *c, fs_error *e);
void fs_cmp_free(fs_cmp *c);

/* ---------------------------------------------------------------- plot */

/* 1 if a gnuplot executable is found: $FRAGSED_GNUPLOT (a path, or "none"
 * to disable), else `gnuplot` on $PATH. */
int fs_plot_have_gnuplot(void);
/* Run gnuplot on dir/script with dir as working directory, its output going
 * to dir/script.log.  *ran = 0 (and FS_OK) when gnuplot is missing. */
fs_status fs_plot_run(const char *dir, const char *script, int *ran, fs_error *e);
/* The preamble and closing of a figure script that writes name.png (pngcairo)
 * and name.svg from the same plot commands. */
void fs_plot_begin(FILE *f, const char *name, int width, int height);
void fs_plot_end(FILE *f);

/* Create a directory and missing parents (mkdir -p). */
fs_status fs_an_mkdirs(const char *path, fs_error *e);

#endif
