/* group.c: runs into groups (model, variant, init, L, ell) and groups into
 * series (model, variant, init, L); per run the h(t) fit and the steady-state
 * means, per group the seed statistics and the pooled fragment histogram. */
#include "an_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_run_seed(const void *a, const void *b, const fs_an_run *runs)
{
    const fs_an_run *x = &runs[*(const size_t *)a], *y = &runs[*(const size_t *)b];
    if (x->seed != y->seed)
        return x->seed < y->seed ? -1 : 1;
    return strcmp(x->dir, y->dir);
}

/* qsort has no context argument in C17; an insertion sort keeps this local. */
static void sort_runs(size_t *idx, size_t n, const fs_an_run *runs)
{
    for (size_t i = 1; i < n; i++) {
        size_t v = idx[i], j = i;
        while (j > 0 && cmp_run_seed(&idx[j - 1], &v, runs) > 0) {
            idx[j] = idx[j - 1];
            j--;
        }
        idx[j] = v;
    }
}

static double mean_of(const double *v, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++)
        s += v[i];
    return n ? s / (double)n : NAN;
}

static double sem_of(const double *v, size_t n)
{
    if (n < 2)
        return NAN;
    double m = mean_of(v, n), s = 0;
    for (size_t i = 0; i < n; i++)
        s += (v[i] - m) * (v[i] - m);
    return sqrt(s / (double)(n - 1) / (double)n);
}

/* First row of the h(t) fits (see fs_an_options.fit_from). */
static int64_t fit_start(const fs_an_options *o, const char *init, int64_t nrows)
{
    int64_t t0 = o->fit_from >= 0 ? o->fit_from : !strcmp(init, "needle") ? 1 : 0;
    return t0 < nrows ? t0 : nrows;
}

fs_status fs_an_analyse_run(const fs_an_options *o, const fs_an_run *r, run_result *out)
{
    fs_error e;
    memset(out, 0, sizeof *out);
    int64_t t0 = fit_start(o, r->init, r->nrows);
    out->fit_ok = fs_an_fit_relax(r->t + t0, r->h + t0, (size_t)(r->nrows - t0), &out->fit, &e) ==
                  FS_OK;
    double s = 0, s2 = 0, mm = 0, mm2 = 0;
    size_t n = 0, nf = 0;
    for (int64_t i = r->steady_from; i < r->nrows; i++) {
        s += r->h[i];
        s2 += r->h[i] * r->h[i];
        n++;
        if (r->fragments[i] > 0) {
            double v = (double)r->N / r->fragments[i];
            mm += v;
            mm2 += v * v;
            nf++;
        }
    }
    out->steady_mean = n ? s / (double)n : NAN;
    out->steady_sem = n > 1 ? sqrt(fmax(0, s2 / (double)n - out->steady_mean * out->steady_mean) /
                                   (double)(n - 1))
                            : NAN;
    double cm = 0, cc = 0;
    for (int64_t i = 0; i < r->nm; i++) {
        cm += (double)r->m[i] * r->count[i];
        cc += r->count[i];
    }
    out->mbar = cm / cc;
    double mmean = nf ? mm / (double)nf : NAN;
    out->mbar_sem = nf > 1 ? sqrt(fmax(0, mm2 / (double)nf - mmean * mmean) / (double)(nf - 1))
                           : NAN;
    return FS_OK;
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return x < y ? -1 : x > y;
}

/* Pool the histograms of the group's runs (sum of counts per mass). */
static fs_status pool_fragments(ctx *c, group *g, fs_error *e)
{
    size_t tot = 0;
    for (size_t k = 0; k < g->nrun; k++)
        tot += (size_t)c->runs[g->run[k]].nm;
    int64_t *all = malloc((tot + 1) * sizeof *all);
    if (!all)
        return fs_fail(e, FS_ENOMEM, "out of memory pooling histograms");
    size_t n = 0;
    for (size_t k = 0; k < g->nrun; k++) {
        const fs_an_run *r = &c->runs[g->run[k]];
        for (int64_t i = 0; i < r->nm; i++)
            all[n++] = r->m[i];
    }
    qsort(all, n, sizeof *all, cmp_i64);
    size_t u = 0;
    for (size_t i = 0; i < n; i++)
        if (u == 0 || all[i] != all[u - 1])
            all[u++] = all[i];
    g->m = all;
    g->nm = u;
    g->count = calloc(u + 1, sizeof *g->count);
    if (!g->count)
        return fs_fail(e, FS_ENOMEM, "out of memory pooling histograms");
    for (size_t k = 0; k < g->nrun; k++) {
        const fs_an_run *r = &c->runs[g->run[k]];
        size_t j = 0;
        for (int64_t i = 0; i < r->nm; i++) {
            while (g->m[j] < r->m[i])
                j++;
            g->count[j] += r->count[i];
        }
    }
    return FS_OK;
}

/* Mean h(t) over the seeds, up to the shortest run, and the mean h0. */
static fs_status mean_curve(ctx *c, group *g, fs_error *e)
{
    size_t nt = (size_t)c->runs[g->run[0]].nrows;
    double h0 = 0;
    for (size_t k = 0; k < g->nrun; k++) {
        const fs_an_run *r = &c->runs[g->run[k]];
        if ((size_t)r->nrows < nt)
            nt = (size_t)r->nrows;
        h0 += r->h0;
    }
    g->h0 = h0 / (double)g->nrun;
    g->nt = nt;
    g->t = malloc(nt * sizeof(double));
    g->hmean = calloc(nt, sizeof(double));
    g->hsd = calloc(nt, sizeof(double));
    if (!g->t || !g->hmean || !g->hsd)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    for (size_t i = 0; i < nt; i++) {
        double s = 0, s2 = 0;
        for (size_t k = 0; k < g->nrun; k++) {
            double v = c->runs[g->run[k]].h[i];
            s += v;
            s2 += v * v;
        }
        g->t[i] = (double)i;
        g->hmean[i] = s / (double)g->nrun;
        g->hsd[i] = g->nrun > 1
                        ? sqrt(fmax(0, (s2 - s * s / (double)g->nrun) / (double)(g->nrun - 1)))
                        : 0;
    }
    return FS_OK;
}

fs_status fs_an_analyse_group(ctx *c, group *g, fs_error *e)
{
    sort_runs(g->run, g->nrun, c->runs);
    fs_status st0 = mean_curve(c, g, e);
    if (st0)
        return st0;
    fs_error fe;
    g->fit_from = fit_start(c->o, g->init, (int64_t)g->nt);
    g->pooled_ok = fs_an_fit_relax(g->t + g->fit_from, g->hmean + g->fit_from,
                                   g->nt - (size_t)g->fit_from, &g->pooled, &fe) == FS_OK;

    /* Seed statistics: h_inf/h0 and t_s from each seed's own fit; the error is
     * the standard error of the mean over seeds (the scatter between seeds),
     * or the fit's own error when there is a single seed. */
    /* the five per-seed arrays in one block: one allocation to check and to free */
    double *rel = calloc(5 * g->nrun, sizeof(double));
    if (!rel)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    double *ts = rel + g->nrun, *hi = ts + g->nrun, *sr = hi + g->nrun, *mb = sr + g->nrun;
    size_t nf = 0;
    for (size_t k = 0; k < g->nrun; k++) {
        const fs_an_run *r = &c->runs[g->run[k]];
        const run_result *q = &c->res[g->run[k]];
        sr[k] = q->steady_mean / r->h0;
        mb[k] = q->mbar;
        if (q->fit_ok) {
            rel[nf] = q->fit.hinf / r->h0;
            ts[nf] = q->fit.ts;
            hi[nf] = q->fit.hinit / r->h0;
            nf++;
        }
    }
    g->nfit = (int)nf;
    g->rel = mean_of(rel, nf);
    g->ts = mean_of(ts, nf);
    g->hinit_rel = mean_of(hi, nf);
    g->srel = mean_of(sr, g->nrun);
    g->mbar = mean_of(mb, g->nrun);
    if (nf >= 2) {
        g->rel_err = sem_of(rel, nf);
        g->ts_err = sem_of(ts, nf);
    } else if (nf == 1) {
        const run_result *q = NULL;
        const fs_an_run *r = NULL;
        for (size_t k = 0; k < g->nrun; k++)
            if (c->res[g->run[k]].fit_ok) {
                q = &c->res[g->run[k]];
                r = &c->runs[g->run[k]];
            }
        g->rel_err = q->fit.hinf_err / r->h0;
        g->ts_err = q->fit.ts_err;
    } else {
        g->rel_err = g->ts_err = NAN;
    }
    if (g->nrun >= 2) {
        g->srel_err = sem_of(sr, g->nrun);
        g->mbar_err = sem_of(mb, g->nrun);
    } else {
        g->srel_err = c->res[g->run[0]].steady_sem / c->runs[g->run[0]].h0;
        g->mbar_err = c->res[g->run[0]].mbar_sem;
    }
    free(rel);

    /* Fragments: pooled histogram, log bins, tau over the dust range. */
    fs_status st = pool_fragments(c, g, e);
    if (st)
        return st;
    g->bins_ok = fs_an_logbin(g->m, g->count, g->nm, c->o->per_decade, &g->bins, &fe) == FS_OK;
    if (!g->bins_ok) {
        fs_an_scopy(g->tau_note, sizeof g->tau_note, fe.msg);
    } else {
        g->tau_ok = fs_an_fit_tau(&g->bins, &c->o->dust, &g->tau, &fe) == FS_OK;
        if (!g->tau_ok)
            fs_an_scopy(g->tau_note, sizeof g->tau_note, fe.msg);
    }
    return FS_OK;
}


/* prefix + suffix into buf, shortening the prefix when it does not fit, so
 * that the key parts in the suffix (L, ell) always survive. */
static void key_name(char *buf, size_t n, const char *prefix, const char *suffix)
{
    size_t ls = strlen(suffix), lp = strlen(prefix);
    if (ls >= n)
        ls = n - 1;
    if (lp > n - 1 - ls)
        lp = n - 1 - ls;
    memcpy(buf, prefix, lp);
    memcpy(buf + lp, suffix, ls);
    buf[lp + ls] = '\0';
}

/* Sort groups by (model, variant, init, L, ell) for a stable report. */
static void sort_groups(ctx *c)
{
    for (size_t i = 1; i < c->ngroups; i++) {
        group v = c->groups[i];
        size_t j = i;
        while (j > 0) {
            const group *p = &c->groups[j - 1];
            int d = strcmp(p->model, v.model);
            if (!d)
                d = strcmp(p->variant, v.variant);
            if (!d)
                d = strcmp(p->init, v.init);
            if (!d)
                d = p->L > v.L ? 1 : p->L < v.L ? -1 : 0;
            if (!d)
                d = p->ell > v.ell ? 1 : p->ell < v.ell ? -1 : 0;
            if (d <= 0)
                break;
            c->groups[j] = c->groups[j - 1];
            j--;
        }
        c->groups[j] = v;
    }
}

/* Two runs of a group with the same seed and N are the same draw (a rerun, a
 * copy): pooled as two seeds they understate the scatter between seeds.  A
 * warning names each such pair (the first of its kind per group). */
static void warn_repeated_seeds(const ctx *c)
{
    for (size_t j = 0; j < c->ngroups; j++) {
        const group *g = &c->groups[j];
        for (size_t a = 0; a < g->nrun; a++)
            for (size_t b = a + 1; b < g->nrun; b++) {
                const fs_an_run *x = &c->runs[g->run[a]], *y = &c->runs[g->run[b]];
                if (x->seed != y->seed || x->N != y->N)
                    continue;
                fs_an_warn(c,
                           "group %s: %s and %s have the same seed %lld and N: the same draw, "
                           "pooled anyway as two seeds, which understates the error bars "
                           "(leave one out)",
                           g->name, x->dir, y->dir, (long long)x->seed);
                a = b = g->nrun; /* one warning per group */
            }
    }
}

fs_status fs_an_build_groups(ctx *c, fs_error *e)
{
    c->groups = calloc(c->nruns, sizeof *c->groups);
    if (!c->groups)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    for (size_t i = 0; i < c->nruns; i++) {
        const fs_an_run *r = &c->runs[i];
        size_t j;
        for (j = 0; j < c->ngroups; j++) {
            const group *g = &c->groups[j];
            /* h_inf/h0 at fixed ell depends on L (finite-size effects), so
             * runs of different L are never pooled; N is not part of the
             * key (every height is divided by its own run's h0). */
            if (!strcmp(g->model, r->model) && !strcmp(g->variant, r->variant) &&
                !strcmp(g->init, r->init) && g->L == r->L && g->ell == r->ell)
                break;
        }
        group *g = &c->groups[j];
        if (j == c->ngroups) {
            c->ngroups++;
            strcpy(g->model, r->model);
            strcpy(g->variant, r->variant);
            strcpy(g->init, r->init);
            g->L = r->L;
            g->ell = r->ell;
            g->D = r->D;
            g->N_min = g->N_max = r->N;
            g->run = malloc(c->nruns * sizeof *g->run);
            if (!g->run)
                return fs_fail(e, FS_ENOMEM, "out of memory");
            /* A long init path may shorten the name (never its L and ell);
             * the group stays apart in memory, only its directory name could
             * collide. */
            char pre[3 * FS_PATH_MAX], suf[64];
            snprintf(pre, sizeof pre, "%s_%s_%s", r->model, r->variant, fs_an_init_label(r->init));
            snprintf(suf, sizeof suf, "_L%lld_ell%lld", (long long)r->L, (long long)r->ell);
            key_name(g->name, sizeof g->name, pre, suf);
            fs_an_sanitize(g->name);
        }
        g->run[g->nrun++] = i;
        if (r->N < g->N_min)
            g->N_min = r->N;
        if (r->N > g->N_max)
            g->N_max = r->N;
    }
    warn_repeated_seeds(c);
    for (size_t j = 0; j < c->ngroups; j++)
        if (c->groups[j].N_min != c->groups[j].N_max)
            fs_an_warn(c,
                       "group %s: runs differ in N (%lld to %lld); pooled anyway, every height is "
                       "divided by its own run's h0",
                       c->groups[j].name, (long long)c->groups[j].N_min,
                       (long long)c->groups[j].N_max);
    sort_groups(c);
    c->ser = calloc(c->ngroups, sizeof *c->ser);
    if (!c->ser)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    for (size_t i = 0; i < c->ngroups; i++) {
        const group *g = &c->groups[i];
        series *s = c->nser ? &c->ser[c->nser - 1] : NULL;
        if (!s || strcmp(s->model, g->model) || strcmp(s->variant, g->variant) ||
            strcmp(s->init, g->init) || s->L != g->L) {
            s = &c->ser[c->nser++];
            strcpy(s->model, g->model);
            strcpy(s->variant, g->variant);
            strcpy(s->init, g->init);
            s->L = g->L;
            s->D = g->D;
            s->g = malloc(c->ngroups * sizeof *s->g);
            if (!s->g)
                return fs_fail(e, FS_ENOMEM, "out of memory");
            char pre[3 * FS_PATH_MAX], suf[32];
            snprintf(pre, sizeof pre, "%s_%s_%s", g->model, g->variant, fs_an_init_label(g->init));
            snprintf(suf, sizeof suf, "_L%lld", (long long)g->L);
            key_name(s->name, sizeof s->name, pre, suf);
            fs_an_sanitize(s->name);
            if ((size_t)snprintf(s->label, sizeof s->label, "%s %s %s L = %lld", g->model,
                                 g->variant, fs_an_init_label(g->init),
                                 (long long)g->L) >= sizeof s->label)
                s->label[sizeof s->label - 1] = '\0';
            /* gnuplot's enhanced text: no quotes, escapes, sub- or superscripts */
            for (char *q = s->label; *q; q++)
                if (*q == '"' || *q == '\\' || *q == '_' || *q == '^' || *q == '{' || *q == '}' ||
                    *q == '@' || *q == '&' || *q == '~')
                    *q = ' ';
        }
        s->g[s->ng++] = i;
        s->nruns += g->nrun;
    }
    return FS_OK;
}
