/* report.c: the text outputs of a report: report.md, summary.csv,
 * groups.csv, and per group h.csv, fit.csv, runs.csv, fragments.csv, fm.csv. */
#include "an_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

fs_status fs_an_write_group_files(ctx *c, group *g, fs_error *e)
{
    char dir[FS_PATH_MAX];
    if ((size_t)snprintf(dir, sizeof dir, "%s/groups/%s", c->o->out, g->name) >= sizeof dir)
        return fs_fail(e, FS_EINVAL, "path too long under %s", c->o->out);
    fs_status st = fs_an_mkdirs(dir, e);
    if (st)
        return st;
    FILE *f = fs_an_open_out(dir, "h.csv", e, &st);
    if (!f)
        return st;
    fprintf(f, "t,h_mean,h_sd,runs,h_fit\n");
    for (size_t i = 0; i < g->nt; i++)
        fprintf(f, "%.0f,%.10g,%.10g,%zu,%.10g\n", g->t[i], g->hmean[i], g->hsd[i], g->nrun,
                g->pooled_ok && g->t[i] >= (double)g->fit_from ? fs_an_relax_eval(&g->pooled, g->t[i]) : NAN);
    if ((st = fs_an_close_out(f, dir, "h.csv", e)))
        return st;

    if (!(f = fs_an_open_out(dir, "fit.csv", e, &st)))
        return st;
    fprintf(f, "quantity,value,error,note\n");
    fprintf(f, "h_inf,%.10g,%.10g,fit of the seed-averaged h(t)\n", g->pooled_ok ? g->pooled.hinf : NAN,
            g->pooled_ok ? g->pooled.hinf_err : NAN);
    fprintf(f, "h_init,%.10g,%.10g,fit of the seed-averaged h(t)\n", g->pooled_ok ? g->pooled.hinit : NAN,
            g->pooled_ok ? g->pooled.hinit_err : NAN);
    fprintf(f, "t_s,%.10g,%.10g,fit of the seed-averaged h(t)\n", g->pooled_ok ? g->pooled.ts : NAN,
            g->pooled_ok ? g->pooled.ts_err : NAN);
    fprintf(f, "fit_from,%lld,0,first cycle of the h(t) fits\n", (long long)g->fit_from);
    fprintf(f, "h0,%.10g,0,N v / L^(D-1)\n", g->h0);
    fprintf(f, "h_inf/h0,%.10g,%.10g,mean of the seeds' fits; error: scatter between seeds\n", g->rel, g->rel_err);
    fprintf(f, "t_s_seeds,%.10g,%.10g,mean of the seeds' fits; error: scatter between seeds\n", g->ts, g->ts_err);
    fprintf(f, "h_steady/h0,%.10g,%.10g,mean h over t >= steady-from\n", g->srel, g->srel_err);
    fprintf(f, "mean_mass,%.10g,%.10g,mean fragment mass over the steady state\n", g->mbar, g->mbar_err);
    fprintf(f, "tau,%.10g,%.10g,power-law fit over m = %g..%g (peak of m^2 f at %g)\n",
            g->tau_ok ? g->tau.tau : NAN, g->tau_ok ? g->tau.tau_err : NAN, g->tau.m_lo, g->tau.m_hi,
            g->tau.m_peak);
    if ((st = fs_an_close_out(f, dir, "fit.csv", e)))
        return st;

    if (!(f = fs_an_open_out(dir, "runs.csv", e, &st)))
        return st;
    fprintf(f, "seed,dir,L,N,h0,h_inf,h_inf_err,h_init,t_s,t_s_err,h_steady,mean_mass\n");
    for (size_t k = 0; k < g->nrun; k++) {
        const fs_an_run *r = &c->runs[g->run[k]];
        const run_result *q = &c->res[g->run[k]];
        fprintf(f, "%lld,%s,%lld,%lld,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n",
                (long long)r->seed, r->dir, (long long)r->L, (long long)r->N, r->h0,
                q->fit_ok ? q->fit.hinf : NAN, q->fit_ok ? q->fit.hinf_err : NAN,
                q->fit_ok ? q->fit.hinit : NAN, q->fit_ok ? q->fit.ts : NAN,
                q->fit_ok ? q->fit.ts_err : NAN, q->steady_mean, q->mbar);
    }
    if ((st = fs_an_close_out(f, dir, "runs.csv", e)))
        return st;

    if (!(f = fs_an_open_out(dir, "fragments.csv", e, &st)))
        return st;
    fprintf(f, "m,count\n");
    for (size_t i = 0; i < g->nm; i++)
        fprintf(f, "%lld,%.17g\n", (long long)g->m[i], g->count[i]);
    if ((st = fs_an_close_out(f, dir, "fragments.csv", e)))
        return st;

    if (!(f = fs_an_open_out(dir, "fm.csv", e, &st)))
        return st;
    fprintf(f, "m_lo,m_hi,m_center,count,density,density_err\n");
    for (size_t i = 0; g->bins_ok && i < g->bins.n; i++)
        fprintf(f, "%.0f,%.0f,%.10g,%.17g,%.10g,%.10g\n", g->bins.lo[i], g->bins.hi[i] - 1,
                g->bins.center[i], g->bins.count[i], g->bins.density[i], g->bins.density_err[i]);
    return fs_an_close_out(f, dir, "fm.csv", e);
}

static void fmt_pm(char *buf, size_t n, double v, double err)
{
    if (!isfinite(v))
        snprintf(buf, n, "—");
    else if (!isfinite(err))
        snprintf(buf, n, "%.4f", v);
    else
        snprintf(buf, n, "%.4f ± %.4f", v, err);
}

static void csv_num(FILE *f, double v)
{
    fprintf(f, ",%.10g", v);
}

fs_status fs_an_write_summary(ctx *c, fs_error *e)
{
    fs_status st;
    FILE *f = fs_an_open_out(c->o->out, "summary.csv", e, &st);
    if (!f)
        return st;
    fprintf(f, "model,variant,init,L,D,n_ell,n_runs,alpha,alpha_err,df,df_err,alpha_steady,"
               "alpha_steady_err,ts_slope,ts_slope_err,ts_intercept,ts_intercept_err,tau_inf,"
               "tau_inf_err,beta,beta_err,tau_mom,tau_mom_err,tau_col,tau_col_err,relation_fit,"
               "relation_fit_err,relation_col,relation_col_err,relation_mom,relation_mom_err,"
               "chapter_alpha,chapter_alpha_err,chapter_df,chapter_df_err,chapter_tau,"
               "chapter_tau_err,chapter_relation,fit_ell_min,fit_ell_max\n");
    for (size_t i = 0; i < c->nser; i++) {
        const series *s = &c->ser[i];
        const chapter *ch = fs_an_chapter_for(s->model, s->variant);
        fprintf(f, "%s,%s,%s,%lld,%d,%zu,%zu", s->model, s->variant, fs_an_init_label(s->init), (long long)s->L,
                s->D, s->ng, s->nruns);
        csv_num(f, s->alpha);
        csv_num(f, s->alpha_err);
        csv_num(f, s->df);
        csv_num(f, s->df_err);
        csv_num(f, s->alpha_s);
        csv_num(f, s->alpha_s_err);
        csv_num(f, s->ts_ok ? s->tsfit.c1 : NAN);
        csv_num(f, s->ts_ok ? s->tsfit.c1_err : NAN);
        csv_num(f, s->ts_ok ? s->tsfit.c0 : NAN);
        csv_num(f, s->ts_ok ? s->tsfit.c0_err : NAN);
        csv_num(f, s->tau_inf);
        csv_num(f, s->tau_inf_err);
        csv_num(f, s->beta);
        csv_num(f, s->beta_err);
        csv_num(f, s->tau_mom);
        csv_num(f, s->tau_mom_err);
        csv_num(f, s->col.tau);
        csv_num(f, s->col.tau_err);
        csv_num(f, s->rel_fit);
        csv_num(f, s->rel_fit_err);
        csv_num(f, s->rel_col);
        csv_num(f, s->rel_col_err);
        csv_num(f, s->beta);   /* d_f (2 - tau_mom) = beta by construction */
        csv_num(f, s->beta_err);
        csv_num(f, ch ? ch->alpha : NAN);
        csv_num(f, ch ? ch->alpha_err : NAN);
        csv_num(f, ch ? ch->df : NAN);
        csv_num(f, ch ? ch->df_err : NAN);
        csv_num(f, ch ? ch->tau : NAN);
        csv_num(f, ch ? ch->tau_err : NAN);
        csv_num(f, ch ? ch->rel : NAN);
        fprintf(f, ",%lld,%lld\n", (long long)s->fit_lo, (long long)s->fit_hi);
    }
    if ((st = fs_an_close_out(f, c->o->out, "summary.csv", e)))
        return st;

    if (!(f = fs_an_open_out(c->o->out, "groups.csv", e, &st)))
        return st;
    fprintf(f, "model,variant,init,ell,runs,L,N,h0,h_inf_over_h0,h_inf_over_h0_err,h_steady_over_h0,"
               "h_steady_over_h0_err,t_s,t_s_err,h_init_over_h0,tau,tau_err,dust_m_lo,dust_m_hi,"
               "m_peak,mean_mass,mean_mass_err,dir\n");
    for (size_t i = 0; i < c->ngroups; i++) {
        const group *g = &c->groups[i];
        const fs_an_run *r = &c->runs[g->run[0]];
        /* N: the run with the lowest seed's (runs.csv has every run's) */
        fprintf(f, "%s,%s,%s,%lld,%zu,%lld,%lld", g->model, g->variant, fs_an_init_label(g->init),
                (long long)g->ell, g->nrun, (long long)g->L, (long long)r->N);
        csv_num(f, g->h0);
        csv_num(f, g->rel);
        csv_num(f, g->rel_err);
        csv_num(f, g->srel);
        csv_num(f, g->srel_err);
        csv_num(f, g->ts);
        csv_num(f, g->ts_err);
        csv_num(f, g->hinit_rel);
        csv_num(f, g->tau_ok ? g->tau.tau : NAN);
        csv_num(f, g->tau_ok ? g->tau.tau_err : NAN);
        csv_num(f, g->tau.m_lo);
        csv_num(f, g->tau.m_hi);
        csv_num(f, g->tau.m_peak);
        csv_num(f, g->mbar);
        csv_num(f, g->mbar_err);
        fprintf(f, ",groups/%s\n", g->name);
    }
    return fs_an_close_out(f, c->o->out, "groups.csv", e);
}

static void md_fig(FILE *f, const ctx *c, const char *name, const char *caption)
{
    fprintf(f, "![%s](figures/%s.png)\n\n*%s.* Script `figures/%s.gp`, data `figures/%s.dat`, "
               "vector image `figures/%s.svg`%s.\n\n",
            caption, name, caption, name, name, name, c->gnuplot_found ? "" : " (made when gnuplot runs)");
}

fs_status fs_an_write_report(ctx *c, fs_error *e)
{
    fs_status st;
    FILE *f = fs_an_open_out(c->o->out, "report.md", e, &st);
    if (!f)
        return st;
    fprintf(f, "# fragsed analysis report\n\n");
    fprintf(f, "%zu run directories in %zu groups (model, variant, init, L, ℓ) and %zu series "
               "(model, variant, init, L). Runs of different L are never pooled: h∞/h0 at fixed ℓ "
               "depends on L through finite-size effects.\n\n", c->nruns, c->ngroups, c->nser);
    if (c->nskipped) {
        fprintf(f, "Skipped (bad or incomplete, `--skip-bad`):\n\n");
        for (size_t i = 0; i < c->nskipped; i++)
            fprintf(f, "- %s\n", c->skipped[i]);
        fprintf(f, "\n");
    }
    if (!c->gnuplot_found)
        fprintf(f, "> **gnuplot was %s**, so the figures below are not drawn yet. Their data and "
                   "scripts are in `figures/`; install gnuplot (Debian: `apt-get install gnuplot-nox`) and "
                   "run `cd figures && for s in *.gp; do gnuplot \"$s\"; done` to make the PNG and SVG files.\n\n",
                c->o->gnuplot ? "not found" : "not run (--no-gnuplot)");
    else if (c->gnuplot_failed)
        fprintf(f, "> gnuplot failed on at least one figure: %s\n\n", c->gnuplot_msg);

    fprintf(f, "## Exponents: this project and the chapter (MODEL.md §9)\n\n");
    fprintf(f, "| series | L | runs | ℓ values | α | d_f = D − α | τ_fit (ℓ→∞) | τ_mom | τ_col | "
               "d_f(2 − τ_fit) | d_f(2 − τ_col) | β = d_f(2 − τ_mom) |\n");
    fprintf(f, "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    char a[64], b[64], t1[64], t2[64], t3[64], r1[64], r2[64], r3[64];
    for (size_t i = 0; i < c->nser; i++) {
        const series *s = &c->ser[i];
        fmt_pm(a, sizeof a, s->alpha, s->alpha_err);
        fmt_pm(b, sizeof b, s->df, s->df_err);
        fmt_pm(t1, sizeof t1, s->tau_inf, s->tau_inf_err);
        fmt_pm(t2, sizeof t2, s->tau_mom, s->tau_mom_err);
        fmt_pm(t3, sizeof t3, s->col.tau, s->col.tau_err);
        fmt_pm(r1, sizeof r1, s->rel_fit, s->rel_fit_err);
        fmt_pm(r2, sizeof r2, s->rel_col, s->rel_col_err);
        fmt_pm(r3, sizeof r3, s->beta, s->beta_err);
        fprintf(f, "| %s | %lld | %zu | ", s->name, (long long)s->L, s->nruns);
        for (size_t k = 0; k < s->ng; k++) {
            int64_t l = c->groups[s->g[k]].ell;
            /* ell left out of the fits (--ell-min/--ell-max) in parentheses */
            fprintf(f, fs_an_in_fit_range(c->o, l) ? "%s%lld" : "%s(%lld)", k ? ", " : "", (long long)l);
        }
        fprintf(f, " | %s | %s | %s | %s | %s | %s | %s | %s |\n", a, b, t1, t2, t3, r1, r2, r3);
        const chapter *ch = fs_an_chapter_for(s->model, s->variant);
        if (ch) {
            fmt_pm(a, sizeof a, ch->alpha, ch->alpha_err);
            fmt_pm(b, sizeof b, ch->df, ch->df_err);
            fmt_pm(t1, sizeof t1, ch->tau, ch->tau_err);
            fprintf(f, "| *chapter: %s %s* | | | | %s | %s | %s | | | %s | | |\n", ch->model, ch->variant, a, b,
                    t1, isfinite(ch->rel) ? (snprintf(r1, sizeof r1, "%.2f", ch->rel), r1) : "(relation fails)");
        }
    }
    fprintf(f, "\nErrors are one standard error. α and d_f come from the weighted log–log fit of "
               "h∞/h0 versus ℓ, the weights from the scatter of h∞ between seeds (the fit error when a "
               "group has one seed). τ_fit is the power-law fit of the dust range of f(m) at each ℓ, "
               "extrapolated linearly in 1/ℓ. τ_mom = 2 − β/d_f with m̄ ∝ ℓ^β. τ_col is the τ that best "
               "collapses m^τ f(m) versus m/ℓ^(d_f). The chapter's τ is the ℓ→∞ extrapolation "
               "(off-lattice 3D) or its Table 1 value. See `docs/analysis.md` for the rules.\n\n");
    if (c->o->ell_min > 0 || c->o->ell_max > 0) {
        char rng[128];
        if (c->o->ell_min > 0 && c->o->ell_max > 0)
            snprintf(rng, sizeof rng, "%lld ≤ ℓ ≤ %lld", (long long)c->o->ell_min, (long long)c->o->ell_max);
        else if (c->o->ell_min > 0)
            snprintf(rng, sizeof rng, "ℓ ≥ %lld", (long long)c->o->ell_min);
        else
            snprintf(rng, sizeof rng, "ℓ ≤ %lld", (long long)c->o->ell_max);
        fprintf(f, "Fits over ℓ (α, t_s, β, τ extrapolation, collapse) use only %s "
                   "(--ell-min/--ell-max); values of ℓ left out are in parentheses.\n\n", rng);
    }
    fprintf(f, "Dust range rule: bins with centre m from %g up to %s.\n\n", c->o->dust.m_min,
            c->o->dust.m_max > 0 ? "the given --dust-max" : "--dust-frac × the position of the maximum of m² f(m) (the chunk peak / cutoff)");
    if (c->o->dust.m_max > 0)
        fprintf(f, "(--dust-max = %g)\n\n", c->o->dust.m_max);
    else
        fprintf(f, "(--dust-frac = %g)\n\n", c->o->dust.frac);

    for (size_t i = 0; i < c->nser; i++) {
        const series *s = &c->ser[i];
        char name[300];
        fprintf(f, "## %s\n\n", s->name);
        if (s->notes[0])
            fprintf(f, "Notes: %s\n\n", s->notes);
        fprintf(f, "| L | ℓ | N | runs | h∞/h0 (fit) | h/h0 (steady mean) | t_s | τ(ℓ) | dust range | m̄ |\n");
        fprintf(f, "|---|---|---|---|---|---|---|---|---|---|\n");
        for (size_t k = 0; k < s->ng; k++) {
            const group *g = &c->groups[s->g[k]];
            fmt_pm(a, sizeof a, g->rel, g->rel_err);
            fmt_pm(b, sizeof b, g->srel, g->srel_err);
            fmt_pm(t1, sizeof t1, g->ts, g->ts_err);
            fmt_pm(t2, sizeof t2, g->tau_ok ? g->tau.tau : NAN, g->tau.tau_err);
            fmt_pm(t3, sizeof t3, g->mbar, g->mbar_err);
            if (g->N_min == g->N_max)
                fprintf(f, "| %lld | %lld | %lld | %zu | %s | %s | %s | %s | ", (long long)g->L, (long long)g->ell,
                        (long long)g->N_min, g->nrun, a, b, t1, t2);
            else
                fprintf(f, "| %lld | %lld | %lld–%lld | %zu | %s | %s | %s | %s | ", (long long)g->L,
                        (long long)g->ell, (long long)g->N_min, (long long)g->N_max, g->nrun, a, b, t1, t2);
            if (g->tau_ok)
                fprintf(f, "%g–%g (%zu bins) | %s |\n", g->tau.m_lo, g->tau.m_hi, g->tau.nbins, t3);
            else
                fprintf(f, "%s | %s |\n", g->tau_note, t3);
        }
        fprintf(f, "\n");
        if (s->ts_ok)
            fprintf(f, "t_s = (%.4g ± %.3g) + (%.4g ± %.3g) ℓ.\n\n", s->tsfit.c0, s->tsfit.c0_err,
                    s->tsfit.c1, s->tsfit.c1_err);
        if (s->alphas_ok)
            fprintf(f, "Check: α from the steady-state mean heights = %.4f ± %.4f.\n\n", s->alpha_s,
                    s->alpha_s_err);
        snprintf(name, sizeof name, "ht_%s", s->name);
        if (s->fig_ht)
            md_fig(f, c, name, "h(t) for each ℓ (points: mean over seeds) with the fitted relaxation");
        snprintf(name, sizeof name, "hinf_%s", s->name);
        if (s->fig_hinf)
            md_fig(f, c, name, "h∞/h0 versus ℓ (log–log) with the fit; inset: t_s versus ℓ with a linear fit");
        snprintf(name, sizeof name, "fm_%s", s->name);
        if (s->fig_fm)
            md_fig(f, c, name, "fragment-size distribution f(m), logarithmic bins");
        snprintf(name, sizeof name, "collapse_%s", s->name);
        if (s->fig_col)
            md_fig(f, c, name, "data collapse m^τ f(m) versus m/ℓ^(d_f), τ = τ_col (τ_fit∞ when there is no τ_col)");
        snprintf(name, sizeof name, "tau_%s", s->name);
        if (s->fig_tau)
            md_fig(f, c, name, "τ(ℓ) versus 1/ℓ with the linear extrapolation and the other estimators");
        for (size_t k = 0; k < s->ng; k++) {
            const group *g = &c->groups[s->g[k]];
            if (g->snap_first[0] || g->snap_last[0]) {
                fprintf(f, "Snapshots, ℓ = %lld (seed %lld):", (long long)g->ell,
                        (long long)c->runs[g->run[0]].seed);
                if (g->snap_first[0])
                    fprintf(f, " first ![first](%s)", g->snap_first);
                if (g->snap_last[0])
                    fprintf(f, " last ![last](%s)", g->snap_last);
                fprintf(f, "\n\n");
            }
        }
    }
    /* dense versus needle */
    int any = 0;
    for (size_t i = 0; i < c->ngroups; i++) {
        const group *g = &c->groups[i];
        if (strcmp(g->init, "dense"))
            continue;
        for (size_t j = 0; j < c->ngroups; j++) {
            const group *h = &c->groups[j];
            if (strcmp(h->init, "needle") || strcmp(h->model, g->model) || strcmp(h->variant, g->variant) ||
                h->L != g->L || h->ell != g->ell)
                continue;
            if (!any)
                fprintf(f, "## dense versus needle\n\n");
            any = 1;
            char name[300];
            snprintf(name, sizeof name, "ht_dense_needle_%s_%s_L%lld_ell%lld", g->model, g->variant,
                     (long long)g->L, (long long)g->ell);
            fs_an_sanitize(name);
            fmt_pm(a, sizeof a, g->rel, g->rel_err);
            fmt_pm(b, sizeof b, h->rel, h->rel_err);
            fprintf(f, "%s %s, L = %lld, ℓ = %lld: h∞/h0 = %s (dense) and %s (needle).\n\n", g->model,
                    g->variant, (long long)g->L, (long long)g->ell, a, b);
            md_fig(f, c, name, "h(t) from a dense and from a needle start");
        }
    }
    fprintf(f, "## Files\n\n"
               "- `summary.csv`: one row per series (model, variant, init, L): exponents with errors and the chapter's values.\n"
               "- `groups.csv`: one row per group (model, variant, init, L, ℓ): h∞/h0, t_s, τ(ℓ), m̄.\n"
               "- `groups/NAME/`: `h.csv` (seed-averaged h(t) and the fit), `fit.csv` (fit parameters), "
               "`runs.csv` (each seed), `fragments.csv` (pooled histogram), `fm.csv` (logarithmic bins), snapshots.\n"
               "- `figures/`: for each figure a `.gp` script, its `.dat` data and (with gnuplot) `.png` and `.svg`.\n");
    return fs_an_close_out(f, c->o->out, "report.md", e);
}
