/* an_internal.h: what the modules of `fragsed analyze` share and nothing
 * else sees: the run results, groups, series and the analysis context, and
 * the functions one module calls in another. */
#ifndef FS_AN_INTERNAL_H
#define FS_AN_INTERNAL_H

#include "analysis.h"

#include <stdio.h>

/* ------------------------------------------------------------ grouping */

typedef struct run_result {
    int fit_ok;
    fs_an_relax fit;
    double steady_mean; /* mean h over t >= steady_from */
    double steady_sem;
    double mbar;     /* mean fragment mass from the histogram */
    double mbar_sem; /* from the cycles.csv time series */
} run_result;

typedef struct group {
    char model[FS_NAME_MAX], variant[FS_NAME_MAX], init[FS_PATH_MAX];
    char name[256];
    int64_t L, ell; /* the group key is (model, variant, init, L, ell) */
    int D;
    size_t *run, nrun;
    int64_t N_min, N_max; /* runs of a group may differ in N (and so in h0) */
    double h0;            /* mean of the runs' h0 */
    int64_t fit_from;     /* first cycle of the h(t) fits */
    /* h(t), averaged over the seeds (t up to the shortest run) */
    size_t nt;
    double *t, *hmean, *hsd;
    int pooled_ok;
    fs_an_relax pooled;
    /* from the seeds */
    int nfit;
    double rel, rel_err, ts, ts_err, hinit_rel;
    double srel, srel_err;
    double mbar, mbar_err;
    /* fragments pooled over the seeds */
    int64_t *m;
    double *count;
    size_t nm;
    int bins_ok, tau_ok;
    fs_an_bins bins;
    fs_an_tau tau;
    char tau_note[512];
    char snap_first[FS_PATH_MAX], snap_last[FS_PATH_MAX];
} group;

/* The chapter's values for one model and variant (docs/model.md §13), and the ell
 * range (and L) of its alpha where the chapter states one (ell_lo 0: none). */
typedef struct chapter {
    const char *model, *variant;
    double alpha, alpha_err, df, df_err, tau, tau_err, rel;
    int64_t ell_lo, ell_hi, L;
    double df_collapse; /* the d_f of the chapter's own collapse; 0: df */
} chapter;

/* Local exponents between successive ell of a series (ell1 < ell2), at
 * ell_mid = sqrt(ell1 ell2); errors propagated from the per-ell errors,
 * which are the scatter between seeds. */
typedef struct local_exp {
    int64_t ell1, ell2;
    double ell_mid;
    double alpha, alpha_err, beta, beta_err, df, tau_mom, tau_mom_err;
} local_exp;

/* A headline number: its value, where it comes from, on how many ell it
 * rests, and the verdict against the chapter. */
typedef struct headline {
    double v, err;
    int n_ell;
    int two;   /* an extrapolation through two points */
    int trend; /* an extrapolation against the trend of its points (fs_an_extrap) */
    char source[160];
    fs_an_verdict verdict;
} headline;

typedef struct series {
    char model[FS_NAME_MAX], variant[FS_NAME_MAX], init[FS_PATH_MAX];
    char name[256];
    char label[300]; /* for figure titles: "model variant init L = ..." */
    int64_t L;       /* the series key is (model, variant, init, L) */
    int D;
    size_t *g, ng; /* groups, sorted by ell */
    size_t nruns;
    int alpha_ok, alphas_ok, ts_ok, beta_ok, tauinf_ok, col_ok;
    fs_an_line afit, asfit, tsfit, bfit, tfit;
    double alpha, alpha_err, df, df_err;
    double alpha_s, alpha_s_err;
    double tau_inf, tau_inf_err;
    double beta, beta_err, tau_mom, tau_mom_err;
    fs_an_collapse col;
    double rel_fit, rel_fit_err, rel_col, rel_col_err;
    int fig_ht, fig_hinf, fig_fm, fig_col, fig_tau; /* which figures were written */
    int64_t fit_lo, fit_hi; /* smallest and largest ell used by the fits over ell */
    local_exp *loc;         /* ng - 1 slots; nloc used */
    size_t nloc;
    fs_an_extrap x_alpha, x_beta, x_taumom, x_taufit;
    int cr_ok; /* alpha fitted over the chapter's ell range */
    fs_an_line crfit;
    int cr_nell;
    headline h_alpha, h_df, h_tau, h_rel;
    int fig_local;
    char notes[2048];
} series;

/* The warnings of an analysis, in the order given (report.md lists them). */
typedef struct warnings {
    char **msg;
    size_t n;
} warnings;

typedef struct ctx {
    const fs_an_options *o;
    warnings *warn; /* every warning, also when o->warn is NULL */
    fs_an_run *runs;
    run_result *res;
    size_t nruns;
    group *groups;
    size_t ngroups;
    series *ser;
    size_t nser;
    char figdir[FS_PATH_MAX];
    int gnuplot_found, gnuplot_failed;
    char gnuplot_msg[1100];
    size_t nskipped;
    char **skipped;
} ctx;

/* analysis.c: file helpers */
void fs_an_scopy(char *d, size_t n, const char *s);
FILE *fs_an_open_out(const char *dir, const char *name, fs_error *e, fs_status *st);
fs_status fs_an_close_out(FILE *f, const char *dir, const char *name, fs_error *e);

/* analyze.c: notes, progress and warnings; names */
void fs_an_note(char *buf, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
void fs_an_progress(const ctx *c, const char *stage, size_t done, size_t total);
void fs_an_warn(const ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void fs_an_sanitize(char *s);
const char *fs_an_init_label(const char *init);

/* group.c */
fs_status fs_an_analyse_run(const fs_an_options *o, const fs_an_run *r, run_result *out);
fs_status fs_an_build_groups(ctx *c, fs_error *e);
fs_status fs_an_analyse_group(ctx *c, group *g, fs_error *e);

/* local.c: local exponents, their extrapolation and the headline numbers */
void fs_an_series_local(ctx *c, series *s);
void fs_an_series_headline(ctx *c, series *s);

/* series.c */
const chapter *fs_an_chapter_for(const char *model, const char *variant);
int fs_an_in_fit_range(const fs_an_options *o, int64_t ell);
void fs_an_analyse_series(ctx *c, series *s);

/* figures.c: by_init 1 names the curves by their start (dense, needle) */
fs_status fs_an_fig_ht(ctx *c, const series *s, const size_t *gi, size_t ng, const char *name,
                       int by_init, fs_error *e);
fs_status fs_an_fig_hinf(ctx *c, const series *s, const char *name, fs_error *e);
fs_status fs_an_fig_fm(ctx *c, const series *s, const char *name, int collapse, fs_error *e);
fs_status fs_an_fig_tau(ctx *c, const series *s, const char *name, fs_error *e);
fs_status fs_an_fig_local(ctx *c, const series *s, const char *name, fs_error *e);

/* report.c */
fs_status fs_an_write_group_files(ctx *c, group *g, fs_error *e);
fs_status fs_an_write_summary(ctx *c, fs_error *e);
fs_status fs_an_write_report(ctx *c, fs_error *e);

#endif
