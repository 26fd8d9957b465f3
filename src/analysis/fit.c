/* fit.c: the fits and estimators of the analysis (relaxation of h(t), straight
 * lines, logarithmic binning, the dust exponent tau by a power-law fit and by
 * data collapse).  GSL does the least squares; its default error handler
 * aborts the process, which a library must never do, so it is switched off
 * before every GSL call that could report an error. */
#include "analysis.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void quiet_gsl(void) { gsl_set_error_handler_off(); }

/* ------------------------------------------------------------ relaxation */

struct relax_data {
    const double *t, *h;
    size_t n;
};

/* Parameters x = (hinf, hinit, u) with ts = exp(u): keeps ts positive and
 * makes the problem better conditioned when ts spans decades. */
/* The residuals f (if not NULL) and the Jacobian J (if not NULL) at x: the
 * model and its derivatives in one place. */
static void relax_eval(const gsl_vector *x, const struct relax_data *d, gsl_vector *f,
                       gsl_matrix *J)
{
    double hinf = gsl_vector_get(x, 0), hi = gsl_vector_get(x, 1);
    double ts = exp(gsl_vector_get(x, 2));
    for (size_t i = 0; i < d->n; i++) {
        double ex = exp(-d->t[i] / ts);
        if (f)
            gsl_vector_set(f, i, hinf - (hinf - hi) * ex - d->h[i]);
        if (J) {
            gsl_matrix_set(J, i, 0, 1.0 - ex);
            gsl_matrix_set(J, i, 1, ex);
            gsl_matrix_set(J, i, 2, -(hinf - hi) * ex * d->t[i] / ts);
        }
    }
}

static int relax_f(const gsl_vector *x, void *data, gsl_vector *f)
{
    relax_eval(x, data, f, NULL);
    return GSL_SUCCESS;
}

static int relax_df(const gsl_vector *x, void *data, gsl_matrix *J)
{
    relax_eval(x, data, NULL, J);
    return GSL_SUCCESS;
}

/* One Levenberg-Marquardt (trust region) fit from a starting ts. */
static int relax_try(const struct relax_data *d, double hinf0, double hi0, double ts0,
                     fs_an_relax *out)
{
    const size_t p = 3;
    gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace *w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par,
                                                                   d->n, p);
    if (!w)
        return 0;
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = relax_f;
    fdf.df = relax_df;
    fdf.fvv = NULL;
    fdf.n = d->n;
    fdf.p = p;
    fdf.params = (void *)d;
    double x0[3] = {hinf0, hi0, log(ts0)};
    gsl_vector_view xv = gsl_vector_view_array(x0, p);
    int ok = 0;
    if (gsl_multifit_nlinear_init(&xv.vector, &fdf, w) == GSL_SUCCESS) {
        int info = 0;
        int st = gsl_multifit_nlinear_driver(500, 1e-12, 1e-12, 0.0, NULL, NULL, &info, w);
        gsl_vector *x = gsl_multifit_nlinear_position(w);
        gsl_vector *f = gsl_multifit_nlinear_residual(w);
        gsl_matrix *J = gsl_multifit_nlinear_jac(w);
        gsl_matrix *cov = gsl_matrix_alloc(p, p);
        double chi2 = 0.0;
        gsl_blas_ddot(f, f, &chi2);
        if (cov && (st == GSL_SUCCESS || st == GSL_EMAXITER) &&
            gsl_multifit_nlinear_covar(J, 0.0, cov) == GSL_SUCCESS) {
            double s2 = chi2 / (double)(d->n - p);
            out->hinf = gsl_vector_get(x, 0);
            out->hinit = gsl_vector_get(x, 1);
            out->ts = exp(gsl_vector_get(x, 2));
            out->hinf_err = sqrt(gsl_matrix_get(cov, 0, 0) * s2);
            out->hinit_err = sqrt(gsl_matrix_get(cov, 1, 1) * s2);
            out->ts_err = out->ts * sqrt(gsl_matrix_get(cov, 2, 2) * s2);
            out->chi2 = chi2;
            out->n = d->n;
            ok = isfinite(out->hinf) && isfinite(out->ts) && isfinite(chi2);
        }
        gsl_matrix_free(cov);
    }
    gsl_multifit_nlinear_free(w);
    return ok;
}

fs_status fs_an_fit_relax(const double *t, const double *h, size_t n, fs_an_relax *out, fs_error *e)
{
    quiet_gsl();
    memset(out, 0, sizeof *out);
    if (n < 5)
        return fs_fail(e, FS_EINVAL, "h(t) fit needs at least 5 rows, got %zu", n);
    /* Start: hinf from the mean of the last quarter, hinit from the first
     * row, ts where the distance to hinf first falls below 1/e of its start. */
    size_t q = n / 4 > 0 ? n / 4 : 1;
    double hinf0 = 0.0;
    for (size_t i = n - q; i < n; i++)
        hinf0 += h[i];
    hinf0 /= (double)q;
    double hi0 = h[0];
    double span = t[n - 1] - t[0] > 0 ? t[n - 1] - t[0] : 1.0;
    double ts0 = span / 5.0;
    for (size_t i = 1; i < n; i++)
        if (fabs(h[i] - hinf0) <= fabs(hi0 - hinf0) / exp(1.0)) {
            ts0 = t[i] - t[0] > 0.5 ? t[i] - t[0] : 0.5;
            break;
        }
    struct relax_data d = {t, h, n};
    /* Several starts guard against the flat valleys of exponential fits;
     * the smallest chi2 wins. */
    const double mult[] = {1.0, 0.3, 3.0, 0.1, 10.0};
    fs_an_relax best;
    int have = 0;
    for (size_t k = 0; k < sizeof mult / sizeof mult[0]; k++) {
        fs_an_relax r;
        memset(&r, 0, sizeof r);
        if (relax_try(&d, hinf0, hi0, ts0 * mult[k], &r) && (!have || r.chi2 < best.chi2)) {
            best = r;
            have = 1;
        }
    }
    if (!have)
        return fs_fail(e, FS_EINVAL, "h(t) fit did not converge (%zu rows)", n);
    *out = best;
    return FS_OK;
}

double fs_an_relax_eval(const fs_an_relax *f, double t)
{
    return f->hinf - (f->hinf - f->hinit) * exp(-t / f->ts);
}

/* ----------------------------------------------------------------- lines */

fs_status fs_an_fit_line(const double *x, const double *y, const double *sigma, size_t n,
                         fs_an_line *out, fs_error *e)
{
    quiet_gsl();
    memset(out, 0, sizeof *out);
    if (n < 2)
        return fs_fail(e, FS_EINVAL, "a straight-line fit needs at least 2 points, got %zu", n);
    double c0, c1, cov00, cov01, cov11, chi2;
    int st;
    if (sigma) {
        double *w = malloc(n * sizeof *w);
        if (!w)
            return fs_fail(e, FS_ENOMEM, "out of memory in a line fit");
        for (size_t i = 0; i < n; i++) {
            if (!(sigma[i] > 0) || !isfinite(sigma[i])) {
                free(w);
                return fs_fail(e, FS_EINVAL, "line fit: error of point %zu is %g (must be > 0)", i,
                               sigma[i]);
            }
            w[i] = 1.0 / (sigma[i] * sigma[i]);
        }
        st = gsl_fit_wlinear(x, 1, w, 1, y, 1, n, &c0, &c1, &cov00, &cov01, &cov11, &chi2);
        free(w);
        if (n > 2) {
            double s = chi2 / (double)(n - 2);
            if (s > 1.0) {
                cov00 *= s;
                cov01 *= s;
                cov11 *= s;
            }
        }
    } else {
        st = gsl_fit_linear(x, 1, y, 1, n, &c0, &c1, &cov00, &cov01, &cov11, &chi2);
    }
    if (st != GSL_SUCCESS || !isfinite(c0) || !isfinite(c1))
        return fs_fail(e, FS_EINVAL, "line fit failed (%s)", gsl_strerror(st));
    out->c0 = c0;
    out->c1 = c1;
    out->c0_err = sqrt(cov00);
    out->c1_err = sqrt(cov11);
    out->cov01 = cov01;
    out->chi2 = chi2;
    out->n = n;
    return FS_OK;
}

/* ----------------------------------------------------------- log binning */

void fs_an_bins_free(fs_an_bins *b)
{
    if (!b)
        return;
    free(b->lo);
    free(b->hi);
    free(b->center);
    free(b->count);
    free(b->density);
    free(b->density_err);
    memset(b, 0, sizeof *b);
}

fs_status fs_an_logbin(const int64_t *m, const double *count, size_t n, int per_decade,
                       fs_an_bins *out, fs_error *e)
{
    memset(out, 0, sizeof *out);
    if (per_decade < 1 || per_decade > 1000)
        return fs_fail(e, FS_EINVAL, "bins per decade must be in 1..1000, got %d", per_decade);
    int64_t mmax = 0;
    double total = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (m[i] < 1)
            return fs_fail(e, FS_EINVAL, "fragment mass %lld < 1", (long long)m[i]);
        if (!(count[i] >= 0))
            return fs_fail(e, FS_EINVAL, "negative count for mass %lld", (long long)m[i]);
        if (count[i] > 0 && m[i] > mmax)
            mmax = m[i];
        total += count[i];
    }
    if (!(total > 0))
        return fs_fail(e, FS_EINVAL, "the fragment histogram is empty");
    /* Edges: distinct round(10^(k/per_decade)) up to past mmax. */
    size_t cap = 64, ne = 0;
    double *edge = malloc(cap * sizeof *edge);
    if (!edge)
        return fs_fail(e, FS_ENOMEM, "out of memory in binning");
    for (int k = 0;; k++) {
        double v = floor(pow(10.0, (double)k / per_decade) + 0.5);
        if (ne > 0 && v <= edge[ne - 1])
            continue;
        if (ne == cap) {
            cap *= 2;
            double *t = realloc(edge, cap * sizeof *t);
            if (!t) {
                free(edge);
                return fs_fail(e, FS_ENOMEM, "out of memory in binning");
            }
            edge = t;
        }
        edge[ne++] = v;
        if (v > (double)mmax)
            break;
    }
    size_t nb = ne - 1;
    out->n = nb;
    out->total = total;
    out->lo = calloc(nb, sizeof(double));
    out->hi = calloc(nb, sizeof(double));
    out->center = calloc(nb, sizeof(double));
    out->count = calloc(nb, sizeof(double));
    out->density = calloc(nb, sizeof(double));
    out->density_err = calloc(nb, sizeof(double));
    if (!out->lo || !out->hi || !out->center || !out->count || !out->density || !out->density_err) {
        free(edge);
        fs_an_bins_free(out);
        return fs_fail(e, FS_ENOMEM, "out of memory in binning");
    }
    for (size_t k = 0; k < nb; k++) {
        out->lo[k] = edge[k];
        out->hi[k] = edge[k + 1];
        out->center[k] = sqrt(edge[k] * (edge[k + 1] - 1.0));
    }
    free(edge);
    /* Masses need not be sorted: find each bin by bisection. */
    for (size_t i = 0; i < n; i++) {
        if (!(count[i] > 0))
            continue;
        double v = (double)m[i];
        size_t a = 0, b = nb;
        while (b - a > 1) {
            size_t c = (a + b) / 2;
            if (out->lo[c] <= v)
                a = c;
            else
                b = c;
        }
        out->count[a] += count[i];
    }
    for (size_t k = 0; k < nb; k++) {
        double w = out->hi[k] - out->lo[k];
        out->density[k] = out->count[k] / (total * w);
        out->density_err[k] = sqrt(out->count[k]) / (total * w);
    }
    return FS_OK;
}

/* ------------------------------------------------------------------- tau */

void fs_an_dust_rule_default(fs_an_dust_rule *r)
{
    r->m_min = 2.0;
    r->frac = 0.1;
    r->m_max = 0.0;
    r->peak_min_count = 10.0;
}

double fs_an_peak_mass(const fs_an_bins *b, double min_count)
{
    double best = -1.0, at = NAN;
    for (size_t k = 0; k < b->n; k++) {
        if (b->count[k] < min_count || !(b->count[k] > 0))
            continue;
        double v = b->center[k] * b->center[k] * b->density[k];
        if (v > best) {
            best = v;
            at = b->center[k];
        }
    }
    return at;
}

fs_status fs_an_fit_tau(const fs_an_bins *b, const fs_an_dust_rule *rule, fs_an_tau *out,
                        fs_error *e)
{
    memset(out, 0, sizeof *out);
    out->tau = out->tau_err = NAN;
    out->m_peak = fs_an_peak_mass(b, rule->peak_min_count);
    double hi = rule->m_max > 0 ? rule->m_max : rule->frac * out->m_peak;
    out->m_lo = rule->m_min;
    out->m_hi = hi;
    if (!isfinite(hi))
        return fs_fail(e, FS_EINVAL, "no chunk peak found (no bin with >= %g fragments)",
                       rule->peak_min_count);
    /* x, y and s in one block: one allocation to check and to free */
    double *x = malloc((3 * b->n + 1) * sizeof *x);
    if (!x)
        return fs_fail(e, FS_ENOMEM, "out of memory in the tau fit");
    double *y = x + b->n, *s = y + b->n;
    size_t k = 0;
    for (size_t i = 0; i < b->n; i++) {
        if (b->center[i] < rule->m_min - 1e-9 || b->center[i] > hi + 1e-9 || !(b->count[i] > 0))
            continue;
        x[k] = log(b->center[i]);
        y[k] = log(b->density[i]);
        s[k] = 1.0 / sqrt(b->count[i]);
        k++;
    }
    fs_status st;
    if (hi < rule->m_min) {
        /* the rule's upper end lies below its lower end: say so rather than
         * print the range backwards */
        st = fs_fail(
            e, FS_EINVAL,
            "no dust range (its upper end %.3g lies below its lower end %g; "
            "the chunk peak is at m = %.3g); widen it with --dust-min/--dust-frac/--dust-max",
            hi, rule->m_min, out->m_peak);
    } else if (k < 3) {
        st = fs_fail(e, FS_EINVAL,
                     "dust range m = %g..%.3g holds %zu bins with fragments (need >= 3); "
                     "widen it with --dust-min/--dust-frac/--dust-max",
                     rule->m_min, hi, k);
    } else {
        fs_an_line l;
        st = fs_an_fit_line(x, y, s, k, &l, e);
        if (st == FS_OK) {
            out->tau = -l.c1;
            out->tau_err = l.c1_err;
            out->ln_amp = l.c0;
            out->nbins = k;
            out->m_lo = exp(x[0]);
            out->m_hi = exp(x[k - 1]);
        }
    }
    free(x);
    return st;
}

/* ------------------------------------------------------------- collapse */

struct curve {
    size_t n;
    double *lx, *lm, *lf, *v; /* ln(m/ell^df), ln m, ln f, variance of ln f */
};

/* Mismatch of all curve pairs at a given tau; *pairs counts comparisons. */
static double collapse_cost(const struct curve *c, size_t nc, double tau, size_t *pairs)
{
    double s = 0.0;
    size_t p = 0;
    for (size_t a = 0; a < nc; a++)
        for (size_t b = 0; b < nc; b++) {
            if (a == b || c[b].n < 2)
                continue;
            const struct curve *A = &c[a], *B = &c[b];
            size_t j = 0;
            for (size_t i = 0; i < A->n; i++) {
                double x = A->lx[i];
                if (x < B->lx[0] || x > B->lx[B->n - 1])
                    continue;
                while (j + 2 < B->n && B->lx[j + 1] < x)
                    j++;
                double x0 = B->lx[j], x1 = B->lx[j + 1];
                double w = x1 > x0 ? (x - x0) / (x1 - x0) : 0.0;
                double y0 = B->lf[j] + tau * B->lm[j], y1 = B->lf[j + 1] + tau * B->lm[j + 1];
                double yb = (1 - w) * y0 + w * y1;
                double vb = (1 - w) * B->v[j] + w * B->v[j + 1];
                double ya = A->lf[i] + tau * A->lm[i];
                s += (ya - yb) * (ya - yb) / (A->v[i] + vb);
                p++;
            }
        }
    if (pairs)
        *pairs = p;
    return s;
}

fs_status fs_an_collapse_tau(const fs_an_bins *const *b, const double *ell, size_t n, double df,
                             double m_min, double min_count, fs_an_collapse *out, fs_error *e)
{
    memset(out, 0, sizeof *out);
    out->tau = out->tau_err = NAN;
    if (n < 2)
        return fs_fail(e, FS_EINVAL, "the collapse needs at least 2 values of ell, got %zu", n);
    if (!isfinite(df) || df <= 0)
        return fs_fail(e, FS_EINVAL, "the collapse needs a fractal dimension, got %g", df);
    struct curve *c = calloc(n, sizeof *c);
    if (!c)
        return fs_fail(e, FS_ENOMEM, "out of memory in the collapse");
    fs_status st = FS_OK;
    for (size_t k = 0; k < n && st == FS_OK; k++) {
        size_t nb = b[k]->n;
        c[k].lx = malloc((nb + 1) * sizeof(double));
        c[k].lm = malloc((nb + 1) * sizeof(double));
        c[k].lf = malloc((nb + 1) * sizeof(double));
        c[k].v = malloc((nb + 1) * sizeof(double));
        if (!c[k].lx || !c[k].lm || !c[k].lf || !c[k].v) {
            st = fs_fail(e, FS_ENOMEM, "out of memory in the collapse");
            break;
        }
        for (size_t i = 0; i < nb; i++) {
            if (b[k]->count[i] < min_count || !(b[k]->count[i] > 0) || b[k]->center[i] < m_min)
                continue;
            size_t j = c[k].n++;
            c[k].lm[j] = log(b[k]->center[i]);
            c[k].lx[j] = c[k].lm[j] - df * log(ell[k]);
            c[k].lf[j] = log(b[k]->density[i]);
            c[k].v[j] = 1.0 / b[k]->count[i];
        }
    }
    if (st == FS_OK) {
        /* Coarse scan, then golden section around the best grid point. */
        double best = INFINITY, bt = NAN;
        for (double tau = 0.5; tau <= 2.5 + 1e-12; tau += 0.005) {
            double s = collapse_cost(c, n, tau, NULL);
            if (s < best) {
                best = s;
                bt = tau;
            }
        }
        size_t pairs = 0;
        collapse_cost(c, n, bt, &pairs);
        if (!isfinite(bt) || pairs < 3) {
            st = fs_fail(e, FS_EINVAL,
                         "the curves of the collapse do not overlap (%zu compared points)", pairs);
        } else {
            double a = bt - 0.005, d = bt + 0.005;
            const double g = (sqrt(5.0) - 1) / 2;
            for (int it = 0; it < 60; it++) {
                double x1 = d - g * (d - a), x2 = a + g * (d - a);
                if (collapse_cost(c, n, x1, NULL) < collapse_cost(c, n, x2, NULL))
                    d = x2;
                else
                    a = x1;
            }
            double tau = (a + d) / 2, h = 0.01;
            double s0 = collapse_cost(c, n, tau, &pairs);
            double sp = collapse_cost(c, n, tau + h, NULL), sm = collapse_cost(c, n, tau - h, NULL);
            /* Every pair is compared in both directions, so chi2 = S/2 and
             * Delta chi2 = 1 gives sigma^2 = 4/S''. */
            double curv = (sp - 2 * s0 + sm) / (h * h);
            double scale = pairs > 1 ? s0 / (double)(pairs - 1) : 1.0;
            out->tau = tau;
            out->tau_err = curv > 0 ? sqrt(4.0 / curv) * (scale > 1 ? sqrt(scale) : 1.0) : NAN;
            out->cost = s0;
            out->pairs = pairs;
        }
    }
    for (size_t k = 0; k < n; k++) {
        free(c[k].lx);
        free(c[k].lm);
        free(c[k].lf);
        free(c[k].v);
    }
    free(c);
    return st;
}
