/* figures.c: the figures of a report, one per figure of the chapter: h(t)
 * for several ell (with the needle start), h_inf/h0 versus ell with the fit,
 * the chapter's slope and the t_s inset, f(m) with the dust-range fits and an
 * m^-tau guide, the collapse with this project's and with the chapter's
 * exponents, the local exponents and tau versus 1/ell with their
 * extrapolation and the chapter's values.  Each is a .dat with its data and a
 * .gp script beside it in REPORT/figures, written through the fig_* helpers
 * below (open, data blocks, settings, curves, close) and run through plot.c
 * when gnuplot is there. */
#include "an_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------ helpers */

/* A figure being written: name.dat and name.gp, both open, the chapter's
 * values for its series (NULL: none known, or no series), the data blocks
 * written so far and the curves of the plot command being written. */
typedef struct fig {
    ctx *c;
    FILE *dat, *gp;
    char dat_name[400], gp_name[400];
    const chapter *ch;
    int blocks, curves;
    long block_start; /* offset in dat after the header of the last block */
} fig;

/* Open name.dat (starting with the comment line header, if not NULL) and
 * name.gp (a width x height picture) for series s. */
static fs_status fig_open(ctx *c, const char *name, const series *s, int width, int height,
                          const char *header, fig *fg, fs_error *e)
{
    fs_status st;
    memset(fg, 0, sizeof *fg);
    fg->c = c;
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
    fs_plot_begin(fg->gp, name, width, height);
    return FS_OK;
}

/* End the plot command being written, if any. */
static void fig_endplot(fig *fg)
{
    if (fg->curves)
        fprintf(fg->gp, "\n");
    fg->curves = 0;
}

/* End the data block being written: an empty one gets a row "NaN" (no
 * point), so that gnuplot counts it and the indices of the later blocks
 * stay those written in their headers. */
static void fig_endblock(fig *fg)
{
    if (fg->blocks && ftell(fg->dat) == fg->block_start)
        fprintf(fg->dat, "NaN\n");
}

/* Close both files and run gnuplot on the script (a gnuplot failure is a
 * warning and a line in report.md, not an error of the analysis). */
static fs_status fig_close(fig *fg, fs_error *e)
{
    ctx *c = fg->c;
    fig_endplot(fg);
    fig_endblock(fg);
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

/* Start data block number fg->blocks (returned): two blank lines after the
 * previous one, then "# block K: " and the header. */
__attribute__((format(printf, 2, 3))) static int fig_block(fig *fg, const char *fmt, ...)
{
    fig_endblock(fg);
    if (fg->blocks)
        fprintf(fg->dat, "\n\n");
    fprintf(fg->dat, "# block %d: ", fg->blocks);
    va_list ap;
    va_start(ap, fmt);
    vfprintf(fg->dat, fmt, ap);
    va_end(ap);
    fprintf(fg->dat, "\n");
    fg->block_start = ftell(fg->dat);
    return fg->blocks++;
}

/* One line of settings (ends the plot command being written). */
__attribute__((format(printf, 2, 3))) static void fig_set(fig *fg, const char *fmt, ...)
{
    fig_endplot(fg);
    fprintf(fg->gp, "  ");
    va_list ap;
    va_start(ap, fmt);
    vfprintf(fg->gp, fmt, ap);
    va_end(ap);
    fprintf(fg->gp, "\n");
}

/* One curve of the plot command (the first starts it). */
__attribute__((format(printf, 2, 3))) static void fig_curve(fig *fg, const char *fmt, ...)
{
    fprintf(fg->gp, fg->curves++ ? ", \\\n       " : "  plot ");
    va_list ap;
    va_start(ap, fmt);
    vfprintf(fg->gp, fmt, ap);
    va_end(ap);
}

static void fig_axes(fig *fg, const char *x, const char *y)
{
    fig_set(fg, "set xlabel \"%s\"\n  set ylabel \"%s\"", x, y);
}

/* A gnuplot assignment; gnuplot spells a missing value NaN, not nan. */
static void fig_const(fig *fg, const char *name, double v)
{
    if (isfinite(v))
        fig_set(fg, "%s = %.10g", name, v);
    else
        fig_set(fg, "%s = NaN", name);
}

/* A y range over [lo, hi] widened to hold ch (the chapter's value), so that
 * the chapter's line is drawn inside the frame. */
static void fig_yrange(fig *fg, double lo, double hi, double ch)
{
    if (isfinite(ch)) {
        lo = isfinite(lo) ? fmin(lo, ch) : ch;
        hi = isfinite(hi) ? fmax(hi, ch) : ch;
    }
    if (!(isfinite(lo) && isfinite(hi)))
        return;
    double pad = hi > lo ? 0.1 * (hi - lo) : 0.05 * fmax(fabs(hi), 1e-3);
    fig_set(fg, "set yrange [%.6g:%.6g]", lo - pad, hi + pad);
}

/* "v ± err" for a title, "v" without an error, words without a value:
 * a title never prints nan. */
static const char *pm(char *buf, size_t n, double v, double err, const char *none)
{
    if (!isfinite(v))
        snprintf(buf, n, "%s", none);
    else if (!isfinite(err))
        snprintf(buf, n, "%.4f", v);
    else
        snprintf(buf, n, "%.4f ± %.4f", v, err);
    return buf;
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

static void span(double *lo, double *hi, double v, double err)
{
    if (!isfinite(v))
        return;
    double d = isfinite(err) ? err : 0;
    *lo = isfinite(*lo) ? fmin(*lo, v - d) : v - d;
    *hi = isfinite(*hi) ? fmax(*hi, v + d) : v + d;
}

static double err0(double err) { return isfinite(err) ? err : 0; }

static void group_title(char *buf, size_t n, const group *g, const char *extra)
{
    snprintf(buf, n, "ℓ = %lld (%zu run%s)%s", (long long)g->ell, g->nrun, g->nrun == 1 ? "" : "s",
             extra);
}

static const group *sgroup(const ctx *c, const series *s, size_t i) { return &c->groups[s->g[i]]; }

/* Does h_inf/h0 of group g enter the fits over ell (alpha, the local
 * exponents)? */
static int hinf_in_fit(const ctx *c, const group *g)
{
    return fs_an_in_fit_range(c->o, g->ell) && g->nfit > 0 && g->rel > 0;
}

/* The chapter's d_f of the collapse (its table says where it differs). */
static double chapter_collapse_df(const chapter *ch)
{
    return ch->df_collapse > 0 ? ch->df_collapse : ch->df;
}

/* ----------------------------------------------------------------- h(t) */

/* The curves of h(t) of group g as data block and plot: points (open for a
 * needle start) and the fitted relaxation, in colour lc. */
static void ht_curve(fig *fg, const group *g, size_t lc, const char *title)
{
    int b = fig_block(fg, "%s L = %lld ell = %lld init = %s; columns: t h_mean h_sd h_fit",
                      g->model, (long long)g->L, (long long)g->ell, g->init);
    for (size_t j = 0; j < g->nt; j++) {
        int fit = g->pooled_ok && g->t[j] >= (double)g->fit_from;
        fprintf(fg->dat, "%.0f %.10g %.10g %.10g\n", g->t[j], g->hmean[j], g->hsd[j],
                fit ? fs_an_relax_eval(&g->pooled, g->t[j]) : NAN);
    }
    int needle = !strcmp(g->init, "needle");
    fig_curve(fg, "\"%s\" index %d using 1:2 with points pt %d ps 0.6 lc %zu title \"%s\"",
              fg->dat_name, b, needle ? 6 : 7, lc, title);
    fig_curve(fg, "\"%s\" index %d using 1:4 with lines lw 2 dt %d lc %zu notitle", fg->dat_name, b,
              needle ? 2 : 1, lc);
}

/* The needle groups drawn with the dense series s: same model, variant, L. */
static int ht_is_partner(const series *s, const group *h)
{
    return !strcmp(s->init, "dense") && !strcmp(h->init, "needle") && !strcmp(h->model, s->model) &&
           !strcmp(h->variant, s->variant) && h->L == s->L;
}

/* The curves of the h(t) figure: the groups gi, then (for a dense series)
 * the needle starts at the same model, variant and L, each needle in the
 * colour of the dense curve at its ell.  Returns their number. */
static size_t ht_list(const ctx *c, const series *s, const size_t *gi, size_t ng, int by_init,
                      const group **g, size_t *lc)
{
    size_t n = 0;
    for (size_t i = 0; i < ng; i++, n++) {
        g[n] = &c->groups[gi[i]];
        lc[n] = i + 1;
    }
    for (size_t j = 0; !by_init && j < c->ngroups; j++) {
        if (!ht_is_partner(s, &c->groups[j]))
            continue;
        g[n] = &c->groups[j];
        lc[n] = n + 1;
        for (size_t i = 0; i < ng; i++)
            lc[n] = g[i]->ell == g[n]->ell ? i + 1 : lc[n];
        n++;
    }
    return n;
}

fs_status fs_an_fig_ht(ctx *c, const series *s, const size_t *gi, size_t ng, const char *name,
                       int by_init, fs_error *e)
{
    const group **g = calloc(ng + c->ngroups + 1, sizeof *g);
    size_t *lc = calloc(ng + c->ngroups + 1, sizeof *lc);
    fig fg;
    fs_status st = g && lc ? fig_open(c, name, s, 900, 650, NULL, &fg, e)
                           : fs_fail(e, FS_ENOMEM, "out of memory in figure %s", name);
    size_t n = st ? 0 : ht_list(c, s, gi, ng, by_init, g, lc);
    double y0 = 0, y = 0; /* the largest h at t = 0 and after */
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < g[i]->nt; j++) {
            if (j == 0)
                y0 = fmax(y0, g[i]->hmean[0]);
            else
                y = fmax(y, g[i]->hmean[j] + g[i]->hsd[j]);
        }
    /* A needle starts N high: the y range holds the later cycles, so that
     * the relaxation stays visible (the t = 0 point is then off scale). */
    if (!st && y > 0 && y0 > 2 * y)
        fig_set(&fg,
                "set yrange [0:%.6g]\n  set label 1 \"t = 0 off scale (needle start)\" at "
                "graph 0.02, graph 0.96",
                1.1 * y);
    if (!st) {
        fig_axes(&fg, "cycle t (cycles)", "filling height h (d)");
        fig_set(
            &fg,
            "set key outside right top Left reverse\n  set title \"%s: h(t) with fits h_∞ − (h_∞ − "
            "h_{init}) e^{−t/t_s}%s\"",
            s->label, n > ng ? "\\nopen symbols, dashed: needle start" : "");
    }
    char t[160];
    for (size_t i = 0; i < n; i++) {
        if (by_init)
            snprintf(t, sizeof t, "%s", fs_an_init_label(g[i]->init));
        else
            group_title(t, sizeof t, g[i], i >= ng ? ", needle start" : "");
        ht_curve(&fg, g[i], lc[i], t);
    }
    free(g);
    free(lc);
    return st ? st : fig_close(&fg, e);
}

/* ---------------------------------------------------- h_inf/h0 versus ell */

/* The prefactor of the power law ell^alpha through the centre (in log-log)
 * of the points in the fit, for comparing slopes. */
static double centre_prefactor(const ctx *c, const series *s, double alpha)
{
    double sx = 0, sy = 0;
    int n = 0;
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = sgroup(c, s, i);
        if (hinf_in_fit(c, g)) {
            sx += log((double)g->ell);
            sy += log(g->rel);
            n++;
        }
    }
    return n && isfinite(alpha) ? exp((sy - alpha * sx) / n) : NAN;
}

/* What the h_inf figure needs to know of its data before the plot. */
typedef struct hinf_info {
    int nres, out_of_fit, ts_out; /* resolved t_s; points not in the fits */
    double ts_hi, ell_hi;
    char left[400]; /* the ell whose t_s is left out of the inset, in words */
} hinf_info;

static void hinf_data(fig *fg, const series *s, hinf_info *q)
{
    const ctx *c = fg->c;
    memset(q, 0, sizeof *q);
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = sgroup(c, s, i);
        int in = hinf_in_fit(c, g), ok = fs_an_ts_resolved(g->ts, g->ts_err);
        int ts_in = ok && g->nfit > 0 && fs_an_in_fit_range(c->o, g->ell);
        fprintf(fg->dat, "%lld %.10g %.10g %.10g %.10g %.10g %.10g %d %d\n", (long long)g->ell,
                g->rel, err0(g->rel_err), ok ? g->ts : NAN, ok ? g->ts_err : NAN, g->srel,
                err0(g->srel_err), in, ts_in);
        q->out_of_fit |= !in && g->rel > 0;
        q->ts_out |= ok && !ts_in;
        q->ell_hi = fmax(q->ell_hi, (double)g->ell);
        if (ok) {
            q->nres++;
            q->ts_hi = fmax(q->ts_hi, g->ts + g->ts_err);
            continue;
        }
        const char *why = !isfinite(g->ts) ? "no fit" : g->ts < 1 ? "< 1 cycle" : "error > value";
        size_t k = strlen(q->left);
        snprintf(q->left + k, sizeof q->left - k, "%s%lld (%s)", k ? ", " : "", (long long)g->ell,
                 why);
    }
}

/* The t_s inset: resolved t_s only, in a range set by them; the left-out
 * ell named in a line inside the inset. */
static void hinf_inset(fig *fg, const series *s, const hinf_info *q)
{
    fig_set(fg, "unset logscale\n  unset title\n  unset label\n  set origin 0.55,0.12\n"
                "  set size 0.4,0.4\n  unset key");
    fig_axes(fg, "ℓ (d)", "t_s (cycles)");
    fig_set(fg, "set xrange [0:%.6g]\n  set yrange [0:%.6g]", 1.1 * q->ell_hi, 1.2 * q->ts_hi);
    if (q->left[0])
        fig_set(fg, "set label 2 \"t_s left out, ℓ = %s\" at graph 0.03, graph 0.92 font \",8\"",
                q->left);
    const char *d = fg->dat_name;
    fig_curve(fg, "\"%s\" using 1:($9>0?$4:1/0):5 with yerrorbars pt 7 lc 1", d);
    if (q->ts_out)
        fig_curve(fg, "\"%s\" using 1:($9>0?1/0:$4):5 with yerrorbars pt 7 lc rgb \"gray60\"", d);
    if (s->ts_ok)
        fig_curve(fg, "[0:*] ts0 + ts1*x with lines lw 2 lc 1");
}

/* The constants of the h_inf script (the fitted line, the chapter's slope
 * through the centre of the fitted points, the t_s line) and its title: the
 * fit over ell and the headline alpha, in words where they are missing. */
static void hinf_head(fig *fg, const series *s)
{
    double ach = fg->ch ? fg->ch->alpha : NAN;
    fig_const(fg, "A", s->alpha_ok ? exp(s->afit.c0) : NAN);
    fig_const(fg, "alpha", s->alpha_ok ? s->alpha : NAN);
    fig_const(fg, "Ach", centre_prefactor(fg->c, s, ach));
    fig_const(fg, "alpha_ch", ach);
    fig_const(fg, "ts0", s->ts_ok ? s->tsfit.c0 : NAN);
    fig_const(fg, "ts1", s->ts_ok ? s->tsfit.c1 : NAN);
    char t1[160], t2[64], hv[200], src[200];
    gp_text(src, sizeof src, s->h_alpha.source);
    if (s->alpha_ok)
        snprintf(t1, sizeof t1, "α = %s (fit over ℓ = %lld–%lld)",
                 pm(t2, sizeof t2, s->alpha, s->alpha_err, ""), (long long)s->fit_lo,
                 (long long)s->fit_hi);
    else
        snprintf(t1, sizeof t1, "α: %s",
                 !s->fit_lo               ? "no ℓ in the fit range"
                 : s->fit_lo == s->fit_hi ? "only one ℓ"
                                          : "no fit (fewer than two fitted h_∞)");
    fig_set(fg,
            "set multiplot\n  set logscale xy\n  set key top left\n  set title \"%s: "
            "%s\\nheadline α%s%s\"",
            s->label, t1, isfinite(s->h_alpha.v) ? " = " : ": ",
            pm(hv, sizeof hv, s->h_alpha.v, s->h_alpha.err, src));
}

fs_status fs_an_fig_hinf(ctx *c, const series *s, const char *name, fs_error *e)
{
    fig fg;
    fs_status st = fig_open(c, name, s, 900, 650,
                            "# ell h_inf/h0 err t_s t_s_err h_steady/h0 err in_fit ts_in_line "
                            "(t_s NaN: unresolved, left out; in_fit 0: not in the fit of alpha)",
                            &fg, e);
    if (st)
        return st;
    hinf_info q;
    hinf_data(&fg, s, &q);
    hinf_head(&fg, s);
    fig_axes(&fg, "fragmentation length ℓ (d)", "h_∞ / h_0");
    if (s->ng == 1) /* one point: a range around it */
        fig_set(&fg, "set xrange [%.6g:%.6g]", 0.5 * q.ell_hi, 2 * q.ell_hi);
    if (!q.nres)
        fig_set(&fg,
                "set label 2 \"t_s unresolved at every ℓ: no inset\" at graph 0.55, graph 0.1");
    const char *d = fg.dat_name;
    fig_curve(&fg,
              "\"%s\" using 1:6:7 with yerrorbars pt 4 ps 1.6 lc 2 title \"steady-state "
              "mean\"",
              d);
    fig_curve(&fg, "\"%s\" using 1:($8>0?$2:1/0):3 with yerrorbars pt 7 lc 1 title \"fit of h(t)\"",
              d);
    if (q.out_of_fit)
        fig_curve(&fg,
                  "\"%s\" using 1:($8>0?1/0:$2):3 with yerrorbars pt 7 lc rgb \"gray60\" "
                  "title \"not in fit\"",
                  d);
    if (s->alpha_ok)
        fig_curve(&fg, "[%lld:%lld] A*x**alpha with lines lw 2 lc 1 title \"A ℓ^α, α = %.4g\"",
                  (long long)s->fit_lo, (long long)s->fit_hi, s->alpha);
    if (fg.ch)
        fig_curve(&fg,
                  "Ach*x**alpha_ch with lines dt 2 lw 2 lc rgb \"black\" title \"chapter: "
                  "slope α = %.4g\"",
                  fg.ch->alpha);
    if (q.nres)
        hinf_inset(&fg, s, &q);
    return fig_close(&fg, e);
}

/* ------------------------------------------------------ local exponents */

/* One panel of the local-exponent figure: the local values (block 0,
 * columns ycol and ycol + 1), the extrapolated value (block 1, same
 * columns), the line to 1/ell = 0 and the chapter's value (chname: what it
 * is) as a dashed line, inside the y range [lo, hi] widened to hold it. */
static void local_panel(fig *fg, int ycol, const char *sym, const fs_an_extrap *x, double lo,
                        double hi, double ch, const char *chname)
{
    fig_yrange(fg, lo, hi, ch);
    fig_set(fg, "set ylabel \"local %s\"\n  set title \"local %s: %s\"", sym, sym,
            x->kind == FS_AN_X_FIT   ? "extrapolated linearly in 1/ℓ"
            : x->kind == FS_AN_X_TWO ? "a line through two points"
            : x->kind == FS_AN_X_ONE ? "only two ℓ: no extrapolation"
                                     : "only one ℓ");
    const char *d = fg->dat_name;
    fig_curve(fg,
              "\"%s\" index 0 using 1:%d:%d with yerrorbars pt 7 lc 1 title \"between "
              "successive ℓ\"",
              d, ycol, ycol + 1);
    if (x->kind >= FS_AN_X_TWO) {
        fig_curve(fg,
                  "\"%s\" index 1 using 1:%d:%d with yerrorbars pt 5 ps 1.3 lc 2 title "
                  "\"ℓ → ∞: %.4g\"",
                  d, ycol, ycol + 1, x->value);
        fig_curve(fg, "[0:*] %.10g + %.10g*x with lines lw 2 lc 2 title \"linear in 1/ℓ\"",
                  x->value, x->slope);
    }
    if (isfinite(ch))
        fig_curve(fg, "%.10g with lines dt 2 lw 2 lc rgb \"black\" title \"chapter: %s = %.4g\"",
                  ch, chname, ch);
}

fs_status fs_an_fig_local(ctx *c, const series *s, const char *name, fs_error *e)
{
    fig fg;
    fs_status st = fig_open(c, name, s, 1500, 560, NULL, &fg, e);
    if (st)
        return st;
    fig_block(&fg, "local exponents; columns: 1/ell_mid alpha err tau_mom err ell1 ell2 beta err");
    double lo[3] = {NAN, NAN, NAN}, hi[3] = {NAN, NAN, NAN};
    for (size_t k = 0; k < s->nloc; k++) {
        const local_exp *q = &s->loc[k];
        fprintf(fg.dat, "%.10g %.10g %.10g %.10g %.10g %lld %lld %.10g %.10g\n", 1.0 / q->ell_mid,
                q->alpha, q->alpha_err, q->tau_mom, q->tau_mom_err, (long long)q->ell1,
                (long long)q->ell2, q->beta, q->beta_err);
        span(&lo[0], &hi[0], q->alpha, q->alpha_err);
        span(&lo[1], &hi[1], q->beta, q->beta_err);
        span(&lo[2], &hi[2], q->tau_mom, q->tau_mom_err);
    }
    const fs_an_extrap *x[3] = {&s->x_alpha, &s->x_beta, &s->x_taumom};
    fig_block(&fg, "ell -> infinity, the same columns (ell1 = ell2 = 0)");
    fprintf(fg.dat, "0 %.10g %.10g %.10g %.10g 0 0 %.10g %.10g\n", x[0]->value, x[0]->value_err,
            x[2]->value, x[2]->value_err, x[1]->value, x[1]->value_err);
    for (int k = 0; k < 3; k++)
        span(&lo[k], &hi[k], x[k]->value, x[k]->value_err);
    const chapter *ch = fg.ch;
    fig_set(&fg,
            "set multiplot layout 1,3 title \"%s: local exponents between successive ℓ\"\n"
            "  set xlabel \"1/ℓ_{mid} (1/d)\"\n  set xrange [-0.01:*]\n  set offsets 0, graph "
            "0.04, 0, 0\n  set key below font \",9\"",
            s->label);
    local_panel(&fg, 2, "α", x[0], lo[0], hi[0], ch ? ch->alpha : NAN, "α");
    local_panel(&fg, 8, "β", x[1], lo[1], hi[1], ch ? ch->df * (2 - ch->tau) : NAN, "d_f (2 − τ)");
    local_panel(&fg, 4, "τ_{mom}", x[2], lo[2], hi[2], ch ? ch->tau : NAN, "τ");
    return fig_close(&fg, e);
}

/* ------------------------------------------------------------------ f(m) */

/* The guide m^-tau for f(m): the chapter's tau (else this project's), drawn
 * a factor 3 above the first bin of the largest ell, over its bins. */
static void fm_guide(fig *fg, const series *s)
{
    const ctx *c = fg->c;
    const group *g = NULL;
    for (size_t i = 0; i < s->ng; i++)
        if (sgroup(c, s, i)->bins_ok && sgroup(c, s, i)->bins.n > 0)
            g = sgroup(c, s, i);
    double tau = fg->ch ? fg->ch->tau : s->h_tau.v;
    if (!g || !isfinite(tau))
        return;
    const fs_an_bins *b = &g->bins;
    double m0 = b->center[0], m1 = b->center[b->n - 1], amp = 3 * b->density[0] * pow(m0, tau);
    fig_curve(fg,
              "[%.6g:%.6g] %.10g*x**(-%.10g) with lines dt 3 lw 2 lc rgb \"gray30\" title "
              "\"guide m^{−τ}, %s τ = %.4g\"",
              m0, m1, amp, tau, fg->ch ? "chapter" : "this project:", tau);
}

static fs_status fig_fm_plain(ctx *c, const series *s, const char *name, fs_error *e)
{
    fig fg;
    fs_status st = fig_open(c, name, s, 900, 650, NULL, &fg, e);
    if (st)
        return st;
    fig_set(&fg,
            "set logscale xy\n  set format y \"10^{%%L}\"\n  set key top right\n"
            "  set title \"%s: f(m), logarithmic bins\\nblack dashed: power-law fits over "
            "each dust range\"",
            s->label);
    fig_axes(&fg, "fragment mass m (particles)", "f(m) (1/particles)");
    char t[160];
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = sgroup(c, s, i);
        int b = fig_block(&fg, "ell = %lld; columns: m_center f(m) error count m_lo m_hi",
                          (long long)g->ell);
        for (size_t j = 0; g->bins_ok && j < g->bins.n; j++)
            if (g->bins.count[j] > 0)
                fprintf(fg.dat, "%.10g %.10g %.10g %.17g %.0f %.0f\n", g->bins.center[j],
                        g->bins.density[j], g->bins.density_err[j], g->bins.count[j], g->bins.lo[j],
                        g->bins.hi[j] - 1);
        group_title(t, sizeof t, g, "");
        fig_curve(&fg, "\"%s\" index %d using 1:2 with linespoints pt 7 ps 0.6 lc %zu title \"%s\"",
                  fg.dat_name, b, i + 1, t);
    }
    fm_guide(&fg, s);
    /* the dust-range fits after every curve, so they are drawn on top, in
     * a colour no data curve has */
    int first = 1;
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = sgroup(c, s, i);
        if (!g->tau_ok)
            continue;
        fig_curve(&fg,
                  "[%.6g:%.6g] exp(%.10g) * x**(-%.10g) with lines dt 2 lw 3 lc rgb "
                  "\"black\" %s",
                  g->tau.m_lo, g->tau.m_hi, g->tau.ln_amp, g->tau.tau,
                  first ? "title \"dust-range fits\"" : "notitle");
        first = 0;
    }
    return fig_close(&fg, e);
}

/* ------------------------------------------------------------- collapse */

/* This project's exponents for the collapse: the headline d_f and tau;
 * without them d_f of the fit over ell with tau_col (else tau_fit
 * extrapolated). */
static const char *project_exponents(const series *s, double *df, double *tau)
{
    if (isfinite(s->h_df.v) && isfinite(s->h_tau.v)) {
        *df = s->h_df.v;
        *tau = s->h_tau.v;
        return "this project (headline)";
    }
    *df = s->df;
    *tau = s->col_ok ? s->col.tau : s->tau_inf;
    return s->col_ok ? "this project (d_f fitted, τ_{col})" : "this project (d_f fitted, τ_{fit∞})";
}

/* One panel of the collapse: a data block per ell with
 * m/ell^df, m^tau f, its error, and the m and f(m) they come from. */
static void collapse_panel(fig *fg, const series *s, const char *who, double df, double tau)
{
    const ctx *c = fg->c;
    char a[48], b[48];
    fig_set(fg, "set title \"%s: d_f = %s, τ = %s\"", who,
            pm(a, sizeof a, df, NAN, "not determined"),
            pm(b, sizeof b, tau, NAN, "not determined"));
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = sgroup(c, s, i);
        int k = fig_block(fg,
                          "%s, ell = %lld; columns: m/ell^df m^tau*f error m_center f(m) (df = "
                          "%.10g, tau = %.10g)",
                          who, (long long)g->ell, df, tau);
        const fs_an_bins *bn = &g->bins;
        for (size_t j = 0; g->bins_ok && j < bn->n; j++)
            if (bn->count[j] > 0)
                fprintf(fg->dat, "%.10g %.10g %.10g %.10g %.10g\n",
                        bn->center[j] / pow((double)g->ell, df),
                        pow(bn->center[j], tau) * bn->density[j],
                        pow(bn->center[j], tau) * bn->density_err[j], bn->center[j],
                        bn->density[j]);
        char t[160];
        group_title(t, sizeof t, g, "");
        fig_curve(fg, "\"%s\" index %d using 1:2 with linespoints pt 7 ps 0.6 lc %zu title \"%s\"",
                  fg->dat_name, k, i + 1, t);
    }
}

static fs_status fig_collapse(ctx *c, const series *s, const char *name, fs_error *e)
{
    fig fg;
    const chapter *ch = fs_an_chapter_for(s->model, s->variant);
    fs_status st = fig_open(c, name, s, ch ? 1500 : 900, 600, NULL, &fg, e);
    if (st)
        return st;
    fig_set(&fg,
            "set multiplot layout 1,%d title \"%s: data collapse\"\n  set logscale xy\n"
            "  set format y \"10^{%%L}\"\n  set key bottom left",
            ch ? 2 : 1, s->label);
    fig_axes(&fg, "m / ℓ^{d_f} (particles / d^{d_f})", "m^τ f(m) (particles^{τ−1})");
    double df, tau;
    const char *who = project_exponents(s, &df, &tau);
    collapse_panel(&fg, s, who, df, tau);
    if (ch)
        collapse_panel(&fg, s, "the chapter", chapter_collapse_df(ch), ch->tau);
    return fig_close(&fg, e);
}

fs_status fs_an_fig_fm(ctx *c, const series *s, const char *name, int collapse, fs_error *e)
{
    return collapse ? fig_collapse(c, s, name, e) : fig_fm_plain(c, s, name, e);
}

/* ------------------------------------------------------ tau versus 1/ell */

/* The data of the tau figure; the y span of everything drawn, and how many
 * tau_fit(ell) lie inside and outside the fit range. */
static void tau_data(fig *fg, const series *s, double *lo, double *hi, int *n_in, int *n_out)
{
    const ctx *c = fg->c;
    fig_block(fg, "tau_fit at each ell; columns: 1/ell tau err ell m_lo m_hi in_fit");
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = sgroup(c, s, i);
        if (!g->tau_ok)
            continue;
        int in = fs_an_in_fit_range(c->o, g->ell);
        fprintf(fg->dat, "%.10g %.10g %.10g %lld %g %g %d\n", 1.0 / (double)g->ell, g->tau.tau,
                g->tau.tau_err, (long long)g->ell, g->tau.m_lo, g->tau.m_hi, in);
        span(lo, hi, g->tau.tau, g->tau.tau_err);
        *(in ? n_in : n_out) += 1;
    }
    const double est[4][2] = {{s->x_taufit.value, s->x_taufit.value_err},
                              {s->tau_mom, s->tau_mom_err},
                              {s->col.tau, s->col.tau_err},
                              {s->x_taumom.value, s->x_taumom.value_err}};
    static const char *what[4] = {"tau_fit extrapolated", "tau_mom of the fit over ell", "tau_col",
                                  "local tau_mom extrapolated"};
    for (int k = 0; k < 4; k++) {
        fig_block(fg, "%s at 1/ell = 0; columns: x tau err", what[k]);
        fprintf(fg->dat, "0 %.10g %.10g\n", est[k][0], err0(est[k][1]));
        span(lo, hi, est[k][0], est[k][1]);
    }
    fig_block(fg, "local tau_mom; columns: 1/ell_mid tau err");
    for (size_t k = 0; k < s->nloc; k++) {
        fprintf(fg->dat, "%.10g %.10g %.10g\n", 1.0 / s->loc[k].ell_mid, s->loc[k].tau_mom,
                s->loc[k].tau_mom_err);
        span(lo, hi, s->loc[k].tau_mom, s->loc[k].tau_mom_err);
    }
}

/* The estimators at 1/ell = 0 (blocks 1-4), side by side, and the lines
 * to 1/ell = 0 of the two extrapolations. */
static void tau_limits(fig *fg, const series *s)
{
    static const char *lab[4] = {"τ_{fit} extrapolated", "τ_{mom} (fit over all ℓ)", "τ_{col}",
                                 "local τ_{mom} extrapolated"};
    static const int pt[4] = {5, 9, 11, 13}, lc[4] = {2, 3, 4, 6};
    const double v[4] = {s->x_taufit.value, s->tau_mom, s->col.tau, s->x_taumom.value};
    for (int k = 0; k < 4; k++)
        if (isfinite(v[k]))
            fig_curve(fg,
                      "\"%s\" index %d using ($1+%.3f):2:3 with yerrorbars pt %d ps 1.3 "
                      "lc %d title \"%s\"",
                      fg->dat_name, k + 1, 0.002 * k, pt[k], lc[k], lab[k]);
    if (s->x_taufit.kind >= FS_AN_X_TWO)
        fig_curve(fg,
                  "[0:*] %.10g + %.10g*x with lines lw 2 lc 2 title \"τ_{fit}: linear in "
                  "1/ℓ\"",
                  s->x_taufit.value, s->x_taufit.slope);
    if (s->x_taumom.kind >= FS_AN_X_TWO)
        fig_curve(fg,
                  "[0:*] %.10g + %.10g*x with lines lw 2 dt 4 lc 6 title \"local τ_{mom}: "
                  "linear in 1/ℓ\"",
                  s->x_taumom.value, s->x_taumom.slope);
}

fs_status fs_an_fig_tau(ctx *c, const series *s, const char *name, fs_error *e)
{
    fig fg;
    fs_status st = fig_open(c, name, s, 1000, 650, NULL, &fg, e);
    if (st)
        return st;
    double lo = NAN, hi = NAN, cht = fg.ch ? fg.ch->tau : NAN;
    int n_in = 0, n_out = 0;
    tau_data(&fg, s, &lo, &hi, &n_in, &n_out);
    char src[200], v[64];
    gp_text(src, sizeof src, s->h_tau.source);
    fig_yrange(&fg, lo, hi, cht);
    fig_axes(&fg, "1/ℓ (1/d)", "τ");
    fig_set(&fg,
            "set key outside right top font \",9\"\n  set xrange [-0.01:*]\n  set offsets 0, graph "
            "0.04, 0, 0\n  set title "
            "\"%s: τ = %s\\n(%s)\"",
            s->label, pm(v, sizeof v, s->h_tau.v, s->h_tau.err, "not determined"), src);
    const char *d = fg.dat_name;
    fig_curve(&fg, "1/0 notitle");
    if (n_in)
        fig_curve(&fg,
                  "\"%s\" index 0 using 1:($7>0?$2:1/0):3 with yerrorbars pt 7 lc 1 title "
                  "\"τ_{fit}(ℓ), dust range\"",
                  d);
    if (n_out)
        fig_curve(&fg,
                  "\"%s\" index 0 using 1:($7>0?1/0:$2):3 with yerrorbars pt 7 lc rgb "
                  "\"gray60\" title \"not in fit\"",
                  d);
    if (s->nloc)
        fig_curve(&fg,
                  "\"%s\" index 5 using 1:2:3 with yerrorbars pt 6 lc 6 title \"local "
                  "τ_{mom}\"",
                  d);
    tau_limits(&fg, s);
    if (isfinite(cht))
        fig_curve(&fg, "%.10g with lines dt 2 lw 2 lc rgb \"black\" title \"chapter: τ = %.4g\"",
                  cht, cht);
    return fig_close(&fg, e);
}
