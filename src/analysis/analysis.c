/* analysis.c: `fragsed analyze` as a library call.  Reads run directories,
 * groups them by (model, ell, init, variant), pools the seeds, computes the
 * fits and the three tau estimators of MODEL.md §9, and writes the report
 * directory (CSV, gnuplot scripts and data, figures, report.md).  The numbers
 * come from fit.c; the pictures from plot.c (gnuplot) and render.c. */
#include "analysis.h"
#include "render.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

/* ------------------------------------------------------------ utilities */

/* Bounded copy (truncating), without snprintf's truncation warnings. */
static void scopy(char *d, size_t n, const char *s)
{
    size_t l = strlen(s);
    if (l >= n)
        l = n - 1;
    memcpy(d, s, l);
    d[l] = '\0';
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\n' || s[n - 1] == '\r'))
        s[--n] = '\0';
    return s;
}

fs_status fs_an_mkdirs(const char *path, fs_error *e)
{
    char buf[FS_PATH_MAX];
    if (strlen(path) >= sizeof buf)
        return fs_fail(e, FS_EINVAL, "path too long: %s", path);
    strcpy(buf, path);
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        if (mkdir(buf, 0755) != 0 && errno != EEXIST)
            return fs_fail(e, FS_EIO, "cannot create directory %s: %s", buf, strerror(errno));
        *p = '/';
    }
    if (mkdir(buf, 0755) != 0 && errno != EEXIST)
        return fs_fail(e, FS_EIO, "cannot create directory %s: %s", buf, strerror(errno));
    struct stat st;
    if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode))
        return fs_fail(e, FS_EINVAL, "%s exists and is not a directory", buf);
    return FS_OK;
}

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static int is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

static fs_status join(char *out, size_t n, const char *a, const char *b, fs_error *e)
{
    if ((size_t)snprintf(out, n, "%s/%s", a, b) >= n)
        return fs_fail(e, FS_EINVAL, "path too long: %s/%s", a, b);
    return FS_OK;
}

static FILE *open_out(const char *dir, const char *name, fs_error *e, fs_status *st)
{
    char p[FS_PATH_MAX];
    *st = join(p, sizeof p, dir, name, e);
    if (*st != FS_OK)
        return NULL;
    FILE *f = fopen(p, "w");
    if (!f)
        *st = fs_fail(e, FS_EIO, "cannot write %s: %s", p, strerror(errno));
    return f;
}

static fs_status close_out(FILE *f, const char *dir, const char *name, fs_error *e)
{
    int bad = ferror(f);
    if (fclose(f) != 0 || bad)
        return fs_fail(e, FS_EIO, "error writing %s/%s", dir, name);
    return FS_OK;
}

static int parse_i64(const char *s, int64_t *v)
{
    char *end;
    errno = 0;
    long long x = strtoll(s, &end, 10);
    if (errno || end == s || *trim(end) != '\0')
        return 0;
    *v = x;
    return 1;
}

static int parse_f64(const char *s, double *v)
{
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (end == s)
        return 0;
    while (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n')
        end++;
    if (*end != '\0')
        return 0;
    *v = x;
    return 1;
}

/* ----------------------------------------------------------- run dirs */

void fs_an_run_free(fs_an_run *r)
{
    if (!r)
        return;
    free(r->t);
    free(r->h);
    free(r->fragments);
    free(r->m);
    free(r->count);
    r->t = r->h = r->fragments = r->count = NULL;
    r->m = NULL;
}

static fs_status load_params(const char *dir, fs_an_run *r, fs_error *e)
{
    char path[FS_PATH_MAX];
    fs_status st = join(path, sizeof path, dir, "params", e);
    if (st)
        return st;
    FILE *f = fopen(path, "r");
    if (!f)
        return fs_fail(e, FS_EINVAL, "%s: no readable params file (not a run directory)", dir);
    char *line = NULL;
    size_t cap = 0;
    int have_model = 0, have_L = 0, have_ell = 0, have_N = 0, have_cycles = 0;
    int lineno = 0;
    r->steady_from = -1;
    strcpy(r->init, "dense");
    strcpy(r->variant, "standard");
    st = FS_OK;
    while (getline(&line, &cap, f) > 0 && st == FS_OK) {
        lineno++;
        char *s = trim(line);
        if (*s == '\0' || *s == '#')
            continue;
        char *eq = strchr(s, '=');
        if (!eq) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: expected `key = value`, got '%s'", path, lineno, s);
            break;
        }
        *eq = '\0';
        char *key = trim(s), *val = trim(eq + 1);
        int64_t v = 0;
        int bad = 0;
        if (!strcmp(key, "model")) {
            if (strlen(val) >= sizeof r->model)
                bad = 1;
            else {
                strcpy(r->model, val);
                have_model = 1;
            }
        } else if (!strcmp(key, "init")) {
            if (strlen(val) >= sizeof r->init)
                bad = 1;
            else
                strcpy(r->init, val);
        } else if (!strcmp(key, "L")) {
            bad = !parse_i64(val, &r->L) || r->L < 1;
            have_L = 1;
        } else if (!strcmp(key, "ell")) {
            bad = !parse_i64(val, &r->ell) || r->ell < 1;
            have_ell = 1;
        } else if (!strcmp(key, "N")) {
            bad = !parse_i64(val, &r->N) || r->N < 1;
            have_N = 1;
        } else if (!strcmp(key, "cycles")) {
            bad = !parse_i64(val, &r->cycles) || r->cycles < 0;
            have_cycles = 1;
        } else if (!strcmp(key, "seed")) {
            bad = !parse_i64(val, &v);
            r->seed = v;
        } else if (!strcmp(key, "steady-from")) {
            bad = !parse_i64(val, &r->steady_from) || r->steady_from < -1;
        } else if (!strcmp(key, "dust-free")) {
            bad = !parse_i64(val, &v);
            if (!bad && v)
                strcpy(r->variant, "dust-free");
        }
        if (bad)
            st = fs_fail(e, FS_EINVAL, "%s line %d: bad value '%s' for key '%s'", path, lineno, val, key);
    }
    free(line);
    fclose(f);
    if (st)
        return st;
    const char *missing = !have_model ? "model" : !have_L ? "L" : !have_ell ? "ell"
                        : !have_N ? "N" : !have_cycles ? "cycles" : NULL;
    if (missing)
        return fs_fail(e, FS_EINVAL, "%s: missing key '%s'", path, missing);
    /* Dimension and particle volume are the model table's (never a NaN). */
    fs_model_info mi;
    fs_error sub;
    if (fs_model_info_get(r->model, &mi, &sub))
        return fs_fail(e, FS_EINVAL, "%s: %s", path, sub.msg);
    r->D = mi.dim;
    if (r->steady_from < 0)
        r->steady_from = r->cycles / 2;
    r->h0 = (double)r->N * mi.particle_volume / pow((double)r->L, r->D - 1);
    return FS_OK;
}

/* Split a CSV line in place; returns the number of fields (at most max). */
static int split_csv(char *s, char **field, int max)
{
    int n = 0;
    while (n < max) {
        field[n++] = s;
        char *c = strchr(s, ',');
        if (!c)
            break;
        *c = '\0';
        s = c + 1;
    }
    for (int i = 0; i < n; i++)
        field[i] = trim(field[i]);
    return n;
}

#define MAXCOL 64

static fs_status load_cycles(const char *dir, fs_an_run *r, fs_error *e)
{
    char path[FS_PATH_MAX];
    fs_status st = join(path, sizeof path, dir, "cycles.csv", e);
    if (st)
        return st;
    FILE *f = fopen(path, "r");
    if (!f)
        return fs_fail(e, FS_EINVAL, "%s: no readable cycles.csv (incomplete run directory)", dir);
    char *line = NULL;
    size_t cap = 0;
    char *field[MAXCOL];
    int ct = -1, ch = -1, cf = -1;
    size_t rcap = (size_t)r->cycles + 1;
    r->t = malloc(rcap * sizeof(double));
    r->h = malloc(rcap * sizeof(double));
    r->fragments = malloc(rcap * sizeof(double));
    if (!r->t || !r->h || !r->fragments) {
        fclose(f);
        return fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
    }
    int lineno = 0, ncol = 0;
    r->nrows = 0;
    while (getline(&line, &cap, f) > 0) {
        lineno++;
        char *s = trim(line);
        if (*s == '\0')
            continue;
        if (ct < 0 && lineno == 1) {
            ncol = split_csv(s, field, MAXCOL);
            for (int i = 0; i < ncol; i++) {
                if (!strcmp(field[i], "t"))
                    ct = i;
                else if (!strcmp(field[i], "h"))
                    ch = i;
                else if (!strcmp(field[i], "fragments"))
                    cf = i;
            }
            if (ct < 0 || ch < 0) {
                st = fs_fail(e, FS_EINVAL, "%s: header line lacks the column '%s'", path,
                             ct < 0 ? "t" : "h");
                break;
            }
            continue;
        }
        if (ct < 0) {
            st = fs_fail(e, FS_EINVAL, "%s: no header line", path);
            break;
        }
        int n = split_csv(s, field, MAXCOL);
        if (n != ncol) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: %d fields, the header has %d", path, lineno, n, ncol);
            break;
        }
        double t, h, fr = NAN;
        if (!parse_f64(field[ct], &t) || !parse_f64(field[ch], &h) || !isfinite(h) ||
            (cf >= 0 && !parse_f64(field[cf], &fr))) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: not a number in column t, h or fragments", path, lineno);
            break;
        }
        if (t != (double)r->nrows) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: t = %g, expected %lld (rows must be t = 0, 1, ...)",
                         path, lineno, t, (long long)r->nrows);
            break;
        }
        if ((size_t)r->nrows >= rcap) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: more rows than cycles = %lld", path, lineno,
                         (long long)r->cycles);
            break;
        }
        r->t[r->nrows] = t;
        r->h[r->nrows] = h;
        r->fragments[r->nrows] = fr;
        r->nrows++;
    }
    free(line);
    fclose(f);
    if (st)
        return st;
    if (ct < 0)
        return fs_fail(e, FS_EINVAL, "%s: empty file", path);
    if (r->nrows != r->cycles + 1)
        return fs_fail(e, FS_EINVAL,
                       "%s: incomplete run (cycles.csv has rows up to t = %lld of %lld)", dir,
                       (long long)r->nrows - 1, (long long)r->cycles);
    return FS_OK;
}

static fs_status load_fragments(const char *dir, fs_an_run *r, fs_error *e)
{
    char path[FS_PATH_MAX];
    fs_status st = join(path, sizeof path, dir, "fragments.csv", e);
    if (st)
        return st;
    FILE *f = fopen(path, "r");
    if (!f)
        return fs_fail(e, FS_EINVAL, "%s: no readable fragments.csv (the run has not finished)", dir);
    char *line = NULL;
    size_t cap = 0, mcap = 256;
    char *field[MAXCOL];
    int cm = -1, cc = -1, ncol = 0, lineno = 0;
    r->m = malloc(mcap * sizeof *r->m);
    r->count = malloc(mcap * sizeof *r->count);
    r->nm = 0;
    double total = 0;
    if (!r->m || !r->count)
        st = fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
    while (st == FS_OK && getline(&line, &cap, f) > 0) {
        lineno++;
        char *s = trim(line);
        if (*s == '\0')
            continue;
        if (lineno == 1) {
            ncol = split_csv(s, field, MAXCOL);
            for (int i = 0; i < ncol; i++) {
                if (!strcmp(field[i], "m"))
                    cm = i;
                else if (!strcmp(field[i], "count"))
                    cc = i;
            }
            if (cm < 0 || cc < 0)
                st = fs_fail(e, FS_EINVAL, "%s: header must name the columns m and count", path);
            continue;
        }
        int n = split_csv(s, field, MAXCOL);
        int64_t m;
        double c;
        if (n != ncol || !parse_i64(field[cm], &m) || !parse_f64(field[cc], &c) || m < 1 ||
            !(c >= 0)) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: expected `m,count` with m >= 1, count >= 0",
                         path, lineno);
            break;
        }
        if (r->nm > 0 && m <= r->m[r->nm - 1]) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: masses must increase", path, lineno);
            break;
        }
        if ((size_t)r->nm == mcap) {
            mcap *= 2;
            int64_t *a = realloc(r->m, mcap * sizeof *a);
            if (a)
                r->m = a;
            double *b = realloc(r->count, mcap * sizeof *b);
            if (b)
                r->count = b;
            if (!a || !b) {
                st = fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
                break;
            }
        }
        r->m[r->nm] = m;
        r->count[r->nm] = c;
        r->nm++;
        total += c;
    }
    free(line);
    fclose(f);
    if (st)
        return st;
    if (cm < 0)
        return fs_fail(e, FS_EINVAL, "%s: empty file", path);
    if (!(total > 0))
        return fs_fail(e, FS_EINVAL, "%s: the histogram holds no fragments", path);
    return FS_OK;
}

/* The initial packing, if the run kept one: a file of a conventional name in
 * the run directory, else the --init PATH file itself. */
static void find_first(const char *dir, fs_an_run *r)
{
    static const char *names[] = {"packing-0.xyz", "packing_0.xyz", "packing0.xyz",
                                  "initial.xyz", "packing-initial.xyz"};
    char p[FS_PATH_MAX];
    r->first_xyz[0] = '\0';
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        if ((size_t)snprintf(p, sizeof p, "%s/%s", dir, names[i]) < sizeof p && is_file(p)) {
            strcpy(r->first_xyz, p);
            return;
        }
    }
    if (strcmp(r->init, "dense") && strcmp(r->init, "needle")) {
        if (r->init[0] == '/' && is_file(r->init))
            scopy(r->first_xyz, sizeof r->first_xyz, r->init);
        else if ((size_t)snprintf(p, sizeof p, "%s/%s", dir, r->init) < sizeof p && is_file(p))
            strcpy(r->first_xyz, p);
    }
}

fs_status fs_an_run_load(const char *dir, fs_an_run *r, fs_error *e)
{
    memset(r, 0, sizeof *r);
    if (strlen(dir) >= sizeof r->dir)
        return fs_fail(e, FS_EINVAL, "path too long: %s", dir);
    strcpy(r->dir, dir);
    if (!is_dir(dir))
        return fs_fail(e, FS_EINVAL, "%s: not a directory", dir);
    fs_status st = load_params(dir, r, e);
    if (!st)
        st = load_cycles(dir, r, e);
    if (!st)
        st = load_fragments(dir, r, e);
    if (st) {
        fs_an_run_free(r);
        return st;
    }
    char p[FS_PATH_MAX];
    if ((size_t)snprintf(p, sizeof p, "%s/packing.xyz", dir) < sizeof p && is_file(p))
        strcpy(r->last_xyz, p);
    find_first(dir, r);
    return FS_OK;
}

void fs_an_paths_free(fs_an_paths *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->path[i]);
    free(l->path);
    memset(l, 0, sizeof *l);
}

static fs_status paths_add(fs_an_paths *l, const char *p, fs_error *e)
{
    if (l->n == l->cap) {
        size_t c = l->cap ? 2 * l->cap : 16;
        char **a = realloc(l->path, c * sizeof *a);
        if (!a)
            return fs_fail(e, FS_ENOMEM, "out of memory");
        l->path = a;
        l->cap = c;
    }
    l->path[l->n] = strdup(p);
    if (!l->path[l->n])
        return fs_fail(e, FS_ENOMEM, "out of memory");
    l->n++;
    return FS_OK;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static fs_status find_rec(const char *root, fs_an_paths *out, int depth, fs_error *e)
{
    char p[FS_PATH_MAX];
    fs_status st = join(p, sizeof p, root, "params", e);
    if (st)
        return st;
    if (is_file(p))
        return paths_add(out, root, e);
    if (depth > 32)
        return FS_OK;
    DIR *d = opendir(root);
    if (!d)
        return FS_OK;
    fs_an_paths sub = {0};
    struct dirent *de;
    while ((de = readdir(d)) && st == FS_OK) {
        if (de->d_name[0] == '.')
            continue;
        st = join(p, sizeof p, root, de->d_name, e);
        if (!st && is_dir(p))
            st = paths_add(&sub, p, e);
    }
    closedir(d);
    if (sub.n)
        qsort(sub.path, sub.n, sizeof *sub.path, cmp_str);
    for (size_t i = 0; i < sub.n && st == FS_OK; i++)
        st = find_rec(sub.path[i], out, depth + 1, e);
    fs_an_paths_free(&sub);
    return st;
}

fs_status fs_an_find_runs(const char *root, fs_an_paths *out, fs_error *e)
{
    if (!is_dir(root))
        return fs_fail(e, FS_EINVAL, "%s: not a directory", root);
    size_t before = out->n;
    fs_status st = find_rec(root, out, 0, e);
    if (st == FS_OK && out->n == before)
        return fs_fail(e, FS_EINVAL, "%s: no run directory (a directory with a params file) found",
                       root);
    return st;
}

/* ------------------------------------------------------------ grouping */

typedef struct run_result {
    int fit_ok;
    fs_an_relax fit;
    double steady_mean;   /* mean h over t >= steady_from */
    double steady_sem;
    double mbar;          /* mean fragment mass from the histogram */
    double mbar_sem;      /* from the cycles.csv time series */
} run_result;

typedef struct group {
    char model[FS_NAME_MAX], variant[FS_NAME_MAX], init[FS_PATH_MAX];
    char name[256];
    int64_t L, ell;         /* the group key is (model, variant, init, L, ell) */
    int D;
    size_t *run, nrun;
    int64_t N_min, N_max;   /* runs of a group may differ in N (and so in h0) */
    double h0;              /* mean of the runs' h0 */
    int64_t fit_from;       /* first cycle of the h(t) fits */
    /* h(t), averaged over the seeds (t up to the shortest run) */
    size_t nt;
    double *t, *hmean, *hsd;
    int pooled_ok;
    fs_an_relax pooled;
    /* from the seeds */
    int nfit;
    double rel, rel_err, ts, ts_err, hinit_rel;
    double srel, srel_err;
    double mbar, mbar_err;
    /* fragments pooled over the seeds */
    int64_t *m;
    double *count;
    size_t nm;
    int bins_ok, tau_ok;
    fs_an_bins bins;
    fs_an_tau tau;
    char tau_note[512];
    char snap_first[FS_PATH_MAX], snap_last[FS_PATH_MAX];
} group;

typedef struct chapter {
    const char *model, *variant;
    double alpha, alpha_err, df, df_err, tau, tau_err, rel;
} chapter;

/* MODEL.md §9 (the chapter's Table 1 and text). */
static const chapter chapter_values[] = {
    {"offlattice3d", "standard", 0.79, 0.01, 2.21, 0.01, 1.54, 0.1, 1.02},
    {"lattice3d", "standard", 0.876, 0.007, 2.124, 0.007, 1.52, 0.1, 1.02},
    {"offlattice2d", "standard", 0.33, 0.03, 1.67, 0.03, 1.42, 0.05, 0.97},
    {"lattice2d", "standard", 0.398, 0.005, 1.602, 0.005, 1.377, 0.004, 1.00},
    {"offlattice2d", "dust-free", 0.44, 0.03, 1.56, 0.03, 1.46, 0.03, NAN},
};

static const chapter *chapter_for(const char *model, const char *variant)
{
    for (size_t i = 0; i < sizeof chapter_values / sizeof chapter_values[0]; i++)
        if (!strcmp(chapter_values[i].model, model) && !strcmp(chapter_values[i].variant, variant))
            return &chapter_values[i];
    return NULL;
}

typedef struct series {
    char model[FS_NAME_MAX], variant[FS_NAME_MAX], init[FS_PATH_MAX];
    char name[256];
    char label[300];        /* for figure titles: "model variant init L = ..." */
    int64_t L;              /* the series key is (model, variant, init, L) */
    int D;
    size_t *g, ng;          /* groups, sorted by ell */
    size_t nruns;
    int alpha_ok, alphas_ok, ts_ok, beta_ok, tauinf_ok, col_ok;
    fs_an_line afit, asfit, tsfit, bfit, tfit;
    double alpha, alpha_err, df, df_err;
    double alpha_s, alpha_s_err;
    double tau_inf, tau_inf_err;
    double beta, beta_err, tau_mom, tau_mom_err;
    fs_an_collapse col;
    double rel_fit, rel_fit_err, rel_col, rel_col_err;
    int fig_ht, fig_hinf, fig_fm, fig_col, fig_tau;   /* which figures were written */
    int64_t fit_lo, fit_hi;   /* smallest and largest ell used by the fits over ell */
    char notes[2048];
} series;

typedef struct ctx {
    const fs_an_options *o;
    fs_an_run *runs;
    run_result *res;
    size_t nruns;
    group *groups;
    size_t ngroups;
    series *ser;
    size_t nser;
    char figdir[FS_PATH_MAX];
    int gnuplot_found, gnuplot_failed;
    char gnuplot_msg[1100];
    size_t nskipped;
    char **skipped;
} ctx;

static void note(char *buf, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void note(char *buf, size_t n, const char *fmt, ...)
{
    size_t len = strlen(buf);
    if (len + 1 >= n)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf + len, n - len, fmt, ap);
    va_end(ap);
}

static void progress(const ctx *c, const char *stage, size_t done, size_t total)
{
    if (c->o->progress)
        c->o->progress(c->o->ctx, stage, done, total);
}

static void warn(const ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void warn(const ctx *c, const char *fmt, ...)
{
    if (!c->o->warn)
        return;
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    c->o->warn(c->o->ctx, buf);
}

/* A file-name-safe label: letters, digits, '-', '.'; others become '_'. */
static void sanitize(char *s)
{
    for (; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
              *s == '-' || *s == '.'))
            *s = '_';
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

static const char *init_label(const char *init)
{
    if (!strcmp(init, "dense") || !strcmp(init, "needle"))
        return init;
    const char *b = strrchr(init, '/');
    return b ? b + 1 : init;
}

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

static fs_status analyse_run(const fs_an_options *o, const fs_an_run *r, run_result *out)
{
    fs_error e;
    memset(out, 0, sizeof *out);
    int64_t t0 = fit_start(o, r->init, r->nrows);
    out->fit_ok = fs_an_fit_relax(r->t + t0, r->h + t0, (size_t)(r->nrows - t0), &out->fit, &e) == FS_OK;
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
                                   (double)(n - 1)) : NAN;
    double cm = 0, cc = 0;
    for (int64_t i = 0; i < r->nm; i++) {
        cm += (double)r->m[i] * r->count[i];
        cc += r->count[i];
    }
    out->mbar = cm / cc;
    double mmean = nf ? mm / (double)nf : NAN;
    out->mbar_sem = nf > 1 ? sqrt(fmax(0, mm2 / (double)nf - mmean * mmean) / (double)(nf - 1)) : NAN;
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

static fs_status analyse_group(ctx *c, group *g, fs_error *e)
{
    sort_runs(g->run, g->nrun, c->runs);
    /* Mean h(t) over the seeds, up to the shortest run. */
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
        g->hsd[i] = g->nrun > 1 ? sqrt(fmax(0, (s2 - s * s / (double)g->nrun) / (double)(g->nrun - 1))) : 0;
    }
    fs_error fe;
    g->fit_from = fit_start(c->o, g->init, (int64_t)nt);
    g->pooled_ok = fs_an_fit_relax(g->t + g->fit_from, g->hmean + g->fit_from, nt - (size_t)g->fit_from,
                                   &g->pooled, &fe) == FS_OK;

    /* Seed statistics: h_inf/h0 and t_s from each seed's own fit; the error is
     * the standard error of the mean over seeds (the scatter between seeds),
     * or the fit's own error when there is a single seed. */
    double *rel = calloc(g->nrun, sizeof(double)), *ts = calloc(g->nrun, sizeof(double)),
           *hi = calloc(g->nrun, sizeof(double)), *sr = calloc(g->nrun, sizeof(double)),
           *mb = calloc(g->nrun, sizeof(double));
    if (!rel || !ts || !hi || !sr || !mb) {
        free(rel);
        free(ts);
        free(hi);
        free(sr);
        free(mb);
        return fs_fail(e, FS_ENOMEM, "out of memory");
    }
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
    free(ts);
    free(hi);
    free(sr);
    free(mb);

    /* Fragments: pooled histogram, log bins, tau over the dust range. */
    fs_status st = pool_fragments(c, g, e);
    if (st)
        return st;
    g->bins_ok = fs_an_logbin(g->m, g->count, g->nm, c->o->per_decade, &g->bins, &fe) == FS_OK;
    if (!g->bins_ok) {
        scopy(g->tau_note, sizeof g->tau_note, fe.msg);
    } else {
        g->tau_ok = fs_an_fit_tau(&g->bins, &c->o->dust, &g->tau, &fe) == FS_OK;
        if (!g->tau_ok)
            scopy(g->tau_note, sizeof g->tau_note, fe.msg);
    }
    return FS_OK;
}

/* Weighted when every error is usable, else ordinary least squares. */
static int fit_line_auto(const double *x, const double *y, const double *s, size_t n,
                         fs_an_line *l)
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
static int in_fit_range(const fs_an_options *o, int64_t ell)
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
        if (!in_fit_range(c->o, g->ell))
            continue;
        double v, err;
        int ok;
        switch (q) {
        case Q_HINF:
            ok = g->nfit > 0 && g->rel > 0, v = g->rel, err = g->rel_err;
            break;
        case Q_HSTEADY:
            ok = g->srel > 0, v = g->srel, err = g->srel_err;
            break;
        case Q_TS:
            ok = g->nfit > 0, v = g->ts, err = g->ts_err;
            break;
        default:
            ok = g->mbar > 0, v = g->mbar, err = g->mbar_err;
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

static void analyse_series(ctx *c, series *s)
{
    size_t n = s->ng;
    double *x = calloc(n + 1, sizeof(double)), *y = calloc(n + 1, sizeof(double)),
           *w = calloc(n + 1, sizeof(double));
    if (!x || !y || !w) {
        free(x);
        free(y);
        free(w);
        note(s->notes, sizeof s->notes, "out of memory; ");
        return;
    }
    s->alpha = s->alpha_err = s->df = s->df_err = s->alpha_s = s->alpha_s_err = NAN;
    s->tau_inf = s->tau_inf_err = s->beta = s->beta_err = s->tau_mom = s->tau_mom_err = NAN;
    s->rel_fit = s->rel_fit_err = s->rel_col = s->rel_col_err = NAN;
    s->col.tau = s->col.tau_err = NAN;
    s->fit_lo = s->fit_hi = 0;
    for (size_t i = 0; i < n; i++) {
        int64_t l = c->groups[s->g[i]].ell;
        if (in_fit_range(c->o, l)) {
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
        note(s->notes, sizeof s->notes, "alpha needs >= 2 values of ell with a fitted h_inf; ");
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
        if (!in_fit_range(c->o, g->ell))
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
        note(s->notes, sizeof s->notes, "tau extrapolation needs >= 2 values of ell with a tau fit; ");
    }
    /* tau_col */
    if (s->alpha_ok) {
        const fs_an_bins **b = calloc(n, sizeof *b);
        double *ell = calloc(n, sizeof *ell);
        size_t nb = 0;
        for (size_t i = 0; b && ell && i < n; i++) {
            const group *g = &c->groups[s->g[i]];
            if (!in_fit_range(c->o, g->ell))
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
            note(s->notes, sizeof s->notes, "no collapse: %s; ",
                 nb < 2 ? "needs >= 2 values of ell" : e.msg);
        free(b);
        free(ell);
    }
    if (s->alpha_ok && s->tauinf_ok) {
        s->rel_fit = s->df * (2 - s->tau_inf);
        s->rel_fit_err = sqrt(pow((2 - s->tau_inf) * s->df_err, 2) + pow(s->df * s->tau_inf_err, 2));
    }
    if (s->alpha_ok && s->col_ok) {
        s->rel_col = s->df * (2 - s->col.tau);
        s->rel_col_err = sqrt(pow((2 - s->col.tau) * s->df_err, 2) + pow(s->df * s->col.tau_err, 2));
    }
    free(x);
    free(y);
    free(w);
}

/* ----------------------------------------------------------- writing */

static fs_status write_group_files(ctx *c, group *g, fs_error *e)
{
    char dir[FS_PATH_MAX];
    if ((size_t)snprintf(dir, sizeof dir, "%s/groups/%s", c->o->out, g->name) >= sizeof dir)
        return fs_fail(e, FS_EINVAL, "path too long under %s", c->o->out);
    fs_status st = fs_an_mkdirs(dir, e);
    if (st)
        return st;
    FILE *f = open_out(dir, "h.csv", e, &st);
    if (!f)
        return st;
    fprintf(f, "t,h_mean,h_sd,runs,h_fit\n");
    for (size_t i = 0; i < g->nt; i++)
        fprintf(f, "%.0f,%.10g,%.10g,%zu,%.10g\n", g->t[i], g->hmean[i], g->hsd[i], g->nrun,
                g->pooled_ok && g->t[i] >= (double)g->fit_from ? fs_an_relax_eval(&g->pooled, g->t[i]) : NAN);
    if ((st = close_out(f, dir, "h.csv", e)))
        return st;

    if (!(f = open_out(dir, "fit.csv", e, &st)))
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
    if ((st = close_out(f, dir, "fit.csv", e)))
        return st;

    if (!(f = open_out(dir, "runs.csv", e, &st)))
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
    if ((st = close_out(f, dir, "runs.csv", e)))
        return st;

    if (!(f = open_out(dir, "fragments.csv", e, &st)))
        return st;
    fprintf(f, "m,count\n");
    for (size_t i = 0; i < g->nm; i++)
        fprintf(f, "%lld,%.17g\n", (long long)g->m[i], g->count[i]);
    if ((st = close_out(f, dir, "fragments.csv", e)))
        return st;

    if (!(f = open_out(dir, "fm.csv", e, &st)))
        return st;
    fprintf(f, "m_lo,m_hi,m_center,count,density,density_err\n");
    for (size_t i = 0; g->bins_ok && i < g->bins.n; i++)
        fprintf(f, "%.0f,%.0f,%.10g,%.17g,%.10g,%.10g\n", g->bins.lo[i], g->bins.hi[i] - 1,
                g->bins.center[i], g->bins.count[i], g->bins.density[i], g->bins.density_err[i]);
    return close_out(f, dir, "fm.csv", e);
}

static void gp_title_group(FILE *f, const group *g)
{
    fprintf(f, "\"ℓ = %lld (%zu run%s)\"", (long long)g->ell, g->nrun, g->nrun == 1 ? "" : "s");
}

/* Write name.dat (by the callback's caller) and name.gp; run gnuplot. */
static fs_status run_figure(ctx *c, const char *name, fs_error *e)
{
    if (!c->gnuplot_found)
        return FS_OK;
    char script[400];
    snprintf(script, sizeof script, "%s.gp", name);
    int ran = 0;
    fs_error pe;
    if (fs_plot_run(c->figdir, script, &ran, &pe) != FS_OK) {
        c->gnuplot_failed = 1;
        scopy(c->gnuplot_msg, sizeof c->gnuplot_msg, pe.msg);
        warn(c, "%s", pe.msg);
    }
    (void)e;
    return FS_OK;
}

static fs_status fig_ht(ctx *c, const series *s, const size_t *gi, size_t ng, const char *name,
                        int by_init, fs_error *e)
{
    fs_status st;
    char dat[400];
    snprintf(dat, sizeof dat, "%s.dat", name);
    FILE *f = open_out(c->figdir, dat, e, &st);
    if (!f)
        return st;
    for (size_t i = 0; i < ng; i++) {
        const group *g = &c->groups[gi[i]];
        fprintf(f, "# block %zu: %s L = %lld ell = %lld init = %s; columns: t h_mean h_sd h_fit\n", i,
                g->model, (long long)g->L, (long long)g->ell, g->init);
        for (size_t j = 0; j < g->nt; j++)
            fprintf(f, "%.0f %.10g %.10g %.10g\n", g->t[j], g->hmean[j], g->hsd[j],
                    g->pooled_ok && g->t[j] >= (double)g->fit_from ? fs_an_relax_eval(&g->pooled, g->t[j]) : NAN);
        fprintf(f, "\n\n");
    }
    if ((st = close_out(f, c->figdir, dat, e)))
        return st;
    char gp[400];
    snprintf(gp, sizeof gp, "%s.gp", name);
    if (!(f = open_out(c->figdir, gp, e, &st)))
        return st;
    fs_plot_begin(f, name, 900, 650);
    /* A needle starts N high: keep the y range to the later cycles so that
     * the relaxation stays visible (the t = 0 point is then off scale). */
    double y0max = 0, ymax = 0;
    for (size_t i = 0; i < ng; i++) {
        const group *g = &c->groups[gi[i]];
        for (size_t j = 0; j < g->nt; j++) {
            if (j == 0)
                y0max = fmax(y0max, g->hmean[j]);
            else
                ymax = fmax(ymax, g->hmean[j] + g->hsd[j]);
        }
    }
    if (ymax > 0 && y0max > 2 * ymax)
        fprintf(f, "  set yrange [0:%.6g]\n  set label 1 \"t = 0 off scale (needle start)\" at graph 0.02, graph 0.96\n",
                1.1 * ymax);
    fprintf(f, "  set xlabel \"cycle t\"\n  set ylabel \"filling height h\"\n"
               "  set key outside right\n  set title \"%s: h(t) with fits h_∞ - "
               "(h_∞ - h_{init}) exp(-t/t_s)\"\n  plot \\\n",
            s->label);
    for (size_t i = 0; i < ng; i++) {
        const group *g = &c->groups[gi[i]];
        fprintf(f, "    \"%s\" index %zu using 1:2 with points pt 7 ps 0.5 lc %zu title ", dat, i, i + 1);
        if (by_init)
            fprintf(f, "\"%s\"", init_label(g->init));
        else
            gp_title_group(f, g);
        fprintf(f, ", \\\n    \"%s\" index %zu using 1:4 with lines lw 2 lc %zu notitle%s\n", dat, i,
                i + 1, i + 1 < ng ? ", \\" : "");
    }
    fs_plot_end(f);
    if ((st = close_out(f, c->figdir, gp, e)))
        return st;
    return run_figure(c, name, e);
}

/* A gnuplot assignment; gnuplot spells a missing value NaN, not nan. */
static void gp_const(FILE *f, const char *name, double v)
{
    if (isfinite(v))
        fprintf(f, "  %s = %.10g\n", name, v);
    else
        fprintf(f, "  %s = NaN\n", name);
}

static fs_status fig_hinf(ctx *c, const series *s, const char *name, fs_error *e)
{
    fs_status st;
    char dat[400], gp[400];
    snprintf(dat, sizeof dat, "%s.dat", name);
    snprintf(gp, sizeof gp, "%s.gp", name);
    FILE *f = open_out(c->figdir, dat, e, &st);
    if (!f)
        return st;
    fprintf(f, "# ell h_inf/h0 err t_s t_s_err h_steady/h0 err\n");
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        fprintf(f, "%lld %.10g %.10g %.10g %.10g %.10g %.10g\n", (long long)g->ell, g->rel,
                isfinite(g->rel_err) ? g->rel_err : 0, g->ts, isfinite(g->ts_err) ? g->ts_err : 0,
                g->srel, isfinite(g->srel_err) ? g->srel_err : 0);
    }
    if ((st = close_out(f, c->figdir, dat, e)))
        return st;
    if (!(f = open_out(c->figdir, gp, e, &st)))
        return st;
    fs_plot_begin(f, name, 900, 650);
    gp_const(f, "A", s->alpha_ok ? exp(s->afit.c0) : NAN);
    gp_const(f, "alpha", s->alpha_ok ? s->alpha : NAN);
    gp_const(f, "ts0", s->ts_ok ? s->tsfit.c0 : NAN);
    gp_const(f, "ts1", s->ts_ok ? s->tsfit.c1 : NAN);
    fprintf(f, "  set multiplot\n  set logscale xy\n  set xlabel \"ℓ\"\n"
               "  set ylabel \"h_∞ / h_0\"\n  set key top left\n"
               "  set title \"%s: α = %.4f ± %.4f\"\n"
               "  plot \"%s\" using 1:2:3 with yerrorbars pt 7 title \"fit of h(t)\", \\\n"
               "       \"%s\" using 1:6:7 with yerrorbars pt 6 title \"steady-state mean\"%s\n",
            s->label, s->alpha, s->alpha_err, dat, dat,
            s->alpha_ok ? ", \\\n       A*x**alpha with lines lw 2 title \"A ℓ^α\"" : "");
    fprintf(f, "  unset logscale\n  unset title\n  set origin 0.55,0.12\n  set size 0.4,0.4\n"
               "  set xlabel \"ℓ\"\n  set ylabel \"t_s\"\n  unset key\n"
               "  plot \"%s\" using 1:4:5 with yerrorbars pt 7%s\n",
            dat, s->ts_ok ? ", ts0 + ts1*x with lines lw 2" : "");
    fs_plot_end(f);
    if ((st = close_out(f, c->figdir, gp, e)))
        return st;
    return run_figure(c, name, e);
}

static fs_status fig_fm(ctx *c, const series *s, const char *name, int collapse, fs_error *e)
{
    fs_status st;
    char dat[400], gp[400];
    snprintf(dat, sizeof dat, "%s.dat", name);
    snprintf(gp, sizeof gp, "%s.gp", name);
    double tau = s->col_ok ? s->col.tau : s->tau_inf;
    FILE *f = open_out(c->figdir, dat, e, &st);
    if (!f)
        return st;
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        if (collapse)
            fprintf(f, "# block %zu: ell = %lld; columns: m/ell^df  m^tau f  error (df = %.6g, tau = %.6g)\n",
                    i, (long long)g->ell, s->df, tau);
        else
            fprintf(f, "# block %zu: ell = %lld; columns: m_center f(m) error count m_lo m_hi\n", i,
                    (long long)g->ell);
        for (size_t j = 0; g->bins_ok && j < g->bins.n; j++) {
            const fs_an_bins *b = &g->bins;
            if (!(b->count[j] > 0))
                continue;
            if (collapse)
                fprintf(f, "%.10g %.10g %.10g\n", b->center[j] / pow((double)g->ell, s->df),
                        pow(b->center[j], tau) * b->density[j], pow(b->center[j], tau) * b->density_err[j]);
            else
                fprintf(f, "%.10g %.10g %.10g %.17g %.0f %.0f\n", b->center[j], b->density[j],
                        b->density_err[j], b->count[j], b->lo[j], b->hi[j] - 1);
        }
        fprintf(f, "\n\n");
    }
    if ((st = close_out(f, c->figdir, dat, e)))
        return st;
    if (!(f = open_out(c->figdir, gp, e, &st)))
        return st;
    fs_plot_begin(f, name, 900, 650);
    fprintf(f, "  set logscale xy\n  set format y \"10^{%%L}\"\n  set key top right\n");
    if (collapse)
        fprintf(f, "  set xlabel \"m / ℓ^{d_f}\"\n  set ylabel \"m^τ f(m)\"\n"
                   "  set title \"%s: collapse with d_f = %.4f, τ = %.4f\"\n",
                s->label, s->df, tau);
    else
        fprintf(f, "  set xlabel \"fragment mass m\"\n  set ylabel \"f(m)\"\n"
                   "  set title \"%s: f(m), logarithmic bins; dashed: power-law fits of the dust range\"\n",
                s->label);
    fprintf(f, "  plot \\\n");
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        fprintf(f, "    \"%s\" index %zu using 1:2 with linespoints pt 7 ps 0.6 lc %zu title ", dat, i, i + 1);
        gp_title_group(f, g);
        fprintf(f, "%s\n", i + 1 < s->ng || (!collapse && g->tau_ok) ? ", \\" : "");
        /* the power law fitted over the dust range, dashed */
        if (!collapse && g->tau_ok) {
            int more = i + 1 < s->ng;
            fprintf(f, "    [%.6g:%.6g] exp(%.10g) * x**(-%.10g) with lines dashtype 2 lw 2 lc %zu notitle%s\n",
                    g->tau.m_lo, g->tau.m_hi, g->tau.ln_amp, g->tau.tau, i + 1, more ? ", \\" : "");
        }
    }
    fs_plot_end(f);
    if ((st = close_out(f, c->figdir, gp, e)))
        return st;
    return run_figure(c, name, e);
}

static fs_status fig_tau(ctx *c, const series *s, const char *name, fs_error *e)
{
    fs_status st;
    char dat[400], gp[400];
    snprintf(dat, sizeof dat, "%s.dat", name);
    snprintf(gp, sizeof gp, "%s.gp", name);
    FILE *f = open_out(c->figdir, dat, e, &st);
    if (!f)
        return st;
    fprintf(f, "# 1/ell tau err ell m_lo m_hi\n");
    for (size_t i = 0; i < s->ng; i++) {
        const group *g = &c->groups[s->g[i]];
        if (g->tau_ok)
            fprintf(f, "%.10g %.10g %.10g %lld %g %g\n", 1.0 / (double)g->ell, g->tau.tau,
                    g->tau.tau_err, (long long)g->ell, g->tau.m_lo, g->tau.m_hi);
    }
    fprintf(f, "\n\n# estimators at 1/ell = 0: x tau err label-index (0 fit, 1 mom, 2 col)\n");
    fprintf(f, "0 %.10g %.10g 0\n", s->tau_inf, isfinite(s->tau_inf_err) ? s->tau_inf_err : 0);
    fprintf(f, "\n\n0 %.10g %.10g 1\n", s->tau_mom, isfinite(s->tau_mom_err) ? s->tau_mom_err : 0);
    fprintf(f, "\n\n0 %.10g %.10g 2\n", s->col.tau, isfinite(s->col.tau_err) ? s->col.tau_err : 0);
    if ((st = close_out(f, c->figdir, dat, e)))
        return st;
    if (!(f = open_out(c->figdir, gp, e, &st)))
        return st;
    fs_plot_begin(f, name, 900, 650);
    gp_const(f, "c0", s->tauinf_ok ? s->tfit.c0 : NAN);
    gp_const(f, "c1", s->tauinf_ok ? s->tfit.c1 : NAN);
    fprintf(f, "  set xlabel \"1/ℓ\"\n  set ylabel \"τ\"\n  set key bottom left\n"
               "  set xrange [-0.01:*]\n"
               "  set title \"%s: τ(ℓ) and its extrapolation τ_∞ = %.4f ± %.4f\"\n"
               "  plot \"%s\" index 0 using 1:2:3 with yerrorbars pt 7 title \"power-law fit of the dust range\"",
            s->label, s->tau_inf, s->tau_inf_err, dat);
    if (isfinite(s->tau_inf))
        fprintf(f, ", \\\n       \"%s\" index 1 using 1:2:3 with yerrorbars pt 5 ps 1.3 title \"τ_∞ (fit, extrapolated)\"", dat);
    if (isfinite(s->tau_mom))
        fprintf(f, ", \\\n       \"%s\" index 2 using ($1+0.002):2:3 with yerrorbars pt 9 ps 1.3 title \"τ_{mom}\"", dat);
    if (isfinite(s->col.tau))
        fprintf(f, ", \\\n       \"%s\" index 3 using ($1+0.004):2:3 with yerrorbars pt 11 ps 1.3 title \"τ_{col}\"", dat);
    if (s->tauinf_ok)
        fprintf(f, ", \\\n       [0:*] c0 + c1*x with lines lw 2 title \"linear in 1/ℓ\"");
    fprintf(f, "\n");
    fs_plot_end(f);
    if ((st = close_out(f, c->figdir, gp, e)))
        return st;
    return run_figure(c, name, e);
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

static fs_status write_summary(ctx *c, fs_error *e)
{
    fs_status st;
    FILE *f = open_out(c->o->out, "summary.csv", e, &st);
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
        const chapter *ch = chapter_for(s->model, s->variant);
        fprintf(f, "%s,%s,%s,%lld,%d,%zu,%zu", s->model, s->variant, init_label(s->init), (long long)s->L,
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
    if ((st = close_out(f, c->o->out, "summary.csv", e)))
        return st;

    if (!(f = open_out(c->o->out, "groups.csv", e, &st)))
        return st;
    fprintf(f, "model,variant,init,ell,runs,L,N,h0,h_inf_over_h0,h_inf_over_h0_err,h_steady_over_h0,"
               "h_steady_over_h0_err,t_s,t_s_err,h_init_over_h0,tau,tau_err,dust_m_lo,dust_m_hi,"
               "m_peak,mean_mass,mean_mass_err,dir\n");
    for (size_t i = 0; i < c->ngroups; i++) {
        const group *g = &c->groups[i];
        const fs_an_run *r = &c->runs[g->run[0]];
        /* N: the run with the lowest seed's (runs.csv has every run's) */
        fprintf(f, "%s,%s,%s,%lld,%zu,%lld,%lld", g->model, g->variant, init_label(g->init),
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
    return close_out(f, c->o->out, "groups.csv", e);
}

static void md_fig(FILE *f, const ctx *c, const char *name, const char *caption)
{
    fprintf(f, "![%s](figures/%s.png)\n\n*%s.* Script `figures/%s.gp`, data `figures/%s.dat`, "
               "vector image `figures/%s.svg`%s.\n\n",
            caption, name, caption, name, name, name, c->gnuplot_found ? "" : " (made when gnuplot runs)");
}

static fs_status write_report(ctx *c, fs_error *e)
{
    fs_status st;
    FILE *f = open_out(c->o->out, "report.md", e, &st);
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
            fprintf(f, in_fit_range(c->o, l) ? "%s%lld" : "%s(%lld)", k ? ", " : "", (long long)l);
        }
        fprintf(f, " | %s | %s | %s | %s | %s | %s | %s | %s |\n", a, b, t1, t2, t3, r1, r2, r3);
        const chapter *ch = chapter_for(s->model, s->variant);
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
            sanitize(name);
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
    return close_out(f, c->o->out, "report.md", e);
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
            scopy(dst[k], FS_PATH_MAX, rel);
        else
            warn(c, "snapshot of %s not made: %s", src[k], e.msg);
    }
    progress(c, "snapshots", gi + 1, c->ngroups);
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
    for (size_t i = 0; i < c->nser; i++)
        free(c->ser[i].g);
    free(c->ser);
    for (size_t i = 0; i < c->nskipped; i++)
        free(c->skipped[i]);
    free(c->skipped);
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

static fs_status build_groups(ctx *c, fs_error *e)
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
            snprintf(pre, sizeof pre, "%s_%s_%s", r->model, r->variant, init_label(r->init));
            snprintf(suf, sizeof suf, "_L%lld_ell%lld", (long long)r->L, (long long)r->ell);
            key_name(g->name, sizeof g->name, pre, suf);
            sanitize(g->name);
        }
        g->run[g->nrun++] = i;
        if (r->N < g->N_min)
            g->N_min = r->N;
        if (r->N > g->N_max)
            g->N_max = r->N;
    }
    for (size_t j = 0; j < c->ngroups; j++)
        if (c->groups[j].N_min != c->groups[j].N_max)
            warn(c, "group %s: runs differ in N (%lld to %lld); pooled anyway, every height is "
                    "divided by its own run's h0", c->groups[j].name, (long long)c->groups[j].N_min,
                 (long long)c->groups[j].N_max);
    /* Sort groups by (model, variant, init, L, ell) for a stable report. */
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
    c->ser = calloc(c->ngroups, sizeof *c->ser);
    if (!c->ser)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    for (size_t i = 0; i < c->ngroups; i++) {
        const group *g = &c->groups[i];
        series *s = c->nser ? &c->ser[c->nser - 1] : NULL;
        if (!s || strcmp(s->model, g->model) || strcmp(s->variant, g->variant) || strcmp(s->init, g->init) ||
            s->L != g->L) {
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
            snprintf(pre, sizeof pre, "%s_%s_%s", g->model, g->variant, init_label(g->init));
            snprintf(suf, sizeof suf, "_L%lld", (long long)g->L);
            key_name(s->name, sizeof s->name, pre, suf);
            sanitize(s->name);
            if ((size_t)snprintf(s->label, sizeof s->label, "%s %s %s L = %lld", g->model, g->variant,
                                 init_label(g->init), (long long)g->L) >= sizeof s->label)
                s->label[sizeof s->label - 1] = '\0';
            /* gnuplot's enhanced text: no quotes, escapes, sub- or superscripts */
            for (char *q = s->label; *q; q++)
                if (*q == '"' || *q == '\\' || *q == '_' || *q == '^' || *q == '{' || *q == '}' || *q == '@' || *q == '&' || *q == '~')
                    *q = ' ';
        }
        s->g[s->ng++] = i;
        s->nruns += g->nrun;
    }
    return FS_OK;
}

fs_status fs_an_analyze(const char *const *paths, size_t npaths, const fs_an_options *o,
                        fs_error *e)
{
    ctx c;
    memset(&c, 0, sizeof c);
    c.o = o;
    if (!o->out || !*o->out)
        return fs_fail(e, FS_EINVAL, "--out: a report directory is required");
    if (npaths == 0)
        return fs_fail(e, FS_EINVAL, "no run directory given");
    fs_an_paths dirs = {0};
    fs_status st = FS_OK;
    for (size_t i = 0; i < npaths && st == FS_OK; i++) {
        fs_error fe;
        fs_status s1 = fs_an_find_runs(paths[i], &dirs, &fe);
        if (s1 == FS_EINVAL && o->skip_bad) {
            warn(&c, "skipping %s", fe.msg);
        } else if (s1) {
            st = s1;
            *e = fe;
        }
    }
    if (st) {
        fs_an_paths_free(&dirs);
        return st;
    }
    struct stat *seen = calloc(dirs.n + 1, sizeof *seen);   /* identities of the dirs read */
    size_t nseen = 0;
    c.runs = calloc(dirs.n + 1, sizeof *c.runs);
    c.skipped = calloc(dirs.n + 1, sizeof *c.skipped);
    if (!c.runs || !c.skipped || !seen) {
        free(seen);
        fs_an_paths_free(&dirs);
        free_ctx(&c);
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
            warn(&c, "%s: given more than once, read once", dirs.path[i]);
            continue;
        }
        fs_error fe;
        fs_status s1 = fs_an_run_load(dirs.path[i], &c.runs[c.nruns], &fe);
        if (s1 == FS_OK) {
            c.nruns++;
        } else if (s1 == FS_EINVAL && o->skip_bad) {
            warn(&c, "skipping %s", fe.msg);
            c.skipped[c.nskipped++] = strdup(fe.msg);
        } else {
            *e = fe;
            st = s1;
            break;
        }
        progress(&c, "reading", i + 1, dirs.n);
    }
    fs_an_paths_free(&dirs);
    free(seen);
    if (st == FS_OK && c.nruns == 0)
        st = fs_fail(e, FS_EINVAL, "no complete run directory to analyse");
    if (st == FS_OK) {
        c.res = calloc(c.nruns, sizeof *c.res);
        if (!c.res)
            st = fs_fail(e, FS_ENOMEM, "out of memory");
    }
    for (size_t i = 0; st == FS_OK && i < c.nruns; i++) {
        analyse_run(o, &c.runs[i], &c.res[i]);
        progress(&c, "fitting runs", i + 1, c.nruns);
    }
    if (st == FS_OK)
        st = build_groups(&c, e);
    for (size_t i = 0; st == FS_OK && i < c.ngroups; i++)
        st = analyse_group(&c, &c.groups[i], e);
    for (size_t i = 0; st == FS_OK && i < c.nser; i++)
        analyse_series(&c, &c.ser[i]);
    if (st == FS_OK)
        st = fs_an_mkdirs(o->out, e);
    if (st == FS_OK && (size_t)snprintf(c.figdir, sizeof c.figdir, "%s/figures", o->out) >= sizeof c.figdir)
        st = fs_fail(e, FS_EINVAL, "path too long: %s", o->out);
    if (st == FS_OK)
        st = fs_an_mkdirs(c.figdir, e);
    for (size_t i = 0; st == FS_OK && i < c.ngroups; i++)
        st = write_group_files(&c, &c.groups[i], e);
    c.gnuplot_found = o->gnuplot && fs_plot_have_gnuplot();
    size_t nfig = 0, done = 0;
    for (size_t i = 0; i < c.nser; i++)
        nfig += 5;
    for (size_t i = 0; st == FS_OK && i < c.nser; i++) {
        series *s = &c.ser[i];
        int any_bins = 0, any_tau = 0;
        for (size_t k = 0; k < s->ng; k++) {
            any_bins |= c.groups[s->g[k]].bins_ok;
            any_tau |= c.groups[s->g[k]].tau_ok;
        }
        char name[300];
        snprintf(name, sizeof name, "ht_%s", s->name);
        st = fig_ht(&c, s, s->g, s->ng, name, 0, e);
        s->fig_ht = st == FS_OK;
        progress(&c, "figures", ++done, nfig);
        snprintf(name, sizeof name, "hinf_%s", s->name);
        if (!st && (s->fig_hinf = isfinite(c.groups[s->g[0]].rel) || s->ng > 1))
            st = fig_hinf(&c, s, name, e);
        progress(&c, "figures", ++done, nfig);
        snprintf(name, sizeof name, "fm_%s", s->name);
        if (!st && (s->fig_fm = any_bins))
            st = fig_fm(&c, s, name, 0, e);
        progress(&c, "figures", ++done, nfig);
        snprintf(name, sizeof name, "collapse_%s", s->name);
        if (!st && (s->fig_col = any_bins && s->alpha_ok && (s->col_ok || s->tauinf_ok)))
            st = fig_fm(&c, s, name, 1, e);
        progress(&c, "figures", ++done, nfig);
        snprintf(name, sizeof name, "tau_%s", s->name);
        if (!st && (s->fig_tau = any_tau))
            st = fig_tau(&c, s, name, e);
        progress(&c, "figures", ++done, nfig);
    }
    for (size_t i = 0; st == FS_OK && i < c.ngroups; i++) {
        const group *g = &c.groups[i];
        if (strcmp(g->init, "dense"))
            continue;
        for (size_t j = 0; st == FS_OK && j < c.ngroups; j++) {
            const group *h = &c.groups[j];
            if (strcmp(h->init, "needle") || strcmp(h->model, g->model) ||
                strcmp(h->variant, g->variant) || h->L != g->L || h->ell != g->ell)
                continue;
            size_t pair[2] = {i, j};
            char name[300];
            series tmp;
            memset(&tmp, 0, sizeof tmp);
            snprintf(tmp.label, sizeof tmp.label, "%s %s L = %lld ℓ = %lld", g->model, g->variant,
                     (long long)g->L, (long long)g->ell);
            snprintf(name, sizeof name, "ht_dense_needle_%s_%s_L%lld_ell%lld", g->model, g->variant,
                     (long long)g->L, (long long)g->ell);
            sanitize(name);
            st = fig_ht(&c, &tmp, pair, 2, name, 1, e);
        }
    }
    for (size_t i = 0; st == FS_OK && o->snapshots && i < c.ngroups; i++)
        render_snapshots(&c, &c.groups[i], i);
    if (st == FS_OK)
        st = write_summary(&c, e);
    if (st == FS_OK)
        st = write_report(&c, e);
    free_ctx(&c);
    return st;
}
