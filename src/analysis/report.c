/* report.c: the tables of a report: summary.csv (headline numbers first),
 * groups.csv, and per group h.csv, fit.csv, runs.csv, fragments.csv, fm.csv. */
#include "an_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void csv_num(FILE *f, double v) { fprintf(f, ",%.10g", v); }

/* A text field: commas would split it, so they become semicolons. */
static void csv_text(FILE *f, const char *s)
{
    fputc(',', f);
    for (; *s; s++)
        fputc(*s == ',' || *s == '\n' ? ';' : *s, f);
}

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
                g->pooled_ok && g->t[i] >= (double)g->fit_from
                    ? fs_an_relax_eval(&g->pooled, g->t[i])
                    : NAN);
    if ((st = fs_an_close_out(f, dir, "h.csv", e)))
        return st;

    if (!(f = fs_an_open_out(dir, "fit.csv", e, &st)))
        return st;
    fprintf(f, "quantity,value,error,note\n");
    fprintf(f, "h_inf,%.10g,%.10g,fit of the seed-averaged h(t)\n",
            g->pooled_ok ? g->pooled.hinf : NAN, g->pooled_ok ? g->pooled.hinf_err : NAN);
    fprintf(f, "h_init,%.10g,%.10g,fit of the seed-averaged h(t)\n",
            g->pooled_ok ? g->pooled.hinit : NAN, g->pooled_ok ? g->pooled.hinit_err : NAN);
    fprintf(f, "t_s,%.10g,%.10g,fit of the seed-averaged h(t)\n", g->pooled_ok ? g->pooled.ts : NAN,
            g->pooled_ok ? g->pooled.ts_err : NAN);
    fprintf(f, "fit_from,%lld,0,first cycle of the h(t) fits\n", (long long)g->fit_from);
    fprintf(f, "h0,%.10g,0,N v / L^(D-1)\n", g->h0);
    fprintf(f, "h_inf/h0,%.10g,%.10g,mean of the seeds' fits; error: scatter between seeds\n",
            g->rel, g->rel_err);
    fprintf(f, "t_s_seeds,%.10g,%.10g,mean of the seeds' fits; error: scatter between seeds\n",
            g->ts, g->ts_err);
    fprintf(f, "h_steady/h0,%.10g,%.10g,mean h over t >= steady-from\n", g->srel, g->srel_err);
    fprintf(f, "mean_mass,%.10g,%.10g,mean fragment mass over the steady state\n", g->mbar,
            g->mbar_err);
    if (g->tau_ok) {
        fprintf(f, "tau,%.10g,%.10g,power-law fit over m = %g..%g (peak of m^2 f at %g)\n",
                g->tau.tau, g->tau.tau_err, g->tau.m_lo, g->tau.m_hi, g->tau.m_peak);
    } else {
        fprintf(f, "tau,nan,nan");
        csv_text(f, g->tau_note);
        fputc('\n', f);
    }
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

/* Words for the verdicts of a series: NAME_far (> 2 sigma from the chapter)
 * NAME_few (fewer than three ell), NAME_two_points (an extrapolation
 * through two points) and NAME_against_trend (an extrapolation against the
 * trend of its local values), space separated. */
static void csv_flags(FILE *f, const series *s)
{
    const headline *h[4] = {&s->h_alpha, &s->h_df, &s->h_tau, &s->h_rel};
    const char *nm[4] = {"alpha", "d_f", "tau", "relation"};
    int any = 0;
    fputc(',', f);
    for (int k = 0; k < 4; k++) {
        if (h[k]->verdict.far)
            fprintf(f, "%s%s_far", any++ ? " " : "", nm[k]);
        if (h[k]->verdict.few)
            fprintf(f, "%s%s_few", any++ ? " " : "", nm[k]);
        if (h[k]->two)
            fprintf(f, "%s%s_two_points", any++ ? " " : "", nm[k]);
        if (h[k]->trend)
            fprintf(f, "%s%s_against_trend", any++ ? " " : "", nm[k]);
    }
}

/* The headline columns, then every other estimator, labelled. */
static void summary_row(FILE *f, const series *s, const chapter *ch)
{
    fprintf(f, "%s,%s,%s,%lld,%d", s->model, s->variant, fs_an_init_label(s->init), (long long)s->L,
            s->D);
    const headline *h[4] = {&s->h_alpha, &s->h_df, &s->h_tau, &s->h_rel};
    for (int k = 0; k < 4; k++) {
        csv_num(f, h[k]->v);
        csv_num(f, h[k]->err);
    }
    for (int k = 0; k < 4; k++)
        csv_num(f, h[k]->verdict.z);
    fprintf(f, ",%d,%d", s->h_alpha.n_ell, s->h_tau.n_ell);
    csv_flags(f, s);
    csv_text(f, s->h_alpha.source);
    csv_text(f, s->h_tau.source);
    fprintf(f, ",%zu,%zu", s->ng, s->nruns);
    const double v[] = {
        s->alpha,
        s->alpha_err,
        s->df,
        s->df_err,
        s->alpha_s,
        s->alpha_s_err,
        s->ts_ok ? s->tsfit.c1 : NAN,
        s->ts_ok ? s->tsfit.c1_err : NAN,
        s->ts_ok ? s->tsfit.c0 : NAN,
        s->ts_ok ? s->tsfit.c0_err : NAN,
        s->tau_inf,
        s->tau_inf_err,
        s->beta,
        s->beta_err,
        s->tau_mom,
        s->tau_mom_err,
        s->col.tau,
        s->col.tau_err,
        s->rel_fit,
        s->rel_fit_err,
        s->rel_col,
        s->rel_col_err,
        s->beta,
        s->beta_err, /* d_f (2 - tau_mom) = beta by construction */
        s->cr_ok ? s->crfit.c1 : NAN,
        s->cr_ok ? s->crfit.c1_err : NAN,
        s->x_alpha.value,
        s->x_alpha.value_err,
        s->x_beta.value,
        s->x_beta.value_err,
        s->x_taumom.value,
        s->x_taumom.value_err,
        s->x_taufit.value,
        s->x_taufit.value_err,
        ch ? ch->alpha : NAN,
        ch ? ch->alpha_err : NAN,
        ch ? ch->df : NAN,
        ch ? ch->df_err : NAN,
        ch ? ch->tau : NAN,
        ch ? ch->tau_err : NAN,
        ch ? ch->rel : NAN,
    };
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++)
        csv_num(f, v[k]);
    fprintf(f, ",%zu,%lld,%lld\n", s->nloc, (long long)s->fit_lo, (long long)s->fit_hi);
}

fs_status fs_an_write_summary(ctx *c, fs_error *e)
{
    fs_status st;
    FILE *f = fs_an_open_out(c->o->out, "summary.csv", e, &st);
    if (!f)
        return st;
    fprintf(f,
            "model,variant,init,L,D,alpha,alpha_err,d_f,d_f_err,tau,tau_err,relation,relation_err,"
            "alpha_sigma,d_f_sigma,tau_sigma,relation_sigma,alpha_n_ell,tau_n_ell,flags,"
            "alpha_source,tau_source,n_ell,n_runs,"
            "alpha_fit,alpha_fit_err,df_fit,df_fit_err,alpha_steady,"
            "alpha_steady_err,ts_slope,ts_slope_err,ts_intercept,ts_intercept_err,tau_inf,"
            "tau_inf_err,beta,beta_err,tau_mom,tau_mom_err,tau_col,tau_col_err,relation_fit,"
            "relation_fit_err,relation_col,relation_col_err,relation_mom,relation_mom_err,"
            "alpha_chapter_range,alpha_chapter_range_err,alpha_local_inf,alpha_local_inf_err,"
            "beta_local_inf,beta_local_inf_err,tau_mom_local_inf,tau_mom_local_inf_err,"
            "tau_fit_local_inf,tau_fit_local_inf_err,"
            "chapter_alpha,chapter_alpha_err,chapter_df,chapter_df_err,chapter_tau,"
            "chapter_tau_err,chapter_relation,n_local,fit_ell_min,fit_ell_max\n");
    for (size_t i = 0; i < c->nser; i++)
        summary_row(f, &c->ser[i], fs_an_chapter_for(c->ser[i].model, c->ser[i].variant));
    if ((st = fs_an_close_out(f, c->o->out, "summary.csv", e)))
        return st;

    if (!(f = fs_an_open_out(c->o->out, "groups.csv", e, &st)))
        return st;
    fprintf(f,
            "model,variant,init,ell,runs,L,N,h0,h_inf_over_h0,h_inf_over_h0_err,h_steady_over_h0,"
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
