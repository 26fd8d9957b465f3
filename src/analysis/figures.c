/* figures.c: the gnuplot figures of a report (h(t), h_inf/h0 versus ell, the
 * local exponents, f(m), the collapse, tau versus 1/ell): each a .dat with
 * its data and a .gp script beside it in REPORT/figures, opened and closed by
 * one helper, run through plot.c when gnuplot is there. */
#include "an_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* A figure being written: name.dat and name.gp, both open, and the
 * chapter's values for its series (NULL: none known, or no series). */
typedef struct fig {
    FILE *dat, *gp;
    char dat_name[400], gp_name[400];
    const chapter *ch;
} fig;

/* Open name.dat (starting with the comment line header, if not NULL) and
 * name.gp for series s. */
static fs_status fig_open(ctx *c, const char *name, const series *s, const char *header, fig *fg,
                          fs_error *e)
{
    fs_status st;
    memset(fg, 0, sizeof *fg);
    fg->ch = s ? fs_an_chapter_for(s->model, s->variant) : NULL;
    snprintf(fg->dat_name, sizeof fg->dat_name, "%s.dat", name);
    snprintf(fg->gp_name, sizeof fg->gp_name, "%s.gp", name);
    if (!(fg->dat = fs_an_open_out(c->figdir, fg->dat_name, e, &st)))
        return st;
    if (!(fg->gp = fs_an_open_out(c->figdir, fg->gp_name, e, &st))) {
        fclose(fg->dat);
        return st;
    }
    if (header)
        fprintf(fg->dat, "%s\n", header);
    fs_plot_begin(fg->gp, name, 900, 650);
    return FS_OK;
}

/* Close both files and run gnuplot on the script (a gnuplot failure is a
 * warning and a line in report.md, not an error of the analysis). */
static fs_status fig_close(ctx *c, fig *fg, fs_error *e)
{
    fs_plot_end(fg->gp);
    fs_error e2;
    fs_status s1 = fs_an_close_out(fg->dat, c->figdir, fg->dat_name, e);
    fs_status s2 = fs_an_close_out(fg->gp, c->figdir, fg->gp_name, &e2);
    if (s1)
        return s1;
    if (s2) {
        *e = e2;
        return s2;
    }
    if (!c->gnuplot_found)
        return FS_OK;
    int ran = 0;
    fs_error pe;
    if (fs_plot_run(c->figdir, fg->gp_name, &ran, &pe) != FS_OK) {
        c->gnuplot_failed = 1;
        fs_an_scopy(c->gnuplot_msg, sizeof c->gnuplot_msg, pe.msg);
        fs_an_warn(c, "%s", pe.msg);
    }
    return FS_OK;
}

static void gp_title_group(FILE *f, const group *g)
{
    fprintf(f, "\"ℓ = %lld (%zu run%s)\"", (long long)g->ell, g->nrun, g->nrun == 1 ? "" : "s");
}

/* A gnuplot assignment; gnuplot spells a missing value NaN, not nan. */
static void gp_const(FILE *f, const char *name, double v)
{
    if (isfinite(v))
        fprintf(f, "  %s = %.10g\n", name, v);
    else
        fprintf(f, "  %s = NaN\n", name);
}

/* Text for gnuplot's enhanced mode: a subscript after '_' is braced
 * ("τ_mom" becomes "τ_{mom}"), and quotes and other markup are dropped. */
static void gp_text(char *dst, size_t n, const char *src)
{
    size_t k = 0;
    while (*src && k + 4 < n) {
        char ch = *src++;
        if (ch == '"' || ch == '\\' || ch == '^' || ch == '{' || ch == '}' || ch == '@' ||
            ch == '&' || ch == '~')
            continue;
        dst[k++] = ch;
        if (ch != '_')
            continue;
        dst[k++] = '{';
        while (((*src >= 'a' && *src <= 'z') || (*src >= 'A' && *src <= 'Z')) && k + 2 < n)
            dst[k++] = *src++;
        dst[k++] = '}';
    }
    dst[k] = '\0';
}

/* A y range over [lo, hi] widened to hold ch (the chapter's value), so that
 * the chapter's line is drawn inside the frame. */
static void gp_yrange(FILE *f, double lo, double hi, double ch)
{
    if (isfinite(ch)) {
        lo = isfinite(lo) ? fmin(lo, ch) : ch;
        hi = isfinite(hi) ? fmax(hi, ch) : ch;
    }
    if (!(isfinite(lo) && isfinite(hi)))
        return;
    double pad = hi > lo ? 0.1 * (hi - lo) : 0.05 * fmax(fabs(hi), 1e-3);
    fprintf(f, "  set yrange [%.6g:%.6g]\n", lo - pad, hi + pad);
}

static void span(double *lo, double *hi, double v, double err)
{
    if (!isfinite(v))
        return;
    double d = isfinite(err) ? err : 0;
    *lo = isfinite(*lo) ? fmin(*lo, v - d) : v - d;
    *hi = isfinite(*hi) ? fmax(*hi, v + d) : v + d;
}

fs_status fs_an_fig_ht(ctx *c, const series *s, const size_t *gi, size_t ng, const char *name,
                       int by_init, fs_error *e)
{
    fig fg;
    fs_status st = fig_open(c, name, s, NULL, &fg, e);
    if (st)
        return st;
    double y0max = 0, ymax = 0;
    for (size_t i = 0; i < ng; i++) {
        const group *g = &c->groups[gi[i]];
        fprintf(fg.dat,
                "# block %zu: %s L = %lld ell = %lld init = %s; columns: t h_mean h_sd h_fit\n", i,
                g->model, (long long)g->L, (long long)g->ell, g->init);
        for (size_t j = 0; j < g->nt; j++) {
            fprintf(fg.dat, "%.0f %.10g %.10g %.10g\n", g->t[j], g->hmean[j], g->hsd[j],
                    g->pooled_ok && g->t[j] >= (double)g->fit_from
                        ? fs_an_relax_eval(&g->pooled, g->t[j])
                        : NAN);
            if (j == 0)
                y0max = fmax(y0max, g->hmean[j]);
            else
                ymax = fmax(ymax, g->hmean[j] + g->hsd[j]);
        }
        fprintf(fg.dat, "\n\n");
    }
    /* A needle starts N high: keep the y range to the later cycles so that
     * the relaxation stays visible (the t = 0 point is then off scale). */
    if (ymax > 0 && y0max > 2 * ymax)
        fprintf(fg.gp,
                "  set yrange [0:%.6g]\n  set label 1 \"t = 0 off scale (needle start)\" at graph "
                "0.02, graph 0.96\n",
                1.1 * ymax);
    fprintf(fg.gp,
            "  set xlabel \"cycle t (cycles)\"\n  set ylabel \"filling height h (d)\"\n"
            "  set key outside right\n  set title \"%s: h(t) with fits h_∞ - "
            "(h_∞ - h_{init}) exp(-t/t_s)\"\n  plot \\\n",
            s->label);
    for (size_t i = 0; i < ng; i++) {
        fprintf(fg.gp, "    \"%s\" index %zu using 1:2 with points pt 7 ps 0.5 lc %zu title ",
                fg.dat_name, i, i + 1);
        if (by_init)
            fprintf(fg.gp, "\"%s\"", fs_an_init_label(c->groups[gi[i]].init));
        else
            gp_title_group(fg.gp, &c->groups[gi[i]]);
        fprintf(fg.gp, ", \\\n    \"%s\" index %zu using 1:4 with lines lw 2 lc %zu notitle%s\n",
                fg.dat_name, i, i + 1, i + 1 < ng ? ", \\" : "");
    }
    return fig_close(c, &fg, e);
}

/* The prefactor of the chapter's power law drawn through the centre (in
 * log-log) of the points, for comparing slopes. */
static double chapter_prefactor(const ctx *c, const series *s, double alpha)
{
    double sx = 0, sy = 0;
    int n = 0;
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        if (g->rel > 0) {
            sx += log((double)g->ell);
            sy += log(g->rel);
            n++;
        }
    }
    return n && isfinite(alpha) ? exp((sy - alpha * sx) / n) : NAN;
}

fs_status fs_an_fig_hinf(ctx *c, const series *s, const char *name, fs_error *e)
{
    fig fg;
    fs_status st = fig_open(
        c, name, s, "# ell h_inf/h0 err t_s t_s_err h_steady/h0 err (t_s NaN: unresolved)", &fg, e);
    if (st)
        return st;
    double ach = fg.ch ? fg.ch->alpha : NAN;
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        int ok = fs_an_ts_resolved(g->ts, g->ts_err);
        fprintf(fg.dat, "%lld %.10g %.10g %.10g %.10g %.10g %.10g\n", (long long)g->ell, g->rel,
                isfinite(g->rel_err) ? g->rel_err : 0, ok ? g->ts : NAN, ok ? g->ts_err : NAN,
                g->srel, isfinite(g->srel_err) ? g->srel_err : 0);
    }
    gp_const(fg.gp, "A", s->alpha_ok ? exp(s->afit.c0) : NAN);
    gp_const(fg.gp, "alpha", s->alpha_ok ? s->alpha : NAN);
    gp_const(fg.gp, "Ach", chapter_prefactor(c, s, ach));
    gp_const(fg.gp, "alpha_ch", ach);
    gp_const(fg.gp, "ts0", s->ts_ok ? s->tsfit.c0 : NAN);
    gp_const(fg.gp, "ts1", s->ts_ok ? s->tsfit.c1 : NAN);
    char title[160];
    if (s->alpha_ok)
        snprintf(title, sizeof title, "α = %.4f ± %.4f (fit over ℓ = %lld–%lld)", s->alpha,
                 s->alpha_err, (long long)s->fit_lo, (long long)s->fit_hi);
    else
        snprintf(title, sizeof title, "α: only one ℓ");
    fprintf(fg.gp,
            "  set multiplot\n  set logscale xy\n  set xlabel \"fragmentation length ℓ (d)\"\n"
            "  set ylabel \"h_∞ / h_0\"\n  set key top left\n  set title \"%s: %s\"\n"
            "  plot \"%s\" using 1:2:3 with yerrorbars pt 7 title \"fit of h(t)\", \\\n"
            "       \"%s\" using 1:6:7 with yerrorbars pt 6 title \"steady-state mean\"",
            s->label, title, fg.dat_name, fg.dat_name);
    if (s->alpha_ok)
        fprintf(fg.gp, ", \\\n       A*x**alpha with lines lw 2 title \"A ℓ^α\"");
    if (isfinite(ach))
        fprintf(fg.gp,
                ", \\\n       Ach*x**alpha_ch with lines dt 2 lw 2 lc rgb \"black\" "
                "title \"chapter: slope %.3g\"",
                ach);
    fprintf(fg.gp,
            "\n  unset logscale\n  unset title\n  set origin 0.55,0.12\n  set size 0.4,0.4\n"
            "  set xlabel \"ℓ (d)\"\n  set ylabel \"t_s (cycles)\"\n  unset key\n"
            "  plot \"%s\" using 1:4:5 with yerrorbars pt 7%s\n",
            fg.dat_name, s->ts_ok ? ", ts0 + ts1*x with lines lw 2" : "");
    return fig_close(c, &fg, e);
}

/* One panel of the local-exponent figure: points in block 0 (columns ycol,
 * ycol + 1), the extrapolated value in block 1, its line, the chapter's
 * value as a horizontal line. */
static void local_panel(FILE *gp, const char *dat, int ycol, const char *sym, const fs_an_extrap *x,
                        double ch, double lo, double hi)
{
    gp_yrange(gp, lo, hi, ch);
    fprintf(gp, "  set ylabel \"local %s\"\n  set title \"local %s: %s\"\n", sym, sym,
            x->kind == FS_AN_X_FIT   ? "extrapolated linearly in 1/ℓ"
            : x->kind == FS_AN_X_TWO ? "a line through two points"
                                     : "too few ℓ to extrapolate");
    fprintf(
        gp,
        "  plot \"%s\" index 0 using 1:%d:%d with yerrorbars pt 7 title \"between successive ℓ\"",
        dat, ycol, ycol + 1);
    if (x->kind >= FS_AN_X_TWO)
        fprintf(gp,
                ", \\\n       \"%s\" index 1 using 1:%d:%d with yerrorbars pt 5 ps 1.3 title \"ℓ → "
                "∞\", \\\n"
                "       [0:*] %.10g + %.10g*x with lines lw 2 title \"linear in 1/ℓ\"",
                dat, ycol, ycol + 1, x->value, x->slope);
    if (isfinite(ch))
        fprintf(gp,
                ", \\\n       %.10g with lines dt 2 lw 2 lc rgb \"black\" title \"chapter: %.4g\"",
                ch, ch);
    fprintf(gp, "\n");
}

fs_status fs_an_fig_local(ctx *c, const series *s, const char *name, fs_error *e)
{
    fig fg;
    fs_status st = fig_open(c, name, s, "# 1/ell_mid alpha err tau_mom err ell1 ell2", &fg, e);
    if (st)
        return st;
    const chapter *ch = fg.ch;
    double alo = NAN, ahi = NAN, tlo = NAN, thi = NAN;
    for (size_t k = 0; k < s->nloc; k++) {
        const local_exp *q = &s->loc[k];
        fprintf(fg.dat, "%.10g %.10g %.10g %.10g %.10g %lld %lld\n", 1.0 / q->ell_mid, q->alpha,
                q->alpha_err, q->tau_mom, q->tau_mom_err, (long long)q->ell1, (long long)q->ell2);
        span(&alo, &ahi, q->alpha, q->alpha_err);
        span(&tlo, &thi, q->tau_mom, q->tau_mom_err);
    }
    fprintf(fg.dat, "\n\n# ell -> infinity: 0 alpha err tau_mom err\n0 %.10g %.10g %.10g %.10g\n",
            s->x_alpha.value, s->x_alpha.value_err, s->x_taumom.value, s->x_taumom.value_err);
    span(&alo, &ahi, s->x_alpha.value, s->x_alpha.value_err);
    span(&tlo, &thi, s->x_taumom.value, s->x_taumom.value_err);
    fprintf(fg.gp,
            "  set multiplot layout 1,2 title \"%s: local exponents\"\n"
            "  set xlabel \"1/ℓ_{mid} (1/d)\"\n  set xrange [-0.01:*]\n  set key bottom left\n",
            s->label);
    local_panel(fg.gp, fg.dat_name, 2, "α", &s->x_alpha, ch ? ch->alpha : NAN, alo, ahi);
    local_panel(fg.gp, fg.dat_name, 4, "τ_{mom}", &s->x_taumom, ch ? ch->tau : NAN, tlo, thi);
    return fig_close(c, &fg, e);
}

fs_status fs_an_fig_fm(ctx *c, const series *s, const char *name, int collapse, fs_error *e)
{
    fig fg;
    fs_status st = fig_open(c, name, s, NULL, &fg, e);
    if (st)
        return st;
    double tau = s->col_ok ? s->col.tau : s->tau_inf;
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        if (collapse)
            fprintf(fg.dat,
                    "# block %zu: ell = %lld; columns: m/ell^df  m^tau f  error (df = %.6g, tau = "
                    "%.6g)\n",
                    i, (long long)g->ell, s->df, tau);
        else
            fprintf(fg.dat,
                    "# block %zu: ell = %lld; columns: m_center f(m) error count m_lo m_hi\n", i,
                    (long long)g->ell);
        for (size_t j = 0; g->bins_ok && j < g->bins.n; j++) {
            const fs_an_bins *b = &g->bins;
            if (!(b->count[j] > 0))
                continue;
            if (collapse)
                fprintf(fg.dat, "%.10g %.10g %.10g\n", b->center[j] / pow((double)g->ell, s->df),
                        pow(b->center[j], tau) * b->density[j],
                        pow(b->center[j], tau) * b->density_err[j]);
            else
                fprintf(fg.dat, "%.10g %.10g %.10g %.17g %.0f %.0f\n", b->center[j], b->density[j],
                        b->density_err[j], b->count[j], b->lo[j], b->hi[j] - 1);
        }
        fprintf(fg.dat, "\n\n");
    }
    fprintf(fg.gp, "  set logscale xy\n  set format y \"10^{%%L}\"\n  set key top right\n");
    if (collapse)
        fprintf(fg.gp,
                "  set xlabel \"m / ℓ^{d_f} (particles / d^{d_f})\"\n  set ylabel \"m^τ f(m)\"\n"
                "  set title \"%s: collapse with d_f = %.4f, τ = %.4f\"\n",
                s->label, s->df, tau);
    else
        fprintf(
            fg.gp,
            "  set xlabel \"fragment mass m (particles)\"\n  set ylabel \"f(m) (per unit mass)\"\n"
            "  set title \"%s: f(m), logarithmic bins; black dashed: power-law fits of the dust "
            "range\"\n",
            s->label);
    fprintf(fg.gp, "  plot \\\n");
    for (size_t i = 0; i < s->ng; i++) {
        fprintf(fg.gp,
                "%s    \"%s\" index %zu using 1:2 with linespoints pt 7 ps 0.6 lc %zu title ",
                i ? ", \\\n" : "", fg.dat_name, i, i + 1);
        gp_title_group(fg.gp, &c->groups[s->g[i]]);
    }
    /* The dust-range fits after every curve, so they are drawn on top, in a
     * colour no data curve has. */
    int first = 1;
    for (size_t i = 0; !collapse && i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        if (!g->tau_ok)
            continue;
        fprintf(fg.gp,
                ", \\\n    [%.6g:%.6g] exp(%.10g) * x**(-%.10g) with lines dashtype 2 lw 3 "
                "lc rgb \"black\" %s",
                g->tau.m_lo, g->tau.m_hi, g->tau.ln_amp, g->tau.tau,
                first ? "title \"dust-range fits\"" : "notitle");
        first = 0;
    }
    fprintf(fg.gp, "\n");
    return fig_close(c, &fg, e);
}

/* The data of the tau figure; returns the y span of everything drawn. */
static void tau_data(const ctx *c, const series *s, FILE *f, double *lo, double *hi)
{
    fprintf(f, "# 1/ell tau err ell m_lo m_hi (tau_fit at each ell)\n");
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        if (g->tau_ok) {
            fprintf(f, "%.10g %.10g %.10g %lld %g %g\n", 1.0 / (double)g->ell, g->tau.tau,
                    g->tau.tau_err, (long long)g->ell, g->tau.m_lo, g->tau.m_hi);
            span(lo, hi, g->tau.tau, g->tau.tau_err);
        }
    }
    const double est[4][2] = {{s->x_taufit.value, s->x_taufit.value_err},
                              {s->tau_mom, s->tau_mom_err},
                              {s->col.tau, s->col.tau_err},
                              {s->x_taumom.value, s->x_taumom.value_err}};
    fprintf(
        f, "\n\n# at 1/ell = 0: x tau err (blocks 1-4: tau_fit extrapolated, tau_mom fit, tau_col, "
           "local tau_mom extrapolated)\n");
    for (int k = 0; k < 4; k++) {
        fprintf(f, "%s0 %.10g %.10g\n", k ? "\n\n" : "", est[k][0],
                isfinite(est[k][1]) ? est[k][1] : 0);
        span(lo, hi, est[k][0], est[k][1]);
    }
    fprintf(f, "\n\n# local tau_mom: 1/ell_mid tau err\n");
    for (size_t k = 0; k < s->nloc; k++) {
        fprintf(f, "%.10g %.10g %.10g\n", 1.0 / s->loc[k].ell_mid, s->loc[k].tau_mom,
                s->loc[k].tau_mom_err);
        span(lo, hi, s->loc[k].tau_mom, s->loc[k].tau_mom_err);
    }
}

fs_status fs_an_fig_tau(ctx *c, const series *s, const char *name, fs_error *e)
{
    fig fg;
    fs_status st = fig_open(c, name, s, NULL, &fg, e);
    if (st)
        return st;
    double lo = NAN, hi = NAN, cht = fg.ch ? fg.ch->tau : NAN;
    tau_data(c, s, fg.dat, &lo, &hi);
    char title[300], src[200];
    gp_text(src, sizeof src, s->h_tau.source);
    if (isfinite(s->h_tau.v))
        snprintf(title, sizeof title, "τ = %.4f ± %.4f (%s)", s->h_tau.v, s->h_tau.err, src);
    else
        snprintf(title, sizeof title, "τ: %s", src);
    gp_yrange(fg.gp, lo, hi, cht);
    fprintf(
        fg.gp,
        "  set xlabel \"1/ℓ (1/d)\"\n  set ylabel \"τ\"\n  set key outside right top font \",9\"\n"
        "  set xrange [-0.01:*]\n  set title \"%s:\\n%s\"\n  plot 1/0 notitle",
        s->label, title);
    const char *d = fg.dat_name;
    static const char *lab[4] = {"τ_{fit} extrapolated", "τ_{mom} (fit over all ℓ)", "τ_{col}",
                                 "local τ_{mom} extrapolated"};
    static const int pt[4] = {5, 9, 11, 13};
    int any = 0;
    for (size_t i = 0; i < s->ng; i++)
        any |= c->groups[s->g[i]].tau_ok;
    if (any)
        fprintf(fg.gp,
                ", \\\n       \"%s\" index 0 using 1:2:3 with yerrorbars pt 7 title \"τ_{fit}(ℓ), "
                "dust range\"",
                d);
    if (s->nloc)
        fprintf(
            fg.gp,
            ", \\\n       \"%s\" index 5 using 1:2:3 with yerrorbars pt 6 title \"local τ_{mom}\"",
            d);
    const double v[4] = {s->x_taufit.value, s->tau_mom, s->col.tau, s->x_taumom.value};
    for (int k = 0; k < 4; k++)
        if (isfinite(v[k]))
            fprintf(fg.gp,
                    ", \\\n       \"%s\" index %d using ($1+%.3f):2:3 with yerrorbars pt %d ps 1.3 "
                    "title \"%s\"",
                    d, k + 1, 0.002 * k, pt[k], lab[k]);
    if (s->x_taufit.kind >= FS_AN_X_TWO)
        fprintf(
            fg.gp,
            ", \\\n       [0:*] %.10g + %.10g*x with lines lw 2 title \"τ_{fit}: linear in 1/ℓ\"",
            s->x_taufit.value, s->x_taufit.slope);
    if (s->x_taumom.kind >= FS_AN_X_TWO)
        fprintf(fg.gp,
                ", \\\n       [0:*] %.10g + %.10g*x with lines lw 2 dt 4 title \"local τ_{mom}: "
                "linear in 1/ℓ\"",
                s->x_taumom.value, s->x_taumom.slope);
    if (isfinite(cht))
        fprintf(
            fg.gp,
            ", \\\n       %.10g with lines dt 2 lw 2 lc rgb \"black\" title \"chapter: τ = %.4g\"",
            cht, cht);
    fprintf(fg.gp, "\n");
    return fig_close(c, &fg, e);
}
