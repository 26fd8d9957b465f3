/* analyze.c: `fragsed analyze` as a library call, the driver.  Finds and
 * reads the run directories, runs the stages (runs, groups, series, figures,
 * report) in order, and owns the callbacks for progress and warnings. */
#include "an_internal.h"
#include "render.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void fs_an_note(char *buf, size_t n, const char *fmt, ...)
{
    size_t len = strlen(buf);
    if (len + 1 >= n)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf + len, n - len, fmt, ap);
    va_end(ap);
}

void fs_an_progress(const ctx *c, const char *stage, size_t done, size_t total)
{
    if (c->o->progress)
        c->o->progress(c->o->ctx, stage, done, total);
}

void fs_an_warn(const ctx *c, const char *fmt, ...)
{
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (c->warn) { /* kept for report.md; out of memory: only the callback has it */
        char **m = realloc(c->warn->msg, (c->warn->n + 1) * sizeof *m);
        if (m) {
            c->warn->msg = m;
            if ((m[c->warn->n] = strdup(buf)))
                c->warn->n++;
        }
    }
    if (c->o->warn)
        c->o->warn(c->o->ctx, buf);
}

/* A file-name-safe label: letters, digits, '-', '.'; others become '_'. */
void fs_an_sanitize(char *s)
{
    for (; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
              *s == '-' || *s == '.'))
            *s = '_';
}


const char *fs_an_init_label(const char *init)
{
    if (!strcmp(init, "dense") || !strcmp(init, "needle"))
        return init;
    const char *b = strrchr(init, '/');
    return b ? b + 1 : init;
}

static void render_snapshots(ctx *c, group *g, size_t gi)
{
    const fs_an_run *r = &c->runs[g->run[0]];
    fs_rn_options ro;
    fs_rn_options_default(&ro);
    ro.width = c->o->snapshot_width;
    const char *src[2] = {r->first_xyz, r->last_xyz};
    char *dst[2] = {g->snap_first, g->snap_last};
    const char *tag[2] = {"first", "last"};
    for (int k = 0; k < 2; k++) {
        if (!src[k][0])
            continue;
        char rel[FS_PATH_MAX], full[FS_PATH_MAX];
        snprintf(rel, sizeof rel, "groups/%s/snapshot_%s.png", g->name, tag[k]);
        if ((size_t)snprintf(full, sizeof full, "%s/%s", c->o->out, rel) >= sizeof full)
            continue;
        fs_error e;
        if (fs_rn_render_file(src[k], full, &ro, &e) == FS_OK)
            fs_an_scopy(dst[k], FS_PATH_MAX, rel);
        else
            fs_an_warn(c, "snapshot of %s not made: %s", src[k], e.msg);
    }
    fs_an_progress(c, "snapshots", gi + 1, c->ngroups);
}

static void free_ctx(ctx *c)
{
    for (size_t i = 0; i < c->nruns; i++)
        fs_an_run_free(&c->runs[i]);
    free(c->runs);
    free(c->res);
    for (size_t i = 0; i < c->ngroups; i++) {
        group *g = &c->groups[i];
        free(g->run);
        free(g->t);
        free(g->hmean);
        free(g->hsd);
        free(g->m);
        free(g->count);
        fs_an_bins_free(&g->bins);
    }
    free(c->groups);
    for (size_t i = 0; i < c->nser; i++) {
        free(c->ser[i].g);
        free(c->ser[i].loc);
    }
    free(c->ser);
    for (size_t i = 0; i < c->nskipped; i++)
        free(c->skipped[i]);
    free(c->skipped);
    for (size_t i = 0; c->warn && i < c->warn->n; i++)
        free(c->warn->msg[i]);
    if (c->warn)
        free(c->warn->msg);
}

void fs_an_options_default(fs_an_options *o)
{
    memset(o, 0, sizeof *o);
    o->per_decade = 10;
    fs_an_dust_rule_default(&o->dust);
    o->snapshots = 1;
    o->snapshot_width = 800;
    o->gnuplot = 1;
    o->fit_from = -1;
}

/* Find the run directories under paths and load them into c (with
 * skip_bad, bad ones are listed in c->skipped instead). */
static fs_status read_runs(ctx *c, const char *const *paths, size_t npaths, fs_error *e)
{
    const fs_an_options *o = c->o;
    fs_an_paths dirs = {0};
    fs_status st = FS_OK;
    for (size_t i = 0; i < npaths && st == FS_OK; i++) {
        fs_error fe;
        fs_status s1 = fs_an_find_runs(paths[i], &dirs, &fe);
        if (s1 == FS_EINVAL && o->skip_bad) {
            fs_an_warn(c, "skipping %s", fe.msg);
        } else if (s1) {
            st = s1;
            *e = fe;
        }
    }
    if (st) {
        fs_an_paths_free(&dirs);
        return st;
    }
    struct stat *seen = calloc(dirs.n + 1, sizeof *seen); /* identities of the dirs read */
    size_t nseen = 0;
    c->runs = calloc(dirs.n + 1, sizeof *c->runs);
    c->skipped = calloc(dirs.n + 1, sizeof *c->skipped);
    if (!c->runs || !c->skipped || !seen) {
        free(seen);
        fs_an_paths_free(&dirs);
        return fs_fail(e, FS_ENOMEM, "out of memory");
    }
    for (size_t i = 0; i < dirs.n; i++) {
        /* The same directory reached twice (named twice, or via a link) would
         * count its seeds twice. */
        int dup = 0;
        struct stat sb;
        if (stat(dirs.path[i], &sb) == 0) {
            for (size_t j = 0; j < nseen && !dup; j++)
                dup = seen[j].st_dev == sb.st_dev && seen[j].st_ino == sb.st_ino;
            if (!dup)
                seen[nseen++] = sb;
        }
        if (dup) {
            fs_an_warn(c, "%s: given more than once, read once", dirs.path[i]);
            continue;
        }
        fs_error fe;
        fs_status s1 = fs_an_run_load(dirs.path[i], &c->runs[c->nruns], &fe);
        if (s1 == FS_OK) {
            c->nruns++;
        } else if (s1 == FS_EINVAL && o->skip_bad) {
            fs_an_warn(c, "skipping %s", fe.msg);
            c->skipped[c->nskipped++] = strdup(fe.msg);
        } else {
            *e = fe;
            st = s1;
            break;
        }
        fs_an_progress(c, "reading", i + 1, dirs.n);
    }
    fs_an_paths_free(&dirs);
    free(seen);
    if (st == FS_OK && c->nruns == 0)
        st = fs_fail(e, FS_EINVAL, "no complete run directory to analyse");
    return st;
}

/* The figures of every series, then h(t) of dense against needle starts
 * where both exist at the same model, variant, L and ell. */
static fs_status write_figures(ctx *c, fs_error *e)
{
    fs_status st = FS_OK;
    size_t nfig = 6 * c->nser, done = 0;
    char name[300];
    for (size_t i = 0; st == FS_OK && i < c->nser; i++) {
        series *s = &c->ser[i];
        int any_bins = 0, any_tau = 0;
        for (size_t k = 0; k < s->ng; k++) {
            any_bins |= c->groups[s->g[k]].bins_ok;
            any_tau |= c->groups[s->g[k]].tau_ok;
        }
        snprintf(name, sizeof name, "ht_%s", s->name);
        st = fs_an_fig_ht(c, s, s->g, s->ng, name, 0, e);
        s->fig_ht = st == FS_OK;
        snprintf(name, sizeof name, "hinf_%s", s->name);
        if (!st && (s->fig_hinf = isfinite(c->groups[s->g[0]].rel) || s->ng > 1))
            st = fs_an_fig_hinf(c, s, name, e);
        snprintf(name, sizeof name, "local_%s", s->name);
        if (!st && (s->fig_local = s->nloc > 0))
            st = fs_an_fig_local(c, s, name, e);
        snprintf(name, sizeof name, "fm_%s", s->name);
        if (!st && (s->fig_fm = any_bins))
            st = fs_an_fig_fm(c, s, name, 0, e);
        snprintf(name, sizeof name, "collapse_%s", s->name);
        if (!st && (s->fig_col = any_bins && s->alpha_ok && (s->col_ok || s->tauinf_ok)))
            st = fs_an_fig_fm(c, s, name, 1, e);
        snprintf(name, sizeof name, "tau_%s", s->name);
        if (!st && (s->fig_tau = any_tau || s->nloc > 0))
            st = fs_an_fig_tau(c, s, name, e);
        done += 6;
        fs_an_progress(c, "figures", done, nfig);
    }
    for (size_t i = 0; st == FS_OK && i < c->ngroups; i++) {
        const group *g = &c->groups[i];
        if (strcmp(g->init, "dense"))
            continue;
        for (size_t j = 0; st == FS_OK && j < c->ngroups; j++) {
            const group *h = &c->groups[j];
            if (strcmp(h->init, "needle") || strcmp(h->model, g->model) ||
                strcmp(h->variant, g->variant) || h->L != g->L || h->ell != g->ell)
                continue;
            size_t pair[2] = {i, j};
            series tmp;
            memset(&tmp, 0, sizeof tmp);
            snprintf(tmp.label, sizeof tmp.label, "%s %s L = %lld ℓ = %lld", g->model, g->variant,
                     (long long)g->L, (long long)g->ell);
            snprintf(name, sizeof name, "ht_dense_needle_%s_%s_L%lld_ell%lld", g->model, g->variant,
                     (long long)g->L, (long long)g->ell);
            fs_an_sanitize(name);
            st = fs_an_fig_ht(c, &tmp, pair, 2, name, 1, e);
        }
    }
    return st;
}

fs_status fs_an_analyze(const char *const *paths, size_t npaths, const fs_an_options *o,
                        fs_error *e)
{
    ctx c;
    memset(&c, 0, sizeof c);
    c.o = o;
    warnings w = {NULL, 0};
    c.warn = &w;
    if (!o->out || !*o->out)
        return fs_fail(e, FS_EINVAL, "--out: a report directory is required");
    if (npaths == 0)
        return fs_fail(e, FS_EINVAL, "no run directory given");
    fs_status st = read_runs(&c, paths, npaths, e);
    if (st == FS_OK) {
        c.res = calloc(c.nruns, sizeof *c.res);
        if (!c.res)
            st = fs_fail(e, FS_ENOMEM, "out of memory");
    }
    for (size_t i = 0; st == FS_OK && i < c.nruns; i++) {
        fs_an_analyse_run(o, &c.runs[i], &c.res[i]);
        fs_an_progress(&c, "fitting runs", i + 1, c.nruns);
    }
    if (st == FS_OK)
        st = fs_an_build_groups(&c, e);
    for (size_t i = 0; st == FS_OK && i < c.ngroups; i++)
        st = fs_an_analyse_group(&c, &c.groups[i], e);
    for (size_t i = 0; st == FS_OK && i < c.nser; i++) {
        fs_an_analyse_series(&c, &c.ser[i]);
        fs_an_series_local(&c, &c.ser[i]);
        fs_an_series_headline(&c, &c.ser[i]);
    }
    if (st == FS_OK)
        st = fs_an_mkdirs(o->out, e);
    if (st == FS_OK &&
        (size_t)snprintf(c.figdir, sizeof c.figdir, "%s/figures", o->out) >= sizeof c.figdir)
        st = fs_fail(e, FS_EINVAL, "path too long: %s", o->out);
    if (st == FS_OK)
        st = fs_an_mkdirs(c.figdir, e);
    for (size_t i = 0; st == FS_OK && i < c.ngroups; i++)
        st = fs_an_write_group_files(&c, &c.groups[i], e);
    c.gnuplot_found = o->gnuplot && fs_plot_have_gnuplot();
    if (st == FS_OK)
        st = write_figures(&c, e);
    for (size_t i = 0; st == FS_OK && o->snapshots && i < c.ngroups; i++)
        render_snapshots(&c, &c.groups[i], i);
    if (st == FS_OK)
        st = fs_an_write_summary(&c, e);
    if (st == FS_OK)
        st = fs_an_write_report(&c, e);
    free_ctx(&c);
    return st;
}
