/* report_md.c: report.md.  The warnings of the analysis (when there are
 * any) and the headline numbers with their verdicts first, then every other
 * estimator labelled as such, per series the local exponents, the groups and
 * the figures, and at the end the provenance (version, commit, command line,
 * runs, seeds, T, steady window). */
#include "an_internal.h"
#include "fs_version.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void fmt_pm(char *buf, size_t n, double v, double err)
{
    if (!isfinite(v))
        snprintf(buf, n, "—");
    else if (!isfinite(err))
        snprintf(buf, n, "%.4f", v);
    else
        snprintf(buf, n, "%.4f ± %.4f", v, err);
}

static void md_fig(FILE *f, const ctx *c, const char *name, const char *caption)
{
    fprintf(f,
            "![%s](figures/%s.png)\n\n*%s.* Script `figures/%s.gp`, data `figures/%s.dat`, "
            "vector image `figures/%s.svg`%s.\n\n",
            caption, name, caption, name, name, name,
            c->gnuplot_found ? "" : " (made when gnuplot runs)");
}

static void md_head(FILE *f, const ctx *c)
{
    fprintf(f, "# fragsed analysis report\n\n");
    fprintf(f,
            "%zu run directories in %zu groups (model, variant, init, L, ℓ) and %zu series "
            "(model, variant, init, L). Runs of different L are never pooled: h∞/h0 at fixed ℓ "
            "depends on L through finite-size effects.\n\n",
            c->nruns, c->ngroups, c->nser);
    if (c->nskipped) {
        fprintf(f, "Skipped (bad or incomplete, `--skip-bad`):\n\n");
        for (size_t i = 0; i < c->nskipped; i++)
            fprintf(f, "- %s\n", c->skipped[i]);
        fprintf(f, "\n");
    }
    if (!c->gnuplot_found)
        fprintf(f,
                "> **gnuplot was %s**, so the figures below are not drawn yet. Their data and "
                "scripts are in `figures/`; install gnuplot (Debian: `apt-get install "
                "gnuplot-nox`) and "
                "run `cd figures && for s in *.gp; do gnuplot \"$s\"; done` to make the PNG and "
                "SVG files.\n\n",
                c->o->gnuplot ? "not found" : "not run (--no-gnuplot)");
    else if (c->gnuplot_failed)
        fprintf(f, "> gnuplot failed on at least one figure: %s\n\n", c->gnuplot_msg);
}

/* The warnings of the analysis (also given on stderr), when there are any. */
static void md_warnings(FILE *f, const ctx *c)
{
    if (!c->warn || !c->warn->n)
        return;
    fprintf(f, "## Warnings\n\n");
    for (size_t i = 0; i < c->warn->n; i++)
        fprintf(f, "- %s\n", c->warn->msg[i]);
    fprintf(f, "\n");
}

/* One row of the headline table: the number, the chapter's, the verdict and
 * where the number comes from. */
static void md_headline_row(FILE *f, const series *s, const char *what, const headline *h,
                            double ch, double ch_err)
{
    char v[200], cv[64];
    fmt_pm(v, sizeof v, h->v, h->err);
    if (!isfinite(h->v))
        snprintf(v, sizeof v, "%s", h->source);
    if (!isfinite(ch))
        snprintf(cv, sizeof cv, "—");
    else
        fmt_pm(cv, sizeof cv, ch, ch_err > 0 ? ch_err : NAN);
    fprintf(f, "| %s | %s | %s | %s | %s | %s |\n", s->name, what, v, cv, h->verdict.text,
            isfinite(h->v) ? h->source : "");
}

static void md_headlines(FILE *f, const ctx *c)
{
    fprintf(f, "## Headline numbers and the chapter (docs/model.md §13)\n\n");
    fprintf(f, "| series | quantity | this project | chapter | verdict | from |\n");
    fprintf(f, "|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < c->nser; i++) {
        const series *s = &c->ser[i];
        const chapter *ch = fs_an_chapter_for(s->model, s->variant);
        md_headline_row(f, s, "α", &s->h_alpha, ch ? ch->alpha : NAN, ch ? ch->alpha_err : NAN);
        md_headline_row(f, s, "d_f = D − α", &s->h_df, ch ? ch->df : NAN, ch ? ch->df_err : NAN);
        md_headline_row(f, s, "τ", &s->h_tau, ch ? ch->tau : NAN, ch ? ch->tau_err : NAN);
        md_headline_row(f, s, "d_f (2 − τ)", &s->h_rel, ch ? ch->rel : NAN, 0);
    }
    fprintf(
        f,
        "\nThe rule (docs/analysis.md, \"The headline numbers\"): α is the fit over the chapter's "
        "own ℓ range where the chapter states one and the series covers it (3D off-lattice ℓ = "
        "4–32, "
        "3D lattice ℓ = 8–16), else the local α between successive ℓ extrapolated linearly in 1/ℓ "
        "to ℓ → ∞; τ is the local τ_mom = 2 − β/d_f extrapolated the same way (the chapter's τ are "
        "ℓ → ∞ limits), else τ_fit(ℓ) extrapolated when the dust range exists at three ℓ or more. "
        "The verdict is the distance from the chapter in combined standard deviations; the "
        "chapter states the relation without an error. Errors are one standard error.\n\n");
}

/* The ell values of a series, those left out of the fits in parentheses. */
static void md_ells(FILE *f, const ctx *c, const series *s)
{
    for (size_t k = 0; k < s->ng; k++) {
        int64_t l = c->groups[s->g[k]].ell;
        fprintf(f, fs_an_in_fit_range(c->o, l) ? "%s%lld" : "%s(%lld)", k ? ", " : "",
                (long long)l);
    }
}

static void md_estimators(FILE *f, const ctx *c)
{
    fprintf(f, "## Every estimator, labelled\n\n");
    fprintf(
        f,
        "| series | L | runs | ℓ values | α (fit, all ℓ) | α (chapter's range) | α (local, ℓ→∞) | "
        "τ_fit (ℓ→∞) | τ_mom (fit) | τ_mom (local, ℓ→∞) | τ_col | d_f(2 − τ_fit) | d_f(2 − τ_col) "
        "| "
        "β = d_f(2 − τ_mom) | β (local, ℓ→∞) |\n");
    fprintf(f, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    char v[11][64];
    for (size_t i = 0; i < c->nser; i++) {
        const series *s = &c->ser[i];
        fmt_pm(v[0], 64, s->alpha, s->alpha_err);
        fmt_pm(v[1], 64, s->cr_ok ? s->crfit.c1 : NAN, s->crfit.c1_err);
        fmt_pm(v[2], 64, s->x_alpha.value, s->x_alpha.value_err);
        fmt_pm(v[3], 64, s->x_taufit.value, s->x_taufit.value_err);
        fmt_pm(v[4], 64, s->tau_mom, s->tau_mom_err);
        fmt_pm(v[5], 64, s->x_taumom.value, s->x_taumom.value_err);
        fmt_pm(v[6], 64, s->col.tau, s->col.tau_err);
        fmt_pm(v[7], 64, s->rel_fit, s->rel_fit_err);
        fmt_pm(v[8], 64, s->rel_col, s->rel_col_err);
        fmt_pm(v[9], 64, s->beta, s->beta_err);
        fmt_pm(v[10], 64, s->x_beta.value, s->x_beta.value_err);
        fprintf(f, "| %s | %lld | %zu | ", s->name, (long long)s->L, s->nruns);
        md_ells(f, c, s);
        for (int k = 0; k < 11; k++)
            fprintf(f, " | %s", v[k]);
        fprintf(f, " |\n");
    }
    fprintf(
        f,
        "\nα (fit, all ℓ) and β come from weighted log–log fits over every ℓ of the fit range, the "
        "weights from the scatter between seeds. τ_fit is the power-law fit of the dust range of "
        "f(m) at each ℓ; τ_mom (fit) = 2 − β/d_f with the fitted β and d_f; τ_col is the τ that "
        "best "
        "collapses m^τ f(m) versus m/ℓ^(d_f). A straight line through a curved function gives "
        "the slope of its middle, not the ℓ → ∞ answer: the local exponents below show the "
        "curvature. The extrapolations (ℓ→∞) are linear in 1/ℓ: with three points or more a "
        "weighted fit whose covariance is scaled by χ²/dof when that exceeds 1; with two a line "
        "through them, its error propagated only. See `docs/analysis.md` for the rules.\n\n");
    if (c->o->ell_min > 0 || c->o->ell_max > 0) {
        char rng[128];
        if (c->o->ell_min > 0 && c->o->ell_max > 0)
            snprintf(rng, sizeof rng, "%lld ≤ ℓ ≤ %lld", (long long)c->o->ell_min,
                     (long long)c->o->ell_max);
        else if (c->o->ell_min > 0)
            snprintf(rng, sizeof rng, "ℓ ≥ %lld", (long long)c->o->ell_min);
        else
            snprintf(rng, sizeof rng, "ℓ ≤ %lld", (long long)c->o->ell_max);
        fprintf(f,
                "Fits over ℓ (α, t_s, β, local exponents, τ extrapolation, collapse) use only %s "
                "(--ell-min/--ell-max); values of ℓ left out are in parentheses. The fit over the "
                "chapter's range uses that range.\n\n",
                rng);
    }
    fprintf(f, "Dust range rule: bins with centre m from %g up to %s", c->o->dust.m_min,
            c->o->dust.m_max > 0
                ? "the given --dust-max"
                : "--dust-frac × the position of the maximum of m² f(m) (the chunk peak / cutoff)");
    if (c->o->dust.m_max > 0)
        fprintf(f, " (--dust-max = %g).\n\n", c->o->dust.m_max);
    else
        fprintf(f, " (--dust-frac = %g).\n\n", c->o->dust.frac);
}

static void md_extrap_row(FILE *f, const char *what, const fs_an_extrap *x)
{
    char v[64];
    fmt_pm(v, sizeof v, x->value, x->value_err);
    if (x->kind == FS_AN_X_FIT) {
        fprintf(f, "| %s | %s | weighted fit of %zu local values, χ²/dof = %.2f", what, v, x->n,
                x->chi2_dof);
        if (x->against_trend) {
            char last[64];
            fmt_pm(last, sizeof last, x->last, x->last_err);
            fprintf(f,
                    "; **against the trend**: the local values move one way at every step, the "
                    "extrapolation lies the other side of the last one (%s), so y∞ + c/ℓ does "
                    "not follow their approach",
                    last);
        }
        fputs(" |\n", f);
    } else if (x->kind == FS_AN_X_TWO)
        fprintf(f,
                "| %s | %s | a line through two points: error propagated only, nothing to check it "
                "against |\n",
                what, v);
    else
        fprintf(f, "| %s | — | %s |\n", what,
                x->kind == FS_AN_X_ONE ? "only two ℓ: no extrapolation" : "only one ℓ");
}

static void md_local(FILE *f, const series *s)
{
    if (s->nloc == 0) {
        fprintf(f, "Local exponents: only one ℓ.\n\n");
        return;
    }
    fprintf(
        f,
        "Local exponents between successive ℓ (errors propagated from the per-ℓ errors, which are "
        "the scatter between seeds; β and α treated as independent):\n\n");
    fprintf(
        f,
        "| ℓ | ℓ_mid | α_local | β_local | d_f,local | τ_mom,local |\n|---|---|---|---|---|---|\n");
    char a[64], b[64], t[64];
    for (size_t k = 0; k < s->nloc; k++) {
        const local_exp *q = &s->loc[k];
        fmt_pm(a, sizeof a, q->alpha, q->alpha_err);
        fmt_pm(b, sizeof b, q->beta, q->beta_err);
        fmt_pm(t, sizeof t, q->tau_mom, q->tau_mom_err);
        fprintf(f, "| %lld→%lld | %.3g | %s | %s | %.4f | %s |\n", (long long)q->ell1,
                (long long)q->ell2, q->ell_mid, a, b, q->df, t);
    }
    fprintf(f, "\n| ℓ → ∞ (linear in 1/ℓ_mid) | value | how |\n|---|---|---|\n");
    md_extrap_row(f, "α", &s->x_alpha);
    md_extrap_row(f, "β", &s->x_beta);
    md_extrap_row(f, "τ_mom", &s->x_taumom);
    md_extrap_row(f, "τ_fit (at each ℓ)", &s->x_taufit);
    fprintf(f, "\n");
}

static void md_groups(FILE *f, const ctx *c, const series *s)
{
    fprintf(f, "| L | ℓ | N | runs | h∞/h0 (fit) | h/h0 (steady mean) | t_s (cycles) | τ(ℓ) | dust "
               "range | m̄ |\n");
    fprintf(f, "|---|---|---|---|---|---|---|---|---|---|\n");
    char a[64], b[64], t1[96], t2[64], t3[64], n[64];
    for (size_t k = 0; k < s->ng; k++) {
        const group *g = &c->groups[s->g[k]];
        fmt_pm(a, sizeof a, g->rel, g->rel_err);
        fmt_pm(b, sizeof b, g->srel, g->srel_err);
        fs_an_fmt_ts(t1, sizeof t1, g->ts, g->ts_err);
        fmt_pm(t2, sizeof t2, g->tau_ok ? g->tau.tau : NAN, g->tau.tau_err);
        fmt_pm(t3, sizeof t3, g->mbar, g->mbar_err);
        if (g->N_min == g->N_max)
            snprintf(n, sizeof n, "%lld", (long long)g->N_min);
        else
            snprintf(n, sizeof n, "%lld–%lld", (long long)g->N_min, (long long)g->N_max);
        fprintf(f, "| %lld | %lld | %s | %zu | %s | %s | %s | %s | ", (long long)g->L,
                (long long)g->ell, n, g->nrun, a, b, t1, t2);
        if (g->tau_ok)
            fprintf(f, "%g..%.3g (%zu bins) | %s |\n", g->tau.m_lo, g->tau.m_hi, g->tau.nbins, t3);
        else
            fprintf(f, "%s | %s |\n", g->tau_note, t3);
    }
    fprintf(f, "\n");
    if (s->ts_ok)
        fprintf(f, "t_s = (%.4g ± %.3g) + (%.4g ± %.3g) ℓ cycles (resolved t_s only).\n\n",
                s->tsfit.c0, s->tsfit.c0_err, s->tsfit.c1, s->tsfit.c1_err);
    else
        fprintf(f, "t_s(ℓ): no line (fewer than two ℓ with a resolved t_s).\n\n");
    if (s->alphas_ok)
        fprintf(f, "Check: α from the steady-state mean heights = %.4f ± %.4f.\n\n", s->alpha_s,
                s->alpha_s_err);
}

static void md_series_figs(FILE *f, const ctx *c, const series *s)
{
    static const char *pre[] = {"ht", "hinf", "local", "fm", "collapse", "tau"};
    static const char *cap[] = {
        "h(t) for each ℓ (points: mean over seeds; t in cycles, h in particle diameters d) with "
        "the fitted relaxation; with a dense series the needle starts at the same L, where there "
        "are any (open symbols, dashed)",
        "h∞/h0 versus ℓ (log–log) with the fit over the fitted ℓ and the chapter's slope (dashed); "
        "points not in the fit grey; inset: the resolved t_s versus ℓ with its line (unresolved "
        "t_s left out and named)",
        "local α, β and τ_mom between successive ℓ versus 1/ℓ_mid, their extrapolation to 1/ℓ = 0 "
        "and the chapter's values (for β: d_f (2 − τ))",
        "fragment-size distribution f(m), logarithmic bins, with the dust-range fits (black, "
        "dashed) and a guide m^−τ with the chapter's τ (dotted)",
        "data collapse m^τ f(m) versus m/ℓ^(d_f): this project's headline d_f and τ, and beside it "
        "the chapter's",
        "τ versus 1/ℓ: τ_fit(ℓ) (grey: not in the fit), local τ_mom, their extrapolations, the "
        "other estimators at 1/ℓ = 0 and the chapter's value"};
    const int made[] = {s->fig_ht, s->fig_hinf, s->fig_local, s->fig_fm, s->fig_col, s->fig_tau};
    char name[300];
    for (int k = 0; k < 6; k++) {
        snprintf(name, sizeof name, "%s_%s", pre[k], s->name);
        if (made[k])
            md_fig(f, c, name, cap[k]);
    }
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

static void md_dense_needle(FILE *f, const ctx *c)
{
    int any = 0;
    char a[64], b[64];
    for (size_t i = 0; i < c->ngroups; i++) {
        const group *g = &c->groups[i];
        if (strcmp(g->init, "dense"))
            continue;
        for (size_t j = 0; j < c->ngroups; j++) {
            const group *h = &c->groups[j];
            if (strcmp(h->init, "needle") || strcmp(h->model, g->model) ||
                strcmp(h->variant, g->variant) || h->L != g->L || h->ell != g->ell)
                continue;
            if (!any)
                fprintf(f, "## dense versus needle\n\n");
            any = 1;
            char name[300];
            snprintf(name, sizeof name, "ht_dense_needle_%s_%s_L%lld_ell%lld", g->model, g->variant,
                     (long long)g->L, (long long)g->ell);
            fs_an_sanitize(name);
            /* the steady means first: a needle falls to near h_inf in its first
             * cycle, so the fit of what follows often cannot resolve t_s and
             * its h_inf is then the less reliable of the two */
            fmt_pm(a, sizeof a, g->srel, g->srel_err);
            fmt_pm(b, sizeof b, h->srel, h->srel_err);
            fprintf(f, "%s %s, L = %lld, ℓ = %lld: steady-state h/h0 = %s (dense) and %s (needle)",
                    g->model, g->variant, (long long)g->L, (long long)g->ell, a, b);
            fmt_pm(a, sizeof a, g->rel, g->rel_err);
            fmt_pm(b, sizeof b, h->rel, h->rel_err);
            fprintf(f, "; fitted h∞/h0 = %s and %s%s.\n\n", a, b,
                    h->ts < 1 ? " (the needle's t_s is below a cycle: its fit is not resolved)"
                              : "");
            md_fig(f, c, name, "h(t) from a dense and from a needle start");
        }
    }
}

/* Where the numbers come from.  The line naming the commit starts with
 * "- fragsed version" (the golden guard leaves it out of its hash). */
static void md_provenance(FILE *f, const ctx *c)
{
    fprintf(f, "## Provenance\n\n");
    fprintf(f, "- fragsed version %s, commit %s\n", FS_VERSION, FS_GIT_COMMIT);
    fprintf(f, "- command: `%s`\n",
            c->o->command ? c->o->command : "(not stated: called as a library)");
    fprintf(f,
            "- h(t) fits from cycle %s; steady state: t ≥ steady-from of each run (params; default "
            "T/2)\n\n",
            c->o->fit_from >= 0 ? "--fit-from" : "1 for needle starts, 0 otherwise");
    fprintf(f,
            "| run directory | model | L | ℓ | N | seed | T (cycles) | steady window (cycles) |\n");
    fprintf(f, "|---|---|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < c->ngroups; i++) {
        const group *g = &c->groups[i];
        for (size_t k = 0; k < g->nrun; k++) {
            const fs_an_run *r = &c->runs[g->run[k]];
            fprintf(f, "| %s | %s | %lld | %lld | %lld | %lld | %lld | %lld–%lld |\n", r->dir,
                    r->model, (long long)r->L, (long long)r->ell, (long long)r->N,
                    (long long)r->seed, (long long)r->cycles, (long long)r->steady_from,
                    (long long)r->cycles);
        }
    }
    fprintf(f, "\n");
}

fs_status fs_an_write_report(ctx *c, fs_error *e)
{
    fs_status st;
    FILE *f = fs_an_open_out(c->o->out, "report.md", e, &st);
    if (!f)
        return st;
    md_head(f, c);
    md_warnings(f, c);
    md_headlines(f, c);
    md_estimators(f, c);
    for (size_t i = 0; i < c->nser; i++) {
        const series *s = &c->ser[i];
        fprintf(f, "## %s\n\n", s->name);
        if (s->notes[0])
            fprintf(f, "Notes: %s\n\n", s->notes);
        md_local(f, s);
        md_groups(f, c, s);
        md_series_figs(f, c, s);
    }
    md_dense_needle(f, c);
    md_provenance(f, c);
    fprintf(
        f,
        "## Files\n\n"
        "- `summary.csv`: one row per series (model, variant, init, L): the headline numbers with "
        "errors, verdicts and sources first, then every other estimator and the chapter's values.\n"
        "- `groups.csv`: one row per group (model, variant, init, L, ℓ): h∞/h0, t_s, τ(ℓ), m̄.\n"
        "- `groups/NAME/`: `h.csv` (seed-averaged h(t) and the fit), `fit.csv` (fit parameters), "
        "`runs.csv` (each seed), `fragments.csv` (pooled histogram), `fm.csv` (logarithmic bins), "
        "snapshots.\n"
        "- `figures/`: for each figure a `.gp` script, its `.dat` data and (with gnuplot) `.png` "
        "and `.svg`.\n");
    return fs_an_close_out(f, c->o->out, "report.md", e);
}
