/* figures.c: the gnuplot figures of a report (h(t), h_inf/h0 versus ell,
 * f(m), the collapse, tau versus 1/ell): each a .dat with its data and a .gp
 * script beside it in REPORT/figures, run through plot.c when gnuplot is there. */
#include "an_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void gp_title_group(FILE *f, const group *g)
{
    fprintf(f, "\"ℓ = %lld (%zu run%s)\"", (long long)g->ell, g->nrun, g->nrun == 1 ? "" : "s");
}

/* Write name.dat (by the callback's caller) and name.gp; run gnuplot. */
static fs_status run_figure(ctx *c, const char *name, fs_error *e)
{
    if (!c->gnuplot_found)
        return FS_OK;
    char script[400];
    snprintf(script, sizeof script, "%s.gp", name);
    int ran = 0;
    fs_error pe;
    if (fs_plot_run(c->figdir, script, &ran, &pe) != FS_OK) {
        c->gnuplot_failed = 1;
        fs_an_scopy(c->gnuplot_msg, sizeof c->gnuplot_msg, pe.msg);
        fs_an_warn(c, "%s", pe.msg);
    }
    (void)e;
    return FS_OK;
}

fs_status fs_an_fig_ht(ctx *c, const series *s, const size_t *gi, size_t ng, const char *name,
                        int by_init, fs_error *e)
{
    fs_status st;
    char dat[400];
    snprintf(dat, sizeof dat, "%s.dat", name);
    FILE *f = fs_an_open_out(c->figdir, dat, e, &st);
    if (!f)
        return st;
    for (size_t i = 0; i < ng; i++) {
        const group *g = &c->groups[gi[i]];
        fprintf(f, "# block %zu: %s L = %lld ell = %lld init = %s; columns: t h_mean h_sd h_fit\n", i,
                g->model, (long long)g->L, (long long)g->ell, g->init);
        for (size_t j = 0; j < g->nt; j++)
            fprintf(f, "%.0f %.10g %.10g %.10g\n", g->t[j], g->hmean[j], g->hsd[j],
                    g->pooled_ok && g->t[j] >= (double)g->fit_from ? fs_an_relax_eval(&g->pooled, g->t[j]) : NAN);
        fprintf(f, "\n\n");
    }
    if ((st = fs_an_close_out(f, c->figdir, dat, e)))
        return st;
    char gp[400];
    snprintf(gp, sizeof gp, "%s.gp", name);
    if (!(f = fs_an_open_out(c->figdir, gp, e, &st)))
        return st;
    fs_plot_begin(f, name, 900, 650);
    /* A needle starts N high: keep the y range to the later cycles so that
     * the relaxation stays visible (the t = 0 point is then off scale). */
    double y0max = 0, ymax = 0;
    for (size_t i = 0; i < ng; i++) {
        const group *g = &c->groups[gi[i]];
        for (size_t j = 0; j < g->nt; j++) {
            if (j == 0)
                y0max = fmax(y0max, g->hmean[j]);
            else
                ymax = fmax(ymax, g->hmean[j] + g->hsd[j]);
        }
    }
    if (ymax > 0 && y0max > 2 * ymax)
        fprintf(f, "  set yrange [0:%.6g]\n  set label 1 \"t = 0 off scale (needle start)\" at graph 0.02, graph 0.96\n",
                1.1 * ymax);
    fprintf(f, "  set xlabel \"cycle t\"\n  set ylabel \"filling height h\"\n"
               "  set key outside right\n  set title \"%s: h(t) with fits h_∞ - "
               "(h_∞ - h_{init}) exp(-t/t_s)\"\n  plot \\\n",
            s->label);
    for (size_t i = 0; i < ng; i++) {
        const group *g = &c->groups[gi[i]];
        fprintf(f, "    \"%s\" index %zu using 1:2 with points pt 7 ps 0.5 lc %zu title ", dat, i, i + 1);
        if (by_init)
            fprintf(f, "\"%s\"", fs_an_init_label(g->init));
        else
            gp_title_group(f, g);
        fprintf(f, ", \\\n    \"%s\" index %zu using 1:4 with lines lw 2 lc %zu notitle%s\n", dat, i,
                i + 1, i + 1 < ng ? ", \\" : "");
    }
    fs_plot_end(f);
    if ((st = fs_an_close_out(f, c->figdir, gp, e)))
        return st;
    return run_figure(c, name, e);
}

/* A gnuplot assignment; gnuplot spells a missing value NaN, not nan. */
static void gp_const(FILE *f, const char *name, double v)
{
    if (isfinite(v))
        fprintf(f, "  %s = %.10g\n", name, v);
    else
        fprintf(f, "  %s = NaN\n", name);
}

fs_status fs_an_fig_hinf(ctx *c, const series *s, const char *name, fs_error *e)
{
    fs_status st;
    char dat[400], gp[400];
    snprintf(dat, sizeof dat, "%s.dat", name);
    snprintf(gp, sizeof gp, "%s.gp", name);
    FILE *f = fs_an_open_out(c->figdir, dat, e, &st);
    if (!f)
        return st;
    fprintf(f, "# ell h_inf/h0 err t_s t_s_err h_steady/h0 err\n");
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        fprintf(f, "%lld %.10g %.10g %.10g %.10g %.10g %.10g\n", (long long)g->ell, g->rel,
                isfinite(g->rel_err) ? g->rel_err : 0, g->ts, isfinite(g->ts_err) ? g->ts_err : 0,
                g->srel, isfinite(g->srel_err) ? g->srel_err : 0);
    }
    if ((st = fs_an_close_out(f, c->figdir, dat, e)))
        return st;
    if (!(f = fs_an_open_out(c->figdir, gp, e, &st)))
        return st;
    fs_plot_begin(f, name, 900, 650);
    gp_const(f, "A", s->alpha_ok ? exp(s->afit.c0) : NAN);
    gp_const(f, "alpha", s->alpha_ok ? s->alpha : NAN);
    gp_const(f, "ts0", s->ts_ok ? s->tsfit.c0 : NAN);
    gp_const(f, "ts1", s->ts_ok ? s->tsfit.c1 : NAN);
    fprintf(f, "  set multiplot\n  set logscale xy\n  set xlabel \"ℓ\"\n"
               "  set ylabel \"h_∞ / h_0\"\n  set key top left\n"
               "  set title \"%s: α = %.4f ± %.4f\"\n"
               "  plot \"%s\" using 1:2:3 with yerrorbars pt 7 title \"fit of h(t)\", \\\n"
               "       \"%s\" using 1:6:7 with yerrorbars pt 6 title \"steady-state mean\"%s\n",
            s->label, s->alpha, s->alpha_err, dat, dat,
            s->alpha_ok ? ", \\\n       A*x**alpha with lines lw 2 title \"A ℓ^α\"" : "");
    fprintf(f, "  unset logscale\n  unset title\n  set origin 0.55,0.12\n  set size 0.4,0.4\n"
               "  set xlabel \"ℓ\"\n  set ylabel \"t_s\"\n  unset key\n"
               "  plot \"%s\" using 1:4:5 with yerrorbars pt 7%s\n",
            dat, s->ts_ok ? ", ts0 + ts1*x with lines lw 2" : "");
    fs_plot_end(f);
    if ((st = fs_an_close_out(f, c->figdir, gp, e)))
        return st;
    return run_figure(c, name, e);
}

fs_status fs_an_fig_fm(ctx *c, const series *s, const char *name, int collapse, fs_error *e)
{
    fs_status st;
    char dat[400], gp[400];
    snprintf(dat, sizeof dat, "%s.dat", name);
    snprintf(gp, sizeof gp, "%s.gp", name);
    double tau = s->col_ok ? s->col.tau : s->tau_inf;
    FILE *f = fs_an_open_out(c->figdir, dat, e, &st);
    if (!f)
        return st;
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        if (collapse)
            fprintf(f, "# block %zu: ell = %lld; columns: m/ell^df  m^tau f  error (df = %.6g, tau = %.6g)\n",
                    i, (long long)g->ell, s->df, tau);
        else
            fprintf(f, "# block %zu: ell = %lld; columns: m_center f(m) error count m_lo m_hi\n", i,
                    (long long)g->ell);
        for (size_t j = 0; g->bins_ok && j < g->bins.n; j++) {
            const fs_an_bins *b = &g->bins;
            if (!(b->count[j] > 0))
                continue;
            if (collapse)
                fprintf(f, "%.10g %.10g %.10g\n", b->center[j] / pow((double)g->ell, s->df),
                        pow(b->center[j], tau) * b->density[j], pow(b->center[j], tau) * b->density_err[j]);
            else
                fprintf(f, "%.10g %.10g %.10g %.17g %.0f %.0f\n", b->center[j], b->density[j],
                        b->density_err[j], b->count[j], b->lo[j], b->hi[j] - 1);
        }
        fprintf(f, "\n\n");
    }
    if ((st = fs_an_close_out(f, c->figdir, dat, e)))
        return st;
    if (!(f = fs_an_open_out(c->figdir, gp, e, &st)))
        return st;
    fs_plot_begin(f, name, 900, 650);
    fprintf(f, "  set logscale xy\n  set format y \"10^{%%L}\"\n  set key top right\n");
    if (collapse)
        fprintf(f, "  set xlabel \"m / ℓ^{d_f}\"\n  set ylabel \"m^τ f(m)\"\n"
                   "  set title \"%s: collapse with d_f = %.4f, τ = %.4f\"\n",
                s->label, s->df, tau);
    else
        fprintf(f, "  set xlabel \"fragment mass m\"\n  set ylabel \"f(m)\"\n"
                   "  set title \"%s: f(m), logarithmic bins; dashed: power-law fits of the dust range\"\n",
                s->label);
    fprintf(f, "  plot \\\n");
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        fprintf(f, "    \"%s\" index %zu using 1:2 with linespoints pt 7 ps 0.6 lc %zu title ", dat, i, i + 1);
        gp_title_group(f, g);
        fprintf(f, "%s\n", i + 1 < s->ng || (!collapse && g->tau_ok) ? ", \\" : "");
        /* the power law fitted over the dust range, dashed */
        if (!collapse && g->tau_ok) {
            int more = i + 1 < s->ng;
            fprintf(f, "    [%.6g:%.6g] exp(%.10g) * x**(-%.10g) with lines dashtype 2 lw 2 lc %zu notitle%s\n",
                    g->tau.m_lo, g->tau.m_hi, g->tau.ln_amp, g->tau.tau, i + 1, more ? ", \\" : "");
        }
    }
    fs_plot_end(f);
    if ((st = fs_an_close_out(f, c->figdir, gp, e)))
        return st;
    return run_figure(c, name, e);
}

fs_status fs_an_fig_tau(ctx *c, const series *s, const char *name, fs_error *e)
{
    fs_status st;
    char dat[400], gp[400];
    snprintf(dat, sizeof dat, "%s.dat", name);
    snprintf(gp, sizeof gp, "%s.gp", name);
    FILE *f = fs_an_open_out(c->figdir, dat, e, &st);
    if (!f)
        return st;
    fprintf(f, "# 1/ell tau err ell m_lo m_hi\n");
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        if (g->tau_ok)
            fprintf(f, "%.10g %.10g %.10g %lld %g %g\n", 1.0 / (double)g->ell, g->tau.tau,
                    g->tau.tau_err, (long long)g->ell, g->tau.m_lo, g->tau.m_hi);
    }
    fprintf(f, "\n\n# estimators at 1/ell = 0: x tau err label-index (0 fit, 1 mom, 2 col)\n");
    fprintf(f, "0 %.10g %.10g 0\n", s->tau_inf, isfinite(s->tau_inf_err) ? s->tau_inf_err : 0);
    fprintf(f, "\n\n0 %.10g %.10g 1\n", s->tau_mom, isfinite(s->tau_mom_err) ? s->tau_mom_err : 0);
    fprintf(f, "\n\n0 %.10g %.10g 2\n", s->col.tau, isfinite(s->col.tau_err) ? s->col.tau_err : 0);
    if ((st = fs_an_close_out(f, c->figdir, dat, e)))
        return st;
    if (!(f = fs_an_open_out(c->figdir, gp, e, &st)))
        return st;
    fs_plot_begin(f, name, 900, 650);
    gp_const(f, "c0", s->tauinf_ok ? s->tfit.c0 : NAN);
    gp_const(f, "c1", s->tauinf_ok ? s->tfit.c1 : NAN);
    fprintf(f, "  set xlabel \"1/ℓ\"\n  set ylabel \"τ\"\n  set key bottom left\n"
               "  set xrange [-0.01:*]\n"
               "  set title \"%s: τ(ℓ) and its extrapolation τ_∞ = %.4f ± %.4f\"\n"
               "  plot \"%s\" index 0 using 1:2:3 with yerrorbars pt 7 title \"power-law fit of the dust range\"",
            s->label, s->tau_inf, s->tau_inf_err, dat);
    if (isfinite(s->tau_inf))
        fprintf(f, ", \\\n       \"%s\" index 1 using 1:2:3 with yerrorbars pt 5 ps 1.3 title \"τ_∞ (fit, extrapolated)\"", dat);
    if (isfinite(s->tau_mom))
        fprintf(f, ", \\\n       \"%s\" index 2 using ($1+0.002):2:3 with yerrorbars pt 9 ps 1.3 title \"τ_{mom}\"", dat);
    if (isfinite(s->col.tau))
        fprintf(f, ", \\\n       \"%s\" index 3 using ($1+0.004):2:3 with yerrorbars pt 11 ps 1.3 title \"τ_{col}\"", dat);
    if (s->tauinf_ok)
        fprintf(f, ", \\\n       [0:*] c0 + c1*x with lines lw 2 title \"linear in 1/ℓ\"");
    fprintf(f, "\n");
    fs_plot_end(f);
    if ((st = fs_an_close_out(f, c->figdir, gp, e)))
        return st;
    return run_figure(c, name, e);
}
