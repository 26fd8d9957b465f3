/* local.c: the exponents as the chapter means them.  Local exponents between
 * successive ell, their extrapolation to ell -> infinity (linear in 1/ell),
 * the fit over the chapter's own ell range, the headline numbers chosen from
 * these by the rule of docs/analysis.md, and the verdict against the chapter. */
#include "an_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void fs_an_local_slope(double ell1, double q1, double e1, double ell2, double q2, double e2,
                       double *slope, double *err)
{
    *slope = *err = NAN;
    if (!(q1 > 0) || !(q2 > 0) || !(ell1 > 0) || !(ell2 > ell1))
        return;
    double dl = log(ell2 / ell1);
    *slope = log(q2 / q1) / dl;
    if (isfinite(e1) && isfinite(e2) && e1 >= 0 && e2 >= 0)
        *err = sqrt(pow(e1 / q1, 2) + pow(e2 / q2, 2)) / dl;
}

void fs_an_tau_mom(double beta, double beta_err, double df, double df_err, double *tau, double *err)
{
    *tau = *err = NAN;
    if (!isfinite(beta) || !(df > 0))
        return;
    *tau = 2 - beta / df;
    *err = sqrt(pow(beta_err / df, 2) + pow(beta * df_err / (df * df), 2));
}

/* Points (x = 1/ell, y) in the order given: do they rise (or fall) at every
 * step of increasing ell while the intercept y0 lies below (above) the last
 * one, (last, last_err), by more than their combined error? */
static int against_trend(const double *x, const double *y, size_t k, double y0, double y0_err,
                         double last, double last_err)
{
    int up = 1, down = 1;
    for (size_t i = 1; i < k; i++) {
        if (!(x[i] < x[i - 1]))
            return 0; /* not in order of increasing ell */
        up = up && y[i] > y[i - 1];
        down = down && y[i] < y[i - 1];
    }
    double gap = y0 - last, tol = sqrt(y0_err * y0_err + last_err * last_err);
    return isfinite(gap) && isfinite(tol) && ((up && gap < -tol) || (down && gap > tol));
}

fs_status fs_an_extrapolate(const double *ell, const double *y, const double *err, size_t n,
                            fs_an_extrap *out, fs_error *e)
{
    memset(out, 0, sizeof *out);
    out->value = out->value_err = out->slope = out->slope_err = out->chi2_dof = NAN;
    out->last = out->last_err = NAN;
    double *x = malloc((n + 1) * sizeof *x), *v = malloc((n + 1) * sizeof *v),
           *s = malloc((n + 1) * sizeof *s);
    if (!x || !v || !s) {
        free(x);
        free(v);
        free(s);
        return fs_fail(e, FS_ENOMEM, "out of memory in an extrapolation");
    }
    size_t k = 0;
    fs_status st = FS_OK;
    for (size_t i = 0; i < n && st == FS_OK; i++) {
        if (!isfinite(y[i]) || !(ell[i] > 0))
            continue;
        if (!(err[i] > 0) || !isfinite(err[i]))
            st = fs_fail(e, FS_EINVAL, "extrapolation: the point at ℓ = %g has no usable error",
                         ell[i]);
        x[k] = 1.0 / ell[i];
        v[k] = y[i];
        s[k] = err[i];
        k++;
    }
    out->n = k;
    out->kind = k == 0 ? FS_AN_X_NONE : k == 1 ? FS_AN_X_ONE : k == 2 ? FS_AN_X_TWO : FS_AN_X_FIT;
    if (st == FS_OK && k >= 2) {
        /* With two points the weighted line goes through both and its
         * covariance is the propagation of their errors; from three on the
         * covariance is scaled by chi2/dof when that exceeds 1 (fit.c). */
        fs_an_line l;
        st = fs_an_fit_line(x, v, s, k, &l, e);
        if (st == FS_OK) {
            out->value = l.c0;
            out->value_err = l.c0_err;
            out->slope = l.c1;
            out->slope_err = l.c1_err;
            out->chi2_dof = k > 2 ? l.chi2 / (double)(k - 2) : NAN;
        }
    }
    size_t il = 0; /* the point of the largest ell */
    for (size_t i = 1; i < k; i++)
        il = x[i] < x[il] ? i : il;
    if (st == FS_OK && k >= 1) {
        out->last = v[il];
        out->last_err = s[il];
    }
    if (st == FS_OK && k >= 3)
        out->against_trend = against_trend(x, v, k, out->value, out->value_err, out->last,
                                           out->last_err);
    free(x);
    free(v);
    free(s);
    return st;
}

void fs_an_verdict_make(double v, double err, double ch, double ch_err, int n_ell,
                        fs_an_verdict *out)
{
    memset(out, 0, sizeof *out);
    out->z = NAN;
    out->few = n_ell < 3;
    const char *few = out->few ? (n_ell == 1 ? "; only one ℓ" : "; rests on fewer than three ℓ")
                               : "";
    if (!isfinite(v)) {
        snprintf(out->text, sizeof out->text, "not determined%s", few);
        return;
    }
    if (!isfinite(ch)) {
        snprintf(out->text, sizeof out->text, "no chapter value%s", few);
        return;
    }
    double s2 = (isfinite(err) ? err * err : 0) + (isfinite(ch_err) ? ch_err * ch_err : 0);
    if (!(s2 > 0)) {
        snprintf(out->text, sizeof out->text, "no error to compare with%s", few);
        return;
    }
    out->z = fabs(v - ch) / sqrt(s2);
    out->far = out->z > 2;
    snprintf(out->text, sizeof out->text, "%.1fσ%s%s", out->z,
             out->far ? ": > 2σ from the chapter" : " from the chapter", few);
}

int fs_an_ts_resolved(double ts, double err)
{
    return isfinite(ts) && ts >= 1 && isfinite(err) && err <= ts;
}

void fs_an_fmt_ts(char *buf, size_t n, double ts, double err)
{
    if (!isfinite(ts))
        snprintf(buf, n, "no fit");
    else if (ts < 1)
        snprintf(buf, n, "t_s < 1 cycle");
    else if (!fs_an_ts_resolved(ts, err))
        snprintf(buf, n, "unresolved (error larger than the value)");
    else
        snprintf(buf, n, "%.4g ± %.2g", ts, err);
}

/* Local alpha, beta and tau_mom between successive ell of the fit range, and
 * their extrapolations (tau_fit(ell) is already local: it is extrapolated as
 * it is). */
void fs_an_series_local(ctx *c, series *s)
{
    s->loc = calloc(s->ng + 1, sizeof *s->loc);
    double *l = calloc(2 * s->ng + 1, sizeof *l), *y = calloc(3 * s->ng + 1, sizeof *y);
    if (!s->loc || !l || !y) {
        fs_an_note(s->notes, sizeof s->notes, "out of memory; ");
        free(l);
        free(y);
        return;
    }
    const group *prev = NULL;
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        if (!fs_an_in_fit_range(c->o, g->ell) || !(g->nfit > 0 && g->rel > 0 && g->mbar > 0))
            continue;
        if (prev) {
            local_exp *q = &s->loc[s->nloc++];
            q->ell1 = prev->ell;
            q->ell2 = g->ell;
            q->ell_mid = sqrt((double)prev->ell * (double)g->ell);
            fs_an_local_slope((double)prev->ell, prev->rel, prev->rel_err, (double)g->ell, g->rel,
                              g->rel_err, &q->alpha, &q->alpha_err);
            fs_an_local_slope((double)prev->ell, prev->mbar, prev->mbar_err, (double)g->ell,
                              g->mbar, g->mbar_err, &q->beta, &q->beta_err);
            q->df = s->D - q->alpha;
            fs_an_tau_mom(q->beta, q->beta_err, q->df, q->alpha_err, &q->tau_mom, &q->tau_mom_err);
        }
        prev = g;
    }
    double *ya = y, *ye = y + s->ng, *l2 = l + s->ng;
    fs_error e;
    const char *what[3] = {"alpha", "beta", "tau_mom"};
    fs_an_extrap *dst[3] = {&s->x_alpha, &s->x_beta, &s->x_taumom};
    for (int q = 0; q < 3; q++) {
        for (size_t k = 0; k < s->nloc; k++) {
            const local_exp *p = &s->loc[k];
            l[k] = p->ell_mid;
            ya[k] = q == 0 ? p->alpha : q == 1 ? p->beta : p->tau_mom;
            ye[k] = q == 0 ? p->alpha_err : q == 1 ? p->beta_err : p->tau_mom_err;
        }
        if (fs_an_extrapolate(l, ya, ye, s->nloc, dst[q], &e) != FS_OK)
            fs_an_note(s->notes, sizeof s->notes, "local %s: %s; ", what[q], e.msg);
    }
    size_t k = 0;
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        if (fs_an_in_fit_range(c->o, g->ell) && g->tau_ok) {
            l2[k] = (double)g->ell;
            ya[k] = g->tau.tau;
            ye[k] = g->tau.tau_err;
            k++;
        }
    }
    if (fs_an_extrapolate(l2, ya, ye, k, &s->x_taufit, &e) != FS_OK)
        fs_an_note(s->notes, sizeof s->notes, "tau_fit: %s; ", e.msg);
    free(l);
    free(y);
}

/* alpha fitted over the chapter's ell range, when the series has a fitted
 * h_inf at both of its ends. */
static void chapter_range_fit(ctx *c, series *s, const chapter *ch)
{
    if (!ch || !ch->ell_lo)
        return;
    double x[64], y[64], w[64];
    int lo = 0, hi = 0;
    size_t k = 0;
    for (size_t i = 0; i < s->ng && k < 64; i++) {
        const group *g = &c->groups[s->g[i]];
        if (g->ell < ch->ell_lo || g->ell > ch->ell_hi || !(g->nfit > 0 && g->rel > 0))
            continue;
        lo |= g->ell == ch->ell_lo;
        hi |= g->ell == ch->ell_hi;
        x[k] = log((double)g->ell);
        y[k] = log(g->rel);
        w[k] = g->rel_err / g->rel;
        k++;
    }
    int weighted = 1;
    for (size_t i = 0; i < k; i++)
        weighted &= w[i] > 0 && isfinite(w[i]);
    fs_error e;
    if (lo && hi && k >= 2 && (weighted || k > 2) &&
        fs_an_fit_line(x, y, weighted ? w : NULL, k, &s->crfit, &e) == FS_OK) {
        s->cr_ok = 1;
        s->cr_nell = (int)k;
    }
}

/* How an extrapolation is described beside its number. */
static const char *extrap_words(const fs_an_extrap *x)
{
    switch (x->kind) {
    case FS_AN_X_TWO: return "a line through two points (error propagated only)";
    case FS_AN_X_FIT: return "weighted fit, linear in 1/ℓ";
    case FS_AN_X_ONE: return "only two ℓ: one local value and no extrapolation";
    default: return "only one ℓ";
    }
}

static void choose_alpha(series *s, const chapter *ch)
{
    headline *h = &s->h_alpha;
    h->v = h->err = NAN;
    if (s->cr_ok) {
        h->v = s->crfit.c1;
        h->err = s->crfit.c1_err;
        h->n_ell = s->cr_nell;
        snprintf(h->source, sizeof h->source, "fit over the chapter's range ℓ = %lld–%lld",
                 (long long)ch->ell_lo, (long long)ch->ell_hi);
    } else if (s->x_alpha.kind >= FS_AN_X_TWO) {
        h->v = s->x_alpha.value;
        h->err = s->x_alpha.value_err;
        h->n_ell = (int)s->x_alpha.n + 1;
        h->two = s->x_alpha.kind == FS_AN_X_TWO;
        h->trend = s->x_alpha.against_trend;
        snprintf(h->source, sizeof h->source, "local α extrapolated to ℓ → ∞: %s",
                 extrap_words(&s->x_alpha));
    } else if (s->alpha_ok) {
        h->v = s->alpha;
        h->err = s->alpha_err;
        h->n_ell = (int)s->afit.n;
        snprintf(h->source, sizeof h->source, "fit over ℓ = %lld–%lld (too few ℓ to extrapolate)",
                 (long long)s->fit_lo, (long long)s->fit_hi);
    } else {
        h->n_ell = s->fit_lo ? 1 : 0;
        snprintf(h->source, sizeof h->source, "only one ℓ");
    }
}

static void choose_tau(series *s)
{
    headline *h = &s->h_tau;
    h->v = h->err = NAN;
    if (s->x_taumom.kind >= FS_AN_X_TWO) {
        h->v = s->x_taumom.value;
        h->err = s->x_taumom.value_err;
        h->n_ell = (int)s->x_taumom.n + 1;
        h->two = s->x_taumom.kind == FS_AN_X_TWO;
        h->trend = s->x_taumom.against_trend;
        snprintf(h->source, sizeof h->source, "local τ_mom extrapolated to ℓ → ∞: %s",
                 extrap_words(&s->x_taumom));
    } else if (s->x_taufit.kind == FS_AN_X_FIT) {
        h->v = s->x_taufit.value;
        h->err = s->x_taufit.value_err;
        h->n_ell = (int)s->x_taufit.n;
        h->trend = s->x_taufit.against_trend;
        snprintf(h->source, sizeof h->source,
                 "τ_fit(ℓ) extrapolated to ℓ → ∞ (%zu ℓ with a dust range)", s->x_taufit.n);
    } else if (s->nloc == 1 && isfinite(s->loc[0].tau_mom)) {
        h->v = s->loc[0].tau_mom;
        h->err = s->loc[0].tau_mom_err;
        h->n_ell = 2;
        snprintf(h->source, sizeof h->source, "only two ℓ: local τ_mom %lld→%lld, not extrapolated",
                 (long long)s->loc[0].ell1, (long long)s->loc[0].ell2);
    } else {
        h->n_ell = s->fit_lo ? 1 : 0;
        snprintf(h->source, sizeof h->source, "only one ℓ");
    }
}

/* The headline numbers (docs/analysis.md, "The headline numbers"): alpha
 * from the chapter's range when the chapter states one and the series
 * covers it, else the extrapolated local alpha; tau the extrapolated local
 * tau_mom, else tau_fit's extrapolation from >= 3 ell; d_f = D - alpha and
 * the relation d_f (2 - tau) follow, errors propagated as independent. */
void fs_an_series_headline(ctx *c, series *s)
{
    const chapter *ch = fs_an_chapter_for(s->model, s->variant);
    chapter_range_fit(c, s, ch);
    choose_alpha(s, ch);
    choose_tau(s);
    headline *a = &s->h_alpha, *d = &s->h_df, *t = &s->h_tau, *r = &s->h_rel;
    d->v = s->D - a->v;
    d->err = a->err;
    d->n_ell = a->n_ell;
    d->two = a->two;
    d->trend = a->trend;
    snprintf(d->source, sizeof d->source, "D − α");
    r->v = d->v * (2 - t->v);
    r->err = sqrt(pow((2 - t->v) * d->err, 2) + pow(d->v * t->err, 2));
    r->n_ell = a->n_ell < t->n_ell ? a->n_ell : t->n_ell;
    r->two = a->two || t->two;
    r->trend = a->trend || t->trend;
    snprintf(r->source, sizeof r->source, "d_f (2 − τ) of the headline d_f and τ");
    /* a number that is missing says why (that of alpha or tau) */
    if (!isfinite(d->v))
        snprintf(d->source, sizeof d->source, "%s", a->source);
    if (!isfinite(r->v))
        snprintf(r->source, sizeof r->source, "%s", isfinite(a->v) ? t->source : a->source);
    fs_an_verdict_make(a->v, a->err, ch ? ch->alpha : NAN, ch ? ch->alpha_err : NAN, a->n_ell,
                       &a->verdict);
    fs_an_verdict_make(d->v, d->err, ch ? ch->df : NAN, ch ? ch->df_err : NAN, d->n_ell,
                       &d->verdict);
    fs_an_verdict_make(t->v, t->err, ch ? ch->tau : NAN, ch ? ch->tau_err : NAN, t->n_ell,
                       &t->verdict);
    /* the chapter gives the relation without an error */
    fs_an_verdict_make(r->v, r->err, ch ? ch->rel : NAN, 0, r->n_ell, &r->verdict);
    if (ch && !isfinite(ch->rel))
        snprintf(r->verdict.text, sizeof r->verdict.text, "the chapter: the relation fails%s",
                 r->verdict.few ? "; rests on fewer than three ℓ" : "");
    /* a line through two points has nothing to check its error against */
    headline *all[4] = {a, d, t, r};
    for (int k = 0; k < 4; k++) {
        if (all[k]->two)
            fs_an_note(all[k]->verdict.text, sizeof all[k]->verdict.text,
                       "; a line through two points");
        if (all[k]->trend)
            fs_an_note(all[k]->verdict.text, sizeof all[k]->verdict.text,
                       "; the extrapolation goes against the trend of its points");
    }
}
