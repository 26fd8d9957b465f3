/* series.c: the exponents of a series over ell: alpha and d_f from h_inf/h0,
 * the t_s line, beta and tau_mom from the mean fragment mass, tau_fit's
 * extrapolation in 1/ell, tau_col; and the chapter's values (docs/model.md §13). */
#include "an_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The chapter's Table 1 and text (docs/model.md §13).  The alpha ranges: the
 * chapter's 3D off-lattice figures (h(t), f(m)) show ell = 4, 8, 16, 32 at
 * L = 128; for the 3D lattice it states none, and its 0.876 is the 8 -> 16
 * local slope (3D lattice at L = 128: 0.912, 0.877, 0.821 for 4 -> 8 -> 16 ->
 * 32, the last at L/ell = 4); for the 2D models it states none. */
static const chapter chapter_values[] = {
    {"offlattice3d", "standard", 0.79, 0.01, 2.21, 0.01, 1.54, 0.1, 1.02, 4, 32, 128, 0},
    /* the collapse of the chapter's 3D lattice f(m) (its inset) uses d_f^m =
     * 1.96, found from the chunk masses, not 2.124 */
    {"lattice3d", "standard", 0.876, 0.007, 2.124, 0.007, 1.52, 0.1, 1.02, 8, 16, 0, 1.96},
    {"offlattice2d", "standard", 0.33, 0.03, 1.67, 0.03, 1.42, 0.05, 0.97, 0, 0, 0, 0},
    {"lattice2d", "standard", 0.398, 0.005, 1.602, 0.005, 1.377, 0.004, 1.00, 0, 0, 0, 0},
    {"offlattice2d", "dust-free", 0.44, 0.03, 1.56, 0.03, 1.46, 0.03, NAN, 0, 0, 0, 0},
};

const chapter *fs_an_chapter_for(const char *model, const char *variant)
{
    for (size_t i = 0; i < sizeof chapter_values / sizeof chapter_values[0]; i++)
        if (!strcmp(chapter_values[i].model, model) && !strcmp(chapter_values[i].variant, variant))
            return &chapter_values[i];
    return NULL;
}

static int fit_line_auto(const double *x, const double *y, const double *s, size_t n, fs_an_line *l)
{
    fs_error e;
    int w = 1;
    for (size_t i = 0; i < n; i++)
        if (!(s[i] > 0) || !isfinite(s[i]))
            w = 0;
    if (n < 2)
        return 0;
    if (n == 2 && !w)
        return 0;
    return fs_an_fit_line(x, y, w ? s : NULL, n, l, &e) == FS_OK;
}

/* The ell range of the fits over ell (--ell-min, --ell-max): small ell
 * carry corrections to scaling that a user may want to leave out. */
int fs_an_in_fit_range(const fs_an_options *o, int64_t ell)
{
    return ell >= o->ell_min && (o->ell_max <= 0 || ell <= o->ell_max);
}

/* What a line is fitted to across the ell of a series. */
enum series_quantity { Q_HINF, Q_HSTEADY, Q_TS, Q_MBAR };

/* The points of series s inside the fit range for a line fit of quantity q:
 * (ln ell, ln q) with relative errors for the power laws, (ell, t_s) with
 * absolute errors for t_s.  Groups without the quantity are left out.
 * Returns the number of points written to x, y, w. */
static size_t series_points(const ctx *c, const series *s, enum series_quantity q, double *x,
                            double *y, double *w)
{
    size_t k = 0;
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        if (!fs_an_in_fit_range(c->o, g->ell))
            continue;
        double v, err;
        int ok;
        switch (q) {
        case Q_HINF: ok = g->nfit > 0 && g->rel > 0, v = g->rel, err = g->rel_err; break;
        case Q_HSTEADY: ok = g->srel > 0, v = g->srel, err = g->srel_err; break;
        case Q_TS:
            /* an unresolved t_s (below a cycle, or an error above the
             * value) would only pull the line about */
            ok = g->nfit > 0 && fs_an_ts_resolved(g->ts, g->ts_err), v = g->ts, err = g->ts_err;
            break;
        default: ok = g->mbar > 0, v = g->mbar, err = g->mbar_err;
        }
        if (!ok)
            continue;
        if (q == Q_TS) {
            x[k] = (double)g->ell;
            y[k] = v;
            w[k] = err;
        } else {
            x[k] = log((double)g->ell);
            y[k] = log(v);
            w[k] = err / v;
        }
        k++;
    }
    return k;
}

/* tau_col over the groups in the fit range that have bins. */
static void series_collapse(ctx *c, series *s)
{
    size_t n = s->ng;
    if (s->alpha_ok) {
        const fs_an_bins **b = calloc(n, sizeof *b);
        double *ell = calloc(n, sizeof *ell);
        size_t nb = 0;
        for (size_t i = 0; b && ell && i < n; i++) {
            const group *g = &c->groups[s->g[i]];
            if (!fs_an_in_fit_range(c->o, g->ell))
                continue;
            if (g->bins_ok) {
                b[nb] = &g->bins;
                ell[nb] = (double)g->ell;
                nb++;
            }
        }
        fs_error e;
        if (b && ell && nb >= 2 &&
            fs_an_collapse_tau(b, ell, nb, s->df, c->o->dust.m_min, 10, &s->col, &e) == FS_OK)
            s->col_ok = 1;
        else
            fs_an_note(s->notes, sizeof s->notes, "no collapse: %s; ",
                       nb < 2 ? "needs >= 2 values of ell" : e.msg);
        free(b);
        free(ell);
    }
}

void fs_an_analyse_series(ctx *c, series *s)
{
    size_t n = s->ng;
    double *x = calloc(n + 1, sizeof(double)), *y = calloc(n + 1, sizeof(double)),
           *w = calloc(n + 1, sizeof(double));
    if (!x || !y || !w) {
        free(x);
        free(y);
        free(w);
        fs_an_note(s->notes, sizeof s->notes, "out of memory; ");
        return;
    }
    s->alpha = s->alpha_err = s->df = s->df_err = s->alpha_s = s->alpha_s_err = NAN;
    s->tau_inf = s->tau_inf_err = s->beta = s->beta_err = s->tau_mom = s->tau_mom_err = NAN;
    s->rel_fit = s->rel_fit_err = s->rel_col = s->rel_col_err = NAN;
    s->col.tau = s->col.tau_err = NAN;
    s->fit_lo = s->fit_hi = 0;
    for (size_t i = 0; i < n; i++) {
        int64_t l = c->groups[s->g[i]].ell;
        if (fs_an_in_fit_range(c->o, l)) {
            if (!s->fit_lo || l < s->fit_lo)
                s->fit_lo = l;
            if (l > s->fit_hi)
                s->fit_hi = l;
        }
    }
    /* alpha from the fitted h_inf */
    size_t k = series_points(c, s, Q_HINF, x, y, w);
    if (k >= 2 && fit_line_auto(x, y, w, k, &s->afit)) {
        s->alpha_ok = 1;
        s->alpha = s->afit.c1;
        s->alpha_err = s->afit.c1_err;
        s->df = s->D - s->alpha;
        s->df_err = s->alpha_err;
    } else {
        fs_an_note(s->notes, sizeof s->notes,
                   "alpha needs >= 2 values of ell with a fitted h_inf; ");
    }
    /* alpha from the steady-state means (a check on the fit) */
    k = series_points(c, s, Q_HSTEADY, x, y, w);
    if (k >= 2 && fit_line_auto(x, y, w, k, &s->asfit)) {
        s->alphas_ok = 1;
        s->alpha_s = s->asfit.c1;
        s->alpha_s_err = s->asfit.c1_err;
    }
    /* t_s = c0 + c1 ell */
    k = series_points(c, s, Q_TS, x, y, w);
    s->ts_ok = k >= 2 && fit_line_auto(x, y, w, k, &s->tsfit);
    /* beta from the mean fragment mass */
    k = series_points(c, s, Q_MBAR, x, y, w);
    if (k >= 2 && fit_line_auto(x, y, w, k, &s->bfit)) {
        s->beta_ok = 1;
        s->beta = s->bfit.c1;
        s->beta_err = s->bfit.c1_err;
        if (s->alpha_ok) {
            s->tau_mom = 2 - s->beta / s->df;
            s->tau_mom_err = sqrt(pow(s->beta_err / s->df, 2) +
                                  pow(s->beta * s->df_err / (s->df * s->df), 2));
        }
    }
    /* tau(ell) extrapolated linearly in 1/ell */
    k = 0;
    for (size_t i = 0; i < n; i++) {
        const group *g = &c->groups[s->g[i]];
        if (!fs_an_in_fit_range(c->o, g->ell))
            continue;
        if (g->tau_ok) {
            x[k] = 1.0 / (double)g->ell;
            y[k] = g->tau.tau;
            w[k] = g->tau.tau_err;
            k++;
        }
    }
    if (k >= 2 && fit_line_auto(x, y, w, k, &s->tfit)) {
        s->tauinf_ok = 1;
        s->tau_inf = s->tfit.c0;
        s->tau_inf_err = s->tfit.c0_err;
    } else {
        fs_an_note(s->notes, sizeof s->notes,
                   "tau extrapolation needs >= 2 values of ell with a tau fit; ");
    }
    series_collapse(c, s);
    if (s->alpha_ok && s->tauinf_ok) {
        s->rel_fit = s->df * (2 - s->tau_inf);
        s->rel_fit_err = sqrt(pow((2 - s->tau_inf) * s->df_err, 2) +
                              pow(s->df * s->tau_inf_err, 2));
    }
    if (s->alpha_ok && s->col_ok) {
        s->rel_col = s->df * (2 - s->col.tau);
        s->rel_col_err = sqrt(pow((2 - s->col.tau) * s->df_err, 2) +
                              pow(s->df * s->col.tau_err, 2));
    }
    free(x);
    free(y);
    free(w);
}
