/* compare.c: `fragsed compare`, the check of a report against the chapter:
 * reads an expected.tsv (the chapter's values and the tolerance each example
 * size can reach) and the summary.csv (and, for the derived quantities,
 * groups.csv) that `fragsed analyze` wrote, and decides PASS or MISS per row.
 * The tables are read whole; nothing here prints (compare_cmd.c does). */
#include "analysis.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A text table: a header and rows of fields, every field its own string. */
typedef struct table {
    char **head;
    size_t ncol;
    char ***row;
    size_t *nfld; /* fields of each row */
    size_t *line; /* its line in the file */
    size_t nrow;
} table;

static void table_free(table *t)
{
    for (size_t j = 0; j < t->ncol; j++)
        free(t->head[j]);
    free(t->head);
    for (size_t i = 0; i < t->nrow; i++) {
        for (size_t j = 0; j < t->nfld[i]; j++)
            free(t->row[i][j]);
        free(t->row[i]);
    }
    free(t->row);
    free(t->nfld);
    free(t->line);
    *t = (table){0};
}

/* Split s (its line break removed) at delim into a new array of copies. */
static char **split(const char *s, char delim, size_t *n)
{
    size_t cap = 1;
    for (const char *p = s; *p; p++)
        cap += *p == delim;
    char **f = calloc(cap, sizeof *f);
    if (!f)
        return NULL;
    *n = 0;
    for (const char *p = s;; p++) {
        const char *q = p;
        while (*q && *q != delim)
            q++;
        size_t l = (size_t)(q - p);
        if (!(f[*n] = malloc(l + 1))) {
            for (size_t j = 0; j < *n; j++)
                free(f[j]);
            free(f);
            return NULL;
        }
        memcpy(f[*n], p, l);
        f[(*n)++][l] = '\0';
        if (!*q)
            break;
        p = q;
    }
    return f;
}

/* Append a row; 0 on success. */
static int table_push(table *t, char **fld, size_t n, size_t line)
{
    char ***r = realloc(t->row, (t->nrow + 1) * sizeof *r);
    if (r)
        t->row = r;
    size_t *nf = realloc(t->nfld, (t->nrow + 1) * sizeof *nf);
    if (nf)
        t->nfld = nf;
    size_t *ln = realloc(t->line, (t->nrow + 1) * sizeof *ln);
    if (ln)
        t->line = ln;
    if (!r || !nf || !ln)
        return -1;
    t->row[t->nrow] = fld;
    t->nfld[t->nrow] = n;
    t->line[t->nrow++] = line;
    return 0;
}

/* Read path: lines split at delim; with comments, lines starting with '#' and
 * blank lines are skipped.  The first line read is the header. */
static fs_status table_read(const char *path, char delim, int comments, table *t, fs_error *e)
{
    *t = (table){0};
    FILE *f = fopen(path, "r");
    if (!f)
        return fs_fail(e, FS_EINVAL, "cannot read %s: %s", path, strerror(errno));
    char *buf = NULL;
    size_t cap = 0, lineno = 0;
    fs_status st = FS_OK;
    while (getline(&buf, &cap, f) > 0) {
        lineno++;
        buf[strcspn(buf, "\r\n")] = '\0';
        if (comments && (buf[0] == '#' || buf[strspn(buf, " \t")] == '\0'))
            continue;
        size_t n;
        char **fld = split(buf, delim, &n);
        if (!fld) {
            st = fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
            break;
        }
        if (!t->head) {
            t->head = fld;
            t->ncol = n;
        } else if (table_push(t, fld, n, lineno)) {
            for (size_t j = 0; j < n; j++)
                free(fld[j]);
            free(fld);
            st = fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
            break;
        }
    }
    free(buf);
    fclose(f);
    if (!st && !t->head)
        st = fs_fail(e, FS_EINVAL, "%s is empty (it needs a header line)", path);
    if (st)
        table_free(t);
    return st;
}

/* The column called name, or -1. */
static int table_col(const table *t, const char *name)
{
    for (size_t j = 0; j < t->ncol; j++)
        if (!strcmp(t->head[j], name))
            return (int)j;
    return -1;
}

/* Field c of row i, or "" when the row is short. */
static const char *cell(const table *t, size_t i, int c)
{
    return c >= 0 && (size_t)c < t->nfld[i] ? t->row[i][c] : "";
}

static double cell_num(const table *t, size_t i, int c)
{
    const char *s = cell(t, i, c);
    char *end;
    double v = strtod(s, &end);
    return *s && !*end ? v : NAN;
}

/* A number of expected.tsv: finite, >= lo (strictly above lo when open). */
static fs_status parse_num(const char *s, double lo, int open, int dash_zero, const char *what,
                           const char *where, double *v, fs_error *e)
{
    if (dash_zero && !strcmp(s, "-")) {
        *v = 0;
        return FS_OK;
    }
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    if (!*s || *end || errno || !isfinite(*v) || *v < lo || (open && *v == lo))
        return fs_fail(e, FS_EINVAL, "%s: %s must be a number %s %g%s, got '%s'", where, what,
                       open ? ">" : ">=", lo, dash_zero ? " (or - for none)" : "", s);
    return FS_OK;
}

void fs_cmp_free(fs_cmp *c)
{
    free(c->row);
    *c = (fs_cmp){0};
}

static const char *const need_cols[] = {"series",      "quantity",        "chapter_value",
                                        "chapter_err", "tolerance_quick", "tolerance_full"};
#define NNEED (sizeof need_cols / sizeof need_cols[0])

/* One row of expected.tsv into r; col[] are the columns of need_cols, csrc
 * that of source (or -1). */
static fs_status expected_row(const table *t, size_t i, const int *col, int csrc, int full,
                              const char *path, fs_cmp_row *r, fs_error *e)
{
    char where[FS_PATH_MAX + 32];
    snprintf(where, sizeof where, "%s:%zu", path, t->line[i]);
    if (t->nfld[i] < t->ncol)
        return fs_fail(e, FS_EINVAL,
                       "%s: %zu tab-separated fields, the header has %zu (series, quantity, "
                       "chapter_value, chapter_err, tolerance_quick, tolerance_full, ...)",
                       where, t->nfld[i], t->ncol);
    *r = (fs_cmp_row){.value = NAN, .err = NAN, .z = NAN};
    const char *s = cell(t, i, col[0]), *q = cell(t, i, col[1]);
    if (!*s || strlen(s) >= sizeof r->series || !*q || strlen(q) >= sizeof r->quantity)
        return fs_fail(e, FS_EINVAL, "%s: series and quantity must be words of 1 to %d characters",
                       where, FS_NAME_MAX - 1);
    snprintf(r->series, sizeof r->series, "%s", s);
    snprintf(r->quantity, sizeof r->quantity, "%s", q);
    snprintf(r->source, sizeof r->source, "%s", cell(t, i, csrc));
    fs_status st;
    double tq, tf;
    if ((st = parse_num(cell(t, i, col[2]), -INFINITY, 0, 0, "chapter_value", where, &r->chapter,
                        e)) ||
        (st = parse_num(cell(t, i, col[3]), 0, 0, 1, "chapter_err", where, &r->chapter_err, e)) ||
        (st = parse_num(cell(t, i, col[4]), 0, 1, 0, "tolerance_quick", where, &tq, e)) ||
        (st = parse_num(cell(t, i, col[5]), 0, 1, 0, "tolerance_full", where, &tf, e)))
        return st;
    r->tol = full ? tf : tq;
    r->line = t->line[i];
    return FS_OK;
}

fs_status fs_cmp_read_expected(const char *path, int full, fs_cmp *out, fs_error *e)
{
    *out = (fs_cmp){0};
    table t;
    fs_status st = table_read(path, '\t', 1, &t, e);
    if (st)
        return st;
    int col[NNEED];
    for (size_t k = 0; k < NNEED; k++)
        if ((col[k] = table_col(&t, need_cols[k])) < 0) {
            st = fs_fail(e, FS_EINVAL,
                         "%s: the header line lacks the column '%s' (it needs series, quantity, "
                         "chapter_value, chapter_err, tolerance_quick, tolerance_full; "
                         "tab-separated; source optional)",
                         path, need_cols[k]);
            break;
        }
    if (!st && !t.nrow)
        st = fs_fail(e, FS_EINVAL, "%s: no rows below the header", path);
    if (!st && !(out->row = calloc(t.nrow, sizeof *out->row)))
        st = fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
    for (size_t i = 0; !st && i < t.nrow; i++)
        if (!(st = expected_row(&t, i, col, table_col(&t, "source"), full, path, &out->row[i], e)))
            out->n++;
    table_free(&t);
    if (st)
        fs_cmp_free(out);
    return st;
}

/* ------------------------------------------------------------ matching */

/* A series pattern MODEL/VARIANT/INIT[/L], '*' for any part. */
typedef struct pattern {
    char part[4][FS_NAME_MAX];
    int nparts;
} pattern;

static fs_status parse_pattern(const fs_cmp_row *r, const char *path, pattern *p, fs_error *e)
{
    *p = (pattern){0};
    const char *s = r->series;
    while (p->nparts < 4) {
        size_t l = strcspn(s, "/");
        snprintf(p->part[p->nparts++], FS_NAME_MAX, "%.*s", (int)l, s);
        if (!s[l])
            break;
        s += l + 1;
    }
    int bad = p->nparts < 3 || strchr(s, '/') != NULL;
    for (int k = 0; k < p->nparts; k++)
        bad |= !p->part[k][0];
    if (!bad && p->nparts == 4 && strcmp(p->part[3], "*")) {
        char *end;
        long long L = strtoll(p->part[3], &end, 10);
        bad = *end || L < 1;
    }
    if (bad)
        return fs_fail(e, FS_EINVAL,
                       "%s:%zu: series must be MODEL/VARIANT/INIT or MODEL/VARIANT/INIT/L "
                       "(each part a word or *, L an integer >= 1), got '%s'",
                       path, r->line, r->series);
    return FS_OK;
}

static int part_ok(const pattern *p, int k, const char *v)
{
    return k >= p->nparts || !strcmp(p->part[k], "*") || !strcmp(p->part[k], v);
}

/* Row i of a table with model, variant, init, L columns c[0..3] matches p
 * (the init part is ignored when skip_init). */
static int row_matches(const table *t, size_t i, const int *c, const pattern *p, int skip_init)
{
    return part_ok(p, 0, cell(t, i, c[0])) && part_ok(p, 1, cell(t, i, c[1])) &&
           (skip_init || part_ok(p, 2, cell(t, i, c[2]))) && part_ok(p, 3, cell(t, i, c[3]));
}

static void series_name(const table *t, size_t i, const int *c, char *buf, size_t n)
{
    snprintf(buf, n, "%s/%s/%s/%s", cell(t, i, c[0]), cell(t, i, c[1]), cell(t, i, c[2]),
             cell(t, i, c[3]));
}

/* The summary row p matches: the largest L; two rows at that L are ambiguous. */
static fs_status pick_summary(const table *s, const int *c, const pattern *p, const fs_cmp_row *r,
                              const char *path, size_t *out, fs_error *e)
{
    long long best = -1;
    size_t nbest = 0;
    for (size_t i = 0; i < s->nrow; i++) {
        if (!row_matches(s, i, c, p, 0))
            continue;
        long long L = strtoll(cell(s, i, c[3]), NULL, 10);
        if (L > best) {
            best = L;
            *out = i;
            nbest = 1;
        } else if (L == best) {
            nbest++;
        }
    }
    if (!nbest)
        return fs_fail(e, FS_EINVAL, "%s:%zu: no series of the report matches '%s'", path, r->line,
                       r->series);
    if (nbest > 1)
        return fs_fail(e, FS_EINVAL,
                       "%s:%zu: '%s' matches %zu series at L = %lld; name the variant and init",
                       path, r->line, r->series, nbest, best);
    return FS_OK;
}

/* ---------------------------------------------------- derived quantities */

/* The columns of groups.csv the derived quantities use. */
enum { G_MODEL, G_VARIANT, G_INIT, G_L, G_ELL, G_REL, G_REL_ERR, G_TS, G_TS_ERR, G_NCOL };
static const char *const gcol_names[G_NCOL] = {
    "model", "variant", "init", "L", "ell", "h_steady_over_h0", "h_steady_over_h0_err",
    "t_s",   "t_s_err"};

/* needle_over_dense: the steady-state mean h/h0 of the needle start over that
 * of the dense start, at the largest L and then the largest ell where the
 * series (its init part ignored) has both.  The steady means, not the fitted
 * h_inf: a needle falls from N to near h_inf in one cycle, and the relaxation
 * fit of what follows is often unresolved (t_s below a cycle). */
static void needle_over_dense(const table *g, const int *gc, const pattern *p, fs_cmp_row *r)
{
    long long bL = -1, bell = -1;
    for (size_t i = 0; i < g->nrow; i++) {
        if (!row_matches(g, i, gc, p, 1) || strcmp(cell(g, i, gc[G_INIT]), "dense"))
            continue;
        for (size_t j = 0; j < g->nrow; j++) {
            if (strcmp(cell(g, j, gc[G_INIT]), "needle"))
                continue;
            int same = 1;
            for (int k = G_MODEL; k <= G_ELL; k++)
                same &= k == G_INIT || !strcmp(cell(g, i, gc[k]), cell(g, j, gc[k]));
            long long L = strtoll(cell(g, i, gc[G_L]), NULL, 10);
            long long ell = strtoll(cell(g, i, gc[G_ELL]), NULL, 10);
            if (!same || L < bL || (L == bL && ell <= bell))
                continue;
            double d = cell_num(g, i, gc[G_REL]), de = cell_num(g, i, gc[G_REL_ERR]);
            double n = cell_num(g, j, gc[G_REL]), ne = cell_num(g, j, gc[G_REL_ERR]);
            bL = L;
            bell = ell;
            r->value = n / d;
            r->err = r->value * sqrt((de / d) * (de / d) + (ne / n) * (ne / n));
            snprintf(r->matched, sizeof r->matched, "%s/%s/*/%lld", cell(g, i, gc[G_MODEL]),
                     cell(g, i, gc[G_VARIANT]), L);
            snprintf(r->note, sizeof r->note, "at ell = %lld", ell);
        }
    }
    if (bL < 0)
        snprintf(r->note, sizeof r->note, "no ell with both a dense and a needle start");
}

/* large_over_small_L: the steady-state mean h/h0 at the largest L of the
 * series over that at the next smaller L, at the largest ell that both have
 * (the finite-size check: 1 when L does not matter at that ell). */
static long long gnum(const table *g, size_t i, int c) { return strtoll(cell(g, i, c), NULL, 10); }

/* Row of g matching p at this ell (and init, model, variant of row like when
 * like is not SIZE_MAX) with the largest L below Lmax, or SIZE_MAX. */
static size_t largest_L_below(const table *g, const int *gc, const pattern *p, size_t like,
                              long long ell, long long Lmax)
{
    size_t best = SIZE_MAX;
    for (size_t j = 0; j < g->nrow; j++) {
        int ok = row_matches(g, j, gc, p, 0) && gnum(g, j, gc[G_ELL]) == ell &&
                 gnum(g, j, gc[G_L]) < Lmax &&
                 (best == SIZE_MAX || gnum(g, j, gc[G_L]) > gnum(g, best, gc[G_L]));
        for (int k = G_MODEL; ok && like != SIZE_MAX && k <= G_INIT; k++)
            ok = !strcmp(cell(g, like, gc[k]), cell(g, j, gc[k]));
        if (ok)
            best = j;
    }
    return best;
}

/* large_over_small_L: the steady-state mean h/h0 at the largest L of the
 * series over that at the next smaller L, at the largest ell that has two L
 * (the finite-size check: 1 when L does not matter at that ell). */
static void large_over_small_L(const table *g, const int *gc, const pattern *p, fs_cmp_row *r)
{
    size_t big = SIZE_MAX, small = SIZE_MAX;
    for (size_t i = 0; i < g->nrow; i++) {
        if (!row_matches(g, i, gc, p, 0))
            continue;
        long long ell = gnum(g, i, gc[G_ELL]);
        if (big != SIZE_MAX && ell <= gnum(g, big, gc[G_ELL]))
            continue;
        size_t top = largest_L_below(g, gc, p, i, ell, LLONG_MAX);
        size_t next = largest_L_below(g, gc, p, top, ell, gnum(g, top, gc[G_L]));
        if (next != SIZE_MAX)
            big = top, small = next;
    }
    if (big == SIZE_MAX) {
        snprintf(r->note, sizeof r->note, "no ell at two L");
        return;
    }
    double a = cell_num(g, big, gc[G_REL]), ae = cell_num(g, big, gc[G_REL_ERR]);
    double b = cell_num(g, small, gc[G_REL]), be = cell_num(g, small, gc[G_REL_ERR]);
    long long La = gnum(g, big, gc[G_L]), Lb = gnum(g, small, gc[G_L]);
    r->value = a / b;
    r->err = r->value * sqrt((ae / a) * (ae / a) + (be / b) * (be / b));
    snprintf(r->matched, sizeof r->matched, "%s/%s/%s/%lld,%lld", cell(g, big, gc[G_MODEL]),
             cell(g, big, gc[G_VARIANT]), cell(g, big, gc[G_INIT]), Lb, La);
    snprintf(r->note, sizeof r->note, "at ell = %lld: L = %lld over L = %lld",
             gnum(g, big, gc[G_ELL]), La, Lb);
}

/* ts_exponent: the local slope of ln t_s between the two largest ell of the
 * series (at its largest L) whose t_s is resolved (>= 1 cycle, error below
 * the value): 1 when t_s is proportional to ell. */
static void ts_exponent(const table *g, const int *gc, const pattern *p, fs_cmp_row *r)
{
    long long bL = -1;
    for (size_t i = 0; i < g->nrow; i++)
        if (row_matches(g, i, gc, p, 0) && strtoll(cell(g, i, gc[G_L]), NULL, 10) > bL)
            bL = strtoll(cell(g, i, gc[G_L]), NULL, 10);
    long long ell[2] = {-1, -1};
    double ts[2] = {NAN, NAN}, te[2] = {NAN, NAN};
    size_t pick = 0;
    for (size_t i = 0; i < g->nrow; i++) {
        double t = cell_num(g, i, gc[G_TS]), et = cell_num(g, i, gc[G_TS_ERR]);
        long long L = strtoll(cell(g, i, gc[G_L]), NULL, 10);
        long long l = strtoll(cell(g, i, gc[G_ELL]), NULL, 10);
        if (!row_matches(g, i, gc, p, 0) || L != bL || !(t >= 1) || !(et < t) || l <= ell[1] ||
            l == ell[0])
            continue;
        int k = l > ell[0] ? 0 : 1;
        if (k == 0) { /* the largest so far moves to second place */
            ell[1] = ell[0], ts[1] = ts[0], te[1] = te[0];
        }
        ell[k] = l, ts[k] = t, te[k] = et;
        pick = i;
    }
    if (ell[1] < 1) {
        snprintf(r->note, sizeof r->note, "fewer than two ell with a resolved t_s");
        return;
    }
    fs_an_local_slope((double)ell[1], ts[1], te[1], (double)ell[0], ts[0], te[0], &r->value,
                      &r->err);
    series_name(g, pick, gc, r->matched, sizeof r->matched);
    snprintf(r->note, sizeof r->note, "t_s = %.3g, %.3g cycles at ell = %lld, %lld", ts[1], ts[0],
             ell[1], ell[0]);
}

/* The flags of summary row i that concern quantity q (words starting "q_"). */
static void flags_for(const table *s, size_t i, const char *q, char *note, size_t n)
{
    const char *f = cell(s, i, table_col(s, "flags"));
    size_t lq = strlen(q), used = strlen(note);
    while (*f) {
        size_t l = strcspn(f, " ");
        if (l > lq && !strncmp(f, q, lq) && f[lq] == '_' && used + l + 2 < n) {
            used += (size_t)snprintf(note + used, n - used, "%s%.*s", used ? " " : "", (int)l, f);
        }
        f += l + (f[l] == ' ');
    }
}

/* ------------------------------------------------------------ evaluate */

/* The directory of the report: REPORT itself, or the directory of a
 * summary.csv given by its path. */
static fs_status report_paths(const char *report, char *sum, char *grp, size_t n, fs_error *e)
{
    size_t l = strlen(report);
    const char *tail = "summary.csv";
    size_t lt = strlen(tail);
    int is_file = l >= lt && !strcmp(report + l - lt, tail) &&
                  (l == lt || report[l - lt - 1] == '/');
    int w1, w2;
    if (is_file) {
        w1 = snprintf(sum, n, "%s", report);
        w2 = snprintf(grp, n, "%.*sgroups.csv", (int)(l - lt), report);
    } else {
        w1 = snprintf(sum, n, "%s/summary.csv", report);
        w2 = snprintf(grp, n, "%s/groups.csv", report);
    }
    if (w1 < 0 || w2 < 0 || (size_t)w1 >= n || (size_t)w2 >= n)
        return fs_fail(e, FS_EINVAL, "report path too long: %s", report);
    return FS_OK;
}

/* A derived quantity, or 0 when q is not one. */
static int derived(const char *q)
{
    return !strcmp(q, "needle_over_dense")    ? 1
           : !strcmp(q, "ts_exponent")        ? 2
           : !strcmp(q, "large_over_small_L") ? 3
                                              : 0;
}

/* Read groups.csv once, when a derived quantity needs it. */
static fs_status need_groups(const char *path, table *g, int *gc, fs_error *e)
{
    if (g->head)
        return FS_OK;
    fs_status st = table_read(path, ',', 0, g, e);
    if (st)
        return st;
    for (int k = 0; k < G_NCOL; k++)
        if ((gc[k] = table_col(g, gcol_names[k])) < 0) {
            table_free(g);
            return fs_fail(e, FS_EINVAL, "%s: the header line lacks the column '%s'", path,
                           gcol_names[k]);
        }
    return FS_OK;
}

/* Row r from the summary (s, its key columns sc) or from groups.csv. */
static fs_status eval_row(const table *s, const int *sc, table *g, int *gc, const char *gpath,
                          const char *epath, fs_cmp_row *r, fs_error *e)
{
    pattern p;
    fs_status st = parse_pattern(r, epath, &p, e);
    if (st)
        return st;
    int kind = derived(r->quantity);
    if (kind) {
        if ((st = need_groups(gpath, g, gc, e)))
            return st;
        /* gc[G_MODEL .. G_L] are the key columns row_matches expects */
        (kind == 1   ? needle_over_dense
         : kind == 2 ? ts_exponent
                     : large_over_small_L)(g, gc, &p, r);
    } else {
        int qc = table_col(s, r->quantity);
        if (qc < 0)
            return fs_fail(e, FS_EINVAL,
                           "%s:%zu: quantity '%s' is neither a column of summary.csv nor one of "
                           "needle_over_dense, ts_exponent, large_over_small_L",
                           epath, r->line, r->quantity);
        size_t i = 0;
        if ((st = pick_summary(s, sc, &p, r, epath, &i, e)))
            return st;
        char errname[FS_NAME_MAX + 8];
        snprintf(errname, sizeof errname, "%s_err", r->quantity);
        int ec = table_col(s, errname);
        r->value = cell_num(s, i, qc);
        r->err = ec >= 0 ? cell_num(s, i, ec) : 0;
        series_name(s, i, sc, r->matched, sizeof r->matched);
        flags_for(s, i, r->quantity, r->note, sizeof r->note);
    }
    double d = fabs(r->value - r->chapter);
    double sig = sqrt((isfinite(r->err) ? r->err * r->err : 0) + r->chapter_err * r->chapter_err);
    r->z = sig > 0 ? d / sig : NAN;
    r->pass = isfinite(r->value) && d <= r->tol;
    if (!isfinite(r->value) && !r->note[0])
        snprintf(r->note, sizeof r->note, "not measured");
    return FS_OK;
}

fs_status fs_cmp_eval(const char *report, const char *expected, fs_cmp *c, fs_error *e)
{
    char spath[FS_PATH_MAX], gpath[FS_PATH_MAX];
    fs_status st = report_paths(report, spath, gpath, sizeof spath, e);
    table s = {0}, g = {0};
    if (!st)
        st = table_read(spath, ',', 0, &s, e);
    int sc[4] = {table_col(&s, "model"), table_col(&s, "variant"), table_col(&s, "init"),
                 table_col(&s, "L")};
    const char *kn[4] = {"model", "variant", "init", "L"};
    for (int k = 0; !st && k < 4; k++)
        if (sc[k] < 0)
            st = fs_fail(e, FS_EINVAL,
                         "%s: the header line lacks the column '%s' (is it a summary.csv of "
                         "fragsed analyze?)",
                         spath, kn[k]);
    int gc[G_NCOL];
    c->npass = c->nmiss = 0;
    for (size_t i = 0; !st && i < c->n; i++) {
        if (!(st = eval_row(&s, sc, &g, gc, gpath, expected, &c->row[i], e)))
            c->row[i].pass ? c->npass++ : c->nmiss++;
    }
    table_free(&s);
    table_free(&g);
    return st;
}
